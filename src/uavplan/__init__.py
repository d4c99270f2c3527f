"""uavplan: route planning for a UAV through a 3-D field of positioning-error correction points.

The main entry points:

- :func:`uavplan.instance.load_instance` reads a field (CSV or the official XLSX);
- :func:`uavplan.route.evaluate_route` evaluates a route exactly;
- :func:`uavplan.solvers.exact.solve_exact` finds the proven-optimal route;
- ``uavplan`` on the command line does all of it.
"""

from __future__ import annotations

__version__ = "0.1.0"

from .errors import ConfigError, InstanceError, RouteError, UavplanError
from .instance import PRESETS, Instance, Limits, load_instance
from .route import evaluate_route

__all__ = [
    "__version__",
    "Instance",
    "Limits",
    "PRESETS",
    "load_instance",
    "evaluate_route",
    "UavplanError",
    "InstanceError",
    "RouteError",
    "ConfigError",
]

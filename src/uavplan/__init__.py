"""uavplan: route planning for a UAV through a 3-D field of positioning-error correction points.

The main entry points:

- :func:`load_instance` reads a field (CSV, the official XLSX, or a packaged dataset by name);
- :func:`evaluate_route` evaluates a route exactly;
- :func:`solve` runs any registered algorithm (``exact`` by default: proven optima);
- ``uavplan`` on the command line does all of it.

Names are loaded on first use, so ``import uavplan`` is cheap.

Examples
--------
>>> import uavplan
>>> field = uavplan.load_instance("gmcm2019-1")
>>> result = uavplan.solve(field)
>>> result
Result(exact, length: 103,516.89 m, 9 corrections, proven optimal, success probability 0.512)
>>> uavplan.solve(field, objective="corrections").corrections
8
>>> round(uavplan.solve(field, algorithm="gavns+", seed=1, generations=50).length, 2)
103516.89
"""

from __future__ import annotations

from .version import __version__

from typing import Any

__all__ = [
    "__version__",
    "Instance",
    "Limits",
    "PRESETS",
    "Result",
    "load_instance",
    "evaluate_route",
    "solve",
    "UavplanError",
    "InstanceError",
    "RouteError",
    "ConfigError",
    "OutputError",
]

def __getattr__(name: str):
    # Loaded on first use, so that "import uavplan" (and "uavplan --help") stays cheap.
    if name in ("Instance", "Limits", "PRESETS"):
        from . import instance as module
    elif name == "Result":
        from .solvers import result as module
    elif name == "load_instance":
        from .formats import load as module
    elif name == "evaluate_route":
        from . import route as module
    elif name in ("UavplanError", "InstanceError", "RouteError", "ConfigError", "OutputError"):
        from . import errors as module
    else:
        raise AttributeError(f"module 'uavplan' has no attribute {name!r}")
    return getattr(module, name)


def __dir__():
    return sorted(set(globals()) | set(__all__))


def solve(instance, algorithm: str = "exact", *, objective: str | None = None, seed: int | None = None,
          config: Any = None, progress=None, **settings):
    """Solve ``instance`` with a registered algorithm.

    Parameters
    ----------
    instance : Instance
    algorithm : str
        ``exact`` (default), ``gavns``, ``ga``, ``gavns+`` or a registered plug-in.
    objective : str, optional
        One of :data:`uavplan.objectives.OBJECTIVES` (default ``length``, or the config's).
    seed : int, optional
        Seed of the run's ``numpy.random.default_rng`` (metaheuristics).
    config : config object or mapping, optional
        The algorithm's settings; ``settings`` given as keywords are merged into it.
    progress : callable, optional
        ``progress(generation, generations, best_length)`` for metaheuristics.

    Returns
    -------
    Result

    Raises
    ------
    ConfigError
        An unknown algorithm, objective or setting (named, with the known ones), a value out of
        range, or a bad seed.
    """
    from .solvers import config_for, solve as solve_with

    if settings:
        base = config.as_dict() if hasattr(config, "as_dict") else dict(config or {})
        base.update(settings)
        config = base
    return solve_with(algorithm, instance, config_for(algorithm, config, objective), seed=seed, progress=progress)

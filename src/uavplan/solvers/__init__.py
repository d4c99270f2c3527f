"""Solvers. Each has the shape ``solve_<name>(instance, config, rng) -> Result``.

:func:`solve` dispatches by algorithm name (the CLI's ``--algorithm``), seeds the generator
from the seed and records the seed in the result.
"""

from __future__ import annotations

import numpy as np

from ..config import ExactConfig, GAConfig, GAVNSConfig
from ..errors import ConfigError
from .base import History, Result
from .exact import solve_exact
from .ga import solve_ga
from .gavns import PLUS_DEFAULTS, solve_gavns, solve_gavns_plus

__all__ = [
    "ALGORITHMS", "Result", "History", "solve_exact", "solve_ga", "solve_gavns", "solve_gavns_plus", "make_config",
    "solve",
]

#: Algorithm names accepted by :func:`solve` and the CLI.
ALGORITHMS = ("exact", "gavns", "ga", "gavns+")

_METAHEURISTIC_OBJECTIVES = ("length", "reliability")


def make_config(algorithm: str, objective: str = "length", **options):
    """The config of ``algorithm`` with the given settings (unknown settings are an error)."""
    if algorithm == "exact":
        if options:
            raise ConfigError(f"the exact solver takes no {', '.join(sorted(options))} setting")
        return ExactConfig(objective=objective)
    if algorithm not in ALGORITHMS:
        raise ConfigError(f"unknown algorithm {algorithm!r} (known: {', '.join(ALGORITHMS)})")
    if objective not in _METAHEURISTIC_OBJECTIVES:
        raise ConfigError(f"{algorithm} supports the objectives {', '.join(_METAHEURISTIC_OBJECTIVES)}, "
                          f"not {objective!r}; use --algorithm exact")
    base = dict(PLUS_DEFAULTS) if algorithm == "gavns+" else {}
    base.update(options)
    cls = GAConfig if algorithm == "ga" else GAVNSConfig
    try:
        return cls(objective=objective, **base)
    except TypeError as error:
        raise ConfigError(f"{algorithm}: {error}") from None


def solve(algorithm: str, instance, config=None, seed: int | None = None, progress=None) -> Result:
    """Run ``algorithm`` on ``instance`` with ``config`` and ``numpy.random.default_rng(seed)``.

    ``progress`` is None or a callback ``(generation, generations, best_length)``.
    """
    rng = np.random.default_rng(seed)
    if config is None:
        config = make_config(algorithm)
    if algorithm == "exact":
        return solve_exact(instance, config, rng)
    solver = {"ga": solve_ga, "gavns": solve_gavns, "gavns+": solve_gavns_plus}.get(algorithm)
    if solver is None:
        raise ConfigError(f"unknown algorithm {algorithm!r} (known: {', '.join(ALGORITHMS)})")
    result = solver(instance, config, rng, progress=progress).with_changes(seed=seed)
    if instance.has_unreliable and result.feasible and result.success_probability is None:
        from ..unreliable import success_probability

        result = result.with_changes(success_probability=success_probability(instance, result.route))
    return result

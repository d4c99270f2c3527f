"""Solvers. Each has the shape ``solve_<name>(instance, config, rng) -> Result``.

:func:`solve` dispatches by algorithm name (the CLI's ``--algorithm``) and seeds the
generator from the seed.
"""

from __future__ import annotations

import numpy as np

from ..config import ExactConfig
from ..errors import ConfigError
from .base import History, Result
from .exact import solve_exact

__all__ = ["ALGORITHMS", "Result", "History", "solve_exact", "make_config", "solve"]

#: Algorithm names accepted by :func:`solve` and the CLI.
ALGORITHMS = ("exact",)


def make_config(algorithm: str, objective: str = "length", **options):
    """The config of ``algorithm`` with the given settings (unknown settings are an error)."""
    if algorithm == "exact":
        if options:
            raise ConfigError(f"the exact solver takes no {', '.join(sorted(options))} setting")
        return ExactConfig(objective=objective)
    raise ConfigError(f"unknown algorithm {algorithm!r} (known: {', '.join(ALGORITHMS)})")


def solve(algorithm: str, instance, config=None, seed: int | None = None, progress: bool = False) -> Result:
    """Run ``algorithm`` on ``instance`` with ``config`` and a generator seeded by ``seed``."""
    rng = np.random.default_rng(seed)
    if algorithm == "exact":
        return solve_exact(instance, config, rng)
    raise ConfigError(f"unknown algorithm {algorithm!r} (known: {', '.join(ALGORITHMS)})")

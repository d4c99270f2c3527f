"""What every solver returns: the :class:`Result`."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

__all__ = ["Result", "History"]


@dataclass(frozen=True)
class History:
    """Per-generation record of a metaheuristic run (empty for exact solvers).

    All arrays have one entry per generation (generation 0 is the initial population).

    Attributes
    ----------
    best_length : best feasible length so far (m), ``inf`` before the first feasible one
    mean_length : mean length over the feasible individuals of the population (m)
    feasible_share : share of the population that is feasible
    evaluations : route evaluations so far
    seconds : wall time so far
    best_probability : success probability of the best so far (reliability objective), or None
    """

    best_length: np.ndarray
    mean_length: np.ndarray
    feasible_share: np.ndarray
    evaluations: np.ndarray
    seconds: np.ndarray
    best_probability: np.ndarray | None = None

    @classmethod
    def empty(cls) -> "History":
        z = np.zeros(0)
        return cls(z, z, z, np.zeros(0, np.int64), z)

    def __len__(self) -> int:
        return int(self.best_length.shape[0])

    def as_dict(self) -> dict[str, list]:
        def clean(values):
            return [None if not math.isfinite(float(v)) else float(v) for v in values]

        data = {
            "best_length_m": clean(self.best_length),
            "mean_length_m": clean(self.mean_length),
            "feasible_share": [float(v) for v in self.feasible_share],
            "evaluations": [int(v) for v in self.evaluations],
            "seconds": [float(v) for v in self.seconds],
        }
        if self.best_probability is not None:
            data["best_success_probability"] = [float(v) for v in self.best_probability]
        return data

    @classmethod
    def from_dict(cls, data: dict) -> "History":
        def back(values):
            return np.array([math.inf if v is None else v for v in values], dtype=float)

        return cls(
            back(data.get("best_length_m", [])),
            back(data.get("mean_length_m", [])),
            np.asarray(data.get("feasible_share", []), dtype=float),
            np.asarray(data.get("evaluations", []), dtype=np.int64),
            np.asarray(data.get("seconds", []), dtype=float),
            np.asarray(data["best_success_probability"], dtype=float) if "best_success_probability" in data else None,
        )


@dataclass(frozen=True)
class Result:
    """The outcome of one solver run.

    Attributes
    ----------
    route : tuple of int
        Point ids from A to B; empty when no feasible route was found.
    length : float
        Flown length (m) in the instance's flight model; ``inf`` when infeasible.
    corrections : int
        Number of correction points on the route.
    feasible : bool
    history : History
        Per-generation record (metaheuristics only).
    evaluations : int
        Route evaluations (metaheuristics) or labels created (exact solvers).
    seconds : float
        Wall time of the solve.
    seed : int or None
        The seed of the run, when a metaheuristic was seeded.
    algorithm : str
    objective : str
    optimal : bool or None
        True when optimality is proven, False when a proof was attempted and did not close,
        None for metaheuristics (no claim).
    lower_bound : float or None
        Proven lower bound on the optimum (m); equals ``length`` when optimal.
    front : tuple of Result
        For the Pareto objectives, every non-dominated result, in increasing length.
    success_probability : float or None
        Exact probability that the route's checks all pass (instances with unreliable points).
    message : str or None
        Why no route was found, or other notes for the user.
    stats : dict
        Solver counters (labels created, partial routes expanded, ...).
    """

    route: tuple[int, ...]
    length: float
    corrections: int
    feasible: bool
    history: History = field(default_factory=History.empty)
    evaluations: int = 0
    seconds: float = 0.0
    seed: int | None = None
    algorithm: str = ""
    objective: str = "length"
    optimal: bool | None = None
    lower_bound: float | None = None
    front: tuple["Result", ...] = ()
    success_probability: float | None = None
    message: str | None = None
    stats: dict[str, Any] = field(default_factory=dict)

    @property
    def gap(self) -> float | None:
        """Relative gap between the length and the proven lower bound (0 when optimal)."""
        if self.lower_bound is None or not self.feasible or not math.isfinite(self.length):
            return None
        if self.length == 0:
            return 0.0
        return max(0.0, (self.length - self.lower_bound) / self.length)

    def with_changes(self, **changes) -> "Result":
        return replace(self, **changes)

    @classmethod
    def infeasible(cls, algorithm: str, objective: str, message: str, **extra) -> "Result":
        return cls(route=(), length=math.inf, corrections=0, feasible=False, algorithm=algorithm,
                   objective=objective, message=message, **extra)

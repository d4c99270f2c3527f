"""What every solver returns: the :class:`Result`, with its per-generation :class:`History`.

:meth:`Result.to_dict` gives the JSON contract (``route``, ``length_m``, ``corrections``,
``feasible``, ``optimal`` ...; given the instance, also the field's context, the per-point
``points`` and the per-leg ``legs``: what ``uavplan solve --json`` writes), and
:meth:`Result.from_dict` reads it back, keeping the keys of the field's context, so that
``Result.from_dict(data).to_dict() == data`` key for key.

Examples
--------
>>> from uavplan.solvers.result import Result
>>> result = Result(route=(0, 5, 9), length=20_000.0, corrections=1, feasible=True, algorithm="exact",
...                 optimal=True, lower_bound=20_000.0)
>>> result
Result(exact, length: 20,000.00 m, 1 correction, proven optimal)
>>> Result.from_dict(result.to_dict()) == result
True
>>> Result.infeasible("exact", "length", "no route")
Result(exact, length: no feasible route (no route))
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

__all__ = ["Result", "History", "with_success_probability"]


def _finite(value) -> float | None:
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


@dataclass(frozen=True, eq=False, repr=False)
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

    def __repr__(self) -> str:
        if not len(self):
            return "History(empty)"
        return f"History({len(self) - 1} generations, best {self.best_length[-1]:,.2f} m)"

    def __eq__(self, other) -> bool:
        if not isinstance(other, History):
            return NotImplemented
        names = ("best_length", "mean_length", "feasible_share", "evaluations", "seconds")
        same = all(np.array_equal(getattr(self, n), getattr(other, n)) for n in names)
        if (self.best_probability is None) != (other.best_probability is None):
            return False
        return same and (self.best_probability is None or np.array_equal(self.best_probability,
                                                                          other.best_probability))

    def as_dict(self) -> dict[str, list]:
        data = {
            "best_length_m": [_finite(v) for v in self.best_length],
            "mean_length_m": [_finite(v) for v in self.mean_length],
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


class _ClassOnly:
    """A classmethod that is not reachable from instances: ``result.infeasible`` would always
    be truthy (a bound method), a trap next to ``result.feasible``."""

    def __init__(self, function) -> None:
        self.function = function
        self.__doc__ = function.__doc__

    def __get__(self, instance, owner):
        if instance is not None:
            raise AttributeError("Result.infeasible(...) builds a result without a route; to ask whether a result "
                                 "has one, use result.feasible")
        return self.function.__get__(owner, type(owner))


@dataclass(frozen=True, repr=False)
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
        For the front objectives, every non-dominated result, in increasing length.
    success_probability : float or None
        Exact probability that the route's checks all pass (instances with unreliable points).
    message : str or None
        Why no route was found, or other notes for the user.
    stats : dict
        Solver counters (labels created, partial routes expanded, ...).
    settings : dict
        Every setting of the config the run used (:func:`uavplan.solvers.solve` records it).
    context : dict
        The JSON keys of the field's context read by :meth:`from_dict` (``instance``,
        ``limits``, ``points``, ``legs`` ...), written back by :meth:`to_dict`; not compared.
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
    settings: dict[str, Any] = field(default_factory=dict, compare=False, repr=False)
    context: dict[str, Any] = field(default_factory=dict, compare=False, repr=False)

    def __repr__(self) -> str:
        head = f"{self.algorithm or 'result'}, {self.objective}"
        if not self.feasible:
            return f"Result({head}: no feasible route" + (f" ({self.message})" if self.message else "") + ")"
        plural = "" if self.corrections == 1 else "s"
        claim = {True: "proven optimal", False: "not proven optimal", None: "heuristic"}[self.optimal]
        text = f"Result({head}: {self.length:,.2f} m, {self.corrections} correction{plural}, {claim}"
        if self.front:
            text += f", front of {len(self.front)}"
        if self.success_probability is not None and self.success_probability < 1.0:
            text += f", success probability {self.success_probability:.4g}"
        return text + ")"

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

    @_ClassOnly
    def infeasible(cls, algorithm: str, objective: str, message: str, **extra) -> "Result":
        """A result without a route, with ``message`` saying why."""
        return cls(route=(), length=math.inf, corrections=0, feasible=False, algorithm=algorithm,
                   objective=objective, message=message, **extra)

    # -- the JSON contract ----------------------------------------------------------------------
    def to_dict(self, instance=None, preset_name: str | None = None, header: bool = True) -> dict[str, Any]:
        """The JSON contract: the result's keys; with ``instance``, also the field's context
        (``instance``, ``limits``, ``flight_model`` ..., unless ``header`` is False), the
        per-point ``points`` and per-leg ``legs`` of the route and of each front entry (what
        ``uavplan solve --json`` writes). Without it, the context a :meth:`from_dict` read.

        Infinite lengths become None; ``front`` entries are dictionaries of the same shape.
        """
        data: dict[str, Any] = dict(self.context) if instance is None else {}
        if instance is not None and header:
            from ..formats.results import instance_header

            data.update(instance_header(instance, preset_name))
        data.update(self._own_keys())
        if self.front:
            data["front"] = [entry.to_dict() for entry in self.front]
        if instance is not None:
            from ..formats.results import with_rows

            with_rows(instance, data)
        return data

    def _own_keys(self) -> dict[str, Any]:
        data: dict[str, Any] = {
            "algorithm": self.algorithm,
            "objective": self.objective,
            "route": [int(point) for point in self.route],
            "length_m": _finite(self.length),
            "corrections": int(self.corrections),
            "feasible": bool(self.feasible),
            "optimal": self.optimal,
            "lower_bound_m": _finite(self.lower_bound),
            "gap": _finite(self.gap),
            "seconds": float(self.seconds),
            "seed": self.seed,
            "evaluations": int(self.evaluations),
            "success_probability": self.success_probability,
            "message": self.message,
            "stats": {key: (_finite(value) if isinstance(value, float) else value) for key, value in self.stats.items()},
        }
        if len(self.history):
            data["history"] = self.history.as_dict()
        if self.settings:
            data["settings"] = {key: list(value) if isinstance(value, tuple) else value
                                for key, value in self.settings.items()}
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "Result":
        """A result from its JSON form (:meth:`to_dict`, or a whole ``uavplan solve --json``
        file; unknown keys are ignored)."""
        length = data.get("length_m")
        feasible = bool(data.get("feasible", False))
        return cls(
            route=tuple(int(point) for point in data.get("route") or ()),
            length=float(length) if length is not None else math.inf,
            corrections=int(data.get("corrections") or 0),
            feasible=feasible,
            history=History.from_dict(data["history"]) if data.get("history") else History.empty(),
            evaluations=int(data.get("evaluations") or 0),
            seconds=float(data.get("seconds") or 0.0),
            seed=data.get("seed"),
            algorithm=str(data.get("algorithm") or ""),
            objective=str(data.get("objective") or "length"),
            optimal=data.get("optimal"),
            lower_bound=data.get("lower_bound_m"),
            front=tuple(cls.from_dict(entry) for entry in data.get("front") or ()),
            success_probability=data.get("success_probability"),
            message=data.get("message"),
            stats=dict(data.get("stats") or {}),
            settings=dict(data.get("settings") or {}),
            context={key: value for key, value in data.items() if key not in _OWN_KEYS},
        )


#: The keys :meth:`Result.to_dict` makes from the result itself (the rest is the field's context).
_OWN_KEYS = frozenset(("algorithm", "objective", "route", "length_m", "corrections", "feasible", "optimal",
                       "lower_bound_m", "gap", "seconds", "seed", "evaluations", "success_probability", "message",
                       "stats", "history", "front", "settings"))


def with_success_probability(instance, result: Result) -> Result:
    """``result`` with the exact success probability of its route (and of each front entry) on
    a field with unreliable points, where the method did not state it."""
    if not instance.has_unreliable or not result.feasible or result.success_probability is not None:
        return result
    from ..probability import success_probability

    front = tuple(entry if entry.success_probability is not None
                  else entry.with_changes(success_probability=success_probability(instance, entry.route))
                  for entry in result.front)
    return result.with_changes(success_probability=success_probability(instance, result.route), front=front)

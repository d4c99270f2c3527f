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

from ..errors import ResultError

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
        """A history from its JSON form (:meth:`as_dict`).

        Raises
        ------
        ResultError
            Not an object, a column that is not a list of numbers, or columns of different lengths.
        """
        if not isinstance(data, dict):
            raise ResultError(f"history must be an object of columns, got {_json_type(data)}")

        def column(key: str, dtype, lengths: bool = False):
            values = data.get(key, [])
            if not isinstance(values, list) or not all(
                    (value is None and lengths) or (_number(value) and (dtype is float or float(value).is_integer()))
                    for value in values):
                raise ResultError(f"history.{key} must be a list of numbers")
            return np.array([math.inf if value is None else value for value in values], dtype=dtype)

        history = cls(column("best_length_m", float, True), column("mean_length_m", float, True),
                      column("feasible_share", float), column("evaluations", np.int64), column("seconds", float),
                      column("best_success_probability", float) if "best_success_probability" in data else None)
        sizes = {len(history.best_length), len(history.mean_length), len(history.feasible_share),
                 len(history.evaluations), len(history.seconds)}
        if history.best_probability is not None:
            sizes.add(len(history.best_probability))
        if len(sizes) > 1:
            raise ResultError("history: its columns must have one entry per generation each")
        return history


def _json_type(value) -> str:
    return {dict: "an object", list: "a list", str: "a string", bool: "true or false", type(None): "null"}.get(
        type(value), type(value).__name__)


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _read(data: dict, key: str, kind: str, default=None):
    """``data[key]`` checked to be of ``kind`` (or ``default`` when absent or null)."""
    value = data.get(key)
    if value is None:
        return default
    ok = {"number": lambda v: _number(v) and math.isfinite(v),
          "count": lambda v: _number(v) and float(v).is_integer() and 0 <= v < 2 ** 63,
          "integer": lambda v: _number(v) and float(v).is_integer() and abs(v) < 2 ** 63,
          "boolean": lambda v: isinstance(v, bool), "text": lambda v: isinstance(v, str),
          "object": lambda v: isinstance(v, dict), "list": lambda v: isinstance(v, list)}[kind](value)
    if not ok:
        wanted = {"number": "a finite number", "count": "a whole number >= 0", "integer": "an integer",
                  "boolean": "true or false", "text": "a string", "object": "an object", "list": "a list"}[kind]
        raise ResultError(f"{key} must be {wanted}, got {value!r}"[:200])
    return int(value) if kind in ("count", "integer") else value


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
        file; unknown keys are ignored).

        Raises
        ------
        ResultError
            ``data`` is not an object; ``route``, ``length_m`` or ``feasible`` is missing; a
            key has the wrong type (a route of non-integers, a length that is not a number,
            ``feasible`` not true or false); a feasible result without a route or with a
            length that is not finite and >= 0; a success probability outside [0, 1].
        """
        if not isinstance(data, dict):
            raise ResultError(f"a result must be a JSON object, got {_json_type(data)}")
        missing = [key for key in ("route", "length_m", "feasible") if key not in data]
        if missing:
            raise ResultError(f"a result needs the keys route, length_m and feasible; missing: {', '.join(missing)}")
        route = _read(data, "route", "list", [])
        if not all(_number(point) and float(point).is_integer() and abs(point) < 2 ** 63 for point in route):
            raise ResultError(f"route must be a list of point ids (integers), got {route!r}"[:200])
        feasible = _read(data, "feasible", "boolean", False)
        length = _read(data, "length_m", "number", math.inf)
        if feasible and not (route and math.isfinite(length) and length >= 0):
            raise ResultError(f"a feasible result needs a route and a length >= 0, got route {route!r}, "
                              f"length_m {data.get('length_m')!r}"[:200])
        probability = _read(data, "success_probability", "number")
        if probability is not None and not 0.0 <= probability <= 1.0:
            raise ResultError(f"success_probability must lie in [0, 1], got {probability!r}")
        optimal = _read(data, "optimal", "boolean")
        front = _read(data, "front", "list", [])
        history = _read(data, "history", "object")
        return cls(
            route=tuple(int(point) for point in route),
            length=float(length),
            corrections=_read(data, "corrections", "count", 0),
            feasible=feasible,
            history=History.from_dict(history) if history else History.empty(),
            evaluations=_read(data, "evaluations", "count", 0),
            seconds=float(_read(data, "seconds", "number", 0.0)),
            seed=_read(data, "seed", "integer"),
            algorithm=_read(data, "algorithm", "text", ""),
            objective=_read(data, "objective", "text", "length"),
            optimal=optimal,
            lower_bound=_read(data, "lower_bound_m", "number"),
            front=tuple(cls.from_dict(entry) for entry in front),
            success_probability=probability,
            message=_read(data, "message", "text"),
            stats=dict(_read(data, "stats", "object", {})),
            settings=dict(_read(data, "settings", "object", {})),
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

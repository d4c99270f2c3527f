"""The field of correction points: kinds, :class:`Limits`, presets and the :class:`Instance`.

A field holds one start point A, one end point B and correction points of two kinds, V
(vertical-error correction) and H (horizontal-error correction), each with an ``unreliable``
flag. :class:`Limits` carries the six numbers of the model (``docs/model.md``): alpha1, alpha2
(limits on arrival at a V point), beta1, beta2 (at an H point), theta (at B, strict) and
delta (error growth per metre flown). Reading and writing files is :mod:`uavplan.formats`'
business; this module knows no file.

Examples
--------
>>> from uavplan.instance import PRESETS, Instance
>>> PRESETS["gmcm2019-1"].describe()
'alpha1=25 alpha2=15 beta1=20 beta2=25 theta=30 delta=0.001'
>>> field = Instance([[0, 0, 0], [9000, 0, 0], [20000, 0, 0]], kinds=[0, 1, 3], unreliable=[0, 0, 0],
...                  ids=[0, 1, 2], limits=PRESETS["gmcm2019-1"], name="tiny")
>>> field
Instance('tiny': 3 points (1 V, 0 H, 0 unreliable), gmcm2019-1, straight legs)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Sequence

import numpy as np

from .errors import InstanceError, RouteError, known
from .geodesy import Origin
from .model import FLIGHT_MODELS, FlightModel, Reliability

__all__ = [
    "KIND_A",
    "KIND_V",
    "KIND_H",
    "KIND_B",
    "KIND_NAMES",
    "LIMIT_NAMES",
    "Limits",
    "PRESETS",
    "preset",
    "preset_name",
    "CHECK_PASSED",
    "CHECK_VERTICAL",
    "CHECK_HORIZONTAL",
    "arrival_passes",
    "failed_check",
    "check_message",
    "Instance",
    "FLIGHT_MODELS",
    "MAX_COORDINATE",
]

#: The largest coordinate (m, in absolute value) a field may hold: a million kilometres, far
#: beyond any flight, and far enough below the float range that every distance, error and
#: sum of them stays finite.
MAX_COORDINATE = 1e9

#: Integer kind codes used in every array of uavplan (kernels read them as constants).
KIND_A, KIND_V, KIND_H, KIND_B = 0, 1, 2, 3
#: Letter of each kind code, indexable by the code.
KIND_NAMES = ("A", "V", "H", "B")
#: The six limits in the order of :meth:`Limits.as_tuple` (and of every kernel's ``lim``).
LIMIT_NAMES = ("alpha1", "alpha2", "beta1", "beta2", "theta", "delta")


@dataclass(frozen=True)
class Limits:
    """The error limits of the model, in error units (delta in error units per metre).

    Parameters
    ----------
    alpha1, alpha2 : float
        A V point corrects only if the vertical error is at most ``alpha1`` and the horizontal
        error at most ``alpha2`` on arrival.
    beta1, beta2 : float
        An H point corrects only if the vertical error is at most ``beta1`` and the horizontal
        error at most ``beta2`` on arrival.
    theta : float
        At B both errors must be strictly below ``theta``.
    delta : float
        Growth of each error per metre flown; must be positive.

    Raises
    ------
    InstanceError
        A limit that is not a finite non-negative number, or delta 0.
    """

    alpha1: float
    alpha2: float
    beta1: float
    beta2: float
    theta: float
    delta: float

    def __post_init__(self) -> None:
        for name in LIMIT_NAMES:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
                raise InstanceError(f"limit {name} must be a number, got {value!r}")
            value = float(value)
            if not math.isfinite(value):
                raise InstanceError(f"limit {name} must be finite, got {value}")
            if value < 0:
                raise InstanceError(f"limit {name} must not be negative, got {value:g}")
            object.__setattr__(self, name, value)
        if self.delta == 0:
            raise InstanceError("limit delta must be positive, got 0")

    def as_tuple(self) -> tuple[float, float, float, float, float, float]:
        """The six limits in the order alpha1, alpha2, beta1, beta2, theta, delta."""
        return (self.alpha1, self.alpha2, self.beta1, self.beta2, self.theta, self.delta)

    def as_dict(self) -> dict[str, float]:
        return dict(zip(LIMIT_NAMES, self.as_tuple()))

    def leg_radius(self, kind: int, margin: float = 0.0) -> float:
        """Longest straight leg (m) that can end at a point of ``kind``.

        Both errors grow by at least ``delta`` per metre on every leg, so a leg into a V point
        is at most ``min(alpha1, alpha2) / delta`` long, into an H point ``min(beta1, beta2) /
        delta`` and into B ``theta / delta``; a tracking ``margin`` (m per leg) takes that
        much off. Turn-aware legs are longer than their chord, so the same radii bound their
        chords.
        """
        if kind == KIND_V:
            return max(min(self.alpha1, self.alpha2) / self.delta - margin, 0.0)
        if kind == KIND_H:
            return max(min(self.beta1, self.beta2) / self.delta - margin, 0.0)
        if kind == KIND_B:
            return max(self.theta / self.delta - margin, 0.0)
        return 0.0

    @property
    def largest_leg(self) -> float:
        """Longest leg (m) into any kind of point."""
        return max(self.leg_radius(k) for k in (KIND_V, KIND_H, KIND_B))

    def describe(self) -> str:
        return " ".join(f"{name}={value:g}" for name, value in zip(LIMIT_NAMES, self.as_tuple()))


#: Limits of the two competition datasets (docs/model.md).
PRESETS: dict[str, Limits] = {
    "gmcm2019-1": Limits(25, 15, 20, 25, 30, 0.001),
    "gmcm2019-2": Limits(20, 10, 15, 20, 20, 0.001),
}


def preset(name: str) -> Limits:
    """The :class:`Limits` of a named preset.

    Raises
    ------
    InstanceError
        For an unknown name (the message lists the known ones).
    """
    return known(PRESETS, name, "preset", InstanceError)


def preset_name(limits: Limits) -> str:
    """The name of the preset equal to ``limits``, or ``custom``."""
    for name, values in PRESETS.items():
        if values == limits:
            return name
    return "custom"


#: Results of :func:`failed_check`, the arrival check.
CHECK_PASSED, CHECK_VERTICAL, CHECK_HORIZONTAL = 0, 1, 2


def arrival_passes(kind, vertical, horizontal, lim):
    """*The* arrival check: whether a point of ``kind`` accepts these errors on arrival.

    ``lim`` is ``(alpha1, alpha2, beta1, beta2, theta, delta)`` (a tuple or an array): ``<=``
    at V and H points, ``<`` at B, A checks nothing. Plain arithmetic on purpose: route
    evaluation and success probabilities call this function, and the compiled core has it line
    for line (``arrival_ok`` in ``src/core/core.hpp``).
    """
    if kind == KIND_V:
        return vertical <= lim[0] and horizontal <= lim[1]
    if kind == KIND_H:
        return vertical <= lim[2] and horizontal <= lim[3]
    if kind == KIND_B:
        return vertical < lim[4] and horizontal < lim[4]
    return True


def failed_check(kind, vertical, horizontal, lim):
    """:data:`CHECK_PASSED`, or which error fails :func:`arrival_passes` first
    (:data:`CHECK_VERTICAL`, else :data:`CHECK_HORIZONTAL`)."""
    if arrival_passes(kind, vertical, horizontal, lim):
        return CHECK_PASSED
    # With no horizontal error at all, only the vertical part of the check can fail.
    return CHECK_HORIZONTAL if arrival_passes(kind, vertical, -math.inf, lim) else CHECK_VERTICAL


def check_message(kind: int, code: int, vertical: float, horizontal: float, lim) -> str:
    """Words for a failed check, e.g. ``vertical 22.27 > beta1 20``."""
    first = {KIND_V: 0, KIND_H: 2, KIND_B: 4}[int(kind)]
    index = first if code == CHECK_VERTICAL or kind == KIND_B else first + 1
    value = vertical if code == CHECK_VERTICAL else horizontal
    relation = ">=" if kind == KIND_B else ">"
    error = "vertical" if code == CHECK_VERTICAL else "horizontal"
    return f"{error} {value:.4g} {relation} {LIMIT_NAMES[index]} {lim[index]:g}"


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.ascontiguousarray(array)
    array.setflags(write=False)
    return array


#: Where an instance's limits came from (``Instance.limits_origin``).
LIMIT_ORIGINS = ("given", "file", "dataset", "assumed")


@dataclass(frozen=True, eq=False, repr=False)
class Instance:
    """An immutable field of points with its limits, and the models it is flown in.

    The bundle users pass around; each concern has its home (:mod:`uavplan.model`): the field
    (points, kinds, ids, ``limits`` and ``limits_origin``) is this class, the flight model
    :attr:`flight` (a :class:`~uavplan.model.FlightModel` of ``turn_radius``,
    ``initial_heading``, ``approximate_turns``), the reliability model :attr:`reliability` (a
    :class:`~uavplan.model.Reliability` of ``p_success``, ``fail_residual``; the per-point
    ``unreliable`` flags are the field's) and the placement ``origin``.

    Parameters
    ----------
    coordinates : array of shape (n, 3)
        x, y, z of every point, in metres.
    kinds : array of shape (n,)
        Kind codes (:data:`KIND_A`, :data:`KIND_V`, :data:`KIND_H`, :data:`KIND_B`).
    unreliable : array of shape (n,), bool
        Correction points whose correction may fail (competition question 3).
    ids : array of shape (n,), int
        The ids of the file; routes are written in these ids.
    limits : Limits
    name : str
        A short label (file stem or generator description).
    turn_radius : float
        Minimum turning radius R in metres; 0 selects the straight model.
    initial_heading : tuple of 3 floats or None
        Heading at A for the turn-aware model; None leaves it free (first leg straight).
    approximate_turns : bool
        Use the paper's Eq. (6) leg length (turn angle taken as w) instead of the exact one.
    p_success : float
        Probability that a correction at an unreliable point succeeds.
    fail_residual : float
        Error (error units) left by a failed correction: the error becomes ``min(e, fail_residual)``.
    source : str or None
        Path the field was read from.
    limits_origin : str
        Where the limits came from: ``given`` (by the caller), ``file`` (written in the file),
        ``dataset`` (the field is an official dataset) or ``assumed`` (nothing said; the
        loader assumed ``gmcm2019-1``).
    origin : uavplan.geodesy.Origin, optional
        Where the local (0, 0, 0) lies on the Earth (WGS84), for mission exports. It changes
        no solve.
    tracking_margin : float
        Metres each leg may be flown longer than planned, every check still holding (the
        flight model's, :class:`~uavplan.model.FlightModel`); 0 plans the legs as flown exactly.
    max_climb, max_descent : float or None
        The steepest climb and descent, flight-path angles in degrees (the flight model's);
        None: no limit.

    Raises
    ------
    InstanceError
        Arrays of the wrong shape, non-finite coordinates, not exactly one A and one B,
        duplicate ids, or a model option out of range.
    """

    coordinates: np.ndarray
    kinds: np.ndarray
    unreliable: np.ndarray
    ids: np.ndarray
    limits: Limits
    name: str = "field"
    turn_radius: float = 0.0
    initial_heading: tuple[float, float, float] | None = None
    approximate_turns: bool = False
    p_success: float = 0.8
    fail_residual: float = 5.0
    source: str | None = None
    limits_origin: str = "given"
    origin: Origin | None = None
    tracking_margin: float = 0.0
    max_climb: float | None = None
    max_descent: float | None = None
    _index: dict = field(default=None, compare=False)  # id -> row index

    def __post_init__(self) -> None:
        coordinates = self._array("coordinates", self.coordinates, np.float64, "numbers (metres)")
        if coordinates.ndim != 2 or coordinates.shape[1] != 3:
            raise InstanceError(f"{self._where()}: coordinates must have shape (n, 3), got {coordinates.shape}")
        n = coordinates.shape[0]
        kinds = self._kind_codes(n)
        unreliable = self._array("unreliable", self.unreliable, bool, "true or false for each point")
        ids = self._array("ids", self.ids, np.int64, "integers")
        if unreliable.shape != (n,) or ids.shape != (n,):
            raise InstanceError(f"{self._where()}: kinds, unreliable and ids must each have {n} entries")
        if not np.all(np.isfinite(coordinates)):
            row = int(np.argwhere(~np.isfinite(coordinates))[0][0])
            raise InstanceError(f"{self._where()}: point {ids[row]}: coordinate is not finite")
        if coordinates.size and float(np.abs(coordinates).max()) > MAX_COORDINATE:
            row = int(np.argwhere(np.abs(coordinates) > MAX_COORDINATE)[0][0])
            raise InstanceError(f"{self._where()}: point {ids[row]}: coordinate beyond {MAX_COORDINATE:,.0f} m "
                                f"(distances between such points overflow)")
        for code, letter in ((KIND_A, "A"), (KIND_B, "B")):
            count = int(np.count_nonzero(kinds == code))
            if count != 1:
                what = "missing" if count == 0 else f"{count} rows of kind"
                raise InstanceError(f"{self._where()}: {what} {letter} point" + ("" if count == 0 else "s"))
        unique, counts = np.unique(ids, return_counts=True)
        if np.any(counts > 1):
            raise InstanceError(f"{self._where()}: duplicate id {int(unique[counts > 1][0])}")
        if not isinstance(self.limits, Limits):
            raise InstanceError(f"{self._where()}: limits must be a Limits, got {type(self.limits).__name__} "
                                f"(use uavplan.instance.preset(name) for a preset)")
        if self.limits_origin not in LIMIT_ORIGINS:
            raise InstanceError(f"limits_origin must be one of {', '.join(LIMIT_ORIGINS)}, got {self.limits_origin!r}")
        if self.origin is not None and not isinstance(self.origin, Origin):
            raise InstanceError(f"origin must be a uavplan.geodesy.Origin, got {type(self.origin).__name__}")
        self._check_model_options()
        object.__setattr__(self, "coordinates", _frozen(coordinates))
        object.__setattr__(self, "kinds", _frozen(kinds))
        object.__setattr__(self, "unreliable", _frozen(unreliable & (kinds != KIND_A) & (kinds != KIND_B)))
        object.__setattr__(self, "ids", _frozen(ids))
        object.__setattr__(self, "_index", {int(i): k for k, i in enumerate(ids)})

    def _array(self, name: str, values, dtype, what: str) -> np.ndarray:
        try:
            array = np.asarray(values, dtype=dtype)
        except (TypeError, ValueError, OverflowError):
            raise InstanceError(f"{self._where()}: {name} must be {what}") from None
        if dtype is np.int64 and np.asarray(values).dtype.kind == "f" and not np.array_equal(array, values):
            raise InstanceError(f"{self._where()}: {name} must be {what}")
        return array

    def _kind_codes(self, n: int) -> np.ndarray:
        # Checked before narrowing to int8: a code like 257 must be refused, not wrapped to 1.
        try:
            codes = np.asarray(self.kinds)
            valid = codes.shape == (n,) and np.issubdtype(codes.dtype, np.integer)
        except (TypeError, ValueError):
            valid = False
        if not valid:
            raise InstanceError(f"{self._where()}: kinds must be {n} integer codes 0 (A), 1 (V), 2 (H), 3 (B)")
        if np.any((codes < KIND_A) | (codes > KIND_B)):
            bad = codes[(codes < KIND_A) | (codes > KIND_B)][0]
            raise InstanceError(f"{self._where()}: unknown kind code {int(bad)} (0 A, 1 V, 2 H, 3 B)")
        return codes.astype(np.int8)

    def _check_model_options(self) -> None:
        # The flight and reliability models validate (and normalise) their own settings.
        flight = FlightModel(self.turn_radius, self.initial_heading, self.approximate_turns,
                             self.tracking_margin, self.max_climb, self.max_descent)
        reliability = Reliability(self.p_success, self.fail_residual)
        object.__setattr__(self, "tracking_margin", flight.tracking_margin)
        object.__setattr__(self, "max_climb", flight.max_climb)
        object.__setattr__(self, "max_descent", flight.max_descent)
        object.__setattr__(self, "turn_radius", flight.turn_radius)
        object.__setattr__(self, "initial_heading", flight.initial_heading)
        object.__setattr__(self, "approximate_turns", flight.approximate_turns)
        object.__setattr__(self, "p_success", reliability.p_success)
        object.__setattr__(self, "fail_residual", reliability.fail_residual)

    def __setstate__(self, state: dict) -> None:
        # Unpickled arrays come back writable; freeze them again, as the instance's arrays are
        # everywhere else (nothing may change a field a cached kernel view holds).
        for key, value in state.items():
            if isinstance(value, np.ndarray):
                value.setflags(write=False)
            object.__setattr__(self, key, value)

    def __repr__(self) -> str:
        return f"Instance({self.name!r}: {self._summary()})"

    def _where(self) -> str:
        return self.source or self.name

    # -- derived views -------------------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of points, A and B included."""
        return int(self.coordinates.shape[0])

    @property
    def a_index(self) -> int:
        return int(np.flatnonzero(self.kinds == KIND_A)[0])

    @property
    def b_index(self) -> int:
        return int(np.flatnonzero(self.kinds == KIND_B)[0])

    @property
    def flight(self) -> FlightModel:
        """The flight model the field is flown in."""
        return FlightModel(self.turn_radius, self.initial_heading, self.approximate_turns, self.tracking_margin,
                           self.max_climb, self.max_descent)

    @property
    def reliability(self) -> Reliability:
        """What a correction at an unreliable point does."""
        return Reliability(self.p_success, self.fail_residual)

    @property
    def flight_model(self) -> str:
        """``turning`` with a minimum turning radius, else ``straight`` (``flight.name``)."""
        return self.flight.name

    @property
    def turn_aware(self) -> bool:
        """Whether a turning radius or a heading at A is set. Kept for scripts written against
        uavplan 0.2; whether legs are flown with turns is ``flight.turning``."""
        return self.turn_radius > 0 or self.initial_heading is not None

    @property
    def has_unreliable(self) -> bool:
        return bool(self.unreliable.any())

    @property
    def preset(self) -> str:
        """The name of the preset equal to the limits, or ``custom``."""
        return preset_name(self.limits)

    def index_of(self, point_id: int) -> int:
        """Row index of a point id; raises KeyError for an unknown id."""
        return self._index[int(point_id)]

    def route_indices(self, route: Sequence[int], from_a: bool = True) -> np.ndarray:
        """Row indices of a route given in ids, checking its shape (``from_a`` False: a route's
        continuation, which may start at any point but B).

        Raises
        ------
        RouteError
            Not a sequence of integer ids, unknown id, repeated point, not starting at A or not
            ending at B.
        """
        if isinstance(route, (str, bytes)):
            raise RouteError("a route is a sequence of point ids, not text; parse text with "
                             "uavplan.formats.parse_route")
        try:
            items = list(route)
        except TypeError:
            raise RouteError(f"a route is a sequence of point ids, got {type(route).__name__}") from None
        points = []
        for position, item in enumerate(items, start=1):
            if isinstance(item, bool) or not isinstance(item, (int, np.integer)):
                raise RouteError(f"route position {position}: {item!r} is not an integer point id")
            points.append(int(item))
        if len(points) < 2:
            raise RouteError(f"a route needs at least A and B, got {len(points)} point(s)")
        indices = []
        seen: dict[int, int] = {}
        for position, point in enumerate(points):
            try:
                index = self.index_of(point)
            except KeyError:
                raise RouteError(f"route position {position + 1}: unknown point id {point}") from None
            if point in seen:
                raise RouteError(f"route position {position + 1}: point {point} appears twice (first at {seen[point] + 1})")
            seen[point] = position
            indices.append(index)
        kinds = self.kinds
        if from_a and kinds[indices[0]] != KIND_A:
            raise RouteError(f"route must start at A (id {self.ids[self.a_index]}), starts at {points[0]}")
        if not from_a and kinds[indices[0]] == KIND_B:
            raise RouteError(f"a continuation must start before B, starts at {points[0]}")
        if kinds[indices[-1]] != KIND_B:
            raise RouteError(f"route must end at B (id {self.ids[self.b_index]}), ends at {points[-1]}")
        return np.asarray(indices, dtype=np.int64)

    def kind_name(self, index: int) -> str:
        return KIND_NAMES[int(self.kinds[index])]

    def with_options(self, **changes) -> "Instance":
        """A copy with some fields changed (``turn_radius``, ``limits``, ``p_success`` ...).
        New limits are ``given`` unless ``limits_origin`` says otherwise; every other field,
        ``limits_origin`` included, is kept as it is."""
        if "limits" in changes and "limits_origin" not in changes:
            changes["limits_origin"] = "given"
        changes.setdefault("_index", None)
        return replace(self, **changes)

    def with_flight(self, flight: FlightModel) -> "Instance":
        """A copy flown in another flight model."""
        return self.with_options(turn_radius=flight.turn_radius, initial_heading=flight.initial_heading,
                                 approximate_turns=flight.approximate_turns, tracking_margin=flight.tracking_margin,
                                 max_climb=flight.max_climb, max_descent=flight.max_descent)

    def with_reliability(self, reliability: Reliability) -> "Instance":
        """A copy with another reliability model."""
        return self.with_options(p_success=reliability.p_success, fail_residual=reliability.fail_residual)

    def subset(self, rows, name: str | None = None, ids=None) -> "Instance":
        """The sub-field of the points at ``rows`` (A and B among them), every model and the
        limits kept; ``ids`` replaces their ids (default: kept, so routes read the same)."""
        rows = np.asarray(rows, dtype=np.int64)
        return replace(self, coordinates=self.coordinates[rows], kinds=self.kinds[rows],
                       unreliable=self.unreliable[rows], ids=self.ids[rows] if ids is None else ids,
                       name=self.name if name is None else name, _index=None)

    def model_line(self) -> str:
        """The flight model in words."""
        return self.flight.describe()

    def _summary(self) -> str:
        counts = {k: int(np.count_nonzero(self.kinds == c)) for c, k in ((KIND_V, "V"), (KIND_H, "H"))}
        return (f"{self.n} points ({counts['V']} V, {counts['H']} H, {int(self.unreliable.sum())} unreliable), "
                f"{self.preset}, {self.model_line()}")

    def describe(self) -> str:
        counts = {k: int(np.count_nonzero(self.kinds == c)) for c, k in ((KIND_V, "V"), (KIND_H, "H"))}
        return (f"{self.name}: {self.n} points ({counts['V']} V, {counts['H']} H, "
                f"{int(self.unreliable.sum())} unreliable), {self.model_line()}")

"""Leg geometry: straight legs and turn-aware arc-plus-tangent legs, and candidate legs.

Straight model: a leg from i to j is the chord ``|j - i|``.

Turn-aware model (PROBLEM.md): leaving i with unit heading ``u`` toward j (chord ``c``,
``L = |c|``, ``w`` the angle between ``u`` and ``c``) the UAV flies an arc of radius R in the
plane of ``u`` and ``c``, turning toward j, until it points at j, then straight to j. The turn
angle ``t`` solves ``L sin(t - w) = R (1 - cos t)``; with ``a = L cos w`` and ``b = R - L sin w``
this is ``a sin t + b cos t = R``, whose forward root is ``t = asin(R / |Oj|) - atan2(b, a)``
where ``|Oj| = sqrt(a^2 + b^2) = sqrt(R^2 + L^2 - 2 R L sin w)`` is the distance from the
turning centre to j. The leg is ``R t + sqrt(L^2 - 2 R L sin w)`` long, impossible when the
square root's argument is negative (j inside the turning circle), and the arrival heading is
``cos t u + sin t n`` (``n`` the unit normal of ``u`` toward ``c``).

The paper's Eq. (6) takes ``t = w``; :func:`turn_leg` offers it with ``approximate=True``
(same arrival heading, shorter length), named as the approximation it is.

Climb and descent limits (docs/model.md, "Climb and descent limits"): the high-altitude case
of the Dubins airplane (Chitsaz and LaValle 2007; Owen, Beard and McLain 2015). Turns are
level: an arc of radius R in the horizontal plane from the horizontal heading toward the
next point, then the tangent; the height changes at one constant flight-path angle along the
whole leg. A leg whose horizontal length ``l`` is too short to change its height ``dz`` at the
limit angle ``g`` (``|dz| > l tan g``) first flies a helix at the start point: whole turns of
radius at least R, tangent to the heading there, adding ``H = max(|dz| / tan g - l, 2 pi R)``
of horizontal flight. The leg is ``sqrt((l + H)^2 + dz^2)`` long; with straight legs (R = 0)
a steep leg is ``|dz| / sin g``. :func:`level_leg` flies one such leg.

Candidate legs: a leg into a point of kind k is useful only if its chord is at most
:meth:`~uavplan.instance.Limits.leg_radius` of k (both errors grow by delta per metre on every
leg). :func:`candidate_legs` lists those legs in compressed sparse rows, from a KD-tree's ball
queries (memory grows with the usable legs, not n^2) or, for small fields, a dense matrix.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _core
from .instance import KIND_B, KIND_H, KIND_V, Instance

__all__ = [
    "turn_leg",
    "level_leg",
    "straight_length",
    "straight_leg",
    "leg_length",
    "distance_matrix",
    "CandidateLegs",
    "candidate_legs",
    "FlownLegs",
    "flown_legs",
    "fly_leg",
    "LegGeometry",
    "leg_geometries",
    "level_geometry",
]


def turn_leg(ux: float, uy: float, uz: float, px: float, py: float, pz: float, qx: float, qy: float, qz: float,
             radius: float, approximate: bool) -> tuple[float, float, float, float, float, float, float, float]:
    """Fly from p with unit heading u toward q with minimum turning radius ``radius`` (m).

    The compiled core computes it (``src/core/core.hpp``, the same function every kernel
    flies its legs with).

    Returns
    -------
    length : float
        Flown length (m); ``inf`` if q lies inside the turning circle.
    turn_angle : float
        Arc angle t (radians); the arc is ``radius * t`` long.
    hx, hy, hz : float
        Unit heading on arrival at q.
    nx, ny, nz : float
        Unit normal of the turning plane toward q (for drawing the arc).

    Examples
    --------
    >>> length, angle, *_ = turn_leg(1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1000.0, 0.0, 0.0, 200.0, False)
    >>> length, angle
    (1000.0, 0.0)
    """
    return _core.turn_leg(ux, uy, uz, px, py, pz, qx, qy, qz, radius, approximate)


def level_leg(ux: float, uy: float, free: bool, px: float, py: float, pz: float, qx: float, qy: float, qz: float,
              radius: float, climb_deg: float, descent_deg: float) -> tuple[float, float, float, float, float, float, float]:
    """Fly from p with horizontal heading (ux, uy) toward q within flight-path limits (degrees;
    90: none), with level turns of radius ``radius`` (0: straight legs); ``free``: no heading,
    straight toward q. The compiled core computes it (``level_leg`` in ``src/core/core.hpp``),
    the function every kernel flies a limited leg with.

    Returns
    -------
    length : float
        Flown length (m); ``inf`` if q lies inside the (horizontal) turning circle.
    horizontal : float
        Horizontal length of the arc and tangent (m).
    helix : float
        Horizontal length of the helix flown at p first (m; 0: none).
    turn_angle : float
        Arc angle (radians).
    hx, hy : float
        Horizontal unit heading on arrival at q.
    side : float
        +1 when the leg turns left (and its helix circles left), -1 right.

    Examples
    --------
    >>> length, horizontal, helix, *_ = level_leg(1.0, 0.0, False, 0, 0, 0, 784.5, 0, -364.5, 200.0, 10.0, 10.0)
    >>> round(horizontal, 1), round(helix, 1), round(length, 1)  # a 24.9 degree descent at 10 degrees
    (784.5, 1282.7, 2099.1)
    """
    return _core.level_leg(ux, uy, free, px, py, pz, qx, qy, qz, radius, climb_deg, descent_deg)


def straight_length(chord, climb_deg: float = 90.0, descent_deg: float = 90.0) -> float:
    """The leg ``chord`` (dx, dy, dz in m) flown straight within flight-path limits (degrees;
    90: none): the chord's length, or ``|dz| / sin(limit)`` when it is steeper.

    Examples
    --------
    >>> round(straight_length((784.5, 0.0, -364.5), 10.0, 10.0), 1), straight_length((3.0, 0.0, 4.0))
    (2099.1, 5.0)
    """
    cx, cy, cz = (float(value) for value in chord)
    return _core.straight_length(cx, cy, cz, climb_deg, descent_deg)


def straight_leg(instance: Instance, start: int, end: int) -> float:
    """The straight leg from row ``start`` to row ``end`` of ``instance`` (m): the chord, or
    with flight-path limits the leg flown within them (:func:`straight_length`)."""
    chord = instance.coordinates[end] - instance.coordinates[start]
    flight = instance.flight
    if not flight.limited:
        return float(np.linalg.norm(chord))
    return straight_length(chord, *flight.limit_degrees)


def leg_length(
    start: np.ndarray,
    end: np.ndarray,
    heading: np.ndarray | None = None,
    radius: float = 0.0,
    approximate: bool = False,
) -> tuple[float, np.ndarray]:
    """Flown length (m) and arrival heading of one leg; ``heading=None`` flies straight."""
    start = np.asarray(start, dtype=np.float64)
    end = np.asarray(end, dtype=np.float64)
    if heading is None or radius <= 0:
        chord = end - start
        length = float(np.linalg.norm(chord))
        arrival = chord / length if length > 0 else (np.asarray(heading, float) if heading is not None else chord)
        return length, arrival
    u = np.asarray(heading, dtype=np.float64)
    length, _, hx, hy, hz, _, _, _ = turn_leg(
        u[0], u[1], u[2], start[0], start[1], start[2], end[0], end[1], end[2], float(radius), bool(approximate)
    )
    return float(length), np.array([hx, hy, hz])


def distance_matrix(coordinates: np.ndarray) -> np.ndarray:
    """Euclidean distances (m) between all points, shape (n, n) (numpy: no scipy import for the
    small fields that use it)."""
    coordinates = np.asarray(coordinates, dtype=np.float64)
    squared = np.zeros((coordinates.shape[0], coordinates.shape[0]))
    for axis in range(3):
        difference = coordinates[:, None, axis] - coordinates[None, :, axis]
        squared += difference * difference
    return np.sqrt(squared)


@dataclass(frozen=True)
class CandidateLegs:
    """Usable legs in compressed sparse rows.

    Row i lists the points j reachable from i by a leg whose chord is at most the leg radius
    of j's kind, with ``lengths`` the chords (m). Legs into A and out of B are left out.
    ``reverse`` holds the same legs by their end point (for backward searches).

    Attributes
    ----------
    indptr : ndarray of int64, shape (n + 1,)
    indices : ndarray of int64
    lengths : ndarray of float64
    """

    indptr: np.ndarray
    indices: np.ndarray
    lengths: np.ndarray
    reverse_indptr: np.ndarray
    reverse_indices: np.ndarray
    reverse_lengths: np.ndarray

    @property
    def count(self) -> int:
        return int(self.indices.shape[0])

    @property
    def nbytes(self) -> int:
        return sum(
            a.nbytes
            for a in (
                self.indptr, self.indices, self.lengths, self.reverse_indptr, self.reverse_indices, self.reverse_lengths
            )
        )

    def neighbours(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        start, stop = self.indptr[i], self.indptr[i + 1]
        return self.indices[start:stop], self.lengths[start:stop]


def _search_radius(radius):
    # Pair searches use a slightly larger radius; the exact chord filter then decides, so the
    # matrix and the KD-tree select exactly the same legs despite their different rounding.
    return radius * (1.0 + 1e-9) + 1e-6


def _leg_pairs_matrix(instance: Instance, radii: np.ndarray):
    distances = distance_matrix(instance.coordinates)
    rows, columns = np.nonzero(distances <= _search_radius(radii[None, :]))
    return rows, columns


def _leg_pairs_kdtree(instance: Instance, radii: np.ndarray):
    from scipy.spatial import cKDTree

    coordinates = instance.coordinates
    all_tree = cKDTree(coordinates)
    row_parts, column_parts = [], []
    # One tree per target kind: each kind has its own radius.
    for kind in (KIND_V, KIND_H, KIND_B):
        targets = np.flatnonzero(instance.kinds == kind)
        if targets.size == 0:
            continue
        radius = _search_radius(float(radii[targets[0]]))
        target_tree = cKDTree(coordinates[targets])
        # Pairs come back as compact records (i, j, distance), memory proportional to the
        # usable legs; the chords are recomputed exactly below.
        pairs = target_tree.sparse_distance_matrix(all_tree, radius, output_type="ndarray")
        row_parts.append(pairs["j"])
        column_parts.append(targets[pairs["i"]])
    if not row_parts:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    return np.concatenate(row_parts), np.concatenate(column_parts)


def candidate_legs(instance: Instance, method: str = "auto") -> CandidateLegs:
    """The usable legs of ``instance``.

    Parameters
    ----------
    instance : Instance
    method : {"auto", "kdtree", "matrix"}
        ``matrix`` builds the n x n distance matrix (small fields, and as an oracle in tests);
        ``kdtree`` uses scipy's ``cKDTree`` so memory grows with the usable legs; ``auto``
        picks the matrix up to 2,000 points.

    Returns
    -------
    CandidateLegs
        Chords are recomputed exactly from coordinates whichever method finds the pairs, so
        both methods give bit-identical legs.
    """
    n = instance.n
    by_kind = np.array([instance.limits.leg_radius(kind, instance.tracking_margin) for kind in range(4)],
                       dtype=np.float64)
    radii = by_kind[instance.kinds]
    if method == "auto":
        method = "matrix" if n <= 2000 else "kdtree"
    if method == "matrix":
        rows, columns = _leg_pairs_matrix(instance, radii)
    elif method == "kdtree":
        rows, columns = _leg_pairs_kdtree(instance, radii)
    else:
        raise ValueError(f"unknown candidate-leg method {method!r}")
    # The exact chord filter and the sorts by start and by end point (src/core/legs.cpp).
    climb, descent = instance.flight.limit_degrees
    indptr, indices, chords, reverse_indptr, reverse_indices, reverse_chords = _core.build_legs(
        instance.coordinates, np.ascontiguousarray(instance.kinds, dtype=np.int64), radii,
        np.ascontiguousarray(rows, dtype=np.int64), np.ascontiguousarray(columns, dtype=np.int64),
        climb_limit_deg=climb, descent_limit_deg=descent)
    return CandidateLegs(indptr, indices, chords, reverse_indptr, reverse_indices, reverse_chords)


@dataclass(frozen=True)
class FlownLegs:
    """The legs of one route as flown.

    Attributes
    ----------
    lengths : ndarray, shape (k - 1,)
        Flown length of each leg (m); ``inf`` for an impossible turn-aware leg.
    arc_angles : ndarray, shape (k - 1,)
        Turn angle of each leg (radians; 0 on straight legs).
    headings : ndarray, shape (k, 3)
        Unit heading on arrival at each point (row 0: the heading leaving A, or NaN if free).
    normals : ndarray, shape (k - 1, 3)
        Unit normal of each leg's turning plane (zeros where there is no turn); with
        flight-path limits, the horizontal unit vector toward the side the leg turns to.
    horizontal, helices : ndarray, shape (k - 1,), or None
        With flight-path limits: each leg's horizontal length (arc and tangent) and the
        horizontal length of the helix it flies first (0: none); None without limits.
    """

    lengths: np.ndarray
    arc_angles: np.ndarray
    headings: np.ndarray
    normals: np.ndarray
    horizontal: np.ndarray | None = None
    helices: np.ndarray | None = None


def flown_legs(instance: Instance, indices) -> FlownLegs:
    """Fly the route given by row ``indices`` in the instance's flight model."""
    indices = np.asarray(indices, dtype=np.int64)
    coordinates = instance.coordinates
    count = indices.shape[0]
    lengths = np.zeros(max(count - 1, 0))
    arcs = np.zeros_like(lengths)
    headings = np.full((count, 3), np.nan)
    normals = np.zeros((max(count - 1, 0), 3))
    radius = instance.turn_radius
    heading = instance.initial_heading
    if heading is not None:
        headings[0] = heading
    flight = instance.flight
    if flight.limited:
        return _flown_limited(instance, indices, flight)
    if not flight.turning and count > 1:
        # Straight legs: the chords, with the very expression the kernels use.
        chords = coordinates[indices[1:]] - coordinates[indices[:-1]]
        lengths[:] = np.sqrt(chords[:, 0] * chords[:, 0] + chords[:, 1] * chords[:, 1] + chords[:, 2] * chords[:, 2])
        headings[1:] = chords / np.where(lengths > 0, lengths, 1.0)[:, None]  # a zero-length leg: (0, 0, 0)
        return FlownLegs(lengths, arcs, headings, normals)
    for leg in range(count - 1):
        p = coordinates[indices[leg]]
        q = coordinates[indices[leg + 1]]
        if heading is None or radius <= 0:
            # Straight leg: the first leg from A with a free heading, or the straight model.
            length, angle, hx, hy, hz, nx, ny, nz = turn_leg(0.0, 0.0, 0.0, p[0], p[1], p[2], q[0], q[1], q[2], 0.0, False)
        else:
            length, angle, hx, hy, hz, nx, ny, nz = turn_leg(
                heading[0], heading[1], heading[2], p[0], p[1], p[2], q[0], q[1], q[2],
                radius, instance.approximate_turns,
            )
        lengths[leg] = length
        arcs[leg] = angle
        normals[leg] = (nx, ny, nz)
        if not math.isfinite(length):
            lengths[leg + 1:] = math.inf
            break
        heading = (hx, hy, hz)
        headings[leg + 1] = (hx, hy, hz)
    return FlownLegs(lengths, arcs, headings, normals)


def fly_leg(instance: Instance, start: int, end: int, heading) -> tuple[float, tuple[float, float, float]]:
    """One leg from row ``start`` to row ``end`` in the instance's flight model, leaving with
    ``heading`` (a unit 3-vector; None: no heading yet, as out of A without an initial one):
    ``(length, arrival heading)``, as :func:`flown_legs` flies each leg of a route (so an
    adaptive policy's branches, whose next leg depends on the heading its branch arrived with,
    are flown as routes are). The length is ``inf`` where ``end`` lies inside the turning circle.

    Examples
    --------
    >>> from uavplan import load_instance
    >>> field = load_instance("gmcm2019-1").with_options(turn_radius=200.0)
    >>> length, heading = fly_leg(field, 0, field.index_of(503), None)  # out of A: straight
    >>> round(length, 2)
    13387.92
    """
    coordinates = instance.coordinates
    p, q = coordinates[start], coordinates[end]
    flight = instance.flight
    if flight.limited:
        free = heading is None or not flight.turning
        if heading is None:
            ux, uy = 0.0, 0.0
        else:
            norm = math.hypot(heading[0], heading[1])
            ux, uy = (heading[0] / norm, heading[1] / norm) if norm > 0 else (0.0, 0.0)
        climb, descent = flight.limit_degrees
        length, _, _, _, hx, hy, _ = level_leg(ux, uy, free, p[0], p[1], p[2], q[0], q[1], q[2], flight.turn_radius,
                                               climb, descent)
        return float(length), (float(hx), float(hy), 0.0)
    if heading is None or not flight.turning:
        length, _, hx, hy, hz, _, _, _ = turn_leg(0.0, 0.0, 0.0, p[0], p[1], p[2], q[0], q[1], q[2], 0.0, False)
    else:
        length, _, hx, hy, hz, _, _, _ = turn_leg(heading[0], heading[1], heading[2], p[0], p[1], p[2], q[0], q[1],
                                                  q[2], instance.turn_radius, instance.approximate_turns)
    return float(length), (float(hx), float(hy), float(hz))


def _flown_limited(instance: Instance, indices: np.ndarray, flight) -> FlownLegs:
    """:func:`flown_legs` with flight-path limits: every leg by the core's :func:`level_leg`."""
    coordinates = instance.coordinates
    count = indices.shape[0]
    legs = max(count - 1, 0)
    lengths, arcs, horizontal, helices = (np.zeros(legs) for _ in range(4))
    headings = np.full((count, 3), np.nan)
    normals = np.zeros((legs, 3))
    climb, descent = flight.limit_degrees
    radius = flight.turn_radius
    heading = None
    if flight.initial_heading is not None:
        hx, hy = flight.initial_heading[0], flight.initial_heading[1]
        norm = math.hypot(hx, hy)
        heading = (hx / norm, hy / norm)
        headings[0] = (heading[0], heading[1], 0.0)
    for leg in range(legs):
        p = coordinates[indices[leg]]
        q = coordinates[indices[leg + 1]]
        free = heading is None or not flight.turning
        ux, uy = heading if heading is not None else (0.0, 0.0)
        length, flat, helix, angle, hx, hy, side = level_leg(ux, uy, free, p[0], p[1], p[2], q[0], q[1], q[2],
                                                             radius, climb, descent)
        lengths[leg], horizontal[leg], helices[leg], arcs[leg] = length, flat, helix, angle
        if not math.isfinite(length):
            lengths[leg + 1:] = math.inf
            break
        start = heading if not free else (hx, hy)  # the heading at p the arc and helix start from
        normals[leg] = (-side * start[1], side * start[0], 0.0)
        if free and leg == 0 and flight.initial_heading is None:
            headings[0] = (hx, hy, 0.0)
        heading = (hx, hy)
        headings[leg + 1] = (hx, hy, 0.0)
    return FlownLegs(lengths, arcs, headings, normals, horizontal, helices)


@dataclass(frozen=True)
class LegGeometry:
    """One leg as flown, for drawing, exporting and checking.

    A turn-aware leg is an arc of radius ``radius`` from ``start`` (heading ``heading_in``),
    turning by ``turn_angle`` about ``turn_centre`` in the plane of ``heading_in`` and
    ``normal``, to ``tangent_point``, then a straight piece to ``end`` (heading
    ``heading_out``). A straight leg has no arc: ``turn_angle`` 0, ``turn_centre`` None and
    ``tangent_point`` equal to ``start``. ``length`` is the leg's length in the instance's
    model (with ``approximate_turns``, the paper's Eq. (6): not ``arc_length +
    straight_length``); an impossible leg has ``length`` inf and no arc.

    With flight-path limits (``level``) the leg is flown in the order helix, arc, tangent:
    ``helix`` metres of horizontal flight in :attr:`helix_turns` whole turns of radius
    :attr:`helix_radius` at ``start`` (tangent to ``heading_in``, on the side of ``normal``,
    coming back to ``start``'s horizontal place and heading), then the level arc of
    ``turn_angle`` (``normal`` horizontal, toward the turn), then the tangent; the height
    changes at one flight-path angle (:attr:`flight_path_angle`) all along.
    """

    start: np.ndarray
    end: np.ndarray
    length: float
    radius: float
    turn_angle: float
    heading_in: np.ndarray | None
    heading_out: np.ndarray | None
    normal: np.ndarray | None
    level: bool = False
    horizontal: float = 0.0
    helix: float = 0.0

    @property
    def flyable(self) -> bool:
        return math.isfinite(self.length)

    @property
    def has_arc(self) -> bool:
        return self.flyable and self.turn_angle > 0.0 and self.radius > 0.0 and self.heading_in is not None

    @property
    def turn_centre(self) -> np.ndarray | None:
        if not self.has_arc:
            return None
        centre = self.start + self.radius * self.normal
        if self.level:
            centre = centre.copy()
            centre[2] = self._height_at(self.helix)
        return centre

    @property
    def gradient(self) -> float:
        """Height change per metre of horizontal flight (a level leg's tangent of its
        flight-path angle; 0 for a leg without horizontal flight)."""
        flat = self.horizontal + self.helix
        return float((self.end[2] - self.start[2]) / flat) if self.level and flat > 0 else 0.0

    @property
    def flight_path_angle(self) -> float:
        """The leg's flight-path angle in degrees, positive up: a level leg's one angle; any
        other leg's chord angle."""
        if self.level:
            return math.degrees(math.atan2(self.end[2] - self.start[2], self.horizontal + self.helix))
        chord = self.end - self.start
        return math.degrees(math.atan2(chord[2], math.hypot(chord[0], chord[1])))

    @property
    def helix_turns(self) -> int:
        """Whole turns of the helix (0: none): as many of radius R or more as fit."""
        if not self.helix > 0:
            return 0
        if self.radius <= 0:
            return 1
        return max(1, int(self.helix // (2.0 * math.pi * self.radius)))

    @property
    def helix_radius(self) -> float:
        """The helix's radius (m; 0 without one): at least R, below 2R."""
        turns = self.helix_turns
        return self.helix / (2.0 * math.pi * turns) if turns else 0.0

    @property
    def helix_length(self) -> float:
        """The helix's flown length (m), along its climb."""
        return self.helix * math.sqrt(1.0 + self.gradient ** 2)

    def _height_at(self, flat: float) -> float:
        """A level leg's height after ``flat`` metres of horizontal flight."""
        return float(self.start[2] + self.gradient * flat)

    def _circle_point(self, radius: float, angle: float, flat: float) -> np.ndarray:
        point = (self.start + radius * math.sin(angle) * self.heading_in
                 + radius * (1.0 - math.cos(angle)) * self.normal)
        if self.level:
            point = point.copy()
            point[2] = self._height_at(flat)
        return point

    def arc_point(self, angle: float) -> np.ndarray:
        """The point ``angle`` radians along the arc."""
        return self._circle_point(self.radius, angle, self.helix + self.radius * angle)

    def helix_point(self, angle: float) -> np.ndarray:
        """The point ``angle`` radians along the helix (up to ``2 pi`` times its turns)."""
        return self._circle_point(self.helix_radius, angle, self.helix_radius * angle)

    @property
    def tangent_point(self) -> np.ndarray:
        if self.has_arc:
            return self.arc_point(self.turn_angle)
        if self.level and self.helix > 0:
            return self.helix_point(2.0 * math.pi * self.helix_turns)
        return self.start

    @property
    def arc_length(self) -> float:
        if not self.has_arc:
            return 0.0
        return self.radius * self.turn_angle * (math.sqrt(1.0 + self.gradient ** 2) if self.level else 1.0)

    @property
    def straight_length(self) -> float:
        return float(np.linalg.norm(self.end - self.tangent_point)) if self.flyable else math.inf

    def arc_points(self, max_deviation: float) -> np.ndarray:
        """Points along the arc, from ``start`` to ``tangent_point`` included, such that no
        chord between two consecutive ones strays more than ``max_deviation`` metres from the
        arc (the sagitta ``R (1 - cos(step / 2))``). A leg without an arc gives ``start``."""
        if not self.has_arc:
            return self.start[None, :].copy()
        if not max_deviation > 0:
            raise ValueError(f"max_deviation must be positive, got {max_deviation!r}")
        ratio = max(-1.0, 1.0 - max_deviation / self.radius)
        largest_step = 2.0 * math.acos(ratio)
        steps = max(1, math.ceil(self.turn_angle / largest_step - 1e-12))
        return np.array([self.arc_point(angle) for angle in np.linspace(0.0, self.turn_angle, steps + 1)])

    def curves(self) -> list[tuple[str, float, float, float]]:
        """A level leg's curved pieces in flying order, ``(role, radius, angle, before)``:
        ``helix`` and ``arc`` where the leg has them, ``before`` the horizontal flight before
        the piece starts. Any other leg: none."""
        if not self.level or not self.flyable:
            return []
        pieces = []
        if self.helix_turns:
            pieces.append(("helix", self.helix_radius, 2.0 * math.pi * self.helix_turns, 0.0))
        if self.has_arc:
            pieces.append(("arc", self.radius, self.turn_angle, self.helix))
        return pieces

    def tangent_vertices(self, radius: float, angle: float, before: float, steps: int) -> np.ndarray:
        """A curved piece of a level leg (:meth:`curves`) as ``steps`` tangent lines: the
        vertices between them (outside the circle, at ``radius / cos(step / 2)``), then the
        piece's end on the circle. Each segment is at least as long horizontally as the curve it
        stands for and its height follows the curve's horizontal distance, so it climbs or
        descends no more steeply than the leg."""
        step = angle / steps
        reach = radius / math.cos(step / 2.0)
        vertices = []
        for k in range(steps):
            middle = (k + 0.5) * step
            point = (self.start + reach * math.sin(middle) * self.heading_in
                     + (radius - reach * math.cos(middle)) * self.normal).copy()
            point[2] = self._height_at(before + radius * middle)
            vertices.append(point)
        vertices.append(self._circle_point(radius, angle, before + radius * angle))
        return np.array(vertices)

    def path_points(self, max_deviation: float) -> np.ndarray:
        """A level leg as a polyline from ``start`` to ``end`` (both included), its curved
        pieces drawn by :meth:`tangent_vertices` with no vertex more than ``max_deviation``
        metres from its circle, so no segment climbs or descends more steeply than the leg's
        flight-path angle (an exported mission stays within the limits). Any other leg:
        :meth:`arc_points` and ``end``."""
        if not max_deviation > 0:
            raise ValueError(f"max_deviation must be positive, got {max_deviation!r}")
        if not self.level:
            return np.vstack([self.arc_points(max_deviation), self.end[None, :]])
        points = [self.start[None, :].copy()]
        for _, radius, angle, before in self.curves():
            points.append(self.tangent_vertices(radius, angle, before, tangent_steps(radius, angle, max_deviation)))
        points.append(self.end[None, :].copy())
        return np.vstack(points)


def tangent_steps(radius: float, angle: float, max_deviation: float) -> int:
    """The fewest tangent lines drawing ``angle`` radians of a circle of ``radius`` with no
    vertex farther than ``max_deviation`` from it (and none turning more than 90 degrees)."""
    largest = 2.0 * math.acos(min(1.0, radius / (radius + max_deviation)))
    return max(1, math.ceil(angle / min(largest, math.pi / 2) - 1e-12))


def leg_geometries(instance: Instance, indices) -> list[LegGeometry]:
    """The legs of the route given by row ``indices``, as flown (see :class:`LegGeometry`)."""
    indices = np.asarray(indices, dtype=np.int64)
    legs = flown_legs(instance, indices)
    coordinates = instance.coordinates
    radius = instance.turn_radius
    level = legs.horizontal is not None
    geometries = []
    for leg in range(indices.shape[0] - 1):
        heading = legs.headings[leg]
        heading_in = heading.copy() if np.all(np.isfinite(heading)) else None
        outgoing = legs.headings[leg + 1]
        flyable = math.isfinite(float(legs.lengths[leg]))
        curved = flyable and (legs.arc_angles[leg] > 0 or (level and legs.helices[leg] > 0))
        geometries.append(LegGeometry(
            start=coordinates[indices[leg]].copy(), end=coordinates[indices[leg + 1]].copy(),
            length=float(legs.lengths[leg]), radius=float(radius),
            turn_angle=float(legs.arc_angles[leg]) if flyable else 0.0, heading_in=heading_in,
            heading_out=outgoing.copy() if flyable and np.all(np.isfinite(outgoing)) else None,
            normal=legs.normals[leg].copy() if curved else None, level=level,
            horizontal=float(legs.horizontal[leg]) if level else 0.0,
            helix=float(legs.helices[leg]) if level and flyable else 0.0))
    return geometries


def level_geometry(start, end, heading, radius: float, climb_deg: float, descent_deg: float) -> LegGeometry:
    """One leg from ``start`` with the horizontal ``heading`` (a 2- or 3-vector) to ``end``,
    flown within flight-path limits (degrees; 90: none) with level turns of ``radius``, as a
    :class:`LegGeometry` (the leg of :func:`level_leg`): for a mission's take-off climb-out
    and landing descent, which are not legs of the field.

    Examples
    --------
    >>> leg = level_geometry((0, 0, 50), (700, 0, 1_000), (1, 0), 200.0, 8.0, 8.0)
    >>> leg.helix_turns, round(leg.flight_path_angle, 6)  # 950 m up in 700 m: a helix at 8 degrees
    (4, 8.0)
    """
    start = np.asarray(start, dtype=np.float64)
    end = np.asarray(end, dtype=np.float64)
    hx, hy = float(heading[0]), float(heading[1])
    norm = math.hypot(hx, hy)
    if norm == 0:
        raise ValueError("a leg's heading needs a horizontal part")
    hx, hy = hx / norm, hy / norm
    length, flat, helix, angle, ox, oy, side = level_leg(hx, hy, False, *start, *end, float(radius), climb_deg,
                                                         descent_deg)
    return LegGeometry(start=start.copy(), end=end.copy(), length=float(length), radius=float(radius),
                       turn_angle=float(angle) if math.isfinite(length) else 0.0,
                       heading_in=np.array([hx, hy, 0.0]), heading_out=np.array([ox, oy, 0.0]),
                       normal=np.array([-side * hy, side * hx, 0.0]), level=True, horizontal=float(flat),
                       helix=float(helix) if math.isfinite(length) else 0.0)

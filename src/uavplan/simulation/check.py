"""The route's checks re-evaluated on a flown track.

A track is the sequence of positions a vehicle actually flew (local metres, in order). The
route says which field points it was meant to pass. :func:`check_flight` finds where each of
them was passed (the track's closest approach, searched in order along the track), measures each
leg as flown (the track's length between two passes) against the plan, and walks the errors
along the flown path as the model defines them: both errors grow by delta per metre *flown*; a
correction point passed within ``capture_radius`` corrects (if the arrival check passes, the same
check the planner uses, :func:`uavplan.instance.arrival_passes`); one passed farther away does not
correct at all, and the errors keep growing (the route fails there: the plan relied on it). B
must be reached within ``capture_radius`` with both errors below theta. Every correction is
taken to succeed (the nominal branch), except those named failed: an adaptive policy's flight
(:mod:`.policy_flight`) draws each unreliable correction's outcome and says which failed.

Examples
--------
>>> import numpy as np
>>> from uavplan.instance import KIND_A, KIND_B, KIND_V, PRESETS, Instance
>>> field = Instance(np.array([[0.0, 0, 0], [5000.0, 0, 0], [10000.0, 0, 0]]),
...                  np.array([KIND_A, KIND_V, KIND_B]), np.zeros(3, bool), np.arange(3), PRESETS["gmcm2019-1"])
>>> track = np.column_stack([np.linspace(0, 10000, 1001), np.full(1001, 3.0), np.zeros(1001)])
>>> check = check_flight(field, [0, 1, 2], track, capture_radius=50.0)
>>> check.feasible, round(check.worst_pass_m, 3), round(check.flown_length_m, 1)
(True, 3.0, 10000.0)
>>> check_flight(field, [0, 1, 2], track, capture_radius=2.0).violation
'point 1 (V) passed 3.0 m away (capture radius 2 m): not corrected'
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..errors import RouteError
from ..instance import KIND_A, KIND_B, KIND_H, KIND_NAMES, KIND_V, Instance, arrival_passes

__all__ = ["PointPass", "FlightCheck", "check_flight"]


def _closest_approach(track: np.ndarray, target: np.ndarray, first: int, last: int) -> tuple[float, int, float]:
    """The closest approach to ``target`` of the track's segments from sample ``first`` to
    sample ``last``: (distance, sample index, parameter on the segment after it)."""
    last = max(last, first + 1)
    starts, ends = track[first:last], track[first + 1:last + 1]
    steps = ends - starts
    squared = np.einsum("ij,ij->i", steps, steps)
    along = np.clip(np.einsum("ij,ij->i", target - starts, steps) / np.maximum(squared, 1e-12), 0.0, 1.0)
    distances = np.linalg.norm(starts + along[:, None] * steps - target, axis=1)
    if len(distances) == 0:
        return float(np.linalg.norm(track[-1] - target)), len(track) - 1, 0.0
    best = int(np.argmin(distances))
    return float(distances[best]), first + best, float(along[best])


@dataclass(frozen=True)
class PointPass:
    """One route point as flown: where it was passed and what the errors were there."""

    id: int
    kind: str
    pass_distance_m: float
    track_index: int  # the track sample nearest the pass
    flown_leg_m: float  # the track's length from the previous point's pass
    planned_leg_m: float
    vertical_before: float
    horizontal_before: float
    corrected: bool
    passed_check: bool
    failed: bool = False  # an unreliable correction that failed (a policy's flight)

    def as_dict(self) -> dict:
        return {"id": self.id, "kind": self.kind, "pass_distance_m": self.pass_distance_m,
                "flown_leg_m": self.flown_leg_m, "planned_leg_m": self.planned_leg_m,
                "extra_m": self.flown_leg_m - self.planned_leg_m, "vertical_before": self.vertical_before,
                "horizontal_before": self.horizontal_before, "corrected": self.corrected,
                "passed_check": self.passed_check, "failed": self.failed}


@dataclass(frozen=True)
class FlightCheck:
    """The flown route's verdict (see the module)."""

    passes: tuple[PointPass, ...]
    flown_length_m: float  # from A's pass to B's pass
    planned_length_m: float
    capture_radius_m: float
    feasible: bool
    violation: str | None

    @property
    def worst_pass_m(self) -> float:
        """The largest distance at which a correction point or B was passed."""
        return max((item.pass_distance_m for item in self.passes[1:]), default=0.0)

    def as_dict(self) -> dict:
        return {"feasible": self.feasible, "violation": self.violation, "flown_length_m": self.flown_length_m,
                "planned_length_m": self.planned_length_m, "capture_radius_m": self.capture_radius_m,
                "worst_pass_m": self.worst_pass_m, "points": [item.as_dict() for item in self.passes]}


def check_flight(instance: Instance, route: Sequence[int], track: np.ndarray, capture_radius: float,
                 planned_legs: Sequence[float] | None = None, progress: np.ndarray | None = None,
                 point_progress: Sequence[float] | None = None, window: float = 1_000.0,
                 failures: Sequence[int] = ()) -> FlightCheck:
    """Re-evaluate ``route`` (point ids, A to B) on the flown ``track`` (n x 3 metres).

    ``failures`` are the positions in ``route`` of the unreliable corrections that failed on
    this flight (an adaptive policy's): their error becomes ``min(e, r)``, not 0.

    ``planned_legs`` are the plan's leg lengths (for the report); default the straight
    distances between the route's points. Each point's pass is searched on from the previous
    pass; with ``progress`` (each sample's distance along the mission's path, as the guidance
    measured it) and ``point_progress`` (each route point's), only among the samples within
    ``window`` metres of the point along the path, so a track that comes back near a point
    later is not taken for its pass. Without them, the whole rest of the track is searched.

    Raises
    ------
    RouteError
        A route of fewer than two points, or a track of fewer than two finite samples.
    """
    track = np.asarray(track, dtype=float)
    progress = None if progress is None else np.asarray(progress, dtype=float)
    if track.ndim != 2 or track.shape[1] != 3 or len(track) < 2 or not np.isfinite(track).all():
        raise RouteError(f"a flown track needs two or more finite (x, y, z) samples, got shape {track.shape}")
    if len(route) < 2:
        raise RouteError("a route needs A and B")
    indices = [instance.index_of(point) for point in route]
    coordinates = instance.coordinates[indices]
    if planned_legs is None:
        planned_legs = [0.0] + list(np.linalg.norm(np.diff(coordinates, axis=0), axis=1))
    lim = instance.limits.as_tuple()
    delta = lim[5]  # the flown track is the truth: no planning margin on top of it
    failing, residual = {int(position) for position in failures}, float(instance.fail_residual)
    cumulative = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(track, axis=0), axis=1))])
    passes, violation = [], None
    vertical = horizontal = 0.0
    first, start_at, previous_at = 0, 0.0, 0.0
    for number, (point, index) in enumerate(zip(route, indices)):
        # 1. Where the point was passed, searched on from the previous pass.
        last = len(track) - 1
        if progress is not None and point_progress is not None:
            beyond = np.flatnonzero(progress[first:] > point_progress[number] + window)
            last = first + int(beyond[0]) if len(beyond) else last
        distance, sample, along = _closest_approach(track, coordinates[number], first, last)
        at = cumulative[sample] + along * (cumulative[min(sample + 1, len(track) - 1)] - cumulative[sample])
        if number == 0:
            start_at = previous_at = at
        # 2. The errors grow along the length flown since the previous pass.
        flown = at - previous_at
        vertical += flown * delta
        horizontal += flown * delta
        # 3. The arrival check, and the correction, only for a point passed within the capture radius.
        kind = int(instance.kinds[index])
        captured = kind == KIND_A or distance <= capture_radius
        passed = captured and bool(arrival_passes(kind, vertical, horizontal, lim))
        failed = number in failing
        passes.append(PointPass(int(point), KIND_NAMES[kind], distance, sample, flown, float(planned_legs[number]),
                                vertical, horizontal, passed and kind in (KIND_V, KIND_H), passed, failed))
        if violation is None and not captured:
            violation = (f"point {point} ({KIND_NAMES[kind]}) passed {distance:,.1f} m away (capture radius "
                         f"{capture_radius:g} m): {'not reached' if kind == KIND_B else 'not corrected'}")
        elif violation is None and not passed:
            violation = (f"point {point} ({KIND_NAMES[kind]}): vertical {vertical:.2f}, horizontal {horizontal:.2f} "
                         f"on arrival fail its check")
        if passed and kind == KIND_V:
            vertical = min(vertical, residual) if failed else 0.0
        elif passed and kind == KIND_H:
            horizontal = min(horizontal, residual) if failed else 0.0
        first, previous_at = sample, at
    flown_length = previous_at - start_at
    return FlightCheck(tuple(passes), float(flown_length), float(sum(planned_legs)), float(capture_radius),
                       violation is None, violation)

"""Evaluate a route: each point's errors before and after correction, leg and cumulative
lengths, feasibility and the first violated check.

The arithmetic here is the reference every solver matches: errors are kept in error units,
each leg adds ``delta * leg_length`` to both, a V point sets the vertical error to 0 and an H
point the horizontal one. :func:`~uavplan.instance.arrival_passes` is *the* arrival check:
route evaluation and success probabilities call it, and the kernels have the same function
(``arrival_ok`` in the compiled core).
Checks use ``<=`` at correction points and ``<`` at B. After a violation the evaluation goes on
(the correction is still applied) so the table stays informative; ``violation`` names the
first failed check.

Examples
--------
>>> from uavplan import load_instance, evaluate_route
>>> field = load_instance("gmcm2019-1")
>>> evaluation = evaluate_route(field, [0, 503, 69, 506, 28, 183, 194, 450, 594, 397, 612])
>>> round(evaluation.length, 2), evaluation.corrections, evaluation.feasible
(105059.85, 9, True)
>>> evaluate_route(field, [0, 503, 69, 28, 183, 194, 450, 594, 397, 612]).violation
'point 28 (H): vertical 22.27 > beta1 20'
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Iterable, Sequence

import numpy as np

from .instance import (CHECK_HORIZONTAL, CHECK_PASSED, CHECK_VERTICAL, KIND_H, KIND_NAMES, KIND_V, Instance,
                       check_message, failed_check)

__all__ = [
    "CHECK_PASSED",
    "CHECK_VERTICAL",
    "CHECK_HORIZONTAL",
    "extra_length_margin",
    "failed_check",
    "check_message",
    "PointRow",
    "RouteEvaluation",
    "evaluate_route",
    "route_indices",
]

@dataclass(frozen=True)
class PointRow:
    """One point of an evaluated route. Errors in error units, lengths in metres
    (``inf`` after a leg that cannot be flown)."""

    id: int
    kind: str
    vertical_before: float
    horizontal_before: float
    vertical_after: float
    horizontal_after: float
    leg_length: float
    cumulative_length: float
    unreliable: bool = False
    failed: bool = False
    note: str | None = None
    x: float = math.nan
    y: float = math.nan
    z: float = math.nan

    def as_dict(self) -> dict:
        """The row in the JSON contract; a leg that cannot be flown has no lengths (null) and a
        ``note`` saying why (JSON has no infinity)."""
        data = {
            "id": self.id,
            "kind": self.kind,
            "x": self.x,
            "y": self.y,
            "z": self.z,
            "vertical_before": self.vertical_before,
            "horizontal_before": self.horizontal_before,
            "vertical_after": self.vertical_after,
            "horizontal_after": self.horizontal_after,
            "leg_length_m": self.leg_length if math.isfinite(self.leg_length) else None,
            "cumulative_length_m": self.cumulative_length if math.isfinite(self.cumulative_length) else None,
            "unreliable": self.unreliable,
        }
        if self.note:
            data["note"] = self.note
        return data


@dataclass(frozen=True)
class RouteEvaluation:
    """The full evaluation of one route.

    Attributes
    ----------
    route : tuple of int
        Point ids from A to B.
    rows : tuple of PointRow
    length : float
        Total flown length (m); ``inf`` if a turn-aware leg is impossible.
    corrections : int
        Number of correction points on the route.
    feasible : bool
    violation : str or None
        The first failed check, e.g. ``"point 69 (H): vertical 21.3 > beta1 20"``.
    violation_id : int or None
        Id of the point where it failed.
    success_probability : float or None
        Exact probability that every check passes when unreliable corrections may fail
        (only when the instance has unreliable points, else None).
    """

    route: tuple[int, ...]
    rows: tuple[PointRow, ...]
    length: float
    corrections: int
    feasible: bool
    violation: str | None
    violation_id: int | None
    success_probability: float | None = None
    leg_lengths: np.ndarray = field(default=None, repr=False, compare=False)
    # (k, 3): the unit heading on arrival at each point (row 0: the heading leaving the first
    # point, NaN where free), as flown_legs gives it; a continuation after a failed correction
    # leaves that point with its arrival heading.
    headings: np.ndarray = field(default=None, repr=False, compare=False)

    def __repr__(self) -> str:
        status = "feasible" if self.feasible else f"infeasible: {self.violation}"
        return f"RouteEvaluation({len(self.route)} points, {self.length:,.2f} m, {self.corrections} corrections, {status})"


def evaluate_route(
    instance: Instance,
    route: Sequence[int],
    failures: Iterable[int] = (),
    probability: bool = True,
    start: tuple[float, float] | None = None,
) -> RouteEvaluation:
    """Evaluate ``route`` (point ids from A to B) in the instance's flight model.

    Parameters
    ----------
    instance : Instance
    route : sequence of int
        Point ids, A first, B last.
    failures : iterable of int
        Ids of unreliable points whose correction fails in this evaluation (the error becomes
        ``min(e, fail_residual)`` instead of 0). Empty: every correction succeeds.
    probability : bool
        Also compute the exact success probability when the instance has unreliable points.
    start : (vertical, horizontal) or None
        A continuation: the route starts at any point but B with these errors, as they are
        right after that point's correction (or its failure); it is not corrected again, and
        no success probability is computed.

    Returns
    -------
    RouteEvaluation

    Raises
    ------
    RouteError
        A malformed route (see :func:`route_indices`).
    """
    indices = instance.route_indices(route, from_a=start is None)  # before the leg geometry is imported
    route = tuple(int(instance.ids[index]) for index in indices)

    from .flight import flown_legs

    failing = {int(point) for point in failures}
    lim = instance.limits.as_tuple()
    delta, margin = lim[5], instance.tracking_margin
    legs = flown_legs(instance, indices)
    rows: list[PointRow] = []
    vertical, horizontal = (0.0, 0.0) if start is None else (float(start[0]), float(start[1]))
    cumulative = 0.0
    violation = None
    violation_id = None
    unflown = None  # the first leg that cannot be flown
    for position, index in enumerate(indices):
        point_id = int(instance.ids[index])
        kind = int(instance.kinds[index])
        leg = 0.0 if position == 0 else float(legs.lengths[position - 1])
        if position > 0:
            cumulative += leg
            vertical = vertical + (leg + margin) * delta
            horizontal = horizontal + (leg + margin) * delta
        before = (vertical, horizontal)
        if violation is None and position > 0:
            if not math.isfinite(leg):
                previous = int(instance.ids[indices[position - 1]])
                violation = (f"leg {previous} -> {point_id}: point {point_id} lies inside the turning circle "
                             f"(R {instance.turn_radius:g} m)")
                violation_id = point_id
            else:
                code = failed_check(kind, vertical, horizontal, lim)
                if code != CHECK_PASSED:
                    violation = f"point {point_id} ({KIND_NAMES[kind]}): " + check_message(kind, code, vertical,
                                                                                           horizontal, lim)
                    violation_id = point_id
        note = None
        if position > 0 and not math.isfinite(leg):
            if unflown is None:
                unflown = point_id
                note = (f"cannot be flown: point {point_id} lies inside the turning circle (R "
                        f"{instance.turn_radius:g} m) of the leg from point {int(instance.ids[indices[position - 1]])}")
            else:
                note = f"not flown: the leg into point {unflown} cannot be flown"
        failed = point_id in failing and bool(instance.unreliable[index])
        if position == 0:
            pass  # A, or a continuation's first point: its correction is behind it
        elif kind == KIND_V:
            vertical = min(vertical, instance.fail_residual) if failed else 0.0
        elif kind == KIND_H:
            horizontal = min(horizontal, instance.fail_residual) if failed else 0.0
        rows.append(PointRow(id=point_id, kind=KIND_NAMES[kind], vertical_before=before[0],
                             horizontal_before=before[1], vertical_after=vertical, horizontal_after=horizontal,
                             leg_length=leg, cumulative_length=cumulative, unreliable=bool(instance.unreliable[index]),
                             failed=failed, note=note, x=float(instance.coordinates[index, 0]),
                             y=float(instance.coordinates[index, 1]), z=float(instance.coordinates[index, 2])))
    corrections = int(np.count_nonzero((instance.kinds[indices] == KIND_V) | (instance.kinds[indices] == KIND_H)))
    success = None
    if probability and instance.has_unreliable and not failing and start is None:
        from .probability import success_probability

        success = success_probability(instance, route) if violation is None else 0.0
    return RouteEvaluation(
        route=route,
        rows=tuple(rows),
        length=cumulative,
        corrections=corrections,
        feasible=violation is None,
        violation=violation,
        violation_id=violation_id,
        success_probability=success,
        leg_lengths=legs.lengths,
        headings=legs.headings,
    )


def extra_length_margin(instance: Instance, evaluation: RouteEvaluation) -> float:
    """The most metres a flight may add to the route's first leg with every check still kept
    (0 for an infeasible route): how late a continuation may take over.

    Notes
    -----
    Metres flown beyond the plan before the first correction add ``delta`` per metre to both
    errors, and each error carries that excess until a correction of its kind resets it (every
    later correction assumed to succeed, as a mission does). So the margin is the least slack
    ``(limit - error) / delta`` over the checks that meet an error not yet reset. A vehicle that
    flies ``d`` metres on past a failed point before it turns to the continuation's first
    waypoint adds at most ``2 d`` (the triangle inequality), so it may take over within half the
    margin.

    Examples
    --------
    >>> from uavplan import load_instance
    >>> from uavplan.route import evaluate_route, extra_length_margin
    >>> field = load_instance("gmcm2019-1")
    >>> continuation = evaluate_route(field, [200, 80, 237, 170, 278, 369, 214, 397, 612], start=(0.865, 5.0))
    >>> round(extra_length_margin(field, continuation), 1)
    3385.1
    """
    if not evaluation.feasible:
        return 0.0
    lim = instance.limits.as_tuple()
    delta = float(lim[5])
    caps = {"V": (lim[0], lim[1]), "H": (lim[2], lim[3]), "B": (lim[4], lim[4])}
    vertical_carried = horizontal_carried = True
    margin = math.inf
    for row in evaluation.rows[1:]:
        cap_v, cap_h = caps.get(row.kind, (math.inf, math.inf))
        if vertical_carried:
            margin = min(margin, (cap_v - row.vertical_before) / delta)
        if horizontal_carried:
            margin = min(margin, (cap_h - row.horizontal_before) / delta)
        if row.kind == "V":
            vertical_carried = False
        elif row.kind == "H":
            horizontal_carried = False
        if not (vertical_carried or horizontal_carried):
            break
    return max(0.0, float(margin))


def route_indices(instance: Instance, route: Sequence[int]) -> np.ndarray:
    """Row indices of a route given in ids (see :meth:`Instance.route_indices`)."""
    return instance.route_indices(route)

"""Evaluate a route: each point's errors before and after correction, leg and cumulative
lengths, feasibility and the first violated check.

The arithmetic here is the reference every solver matches: errors are kept in error units,
each leg adds ``delta * leg_length`` to both, a V point sets the vertical error to 0 and an H
point the horizontal one. Checks use ``<=`` at correction points and ``<`` at B. After a
violation the evaluation goes on (the correction is still applied) so the table stays
informative; ``violation`` names the first failed check.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Iterable, Sequence

import numpy as np

from .errors import RouteError
from .flight import flown_legs
from .instance import KIND_A, KIND_B, KIND_H, KIND_NAMES, KIND_V, Instance

__all__ = [
    "PointRow",
    "RouteEvaluation",
    "evaluate_route",
    "route_indices",
    "parse_route",
]


@dataclass(frozen=True)
class PointRow:
    """One point of an evaluated route. Errors in error units, lengths in metres."""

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

    def as_dict(self) -> dict:
        return {
            "id": self.id,
            "kind": self.kind,
            "vertical_before": self.vertical_before,
            "horizontal_before": self.horizontal_before,
            "vertical_after": self.vertical_after,
            "horizontal_after": self.horizontal_after,
            "leg_length_m": self.leg_length,
            "cumulative_length_m": self.cumulative_length,
            "unreliable": self.unreliable,
        }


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
        (only when the instance has unreliable points on the route model, else None).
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


def parse_route(text: str) -> list[int]:
    """Parse ``"0,503,69,...,612"`` into a list of ids."""
    parts = [p for p in text.replace(" ", "").replace("->", ",").split(",") if p]
    if not parts:
        raise RouteError("--route is empty; give point ids separated by commas, e.g. 0,503,612")
    route = []
    for part in parts:
        try:
            route.append(int(part))
        except ValueError:
            raise RouteError(f"--route: {part!r} is not a point id") from None
    return route


def route_indices(instance: Instance, route: Sequence[int]) -> np.ndarray:
    """Row indices of a route given in ids, checking its shape.

    Raises
    ------
    RouteError
        Unknown id, repeated point, not starting at A or not ending at B, A or B in between.
    """
    route = [int(point) for point in route]
    if len(route) < 2:
        raise RouteError(f"a route needs at least A and B, got {len(route)} point(s)")
    indices = []
    seen: dict[int, int] = {}
    for position, point in enumerate(route):
        try:
            index = instance.index_of(point)
        except KeyError:
            raise RouteError(f"route position {position + 1}: unknown point id {point}") from None
        if point in seen:
            raise RouteError(f"route position {position + 1}: point {point} appears twice (first at {seen[point] + 1})")
        seen[point] = position
        indices.append(index)
    kinds = instance.kinds
    if kinds[indices[0]] != KIND_A:
        raise RouteError(f"route must start at A (id {instance.ids[instance.a_index]}), starts at {route[0]}")
    if kinds[indices[-1]] != KIND_B:
        raise RouteError(f"route must end at B (id {instance.ids[instance.b_index]}), ends at {route[-1]}")
    return np.asarray(indices, dtype=np.int64)


def _check(kind: int, vertical: float, horizontal: float, limits) -> str | None:
    """The first failed check on arrival at a point of ``kind``, or None."""
    if kind == KIND_V:
        if not vertical <= limits.alpha1:
            return f"vertical {vertical:.4g} > alpha1 {limits.alpha1:g}"
        if not horizontal <= limits.alpha2:
            return f"horizontal {horizontal:.4g} > alpha2 {limits.alpha2:g}"
    elif kind == KIND_H:
        if not vertical <= limits.beta1:
            return f"vertical {vertical:.4g} > beta1 {limits.beta1:g}"
        if not horizontal <= limits.beta2:
            return f"horizontal {horizontal:.4g} > beta2 {limits.beta2:g}"
    elif kind == KIND_B:
        if not vertical < limits.theta:
            return f"vertical {vertical:.4g} >= theta {limits.theta:g}"
        if not horizontal < limits.theta:
            return f"horizontal {horizontal:.4g} >= theta {limits.theta:g}"
    return None


def evaluate_route(
    instance: Instance,
    route: Sequence[int],
    failures: Iterable[int] = (),
    probability: bool = True,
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

    Returns
    -------
    RouteEvaluation
    """
    indices = route_indices(instance, route)
    failing = {int(point) for point in failures}
    limits = instance.limits
    delta = limits.delta
    legs = flown_legs(instance, indices)
    rows: list[PointRow] = []
    vertical = horizontal = 0.0
    cumulative = 0.0
    violation = None
    violation_id = None
    for position, index in enumerate(indices):
        point_id = int(instance.ids[index])
        kind = int(instance.kinds[index])
        leg = 0.0 if position == 0 else float(legs.lengths[position - 1])
        if position > 0:
            cumulative += leg
            vertical = vertical + leg * delta
            horizontal = horizontal + leg * delta
        before = (vertical, horizontal)
        if violation is None and position > 0:
            if not math.isfinite(leg):
                previous = int(instance.ids[indices[position - 1]])
                violation = (
                    f"leg {previous} -> {point_id}: point {point_id} lies inside the turning circle "
                    f"(R {instance.turn_radius:g} m)"
                )
                violation_id = point_id
            else:
                failed_check = _check(kind, vertical, horizontal, limits)
                if failed_check is not None:
                    violation = f"point {point_id} ({KIND_NAMES[kind]}): {failed_check}"
                    violation_id = point_id
        failed = point_id in failing and bool(instance.unreliable[index])
        if kind == KIND_V:
            vertical = min(vertical, instance.fail_residual) if failed else 0.0
        elif kind == KIND_H:
            horizontal = min(horizontal, instance.fail_residual) if failed else 0.0
        rows.append(
            PointRow(
                id=point_id,
                kind=KIND_NAMES[kind],
                vertical_before=before[0],
                horizontal_before=before[1],
                vertical_after=vertical,
                horizontal_after=horizontal,
                leg_length=leg,
                cumulative_length=cumulative,
                unreliable=bool(instance.unreliable[index]),
                failed=failed,
            )
        )
    corrections = int(np.count_nonzero((instance.kinds[indices] == KIND_V) | (instance.kinds[indices] == KIND_H)))
    success = None
    if probability and instance.has_unreliable and not failing:
        from .unreliable import success_probability

        success = success_probability(instance, route) if violation is None else 0.0
    return RouteEvaluation(
        route=tuple(int(point) for point in route),
        rows=tuple(rows),
        length=cumulative,
        corrections=corrections,
        feasible=violation is None,
        violation=violation,
        violation_id=violation_id,
        success_probability=success,
        leg_lengths=legs.lengths,
    )

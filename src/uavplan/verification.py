"""Verifying a published route: feasibility, the claimed length, and which model reading
explains a mismatch.

:func:`verify_solution` runs the checks in order and stops at the first that fails:

1. **Ids.** The route's ids are points of the field (1-based ids, as the paper prints them,
   are recognised: a route from A's id + 1 to B's id + 1), it starts at A and ends at B, and
   visits no point twice.
2. **Feasibility.** Each point's errors on arrival are within its limits, and B's within
   theta; the first violated check is named.
3. **Length.** A claimed length matches uavplan's when within half a unit of its last printed
   digit plus 1 mm (105,059.9 m printed matches 105,059.85 m; a claim given in full precision
   must be within 1 mm). Otherwise the readings of the model that published solutions use
   are tried (:data:`READINGS`) and the one that gives the claim, if any, is named.

Examples
--------
>>> from uavplan import load_instance
>>> from uavplan.formats.solutions import Solution
>>> field = load_instance("gmcm2019-1")
>>> paper_gavns = (1, 504, 70, 507, 29, 184, 195, 451, 595, 398, 613)
>>> verdict = verify_solution(field, Solution(paper_gavns, 105_059.9, 1))
>>> verdict.ok, round(verdict.length, 2), verdict.base
(True, 105059.85, 1)
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from .errors import RouteError
from .formats.solutions import Solution
from .instance import Instance

__all__ = ["Verdict", "verify_solution", "READINGS", "reading_lengths"]

#: Model readings that published results use, by name: what each computes.
READINGS = {
    "straight": "straight legs, exact Euclidean distances",
    "integer distances": "each leg's length rounded to whole metres, then summed",
    "truncated distances": "each leg's length truncated to whole metres, then summed",
    "turn-aware R 200": "arc plus tangent legs, minimum turning radius 200 m",
    "chord-angle turns R 200": "the paper's Eq. (6): the turn angle taken as the chord's angle",
    "horizontal distances": "legs measured in the x-y plane only",
}


@dataclass(frozen=True)
class Verdict:
    """What verifying a solution found.

    Attributes
    ----------
    ok : bool
        Feasible, and the claimed length (if any) matches.
    check : str
        ``ids``, ``feasibility``, ``length`` (the check that failed) or ``passed``.
    line : str
        One line saying it.
    length : float or None
        uavplan's length of the route (None when the ids do not make a route).
    route : tuple of int
        The route in the field's ids (converted from 1-based when it was).
    base : int
        0 or 1: how the given ids counted.
    explained_by : str or None
        The model reading that gives the claimed length, where one does.
    readings : dict
        The route's length under each reading of :data:`READINGS`.
    """

    ok: bool
    check: str
    line: str
    length: float | None = None
    route: tuple[int, ...] = ()
    base: int = 0
    feasible: bool | None = None
    corrections: int | None = None
    claimed_length: float | None = None
    tolerance: float | None = None
    explained_by: str | None = None
    readings: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        from .formats.results import finite_or_none

        return {"ok": self.ok, "check": self.check, "line": self.line, "length_m": finite_or_none(self.length),
                "route": list(self.route), "base": self.base, "feasible": self.feasible,
                "corrections": self.corrections, "claimed_length_m": self.claimed_length,
                "tolerance_m": self.tolerance, "explained_by": self.explained_by,
                "readings_m": {name: finite_or_none(value) for name, value in self.readings.items()}}


def _recognise_base(instance: Instance, route: tuple[int, ...], base: int | None) -> int:
    if base is not None:
        return base
    start, end = int(instance.ids[instance.a_index]), int(instance.ids[instance.b_index])
    if route and route[0] == start + 1 and route[-1] == end + 1 and route[0] != start:
        return 1
    return 0


def reading_lengths(instance: Instance, route) -> dict[str, float]:
    """The route's length under each reading of :data:`READINGS` (inf where a leg cannot be flown)."""
    from .route import evaluate_route

    indices = instance.route_indices(route)
    points = instance.coordinates[indices]
    legs = np.linalg.norm(np.diff(points, axis=0), axis=1)
    # Readings of the competition's model, as published solutions read it: without flight-path limits.
    competition = instance.with_options(max_climb=None, max_descent=None)
    straight = competition.with_options(turn_radius=0.0, approximate_turns=False, initial_heading=None)
    turning = competition.with_options(turn_radius=200.0, approximate_turns=False)
    chord = competition.with_options(turn_radius=200.0, approximate_turns=True)
    return {
        "straight": evaluate_route(straight, route, probability=False).length,
        "integer distances": float(np.sum(np.round(legs))),
        "truncated distances": float(np.sum(np.floor(legs))),
        "turn-aware R 200": evaluate_route(turning, route, probability=False).length,
        "chord-angle turns R 200": evaluate_route(chord, route, probability=False).length,
        "horizontal distances": float(np.sum(np.linalg.norm(np.diff(points[:, :2], axis=0), axis=1))),
    }


def verify_solution(instance: Instance, solution: Solution) -> Verdict:
    """Verify ``solution`` on ``instance`` in the instance's flight model (see the module's
    notes). Never raises for a wrong route: the verdict says what is wrong."""
    from .route import evaluate_route

    base = _recognise_base(instance, solution.route, solution.base)
    route = tuple(point - base for point in solution.route)
    counted = " (ids read 1-based, as the paper prints them)" if base == 1 else ""
    if len(set(route)) != len(route):
        repeated = next(point for point in route if route.count(point) > 1)
        return Verdict(False, "ids", f"ids: point {repeated + base} is visited twice{counted}", route=route, base=base)
    try:
        evaluation = evaluate_route(instance, route)
    except RouteError as error:
        return Verdict(False, "ids", f"ids: {error}{counted}", route=route, base=base)
    length = evaluation.length
    common = dict(length=length, route=route, base=base, feasible=evaluation.feasible,
                  corrections=evaluation.corrections, claimed_length=solution.claimed_length)
    model = instance.model_line()
    if not evaluation.feasible:
        violation = evaluation.violation or ""
        if base == 1:  # name the point as the solution counts it
            violation = re.sub(r"^point (\d+)", lambda m: f"point {int(m.group(1)) + 1} (field id {m.group(1)})",
                               violation)
        return Verdict(False, "feasibility", f"infeasible ({model}): {violation}{counted}", **common)
    shown = f"{length:,.2f} m" if math.isfinite(length) else "a leg that cannot be flown"
    if solution.claimed_length is None:
        return Verdict(True, "passed", f"feasible, {shown}, {evaluation.corrections} corrections ({model}){counted}",
                       **common)
    decimals = solution.claimed_decimals
    tolerance = 1e-3 + (0.5 * 10.0 ** -decimals if decimals is not None else 0.0)
    difference = solution.claimed_length - length
    readings = reading_lengths(instance, route)
    if abs(difference) <= tolerance:
        return Verdict(True, "passed", f"feasible, {shown} (claimed {solution.claimed_length:,.{decimals or 3}f} m: "
                       f"matches within {tolerance:g} m), {evaluation.corrections} corrections ({model}){counted}",
                       tolerance=tolerance, readings=readings, **common)
    explained = [name for name, value in readings.items() if abs(solution.claimed_length - value) <= tolerance]
    if explained:
        why = f"; the claim is this route's length with {explained[0]} ({READINGS[explained[0]]})"
    else:
        closest = min(readings, key=lambda name: abs(readings[name] - solution.claimed_length))
        why = (f"; no model reading explains it (the closest, {closest}, gives {readings[closest]:,.2f} m)")
    line = (f"length: claimed {solution.claimed_length:,.{decimals or 3}f} m, uavplan measures {shown} "
            f"({difference:+,.2f} m; feasible, {model}){why}{counted}")
    return Verdict(False, "length", line, tolerance=tolerance, explained_by=explained[0] if explained else None,
                   readings=readings, **common)

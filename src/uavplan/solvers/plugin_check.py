"""A plug-in's answer, checked: its route evaluated by uavplan, never taken as reported.

A plug-in solver may return a :class:`~uavplan.solvers.result.Result`, a sequence of point
ids, or a mapping with ``route`` (and optionally ``length``, ``feasible``). What it claims is
kept in ``stats`` (``claimed_length_m``, ``claimed_feasible``); the result's route, length,
corrections, feasibility and success probability are uavplan's own evaluation, its time is the
time uavplan measured around the call, and it proves nothing (``optimal`` None). When the
claim and the evaluation disagree, ``stats["plugin_check"]`` says how, in one line, and the
campaign report lists it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from ..errors import RouteError, UavplanError
from .result import History, Result

__all__ = ["check_plugin_result", "LENGTH_TOLERANCE"]

#: A claimed length matches uavplan's when within 1 mm (relative 1e-9 on longer routes).
LENGTH_TOLERANCE = 1e-3


def _claim(outcome) -> tuple[list | None, float | None, bool | None, Result | None]:
    if isinstance(outcome, Result):
        return list(outcome.route), outcome.length, outcome.feasible, outcome
    if isinstance(outcome, Mapping):
        length = outcome.get("length", outcome.get("length_m"))
        feasible = outcome.get("feasible")
        return outcome.get("route"), None if length is None else float(length), feasible, None
    if isinstance(outcome, Sequence) and not isinstance(outcome, (str, bytes)):
        return list(outcome), None, None, None
    return None, None, None, None


def check_plugin_result(instance, outcome, name: str, objective: str, seconds: float) -> Result:
    """uavplan's evaluation of what plug-in ``name`` returned (see the module's notes)."""
    from ..route import evaluate_route

    route, claimed_length, claimed_feasible, original = _claim(outcome)
    stats = dict(original.stats) if original is not None else {}
    stats.update(claimed_length_m=claimed_length if claimed_length is None or math.isfinite(claimed_length)
                 else None, claimed_feasible=claimed_feasible, plugin_check=None)
    common = dict(algorithm=name, objective=objective, seconds=seconds, optimal=None, lower_bound=None,
                  history=original.history if original is not None else History.empty(),
                  evaluations=original.evaluations if original is not None else 0)
    if route is None or (original is not None and not original.feasible and not route):
        if claimed_feasible:
            stats["plugin_check"] = "claimed a feasible route but returned none"
        return Result(route=(), length=math.inf, corrections=0, feasible=False, stats=stats,
                      message=stats["plugin_check"] or (original.message if original else "no route returned"),
                      **common)
    try:
        if any(isinstance(point, bool) or not isinstance(point, int) for point in route):
            raise RouteError("its ids are not integers")
        evaluation = evaluate_route(instance, route)
    except UavplanError as error:
        stats["plugin_check"] = f"returned a route that is not a route of the field: {error}"
        return Result(route=(), length=math.inf, corrections=0, feasible=False, stats=stats,
                      message=stats["plugin_check"], **common)
    problems = []
    if claimed_feasible is not None and bool(claimed_feasible) != evaluation.feasible:
        problems.append(f"claimed {'feasible' if claimed_feasible else 'infeasible'}, uavplan finds "
                        + ("it feasible" if evaluation.feasible else f"it infeasible ({evaluation.violation})"))
    if claimed_length is not None and math.isfinite(evaluation.length) and (
            not math.isfinite(claimed_length)
            or abs(claimed_length - evaluation.length) > max(LENGTH_TOLERANCE, 1e-9 * evaluation.length)):
        problems.append(f"claimed {claimed_length:,.3f} m, uavplan measures {evaluation.length:,.3f} m "
                        f"({claimed_length - evaluation.length:+,.3f} m)")
    if not evaluation.feasible and claimed_feasible is None:
        problems.append(f"returned an infeasible route ({evaluation.violation})")
    stats["plugin_check"] = "; ".join(problems) or None
    message = stats["plugin_check"] or (original.message if original is not None else None)
    return Result(route=tuple(evaluation.route), length=evaluation.length, corrections=evaluation.corrections,
                  feasible=evaluation.feasible, success_probability=evaluation.success_probability if
                  evaluation.feasible else 0.0, stats=stats, message=message, **common)

"""A plug-in's answer, checked: its route evaluated by uavplan, never taken as reported.

A plug-in solver may return a :class:`~uavplan.solvers.result.Result`, a sequence of point
ids, or a mapping with ``route`` (and optionally ``length``, ``feasible``). It reports that it
found no route with ``None``, an empty route (``[]``, ``{"route": [], "feasible": False}``) or
``Result.infeasible(...)``: the result is then infeasible, with no check failed. Anything else
(a number, a string) is a broken plug-in (:class:`~uavplan.errors.PluginError`). What it claims is
kept in ``stats`` (``claimed_length_m``, ``claimed_feasible``, ``claimed_optimal``); the
result's route, length, corrections, feasibility and success probability are uavplan's own
evaluation, its time is the time uavplan measured around the call, and it proves nothing
(``optimal`` None). When the claim and the evaluation disagree, ``stats["plugin_check"]``
says how, in one line, and ``solve``, ``compare``, the campaign report and
:func:`uavplan.testing.check_solver` report it.

A claim of optimality (``Result.optimal`` True, or ``"optimal": true`` in a mapping) for the
length objective is checked against the optimum uavplan proves with its exact solver
(:func:`known_optimum`, within a label budget; where that does not close, the claim stays
unchecked and ``stats["optimum_m"]`` is None): a route longer than the optimum is a false
claim, named with its gap.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from ..errors import PluginError, RouteError, UavplanError
from .result import History, Result

__all__ = ["check_plugin_result", "known_optimum", "LENGTH_TOLERANCE", "REFERENCE_LABELS"]

#: A claimed length matches uavplan's when within 1 mm (relative 1e-9 on longer routes).
LENGTH_TOLERANCE = 1e-3


_SHAPES = "a Result, a list of point ids, a mapping with 'route', or None for no route"

#: The label budget of the exact solve that checks an optimality claim (a few seconds at most
#: on a large field; the official datasets close in milliseconds).
REFERENCE_LABELS = 2_000_000

_optima: dict = {}  # the proven optima of the fields checked in this process


def _field_key(instance) -> tuple:
    return (instance.coordinates.tobytes(), instance.kinds.tobytes(), instance.unreliable.tobytes(),
            instance.limits.as_tuple(), repr(instance.flight.as_dict()), instance.p_success, instance.fail_residual)


def known_optimum(instance) -> float | None:
    """The shortest route's length that uavplan's exact solver proves on ``instance`` (every
    correction succeeding), or None where it does not close within :data:`REFERENCE_LABELS`
    labels, or where no route is feasible. Remembered per field in this process.

    Examples
    --------
    >>> import uavplan
    >>> round(known_optimum(uavplan.load_instance("gmcm2019-1")), 2)
    103516.89
    """
    key = _field_key(instance)
    if key not in _optima:
        from ..config import ExactConfig
        from .exact import solve_exact

        best = solve_exact(instance, ExactConfig(max_labels=REFERENCE_LABELS,
                                                 max_partial_routes=REFERENCE_LABELS // 4))
        _optima[key] = best.length if best.feasible and best.optimal else None
    return _optima[key]


def _claim(outcome, name: str) -> tuple[list | None, float | None, bool | None, Result | None]:
    if outcome is None:
        return [], None, False, None
    if isinstance(outcome, Result):
        return list(outcome.route), outcome.length, outcome.feasible, outcome
    if isinstance(outcome, Mapping):
        length = outcome.get("length", outcome.get("length_m"))
        feasible = outcome.get("feasible")
        route = outcome.get("route")
        if route is not None and (isinstance(route, (str, bytes)) or not isinstance(route, Sequence)):
            raise PluginError(f"the plug-in {name} returned a route of type {type(route).__name__}, not a list of "
                              f"point ids")
        try:
            length = None if length is None else float(length)
        except (TypeError, ValueError):
            raise PluginError(f"the plug-in {name} returned a length that is not a number: {length!r}") from None
        return None if route is None else list(route), length, feasible, None
    if isinstance(outcome, Sequence) and not isinstance(outcome, (str, bytes)):
        return list(outcome), None, None, None
    raise PluginError(f"the plug-in {name} returned a value of type {type(outcome).__name__}: {repr(outcome)[:40]}; "
                      f"a solver returns {_SHAPES}")


def check_plugin_result(instance, outcome, name: str, objective: str, seconds: float) -> Result:
    """uavplan's evaluation of what plug-in ``name`` returned (see the module's notes)."""
    from ..route import evaluate_route

    route, claimed_length, claimed_feasible, original = _claim(outcome, name)
    claimed_optimal = (original.optimal if original is not None
                       else outcome.get("optimal") if isinstance(outcome, Mapping) else None)
    stats = dict(original.stats) if original is not None else {}
    stats.update(claimed_length_m=claimed_length if claimed_length is None or math.isfinite(claimed_length)
                 else None, claimed_feasible=claimed_feasible,
                 claimed_optimal=claimed_optimal if isinstance(claimed_optimal, bool) else None, plugin_check=None)
    common = dict(algorithm=name, objective=objective, seconds=seconds, optimal=None, lower_bound=None,
                  history=original.history if original is not None else History.empty(),
                  evaluations=original.evaluations if original is not None else 0)
    if route is None or not route:  # no route found: honest when it does not claim one
        if claimed_feasible:
            stats["plugin_check"] = "claimed a feasible route but returned none"
        return Result(route=(), length=math.inf, corrections=0, feasible=False, stats=stats,
                      message=stats["plugin_check"] or (original.message if original and original.message
                                                        else f"the plug-in {name} found no route"),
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
    if claimed_optimal is True and objective == "length":
        if not evaluation.feasible:
            problems.append("claimed optimality for an infeasible route")
        else:
            optimum = known_optimum(instance)
            stats["optimum_m"] = optimum
            if optimum is not None and evaluation.length > optimum + max(LENGTH_TOLERANCE, 1e-9 * optimum):
                excess = evaluation.length - optimum
                problems.append(f"claimed optimality, but the proven optimum is {optimum:,.3f} m: its route is "
                                f"{excess:,.3f} m ({excess / optimum:.3%}) longer")
    stats["plugin_check"] = "; ".join(problems) or None
    message = stats["plugin_check"] or (original.message if original is not None else None)
    return Result(route=tuple(evaluation.route), length=evaluation.length, corrections=evaluation.corrections,
                  feasible=evaluation.feasible, success_probability=evaluation.success_probability if
                  evaluation.feasible else 0.0, stats=stats, message=message, **common)

"""Presenting results: the JSON contract and the console tables.

JSON keys (a contract users script against; add, never rename): ``route`` (ids), ``length_m``,
``corrections``, ``feasible``, ``optimal``, ``algorithm``, ``objective``, ``seconds``,
``points`` (per-point rows), and for the front objectives ``front`` (a list of such results);
also ``limits``, ``preset``, ``instance``, ``flight_model``, ``unreliable_model``,
``lower_bound_m``, ``gap``, ``success_probability``, ``message``, ``seed``, ``history``
(metaheuristics), ``stats``. The result's own keys come from :meth:`Result.to_dict`; this
module adds the field's context and the per-point rows.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

from .formats.results import finite_or_none, instance_header
from .instance import Instance
from .route import RouteEvaluation, evaluate_route
from .solvers.result import Result

__all__ = [
    "result_to_dict",
    "evaluation_to_dict",
    "instance_header",
    "print_result",
    "print_evaluation",
]


def _rows(instance: Instance, route: Sequence[int]) -> list[dict]:
    if not route:
        return []
    return [row.as_dict() for row in evaluate_route(instance, route, probability=False).rows]


def _with_rows(instance: Instance, data: dict) -> dict:
    data["points"] = _rows(instance, data["route"])
    if data.get("success_probability") is None:
        data["success_probability"] = 1.0 if data["feasible"] else 0.0
    for entry in data.get("front", ()):
        _with_rows(instance, entry)
    return data


def result_to_dict(instance: Instance, result: Result, preset_name: str | None = None,
                   include_header: bool = True) -> dict[str, Any]:
    """The JSON form of a result (the contract described in the module docstring)."""
    data: dict[str, Any] = instance_header(instance, preset_name) if include_header else {}
    data.update(result.to_dict())
    return _with_rows(instance, data)


def evaluation_to_dict(instance: Instance, evaluation: RouteEvaluation, preset_name: str | None = None) -> dict:
    data = instance_header(instance, preset_name)
    data.update({
        "algorithm": "evaluate",
        "objective": None,
        "route": list(evaluation.route),
        "length_m": finite_or_none(evaluation.length),
        "corrections": evaluation.corrections,
        "feasible": evaluation.feasible,
        "optimal": None,
        "violation": evaluation.violation,
        "violation_id": evaluation.violation_id,
        "success_probability": (evaluation.success_probability if evaluation.success_probability is not None
                                else (1.0 if evaluation.feasible else 0.0)),
        "seconds": 0.0,
        "points": [row.as_dict() for row in evaluation.rows],
    })
    return data


# -- console ----------------------------------------------------------------------------------

def _console(stream=None):
    from rich.console import Console

    class _Console(Console):
        def on_broken_pipe(self) -> None:
            # rich would exit with status 1; the command line treats a closed pipe (| head) as done.
            raise BrokenPipeError

    console = _Console(file=stream, highlight=False)
    if not console.is_terminal:
        # Pipes and files get the full table rather than an 80-column squeeze.
        console = _Console(file=stream, highlight=False, width=132)
    return console


def _points_table(evaluation: RouteEvaluation, title: str | None = None):
    from rich.table import Table

    table = Table(title=title, show_lines=False, title_justify="left")
    for column in ("id", "kind", "vertical\nbefore", "horizontal\nbefore", "vertical\nafter", "horizontal\nafter",
                   "leg\n(m)", "cumulative\n(m)"):
        table.add_column(column, justify="right" if column not in ("kind",) else "center")
    for row in evaluation.rows:
        kind = row.kind + ("*" if row.unreliable else "")
        table.add_row(str(row.id), kind, f"{row.vertical_before:.2f}", f"{row.horizontal_before:.2f}",
                      f"{row.vertical_after:.2f}", f"{row.horizontal_after:.2f}", f"{row.leg_length:,.2f}",
                      f"{row.cumulative_length:,.2f}")
    return table


def _model_line(instance: Instance) -> str:
    if instance.turn_aware and instance.turn_radius > 0:
        model = f"turn-aware, R = {instance.turn_radius:g} m"
        if instance.approximate_turns:
            model += " (paper's Eq. 6 approximation)"
        return model
    return "straight legs"


def print_result(instance: Instance, result: Result, preset_name: str | None = None, stream=None) -> None:
    console = _console(stream)
    limits_from = f" ({preset_name})" if preset_name else ""
    console.print(f"[bold]{instance.describe()}[/bold]")
    console.print(f"limits{limits_from}: {instance.limits.describe()}   flight model: {_model_line(instance)}")
    console.print(f"algorithm: {result.algorithm}   objective: {result.objective}" +
                  (f"   seed: {result.seed}" if result.seed is not None else ""))
    if not result.feasible:
        message = result.message or ""
        reason = message.split(": ", 1)[1] if message.startswith("no feasible route") and ": " in message else message
        console.print(f"[bold red]no feasible route[/bold red]: {reason}" if reason else
                      "[bold red]no feasible route[/bold red]")
        console.print(f"time: {result.seconds:.3f} s")
        return
    entries = result.front or (result,)
    for number, entry in enumerate(entries, start=1):
        if result.front:
            console.print(f"\n[bold]front point {number} of {len(entries)}[/bold]")
        _print_entry(console, instance, entry)
    console.print(f"time: {result.seconds:.3f} s")


def _optimality(entry: Result) -> str:
    if entry.optimal is True:
        return "proven optimal"
    if entry.optimal is False:
        gap = entry.gap
        return "not proven optimal" + (f" (gap to lower bound {entry.lower_bound:,.2f} m: {gap:.3%})"
                                        if gap is not None else "")
    return "heuristic (no optimality claim)"


def _print_entry(console, instance: Instance, entry: Result) -> None:
    route = " -> ".join(str(point) for point in entry.route)
    console.print(f"route: {route}")
    line = f"length: {entry.length:,.2f} m   corrections: {entry.corrections}   {_optimality(entry)}"
    if entry.success_probability is not None:
        line += f"   success probability: {entry.success_probability:.6g}"
    console.print(line)
    evaluation = evaluate_route(instance, entry.route, probability=False)
    console.print(_points_table(evaluation))
    if instance.has_unreliable:
        console.print("* unreliable correction point")


def print_evaluation(instance: Instance, evaluation: RouteEvaluation, preset_name: str | None = None,
                     stream=None) -> None:
    console = _console(stream)
    limits_from = f" ({preset_name})" if preset_name else ""
    console.print(f"[bold]{instance.describe()}[/bold]")
    console.print(f"limits{limits_from}: {instance.limits.describe()}   flight model: {_model_line(instance)}")
    console.print(f"route: {' -> '.join(map(str, evaluation.route))}")
    status = "[green]feasible[/green]" if evaluation.feasible else f"[red]infeasible[/red]: {evaluation.violation}"
    length = f"{evaluation.length:,.2f} m" if math.isfinite(evaluation.length) else "- (a leg cannot be flown)"
    line = f"length: {length}   corrections: {evaluation.corrections}   {status}"
    if evaluation.success_probability is not None:
        line += f"   success probability: {evaluation.success_probability:.6g}"
    console.print(line)
    console.print(_points_table(evaluation))
    for row in evaluation.rows:
        if row.note and row.note.startswith("cannot be flown"):
            console.print(f"leg into point {row.id} {row.note}")

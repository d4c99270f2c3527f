"""Presenting results: the JSON contract, the console tables and the competition workbook.

JSON keys (a contract users script against; add, never rename): ``route`` (ids), ``length_m``,
``corrections``, ``feasible``, ``optimal``, ``algorithm``, ``objective``, ``seconds``,
``points`` (per-point rows), and for Pareto objectives ``front`` (a list of such results);
also ``limits``, ``instance``, ``flight_model``, ``lower_bound_m``, ``gap``,
``success_probability``, ``message``, ``seed``, ``history`` (metaheuristics), ``stats``.
"""

from __future__ import annotations

import json
import math
from typing import Any, Iterable, Sequence

from .instance import Instance
from .io import atomic_path, atomic_write_text
from .route import RouteEvaluation, evaluate_route
from .solvers.base import Result

__all__ = [
    "result_to_dict",
    "evaluation_to_dict",
    "instance_header",
    "dumps",
    "write_json",
    "print_result",
    "print_evaluation",
    "write_route_workbook",
]


def _number(value: float | None) -> float | None:
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def instance_header(instance: Instance, preset_name: str | None = None) -> dict[str, Any]:
    return {
        "instance": instance.name,
        "source": instance.source,
        "points_in_field": instance.n,
        "preset": preset_name,
        "limits": instance.limits.as_dict(),
        "flight_model": {
            "turn_radius_m": instance.turn_radius,
            "initial_heading": list(instance.initial_heading) if instance.initial_heading else None,
            "approximate_turns": instance.approximate_turns,
        },
        "unreliable_model": {"p_success": instance.p_success, "fail_residual": instance.fail_residual},
    }


def _rows(instance: Instance, route: Sequence[int]) -> list[dict]:
    if not route:
        return []
    return [row.as_dict() for row in evaluate_route(instance, route, probability=False).rows]


def result_to_dict(instance: Instance, result: Result, preset_name: str | None = None,
                   include_header: bool = True) -> dict[str, Any]:
    """The JSON form of a result (the contract described in the module docstring)."""
    data: dict[str, Any] = instance_header(instance, preset_name) if include_header else {}
    data.update({
        "algorithm": result.algorithm,
        "objective": result.objective,
        "route": list(result.route),
        "length_m": _number(result.length),
        "corrections": result.corrections,
        "feasible": result.feasible,
        "optimal": result.optimal,
        "lower_bound_m": _number(result.lower_bound),
        "gap": _number(result.gap),
        "seconds": result.seconds,
        "seed": result.seed,
        "evaluations": result.evaluations,
        "success_probability": result.success_probability if instance.has_unreliable or
        result.success_probability is not None else 1.0,
        "message": result.message,
        "points": _rows(instance, result.route),
        "stats": {k: (_number(v) if isinstance(v, float) else v) for k, v in result.stats.items()},
    })
    if result.feasible and data["success_probability"] is None:
        data["success_probability"] = 1.0
    if len(result.history):
        data["history"] = result.history.as_dict()
    if result.front:
        data["front"] = [result_to_dict(instance, entry, include_header=False) for entry in result.front]
    return data


def evaluation_to_dict(instance: Instance, evaluation: RouteEvaluation, preset_name: str | None = None) -> dict:
    data = instance_header(instance, preset_name)
    data.update({
        "algorithm": "evaluate",
        "objective": None,
        "route": list(evaluation.route),
        "length_m": _number(evaluation.length),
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


def dumps(data: Any) -> str:
    return json.dumps(data, indent=2, ensure_ascii=False, allow_nan=False)


def write_json(path: str, data: Any) -> None:
    atomic_write_text(path, dumps(data) + "\n")


# -- console ----------------------------------------------------------------------------------

def _console(stream=None):
    from rich.console import Console

    console = Console(file=stream, highlight=False)
    if not console.is_terminal:
        # Pipes and files get the full table rather than an 80-column squeeze.
        console = Console(file=stream, highlight=False, width=132)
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
        console.print(f"[bold red]no feasible route[/bold red]: {result.message}")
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
    line = f"length: {evaluation.length:,.2f} m   corrections: {evaluation.corrections}   {status}"
    if evaluation.success_probability is not None:
        line += f"   success probability: {evaluation.success_probability:.6g}"
    console.print(line)
    console.print(_points_table(evaluation))


# -- competition workbook --------------------------------------------------------------------------

_WORKBOOK_HEADER = (
    "校正点编号 (point id)",
    "校正前垂直误差 (vertical error before correction)",
    "校正前水平误差 (horizontal error before correction)",
    "校正点类型 (type)",
)


def _type_cell(kind: str):
    return {"A": "出发点A", "B": "终点B", "V": 1, "H": 0}[kind]


def write_route_workbook(path: str, instance: Instance, routes: Iterable[tuple[str, Sequence[int]]]) -> None:
    """Write one sheet per ``(title, route)`` in the competition's result-table shape: point id,
    vertical and horizontal error before correction, type (1 vertical, 0 horizontal,
    出发点A / 终点B)."""
    import openpyxl

    workbook = openpyxl.Workbook()
    workbook.remove(workbook.active)
    for title, route in routes:
        sheet = workbook.create_sheet(title=title[:31])
        sheet.append(list(_WORKBOOK_HEADER))
        evaluation = evaluate_route(instance, route, probability=False)
        for row in evaluation.rows:
            sheet.append([row.id, round(row.vertical_before, 6), round(row.horizontal_before, 6), _type_cell(row.kind)])
        sheet.append([])
        sheet.append(["length (m)", round(evaluation.length, 6)])
        sheet.append(["corrections", evaluation.corrections])
        for column, width in zip("ABCD", (22, 44, 46, 18)):
            sheet.column_dimensions[column].width = width
    with atomic_path(path, suffix=".xlsx") as temporary:
        workbook.save(temporary)

"""Presenting results: the JSON contract and the console tables.

JSON keys (a contract users script against; add, never rename; documented in full in
``docs/json.md``): ``route`` (ids), ``length_m``, ``corrections``, ``feasible``, ``optimal``,
``algorithm``, ``objective``, ``seconds``, ``points`` (per-point rows with ``x``, ``y``,
``z``), ``legs`` (per-leg geometry: arcs, tangent points, headings), and for the front
objectives ``front`` (a list of such results); also ``limits``, ``preset``, ``instance``,
``flight_model``, ``unreliable_model``, ``lower_bound_m``, ``gap``, ``success_probability``,
``message``, ``seed``, ``history`` (metaheuristics), ``stats``. :meth:`Result.to_dict` builds
all of it (given the instance); this module presents it.

Console tables never cut a figure: piped or redirected output is as wide as its widest line,
and a table wider than the terminal is printed as one record per row instead.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

from .formats.results import finite_or_none, instance_header, legs_to_dicts
from .instance import Instance
from .route import RouteEvaluation, evaluate_route
from .solvers.result import Result

__all__ = [
    "result_to_dict",
    "evaluation_to_dict",
    "instance_header",
    "legs_to_dicts",
    "print_result",
    "print_evaluation",
    "print_table",
    "make_console",
    "probability_text",
]


def result_to_dict(instance: Instance, result: Result, preset_name: str | None = None,
                   include_header: bool = True) -> dict[str, Any]:
    """The JSON form of a result: :meth:`Result.to_dict` with the field (the one builder of the
    contract; kept under this name for scripts that call it)."""
    if not include_header:
        return result.to_dict(instance, preset_name, header=False)
    return result.to_dict(instance, preset_name)


def evaluation_to_dict(instance: Instance, evaluation: RouteEvaluation, preset_name: str | None = None,
                       continuation: dict | None = None) -> dict:
    """The JSON of ``evaluate``; ``continuation`` (where the route starts after a failed
    correction) is added as its own entry."""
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
        "legs": legs_to_dicts(instance, evaluation.route, from_a=continuation is None),
    })
    if continuation is not None:
        data["continuation"] = continuation
    return data


# -- console ----------------------------------------------------------------------------------

#: Width of output that is not a terminal: wide enough that nothing is ever wrapped or cut.
PLAIN_WIDTH = 10_000


def make_console(stream=None, stderr: bool = False):
    """A rich console for ``stream`` (stdout, or stderr): the terminal's width on a terminal;
    elsewhere (files, pipes, notebooks' captured output) plain lines as long as they are."""
    from rich.console import Console

    class _Console(Console):
        def on_broken_pipe(self) -> None:
            # rich would exit with status 1; the command line treats a closed pipe (| head) as done.
            raise BrokenPipeError

    console = _Console(file=stream, stderr=stderr, highlight=False)
    if not console.is_terminal:
        console = _Console(file=stream, stderr=stderr, highlight=False, width=PLAIN_WIDTH, soft_wrap=True)
    return console


def probability_text(probability: float | None) -> str:
    """A probability as printed everywhere: six decimals (0.512000, 0.107374, 1.000000)."""
    return "-" if probability is None else f"{probability:.6f}"


def _rich_table(headers: Sequence[str], rows: Sequence[Sequence[str]], title: str | None, align: Sequence[str],
                compact: bool = False):
    from rich import box
    from rich.table import Table

    table = (Table(title=title, title_justify="left", box=box.SIMPLE_HEAD, padding=(0, 1), pad_edge=False)
             if compact else Table(title=title, title_justify="left"))
    for header, justify in zip(headers, align):
        table.add_column(header, justify=justify, no_wrap=True)
    for row in rows:
        table.add_row(*row)
    return table


def print_table(console, headers: Sequence[str], rows: Sequence[Sequence[str]], title: str | None = None,
                align: Sequence[str] | None = None, short_headers: Sequence[str] | None = None) -> None:
    """Print a table whose cells are never cut, in the first layout that fits the console:
    the boxed table; a compact one (light rules, ``short_headers``); one record per row
    (``header value`` pairs, as many to a line as fit)."""
    from rich.markup import escape
    from rich.measure import Measurement

    align = align or ["right"] * len(headers)
    options = console.options.update_width(PLAIN_WIDTH)
    for compact, names in ((False, headers), (True, short_headers or headers)):
        table = _rich_table(names, rows, title and escape(title), align, compact)
        if Measurement.get(console, options, table).maximum <= console.width:
            console.print(table)
            return
    if title:
        console.print(title, markup=False, soft_wrap=True)
    names = [" ".join(header.split()) for header in headers]
    for number, row in enumerate(rows, start=1):
        lines, line = [], f"[{number}]"
        for pair in (f"{name} {cell}" for name, cell in zip(names, row)):
            if len(line) + 3 + len(pair) > console.width and line.strip():
                lines.append(line)
                line = "   " + pair
            else:
                line += "   " + pair
        lines.append(line)
        for text in lines:
            console.print(text, markup=False, soft_wrap=True)


_POINT_HEADERS = ("id", "kind", "vertical\nbefore", "horizontal\nbefore", "vertical\nafter", "horizontal\nafter",
                  "leg\n(m)", "cumulative\n(m)")
_POINT_SHORT_HEADERS = ("id", "kind", "vert\nbefore", "horiz\nbefore", "vert\nafter", "horiz\nafter", "leg\n(m)",
                        "total\n(m)")


def _length_text(value: float) -> str:
    return f"{value:,.2f}" if math.isfinite(value) else "-"


def print_points(console, evaluation: RouteEvaluation, title: str | None = None) -> None:
    rows = [(str(row.id), row.kind + ("*" if row.unreliable else ""), f"{row.vertical_before:.2f}",
             f"{row.horizontal_before:.2f}", f"{row.vertical_after:.2f}", f"{row.horizontal_after:.2f}",
             _length_text(row.leg_length), _length_text(row.cumulative_length)) for row in evaluation.rows]
    align = ["right", "center"] + ["right"] * 6
    print_table(console, _POINT_HEADERS, rows, title, align, _POINT_SHORT_HEADERS)


def model_line(instance: Instance) -> str:
    """The flight model in a few words (the header's 'flight model:')."""
    flight = instance.flight
    limits = ", " + flight.limits_text() if flight.limited else ""
    if flight.turning:
        model = f"turn-aware, R = {instance.turn_radius:g} m" + (", level turns" if flight.limited else "")
        if instance.approximate_turns:
            model += " (paper's Eq. 6 approximation)"
        return model + limits
    return "straight legs" + limits


def _header_lines(console, instance: Instance, preset_name: str | None) -> None:
    limits_from = f" ({preset_name})" if preset_name else ""
    console.print(f"[bold]{instance.describe()}[/bold]")
    console.print(f"limits{limits_from}: {instance.limits.describe()}   flight model: {model_line(instance)}")


def print_result(instance: Instance, result: Result, preset_name: str | None = None, stream=None,
                 verbose: bool = False, console=None, airspeed: float | None = None) -> None:
    """The result on the console: the field, limits and model, the route, its length,
    corrections and optimality, and the per-point table. A front prints one compact row per
    point (``verbose``: each point's route and table too). With ``airspeed`` (m/s), the
    route's flight time from A to B at it."""
    console = console or make_console(stream)
    _header_lines(console, instance, preset_name)
    console.print(f"algorithm: {result.algorithm}   objective: {result.objective}" +
                  (f"   seed: {result.seed}" if result.seed is not None else ""))
    if not result.feasible:
        from rich.markup import escape

        message = result.message or ""
        if result.optimal is False:  # the search stopped: nothing is proven about the field
            console.print("[bold red]no route found[/bold red]: " + escape(message or "the search stopped")
                          + " (not proven infeasible: a route may exist)")
            console.print(f"time: {result.seconds:.3f} s")
            return
        # The message may say "no feasible route ..." itself: print it whole, once.
        rest = message[len("no feasible route"):] if message.startswith("no feasible route") else f": {message}"
        console.print("[bold red]no feasible route[/bold red]" + (escape(rest) if message else ""))
        console.print(f"time: {result.seconds:.3f} s")
        return
    if result.front:
        _print_front(console, instance, result, verbose)
    else:
        _print_entry(console, instance, result)
    if result.stats.get("plugin_check"):
        from rich.markup import escape

        console.print(f"[bold red]checked by uavplan[/bold red]: {escape(result.stats['plugin_check'])}")
    if result.stats.get("stopped") == "time limit":
        console.print(f"stopped by the time limit (--time-limit) after {result.stats.get('generations', '?')} generations")
    if airspeed:
        seconds = int(round(result.length / airspeed))
        hours, rest = divmod(seconds, 3600)
        text = f"{hours} h {rest // 60:02d} min {rest % 60:02d} s" if hours else f"{rest // 60} min {rest % 60:02d} s"
        console.print(f"flight time from A to B: {text} at {airspeed:g} m/s")
    console.print(f"time: {result.seconds:.3f} s")


def _print_front(console, instance: Instance, result: Result, verbose: bool) -> None:
    reliability = any(entry.success_probability is not None for entry in result.front)
    headers = ["point", "corrections", "length (m)"] + (["success probability"] if reliability else []) + ["optimal"]
    rows = []
    for number, entry in enumerate(result.front, start=1):
        rows.append([str(number), str(entry.corrections), f"{entry.length:,.2f}"]
                    + ([probability_text(entry.success_probability)] if reliability else [])
                    + ["yes" if entry.optimal else ("no" if entry.optimal is False else "-")])
    print_table(console, headers, rows, f"front of {len(result.front)} points ({result.objective})")
    for number, entry in enumerate(result.front, start=1):
        if verbose:
            console.print(f"\n[bold]front point {number} of {len(result.front)}[/bold]")
            _print_entry(console, instance, entry)
        else:
            console.print(f"{number}: {' -> '.join(str(point) for point in entry.route)}", markup=False)
    if not verbose:
        console.print("(--verbose prints every front point's table)")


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
    console.print(f"route: {route}", markup=False)
    line = f"length: {entry.length:,.2f} m   corrections: {entry.corrections}   {_optimality(entry)}"
    if entry.success_probability is not None:
        line += f"   success probability: {probability_text(entry.success_probability)}"
    console.print(line)
    evaluation = evaluate_route(instance, entry.route, probability=False)
    print_points(console, evaluation)
    if instance.has_unreliable:
        console.print("* unreliable correction point")


def print_evaluation(instance: Instance, evaluation: RouteEvaluation, preset_name: str | None = None,
                     stream=None, console=None) -> None:
    console = console or make_console(stream)
    _header_lines(console, instance, preset_name)
    console.print(f"route: {' -> '.join(map(str, evaluation.route))}", markup=False)
    status = "[green]feasible[/green]" if evaluation.feasible else f"[red]infeasible[/red]: {evaluation.violation}"
    length = f"{evaluation.length:,.2f} m" if math.isfinite(evaluation.length) else "- (a leg cannot be flown)"
    line = f"length: {length}   corrections: {evaluation.corrections}   {status}"
    if evaluation.success_probability is not None:
        line += f"   success probability: {probability_text(evaluation.success_probability)}"
    console.print(line)
    print_points(console, evaluation)
    for row in evaluation.rows:
        if row.note and row.note.startswith("cannot be flown"):
            console.print(f"leg into point {row.id} {row.note}")

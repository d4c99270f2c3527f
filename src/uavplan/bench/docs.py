"""The timing tables of the README and docs, made from stored benchmark runs.

Every timing the README and docs state stands in a table between the markers
``<!-- bench:NAME -->`` and ``<!-- /bench:NAME -->``, made by :func:`render` from a run stored in
``docs/bench/SUITE.run.json`` (``uavplan bench SUITE --out docs/bench``), and states the
machine and load it ran on. The aircraft's envelopes come from the packaged aircraft table
instead (``uavplan aircraft measure``, which records its command and machine the same way).
``python -m benchmarks docs`` rewrites every table from the stored runs; the test suite checks
that each table in the docs is exactly what the stored run gives.

Examples
--------
>>> from uavplan.bench.docs import TABLES
>>> sorted({table.suite for table in TABLES.values()})
['adaptive', 'aircraft', 'core', 'ga', 'limits', 'margin', 'paper', 'startup', 'unreliable']
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from .common import machine_line

__all__ = ["Table", "TABLES", "render", "regions", "rewrite", "stored_run"]


def _seconds(value) -> str:
    return "" if value is None else f"{float(value):.3g} s" if float(value) < 100 else f"{float(value):,.0f} s"


def _milliseconds(value) -> str:
    return "" if value is None else f"{float(value):.3g} ms" if float(value) < 1000 else f"{float(value):,.0f} ms"


def _count(value) -> str:
    return f"{int(value):,}"


def _load(value) -> str:
    return f"{float(value):.2f}"


def _metres(value) -> str:
    return "" if value is None else f"{float(value):,.2f} m"


@dataclass(frozen=True)
class Table:
    """One docs table: the suite whose stored run it reads, which rows (a test on the row) and
    which columns (heading, key, format)."""

    suite: str
    rows: Callable[[dict], bool]
    columns: tuple[tuple[str, str, Callable], ...]


TABLES: dict[str, Table] = {
    "core": Table("core", lambda row: "case" in row, (
        ("case", "case", str), ("median", "median_ms", _milliseconds), ("fastest", "min_ms", _milliseconds),
        ("length", "length_m", _metres))),
    "unreliable-fronts": Table("unreliable", lambda row: "reliability front (" in str(row.get("case")), (
        ("front", "case", str), ("proof time (median)", "median_s", _seconds), ("labels", "labels", _count))),
    "adaptive": Table("adaptive", lambda row: "case" in row, (
        ("case", "case", str), ("time (median)", "median_s", _seconds), ("optimal", "optimal", str),
        ("expected length", "expected_length_m", _metres), ("labels", "labels", _count),
        ("tree states", "tree_states", _count))),
    "ga": Table("ga", lambda row: "runs" in row and not str(row.get("algorithm", "")).startswith("ablation"), (
        ("case", "case", str), ("algorithm", "algorithm", str), ("runs", "runs", str),
        ("gap mean", "gap_mean_pct", lambda value: f"{float(value):.2f} %"),
        ("gap best", "gap_best_pct", lambda value: f"{float(value):.2f} %"), ("optimum hits", "optimum_hits", str),
        ("time per run", "seconds_per_run", _seconds))),
    "paper": Table("paper", lambda row: "gap_best_pct" in row, (
        ("variant", "variant", str), ("best gap %", "gap_best_pct", lambda value: f"{float(value):.2f}"),
        ("mean gap %", "gap_mean_pct", lambda value: f"{float(value):.2f}"),
        ("worst gap %", "gap_worst_pct", lambda value: f"{float(value):.2f}"),
        ("median generation of the best", "median_best_generation", lambda value: f"{float(value):.1f}"),
        ("improving after 100", "improving_after_100", lambda value: f"{float(value):.2f}"),
        ("best after 10", "best_after_10", lambda value: f"{float(value):.2f}"),
        ("distinct genomes at the end", "distinct_share", lambda value: f"{float(value):.2f}"),
        ("s/run", "seconds_per_run", lambda value: f"{float(value):.2f}"),
        ("Wilcoxon p vs GA", "wilcoxon_p_vs_default_ga", lambda value: f"{float(value):.1e}"))),
    "margin": Table("margin", lambda row: "margin_m" in row, (
        ("case", "case", str), ("margin M", "margin_m", lambda value: f"{float(value):g} m"),
        ("shortest route", "length_m", _metres), ("extra length", "cost_m", _metres),
        ("extra", "cost_pct", lambda value: f"{float(value):.2f} %"), ("corrections", "corrections", str),
        ("proven", "optimal", str))),
    "aircraft": Table("aircraft", lambda row: "turn_radius_m" in row, (
        ("aircraft", "name", str), ("default", "default", lambda value: "yes" if value else ""),
        ("airspeed", "airspeed_mps", lambda value: f"{float(value):g} m/s"),
        ("turning radius", "turn_radius_m", lambda value: f"{float(value):g} m"),
        ("climb", "max_climb_deg", lambda value: f"{float(value):g} degrees"),
        ("descent", "max_descent_deg", lambda value: f"{float(value):g} degrees"),
        ("tracking margin", "tracking_margin_m", lambda value: f"{float(value):g} m"),
        ("altitude band", "altitude_band_m", lambda value: f"{value[0]:,.0f} to {value[1]:,.0f} m"),
        ("test flights", "flights", _count))),
    "limits": Table("limits", lambda row: "limited_median_ms" in row, (
        ("case", "case", str), ("today (median)", "median_ms", _milliseconds),
        ("10-degree limits (median)", "limited_median_ms", _milliseconds),
        ("ratio", "ratio", lambda value: f"{float(value):.2f}"), ("length today", "length_m", _metres),
        ("length within the limits", "limited_length_m", _metres), ("both proven", "optimal", str))),
    "startup": Table("startup", lambda row: "case" in row, (
        ("command", "case", str), ("wall time (median)", "seconds", _seconds),
        ("ratio to the yardstick", "ratio", lambda value: "" if value is None else f"{float(value):.2f}"),
        ("ratio, the run's own time taken off", "ratio_less_run", lambda value: f"{float(value):.2f}"),
        ("load average before", "load_average", _load))),
}


def stored_run(folder: Path, suite: str) -> dict:
    """The stored run of ``suite`` in ``folder`` (``SUITE.run.json``); for ``aircraft``, the
    packaged aircraft table as such a run."""
    if suite == "aircraft":
        from uavplan.aircraft import TABLE

        entries = json.loads(TABLE.read_text(encoding="utf-8"))["aircraft"]
        measured = entries[0]["measured"]
        return {"command": measured["command"], "machine": measured["machine"],
                "load_average_after": measured.get("load_average_after") or [],
                "rows": [{**entry, "flights": entry["measured"]["flights"]} for entry in entries]}
    return json.loads((Path(folder) / f"{suite}.run.json").read_text(encoding="utf-8"))


def render(name: str, record: dict) -> str:
    """The Markdown of table ``name`` from a stored run: the rows, then the command and machine."""
    table = TABLES[name]
    lines = ["| " + " | ".join(heading for heading, _, _ in table.columns) + " |",
             "|" + "---|" * len(table.columns)]
    for row in record["rows"]:
        if table.rows(row):
            cells = [format_(row.get(key)) if row.get(key) is not None else "" for _, key, format_ in table.columns]
            lines.append("| " + " | ".join(cell.strip() for cell in cells) + " |")
    lines.append("")
    lines.append(f"Measured with `{record['command']}` on {machine_line(record['machine'])}; load average "
                 f"{' / '.join(str(v) for v in record.get('load_average_after') or [])} after.")
    return "\n".join(lines)


_REGION = re.compile(r"<!-- bench:(?P<name>[a-z0-9-]+) -->\n(?P<body>.*?)<!-- /bench:(?P=name) -->", re.DOTALL)


def regions(text: str) -> list[tuple[str, str]]:
    """(name, body) of every table region in ``text``."""
    return [(match["name"], match["body"]) for match in _REGION.finditer(text)]


def rewrite(repository: Path, store: Path | None = None) -> list[Path]:
    """Rewrite every table region of README.md and docs/*.md from the stored runs; returns the
    files changed."""
    repository = Path(repository)
    store = Path(store) if store is not None else repository / "docs" / "bench"
    changed = []
    for path in [repository / "README.md", *sorted((repository / "docs").glob("*.md"))]:
        text = path.read_text(encoding="utf-8")

        def replace(match):
            name = match["name"]
            body = render(name, stored_run(store, TABLES[name].suite))
            return f"<!-- bench:{name} -->\n{body}\n<!-- /bench:{name} -->"

        new = _REGION.sub(replace, text)
        if new != text:
            path.write_text(new, encoding="utf-8")
            changed.append(path)
    return changed

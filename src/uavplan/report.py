"""Tables for reports: statistics of runs, route tables in the paper's shape, Markdown/CSV."""

from __future__ import annotations

import csv
import io
import math
from typing import Iterable, Sequence

import numpy as np

from .instance import Instance
from .route import evaluate_route

__all__ = [
    "route_table",
    "markdown_table",
    "csv_text",
    "run_statistics",
    "format_number",
]

ROUTE_TABLE_HEADERS = ("no. (paper, 1-based)", "id", "vertical before", "horizontal before", "vertical after",
                       "horizontal after", "type")


def _paper_type(kind: str) -> str:
    return {"A": "A", "B": "B", "V": "1", "H": "0"}[kind]


def route_table(instance: Instance, route: Sequence[int]) -> list[list]:
    """Rows in the shape of the paper's Tables 2 and 3: point number, errors before and after
    correction, type (1 vertical, 0 horizontal). Columns hold what they say (the paper's
    tables print the horizontal error under "vertical", see PROBLEM.md)."""
    evaluation = evaluate_route(instance, route, probability=False)
    return [[row.id + 1, row.id, round(row.vertical_before, 2), round(row.horizontal_before, 2),
             round(row.vertical_after, 2), round(row.horizontal_after, 2), _paper_type(row.kind)]
            for row in evaluation.rows]


def format_number(value, digits: int = 2) -> str:
    if value is None:
        return ""
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value)).lower()
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        if not math.isfinite(value):
            return "-"
        return f"{value:,.{digits}f}"
    return str(value)


def markdown_table(headers: Sequence[str], rows: Iterable[Sequence], digits: int = 2) -> str:
    lines = ["| " + " | ".join(headers) + " |", "|" + "|".join("---" for _ in headers) + "|"]
    for row in rows:
        lines.append("| " + " | ".join(format_number(cell, digits) for cell in row) + " |")
    return "\n".join(lines) + "\n"


def csv_text(headers: Sequence[str], rows: Iterable[Sequence]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer)
    writer.writerow(headers)
    for row in rows:
        writer.writerow(["" if cell is None else cell for cell in row])
    return buffer.getvalue()


def run_statistics(lengths: Sequence[float], optimum: float | None = None) -> dict:
    """Best, mean, worst, standard deviation of final lengths; gaps to ``optimum`` (%);
    success rate (share of runs with a feasible route)."""
    values = np.asarray([v for v in lengths if v is not None], dtype=float)
    finite = values[np.isfinite(values)]
    stats = {
        "runs": int(values.size),
        "success_rate": float(finite.size / values.size) if values.size else 0.0,
        "best": float(finite.min()) if finite.size else math.inf,
        "mean": float(finite.mean()) if finite.size else math.inf,
        "worst": float(finite.max()) if finite.size else math.inf,
        "std": float(finite.std(ddof=1)) if finite.size > 1 else 0.0,
    }
    if optimum is not None and math.isfinite(optimum) and finite.size:
        gaps = (finite / optimum - 1.0) * 100.0
        gaps[(gaps < 0) & (gaps > -1e-9)] = 0.0  # rounding of equal lengths, not a better route
        stats.update({
            "gap_best_pct": float(gaps.min()), "gap_mean_pct": float(gaps.mean()), "gap_worst_pct": float(gaps.max()),
            "optimum_hits": int(np.count_nonzero(np.abs(finite - optimum) <= 1e-6 * optimum)),
        })
    return stats

"""Tables for reports and comparisons: route tables in the paper's shape, number formatting,
Markdown and CSV."""

from __future__ import annotations

import csv
import io
import math
from typing import Iterable, Sequence

import numpy as np

from ..instance import Instance
from ..route import evaluate_route

__all__ = ["ROUTE_TABLE_HEADERS", "route_table", "format_number", "format_cell", "markdown_table", "table_csv"]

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


def format_cell(header: str, value, digits: int = 2) -> str:
    """A table cell formatted for its column: p-values in 3 significant digits, percentages
    and rates in 3 decimals, other numbers in ``digits``."""
    if "p-value" in header and isinstance(value, (float, np.floating)) and math.isfinite(value):
        return f"{value:.3g}"
    precision = 3 if ("%" in header or "rate" in header) else digits
    return format_number(value, precision)


def markdown_table(headers: Sequence[str], rows: Iterable[Sequence], digits: int = 2) -> str:
    lines = ["| " + " | ".join(headers) + " |", "|" + "|".join("---" for _ in headers) + "|"]
    for row in rows:
        lines.append("| " + " | ".join(format_cell(h, cell, digits) for h, cell in zip(headers, row)) + " |")
    return "\n".join(lines) + "\n"


def table_csv(headers: Sequence[str], rows: Iterable[Sequence]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer)
    writer.writerow(headers)
    for row in rows:
        writer.writerow(["" if cell is None else cell for cell in row])
    return buffer.getvalue()

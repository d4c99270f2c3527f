"""File formats: fields in (CSV, the official workbooks, packaged datasets by name), results
out (JSON, the competition's workbook), routes and limits as text, and safe writes.

The model (:mod:`uavplan.instance`, :mod:`uavplan.route`) knows no file; everything that
reads or writes one is here.
"""

from __future__ import annotations

from .fields import csv_text, instance_from_rows, limits_comment, parse_csv_bytes
from .limits import ASSUMED_PRESET, limits_from
from .load import load_instance, load_instance_bytes
from .results import dumps, finite_or_none, read_json, write_json
from .safe_write import check_output, check_outputs, output_file, write_bytes, write_text
from .text import parse_limits, parse_route
from .workbook import read_xlsx, write_route_workbook

__all__ = [
    "load_instance",
    "load_instance_bytes",
    "limits_from",
    "ASSUMED_PRESET",
    "parse_csv_bytes",
    "instance_from_rows",
    "csv_text",
    "limits_comment",
    "write_csv",
    "read_xlsx",
    "write_route_workbook",
    "parse_route",
    "parse_limits",
    "dumps",
    "write_json",
    "read_json",
    "finite_or_none",
    "check_output",
    "check_outputs",
    "output_file",
    "write_text",
    "write_bytes",
]


def write_csv(instance, path) -> None:
    """Write ``instance`` in the CSV layout, full precision, with its limits, safely."""
    write_text(path, csv_text(instance), what=str(path))

"""File formats: fields in (CSV, the official workbooks, packaged datasets by name), results
out (JSON, the competition's workbook), routes and limits as text, and safe writes.

The model (:mod:`uavplan.instance`, :mod:`uavplan.route`) knows no file; everything that
reads or writes one is here.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .fields import csv_text, instance_from_rows, limits_comment, parse_csv_bytes
    from .limits import ASSUMED_PRESET, limits_from
    from .load import load_instance, load_instance_bytes
    from .results import dumps, finite_or_none, read_json, write_json
    from .safe_write import check_output, check_outputs, output_file, write_bytes, write_text
    from .text import parse_limits, parse_route
    from .workbook import read_xlsx, write_route_workbook

#: Where each name lives: the modules load on first use, so a command that needs one format
#: (a help text needs none) does not load the others, nor numpy.
_HOMES = {
    "csv_text": "fields", "instance_from_rows": "fields", "limits_comment": "fields", "parse_csv_bytes": "fields",
    "ASSUMED_PRESET": "limits", "limits_from": "limits", "load_instance": "load", "load_instance_bytes": "load",
    "dumps": "results", "finite_or_none": "results", "read_json": "results", "write_json": "results",
    "check_output": "safe_write", "check_outputs": "safe_write", "output_file": "safe_write",
    "write_bytes": "safe_write", "write_text": "safe_write", "parse_limits": "text", "parse_route": "text",
    "read_xlsx": "workbook", "write_route_workbook": "workbook",
}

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


def __getattr__(name: str):
    home = _HOMES.get(name)
    if home == "fields":
        from . import fields as module
    elif home == "limits":
        from . import limits as module
    elif home == "load":
        from . import load as module
    elif home == "results":
        from . import results as module
    elif home == "safe_write":
        from . import safe_write as module
    elif home == "text":
        from . import text as module
    elif home == "workbook":
        from . import workbook as module
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(module, name)


def write_csv(instance, path) -> None:
    """Write ``instance`` in the CSV layout, full precision, with its limits, safely."""
    from .fields import csv_text
    from .safe_write import write_text

    write_text(path, csv_text(instance), what=str(path))

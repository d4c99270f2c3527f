"""Workbooks: the official competition field workbooks in, the competition's result table out.

A field workbook (the contest's ``附件1``/``附件2``, or any sheet in that shape): the first sheet
is read; the header row is the first row whose first cell is ``编号`` or ``id``, rows above it
(the contest's note) are skipped and data follows it. Columns: id, x, y, z, kind
(``A点``/``A 点``/``B点``/``1``/``0``), then an optional unreliable flag; empty trailing columns
and empty rows are ignored. The header names are checked, so a shifted column is refused
rather than read as another.
"""

from __future__ import annotations

import re

import os
from pathlib import Path
from typing import Iterable, Sequence

from ..errors import InstanceError
from ..instance import Instance, Limits, preset
from .fields import instance_from_rows
from .limits import resolve_limits

__all__ = ["read_xlsx", "write_route_workbook"]

#: Columns read from a field sheet; wider sheets are read only this far.
_READ_COLUMNS = 8
#: Most rows read from a field sheet (the official ones have 615 and 329).
MAX_SHEET_ROWS = 1_100_000

# What each header cell must mention (lower case), column by column, and what it must not: the
# official kind column is "校正点类型" or "校正点标记", the flag column "第三问点标记", so "标记"
# alone tells neither; a swapped pair is refused by the other column's own words.
_HEADER_TOKENS = (
    ("编号", "id"),
    ("x",),
    ("y",),
    ("z",),
    ("类型", "标记", "kind", "type"),
    ("第三问", "unreliable", "flag", "标记"),
)
_HEADER_FORBIDDEN = ((), (), (), (), ("第三问", "unreliable", "flag"), ("校正点", "类型", "kind", "type"))


def _rewound(target):
    if hasattr(target, "seek"):
        target.seek(0)
    return target


def _open_rows(source: str, target):
    import warnings
    import zipfile

    import openpyxl

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # openpyxl warns about unknown extensions, also while reading rows
            workbook = openpyxl.load_workbook(_rewound(target), read_only=True, data_only=True)
            try:
                sheet = workbook.worksheets[0]
                records = []
                for row in sheet.iter_rows(values_only=True, max_col=_READ_COLUMNS):
                    records.append(list(row))
                    if len(records) > MAX_SHEET_ROWS:
                        raise InstanceError(f"{source}: more than {MAX_SHEET_ROWS:,} rows, the most a field sheet "
                                            f"may hold")
            finally:
                workbook.close()
    except FileNotFoundError:
        raise InstanceError(f"{source}: cannot read field file (no such file)") from None
    except IsADirectoryError:
        raise InstanceError(f"{source}: cannot read field file (it is a folder)") from None
    except InstanceError:
        raise
    except (zipfile.BadZipFile, KeyError, ValueError, TypeError, OSError, IndexError, AttributeError, EOFError) as error:
        raise InstanceError(f"{source}: not a readable XLSX workbook ({type(error).__name__})") from None
    except Exception as error:  # openpyxl raises assorted parser errors on corrupt files
        raise InstanceError(f"{source}: not a readable XLSX workbook ({type(error).__name__})") from None
    return records


def _formula_in(target, row: int, column: int) -> str | None:
    """The formula of a cell whose value reads as empty (a formula saved without its value), or None."""
    import warnings

    import openpyxl

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            workbook = openpyxl.load_workbook(_rewound(target), read_only=True, data_only=False)
        try:
            for cells in workbook.worksheets[0].iter_rows(min_row=row, max_row=row, min_col=column,
                                                         max_col=column, values_only=True):
                value = cells[0] if cells else None
                return value if isinstance(value, str) and value.startswith("=") else None
        finally:
            workbook.close()
    except Exception:  # only used to improve a message; the caller reports the empty cell anyway
        return None
    return None


def _check_formulas(source: str, target, row: int, cells: list) -> None:
    for column, value in enumerate(cells[:5], start=1):
        if value is None:
            formula = _formula_in(target, row, column)
            if formula is not None:
                letter = "ABCDE"[column - 1]
                raise InstanceError(f"{source}: row {row}: cell {letter}{row} holds the formula {formula[:40]!r} "
                                    f"without a saved value; save the workbook in a spreadsheet program "
                                    f"(which stores the values) or paste values")


def _check_header(record: list, source: str, row: int) -> None:
    cells = list(record)
    while cells and (cells[-1] is None or (isinstance(cells[-1], str) and not cells[-1].strip())):
        cells.pop()
    if len(cells) < 5:
        raise InstanceError(f"{source}: row {row}: header needs at least 5 columns (id, x, y, z, kind), "
                            f"got {len(cells)}")
    for column, (cell, tokens, forbidden) in enumerate(zip(cells, _HEADER_TOKENS, _HEADER_FORBIDDEN), start=1):
        text = str(cell).strip().lower() if cell is not None else ""
        if tokens[0] in ("x", "y", "z"):  # the coordinate's letter first ("X坐标（单位: m）", "x"), not inside a word
            matches = re.match(rf"{tokens[0]}(?![a-z])", text) is not None
        else:
            matches = any(token in text for token in tokens) and not any(token in text for token in forbidden)
        if not matches:
            letter = "ABCDEF"[column - 1]
            raise InstanceError(f"{source}: row {row}: column {letter} header {str(cell)[:30]!r} is not "
                                f"{' / '.join(tokens)}")


def read_xlsx(path, limits: Limits | None = None, source: str | None = None) -> Instance:
    """Read an official competition workbook (or any sheet in that shape).

    ``path`` is a file path or a binary file object; ``source`` names it in messages (default
    the path). ``limits`` None: the limits of the official dataset the sheet holds (recognised
    by its content), else ``gmcm2019-1`` is assumed (see :mod:`uavplan.formats.load`).

    Raises
    ------
    InstanceError
    """
    target = path if hasattr(path, "read") else str(path)
    source = source or str(path)
    records = _open_rows(source, target)
    header_row = None
    for index, record in enumerate(records):
        first = record[0] if record else None
        if isinstance(first, str) and first.strip().lower() in ("编号", "id"):
            header_row = index
            break
    if header_row is None:
        if not any(any(cell is not None and str(cell).strip() for cell in record) for record in records):
            raise InstanceError(f"{source}: empty file")
        raise InstanceError(f"{source}: no header row (a row starting with 编号 or id)")
    _check_header(records[header_row], source, header_row + 1)

    def data_rows():
        for index, record in enumerate(records[header_row + 1:], start=header_row + 2):
            cells = list(record)
            while cells and (cells[-1] is None or (isinstance(cells[-1], str) and not cells[-1].strip())):
                cells.pop()
            if not cells:
                continue
            if len(cells) > 6:
                raise InstanceError(f"{source}: row {index}: {len(cells)} non-empty columns, expected at most 6")
            if None in cells[:5]:
                _check_formulas(source, target, index, cells)
            yield index, cells

    instance = instance_from_rows(data_rows(), limits if limits is not None else preset("gmcm2019-1"), source)
    return resolve_limits(instance, limits, "given")


# -- the competition's result table --------------------------------------------------------------

_WORKBOOK_HEADER = (
    "校正点编号 (point id)",
    "校正前垂直误差 (vertical error before correction)",
    "校正前水平误差 (horizontal error before correction)",
    "校正点类型 (type)",
)


def _type_cell(kind: str):
    return {"A": "出发点A", "B": "终点B", "V": 1, "H": 0}[kind]


def write_route_workbook(path: str | os.PathLike, instance: Instance, routes: Iterable[tuple[str, Sequence[int]]]) -> None:
    """Write one sheet per ``(title, route)`` in the competition's result-table shape: point id,
    vertical and horizontal error before correction, type (1 vertical, 0 horizontal,
    出发点A / 终点B). Written atomically (see :mod:`uavplan.formats.safe_write`)."""
    import openpyxl

    from ..route import evaluate_route
    from .safe_write import output_file

    workbook = openpyxl.Workbook()
    workbook.remove(workbook.active)
    for title, route in routes:
        sheet = workbook.create_sheet(title=title[:31])
        sheet.append(list(_WORKBOOK_HEADER))
        evaluation = evaluate_route(instance, route, probability=instance.has_unreliable)
        for row in evaluation.rows:
            sheet.append([row.id, round(row.vertical_before, 6), round(row.horizontal_before, 6), _type_cell(row.kind)])
        sheet.append([])
        sheet.append(["length (m)", round(evaluation.length, 6) if evaluation.length < float("inf") else None])
        sheet.append(["corrections", evaluation.corrections])
        # The model the route was planned in, so the table says what its length means.
        sheet.append(["flight model", instance.model_line()])
        sheet.append(["turn radius (m)", float(instance.turn_radius)])
        if evaluation.success_probability is not None:
            sheet.append(["success probability", round(float(evaluation.success_probability), 12)])
            sheet.append(["unreliable model", f"p_success {instance.p_success:g}, fail residual "
                                              f"{instance.fail_residual:g}"])
        for column, width in zip("ABCD", (22, 44, 46, 18)):
            sheet.column_dimensions[column].width = width
    with output_file(Path(path), suffix=".xlsx") as temporary:
        workbook.save(temporary)

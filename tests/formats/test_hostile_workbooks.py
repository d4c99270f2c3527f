"""Workbook cells that could mislead the reader are refused in one line."""

from __future__ import annotations

import openpyxl
from hostile import refused


def test_workbook_cells_that_mislead(capsys, here):
    workbook = openpyxl.Workbook()
    sheet = workbook.active
    sheet.append(["编号", "X坐标", "Y坐标", "Z坐标", "校正点类型"])
    sheet.append([True, 0, 0, 0, "A点"])
    workbook.save(here / "true.xlsx")
    refused(capsys, here, "solve", "true.xlsx", message="row 2: id is not a number: True")
    workbook = openpyxl.Workbook()
    sheet = workbook.active
    sheet.append(["编号", "X坐标", "Y坐标", "Z坐标", "校正点类型"])
    sheet.append([0, "=1+2", 0, 0, "A点"])  # openpyxl saves formulas without values
    workbook.save(here / "formula.xlsx")
    refused(capsys, here, "solve", "formula.xlsx", message="cell B2 holds the formula '=1+2' without a saved value")

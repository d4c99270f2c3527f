"""Unbounded requests refused in one line before any work: sizes beyond the limits, endless
devices, memory the population would need."""

from __future__ import annotations

import json

import openpyxl
import pytest
from commands import run_cli
from hostile import campaign_file, device, refused


@pytest.mark.parametrize("arguments, message", [
    (["compare", "field.csv", "--seeds", "1000000000"], "--seeds must be at most 100,000"),
    (["campaign", "run", "--instance", "field.csv", "--algorithm", "ga", "--seeds", "1000000000", "--out", "c"],
     "seeds must be at most 100,000"),
    (["solve", "field.csv", "--algorithm", "ga", "--population", "1000000000"], "population must be <= 100,000"),
    (["solve", "field.csv", "--algorithm", "ga", "--pool-size", "1000000000"], "pool_size must be <= 100,000"),
    (["generate", "--points", "1000000000", "--seed", "1", "--out", "g.csv"], "points must be at most 2,000,000"),
])
def test_sizes_beyond_the_limits(capsys, here, arguments, message):
    refused(capsys, here, *arguments, message=message)


def test_seeds_in_a_campaign_file_beyond_the_limit(capsys, here):
    toml = campaign_file(here, '[[instances]]\nfile = "field.csv"\n', seeds=1_000_000_000)
    refused(capsys, here, "campaign", "run", toml, "--out", "c", message="seeds must be at most 100,000")


def test_population_times_points_beyond_the_memory_limit(capsys, here):
    code, _, err = run_cli(capsys, "generate", "--points", "30000", "--seed", "1", "--out", "big.csv")
    assert code == 0
    refused(capsys, here, "solve", "big.csv", "--algorithm", "ga", "--population", "100000", "--pool-size", "100000",
            "--generations", "1", message="GiB of chromosomes")


def test_a_workbook_with_a_cell_at_the_last_row_and_column(capsys, here):
    workbook = openpyxl.Workbook()
    sheet = workbook.active
    sheet.append(["编号", "X坐标（单位: m）", "Y坐标（单位: m）", "Z坐标（单位: m）", "校正点类型"])
    sheet.append([0, 0, 0, 0, "A点"])
    sheet.append([1, 10, 0, 0, 1])
    sheet.append([2, 20, 0, 0, "B点"])
    sheet["XFD1048576"] = 1
    workbook.save(here / "huge.xlsx")
    assert (here / "huge.xlsx").stat().st_size < 20_000
    code, out, err = run_cli(capsys, "solve", "huge.xlsx", "--preset", "gmcm2019-1", "--json", "-")
    assert code == 0 and err == "" and json.loads(out)["route"] == [0, 2]


@pytest.mark.parametrize("name", ["zero.csv", "zero.xlsx", "zero.toml"])
def test_a_path_to_an_endless_device(capsys, here, name):
    device(here / "zero", 1, 5)
    (here / name).symlink_to("zero")
    command = ["campaign", "run", name, "--out", "c"] if name.endswith("toml") else ["solve", name]
    refused(capsys, here, *command, message="is a device")

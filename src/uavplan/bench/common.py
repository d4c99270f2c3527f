"""Helpers shared by the benchmarks: finding the data, timing, and writing results."""

from __future__ import annotations

import csv
import json
import statistics
import time
from pathlib import Path
from typing import Callable



def data_directory() -> Path:
    """The folder of the packaged official datasets."""
    from uavplan.datasets import dataset_path

    return dataset_path("gmcm2019-1").parent


def dataset(number: int, turn_radius: float = 0.0):
    from uavplan.formats import load_instance

    instance = load_instance(f"gmcm2019-{number}")
    return instance.with_options(turn_radius=turn_radius) if turn_radius else instance


def timed(function: Callable, repeats: int = 5, warmup: int = 1) -> tuple[float, float, object]:
    """Median and minimum seconds of ``function()`` over ``repeats`` runs after ``warmup`` runs."""
    result = None
    for _ in range(warmup):
        result = function()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - start)
    return statistics.median(times), min(times), result


def write_rows(path: Path, rows: list[dict]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    if not rows:
        return
    keys = list(dict.fromkeys(key for row in rows for key in row))
    with path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=keys)
        writer.writeheader()
        writer.writerows(rows)
    path.with_suffix(".json").write_text(json.dumps(rows, indent=2, default=str))


def print_rows(title: str, rows: list[dict]) -> None:
    """The rows as a table that never cuts a cell (records when the terminal is too narrow)."""
    from uavplan.output import make_console, print_table

    keys = list(dict.fromkeys(key for row in rows for key in row))
    print_table(make_console(), keys, [[_format(row.get(key)) for key in keys] for row in rows], title,
                ["left"] + ["right"] * (len(keys) - 1))


def _format(value) -> str:
    if isinstance(value, float):
        if abs(value) >= 1000:
            return f"{value:,.2f}"
        return f"{value:.4g}"
    return "" if value is None else str(value)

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


def exact_cases(objectives, repeats: int, numbers=(1, 2)):
    """The official datasets ``numbers``, straight and at R = 200 m, solved exactly for each of
    ``objectives``, timed: yields ``(case, median, best, result)``."""
    from uavplan.config import ExactConfig
    from uavplan.solvers.exact import solve_exact

    for number in numbers:
        for radius in (0.0, 200.0):
            for objective in objectives:
                instance = dataset(number, radius)
                median, best, result = timed(lambda: solve_exact(instance, ExactConfig(objective=objective)), repeats)
                yield f"dataset {number}, {'R = 200 m' if radius else 'straight'}, {objective}", median, best, result


def machine() -> dict:
    """What a benchmark ran on: cores, CPU model, load averages, Python and library versions, when."""
    import os
    import platform

    import numpy

    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        import numba

        numba_version = numba.__version__
    except ImportError:
        numba_version = None
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    load = os.getloadavg() if hasattr(os, "getloadavg") else (None, None, None)
    from uavplan import _core
    from uavplan.version import __version__

    return {"cores": cores, "cpu": model, "load_average": [round(value, 2) for value in load],
            "python": platform.python_version(), "numpy": numpy.__version__, "numba": numba_version,
            "engine": getattr(_core, "ENGINE", None), "uavplan": __version__,
            "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())}


def machine_line(info: dict) -> str:
    """One line naming the machine of a stored run (for the docs tables)."""
    load = info.get("load_average") or []
    return (f"{info.get('cores')} cores, {info.get('cpu')}, load average {' / '.join(str(v) for v in load)} "
            f"(1/5/15 min) when it started; Python {info.get('python')}, numpy {info.get('numpy')}, "
            f"{_engine(info)}; {info.get('date')}")


def _engine(info: dict) -> str:
    """What ran the kernels: the compiled core (its engine version) or numba (runs stored by
    versions before the core)."""
    if info.get("engine"):
        return f"compiled core {info['engine']}"
    return f"numba {info.get('numba')}"


def write_run(path: Path, suite: str, rows: list[dict], started: dict) -> None:
    """The suite's rows with the machine they ran on (the load before and after), for the docs."""
    path.parent.mkdir(parents=True, exist_ok=True)
    record = {"suite": suite, "command": f"uavplan bench {suite}", "machine": started,
              "load_average_after": machine()["load_average"], "rows": rows}
    path.write_text(json.dumps(record, indent=1, default=str) + "\n")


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

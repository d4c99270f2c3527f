"""Core speed (issue 2): the exact solver in process after warm-up, and ``uavplan solve`` wall time."""

from __future__ import annotations

import subprocess
import sys
import time

from .common import data_directory, dataset, exact_cases, print_rows, timed


def run(repeats: int = 7) -> list[dict]:
    from uavplan.solvers.exact import solve_exact

    rows = []
    for case, median, best, result in exact_cases(("length", "pareto"), repeats):
        rows.append({"case": case, "median_ms": median * 1e3, "min_ms": best * 1e3, "length_m": result.length,
                     "corrections": result.corrections, "optimal": result.optimal,
                     "partial_routes": result.stats.get("partial_routes_expanded", "")})
    # From a fresh instance: candidate legs built inside the timing too.
    instance = dataset(1)
    median, best, result = timed(lambda: solve_exact(instance.with_options()), repeats)
    rows.append({"case": "dataset 1, straight, length, legs rebuilt each time", "median_ms": median * 1e3,
                 "min_ms": best * 1e3, "length_m": result.length, "corrections": result.corrections,
                 "optimal": result.optimal})
    # Whole command, start-up included.
    command = [sys.executable, "-m", "uavplan", "solve", str(data_directory() / "gmcm2019-f-dataset1.csv")]
    subprocess.run(command, capture_output=True, check=True)  # warm the caches once
    walls = []
    for _ in range(5):
        start = time.perf_counter()
        subprocess.run(command, capture_output=True, check=True)
        walls.append(time.perf_counter() - start)
    rows.append({"case": "uavplan solve dataset 1 (wall, start-up included)", "median_ms": sorted(walls)[2] * 1e3,
                 "min_ms": min(walls) * 1e3})
    return rows


if __name__ == "__main__":
    print_rows("core: exact solver", run())

"""Climb and descent limits: what solving within 10-degree limits costs against today's model,
on the core suite's cases (both datasets, straight and at R = 200 m, length and Pareto), each
case timed without and with the limits side by side in one run, alternating."""

from __future__ import annotations

import statistics
import time

from .common import dataset, print_rows

#: The limits measured (degrees): the library's limits10 models.
LIMITS = (10.0, 10.0)


def _paired(first, second, repeats: int) -> tuple[float, float, object, object]:
    """Median seconds of ``first()`` and ``second()``, each run ``repeats`` times, alternating
    (after one warm-up of each), so that both see the same machine."""
    results = [first(), second()]
    times = ([], [])
    for _ in range(repeats):
        for number, function in enumerate((first, second)):
            start = time.perf_counter()
            results[number] = function()
            times[number].append(time.perf_counter() - start)
    return statistics.median(times[0]), statistics.median(times[1]), results[0], results[1]


def run(repeats: int = 15) -> list[dict]:
    from uavplan.config import ExactConfig
    from uavplan.solvers.exact import solve_exact

    rows = []
    for number in (1, 2):
        for radius in (0.0, 200.0):
            for objective in ("length", "pareto"):
                free = dataset(number, radius)
                limited = free.with_options(max_climb=LIMITS[0], max_descent=LIMITS[1])
                config = ExactConfig(objective=objective)
                before, after, plain, within = _paired(lambda: solve_exact(free, config),
                                                       lambda: solve_exact(limited, config), repeats)
                rows.append({"case": f"dataset {number}, {'R = 200 m' if radius else 'straight'}, {objective}",
                             "median_ms": 1000 * before, "limited_median_ms": 1000 * after, "ratio": after / before,
                             "length_m": plain.length, "limited_length_m": within.length,
                             "optimal": bool(plain.optimal and within.optimal)})
    return rows


if __name__ == "__main__":
    print_rows("climb and descent limits", run())

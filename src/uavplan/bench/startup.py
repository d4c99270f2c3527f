"""Start-up: command-line runs as a new user meets them, each in a fresh process.

Cold: a fresh, empty ``NUMBA_CACHE_DIR``, so every kernel the command needs is compiled (and
cached). Warm: the same cache again. Each figure is printed with the load average before it,
since a busy machine slows compiling down.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time

from .common import print_rows

#: (case, command-line arguments after ``uavplan``)
COLD = (
    ("uavplan solve (default field)", ["solve"]),
    ("uavplan solve gmcm2019-1 --algorithm gavns", ["solve", "gmcm2019-1", "--algorithm", "gavns"]),
    ("uavplan solve gmcm2019-1 --turn-radius 200", ["solve", "gmcm2019-1", "--turn-radius", "200"]),
)
WARM = (
    ("uavplan --help", ["--help"]),
    ("uavplan --version", ["--version"]),
    ("uavplan solve missing.csv (bad input)", ["solve", "missing.csv"]),
    ("uavplan solve gmcm2019-1", ["solve", "gmcm2019-1"]),
)


def _wall(arguments: list[str], cache: str) -> tuple[float, float, int]:
    """Seconds of one run, the 1-minute load average before it, its exit status."""
    environment = dict(os.environ, NUMBA_CACHE_DIR=cache)
    load = os.getloadavg()[0]
    start = time.perf_counter()
    completed = subprocess.run([sys.executable, "-m", "uavplan", *arguments], env=environment,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - start, load, completed.returncode


def run(warm_repeats: int = 5) -> list[dict]:
    rows = []
    with tempfile.TemporaryDirectory(prefix="uavplan-bench-numba-") as shared:
        for case, arguments in COLD:
            with tempfile.TemporaryDirectory(prefix="uavplan-bench-numba-") as cache:
                seconds, load, status = _wall(arguments, cache)
            rows.append({"case": f"cold: {case}", "seconds": seconds, "load_average": load, "exit": status})
        _wall(["solve", "gmcm2019-1"], shared)  # compile once; the warm runs then load
        for case, arguments in WARM:
            figures = [_wall(arguments, shared) for _ in range(warm_repeats)]
            times = [seconds for seconds, _, _ in figures]
            rows.append({"case": f"warm: {case}", "seconds": statistics.median(times), "min_seconds": min(times),
                         "load_average": max(load for _, load, _ in figures), "exit": figures[0][2]})
    return rows


if __name__ == "__main__":
    print_rows("startup", run())

"""Start-up: command-line runs as a new user meets them, each in a fresh process, each paired
with the yardstick ``python -c "import numpy"`` from the same environment.

A metaheuristic's row also gives the ratio with the run's own time (its JSON ``seconds``)
taken off the wall time: what the command adds to the work it asked for.

Cold: a fresh, empty cache folder (``NUMBA_CACHE_DIR``) for every run: a first run after
installing. uavplan's kernels are compiled at install time and cache nothing, so cold and warm
differ only for a version that still compiled numba kernels at run time (measured side by
side against one). Warm: one shared cache folder, filled beforehand. Every run of a command is followed by a run of the
yardstick and the ratio is taken pair by pair (the median of the pairs' ratios), which keeps
it meaningful while the machine's speed drifts. Each row states the load average before it.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from .common import print_rows

#: The yardstick every command is paired with.
BASELINE = [sys.executable, "-c", "import numpy"]

#: (case, command-line arguments after ``uavplan``)
COLD = (
    ("uavplan solve (default field)", ["solve"]),
    ("uavplan solve gmcm2019-1 --turn-radius 200", ["solve", "gmcm2019-1", "--turn-radius", "200"]),
    ("uavplan solve gmcm2019-1 --objective adaptive", ["solve", "gmcm2019-1", "--objective", "adaptive"]),
    ("uavplan solve gmcm2019-1 --algorithm gavns", ["solve", "gmcm2019-1", "--algorithm", "gavns"]),
)
WARM = (
    ("uavplan --help", ["--help"]),
    ("uavplan --version", ["--version"]),
    ("uavplan solve missing.csv (bad input)", ["solve", "missing.csv"]),
    ("uavplan solve gmcm2019-1", ["solve", "gmcm2019-1"]),
    ("uavplan export RESULT.json --out mission.plan", ["export", "{result}", "--out", "{mission}",
                                                       "--origin", "30.5,114.3,50"]),
    ("uavplan verify gmcm2019-1 SOLUTION", ["verify", "gmcm2019-1", "{solution}"]),
    ("uavplan datasets", ["datasets"]),
    ("uavplan library list", ["library", "list"]),
)

#: Dataset 1's optimum (ids), the solution file the verify case reads.
_SOLUTION = "0,503,200,80,237,170,278,369,214,397,612\n"


def _wall(command: list[str], cache: str) -> tuple[float, int]:
    """Seconds of one run and its exit status."""
    environment = dict(os.environ, NUMBA_CACHE_DIR=cache)
    start = time.perf_counter()
    completed = subprocess.run(command, env=environment, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - start, completed.returncode


def _run_seconds(path: Path) -> float:
    """The solve's own time, as the command's JSON reports it."""
    return float(json.loads(path.read_text(encoding="utf-8"))["seconds"])


def _paired(arguments: list[str], repeats: int, cache_for) -> dict:
    """``repeats`` runs of ``uavplan ARGUMENTS``, each followed by the yardstick. A
    metaheuristic's run also writes its JSON, whose ``seconds`` (the run itself) taken off the
    wall time gives the start-up's own ratio (``ratio_less_run``)."""
    load = os.getloadavg()[0]
    times, ratios, statuses, less_run = [], [], [], []
    timed_run = "--algorithm" in arguments
    for _ in range(repeats):
        with cache_for() as cache:
            report = Path(cache) / "run.json"
            command = [sys.executable, "-m", "uavplan", *arguments, *(["--json", str(report)] if timed_run else [])]
            seconds, status = _wall(command, cache)
            run_seconds = _run_seconds(report) if timed_run and status == 0 else None
        baseline, _ = _wall(BASELINE, tempfile.gettempdir())
        times.append(seconds)
        ratios.append(seconds / baseline)
        statuses.append(status)
        if run_seconds is not None:
            less_run.append((seconds - run_seconds) / baseline)
    extra = {"ratio_less_run": statistics.median(less_run)} if less_run else {}
    return {"seconds": statistics.median(times), "min_seconds": min(times), "ratio": statistics.median(ratios), **extra,
            "runs": repeats, "load_average": load, "exit": statuses[0]}


class _Fresh:
    """A new, empty cache folder per run (cold)."""

    def __enter__(self) -> str:
        self._folder = tempfile.TemporaryDirectory(prefix="uavplan-bench-numba-")
        return self._folder.name

    def __exit__(self, *exc) -> None:
        self._folder.cleanup()


class _Shared:
    """One cache folder for every run (warm)."""

    def __init__(self, folder: str):
        self.folder = folder

    def __enter__(self) -> str:
        return self.folder

    def __exit__(self, *exc) -> None:
        return None


def run(warm_repeats: int = 7, cold_repeats: int = 3) -> list[dict]:
    rows = []
    with tempfile.TemporaryDirectory(prefix="uavplan-bench-startup-") as work:
        shared = str(Path(work) / "cache")
        Path(shared).mkdir()
        files = {"result": str(Path(work) / "result.json"), "mission": str(Path(work) / "mission.plan"),
                 "solution": str(Path(work) / "solution.txt")}
        Path(files["solution"]).write_text(_SOLUTION, encoding="utf-8")
        for case, arguments in COLD:
            rows.append({"case": f"cold: {case}", **_paired(arguments, cold_repeats, _Fresh)})
        # Fill the shared cache and write the result the export reads.
        _wall([sys.executable, "-m", "uavplan", "solve", "gmcm2019-1", "--json", files["result"]], shared)
        json.loads(Path(files["result"]).read_text(encoding="utf-8"))
        for case, arguments in WARM:
            arguments = [argument.format(**files) for argument in arguments]
            rows.append({"case": f"warm: {case}", **_paired(arguments, warm_repeats, lambda: _Shared(shared))})
        baseline = [_wall(BASELINE, shared)[0] for _ in range(warm_repeats)]
        rows.append({"case": 'yardstick: python -c "import numpy"', "seconds": statistics.median(baseline),
                     "min_seconds": min(baseline), "ratio": 1.0, "runs": warm_repeats,
                     "load_average": os.getloadavg()[0], "exit": 0})
    return rows


if __name__ == "__main__":
    print_rows("startup", run())

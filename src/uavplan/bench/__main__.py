"""Run uavplan's benchmarks: ``uavplan bench [SUITE ...] [--out DIR]`` (or ``python -m
uavplan.bench``, or ``python -m benchmarks`` in a checkout)."""

from __future__ import annotations

import argparse
from pathlib import Path

from . import SUITES
from .common import machine, print_rows, write_rows, write_run



def _runner(suite: str):
    """The ``run`` function of a suite (its module imported when asked)."""
    from . import adaptive, core, ga, limits, margin, paper, scale, startup, unreliable

    modules = {"core": core, "ga": ga, "paper": paper, "scale": scale, "unreliable": unreliable,
               "adaptive": adaptive, "startup": startup, "margin": margin, "limits": limits}
    return modules[suite].run


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="uavplan bench", description="uavplan benchmarks (report, never assert)")
    parser.add_argument("suites", nargs="*", metavar="SUITE",
                        help="suites to run, or all (none: list them, as uavplan bench does): "
                             + "; ".join(f"{k}: {v}" for k, v in SUITES.items()))
    parser.add_argument("--out", default="bench-results", help="folder for the CSV/JSON results")
    args = parser.parse_args(argv)
    out = Path(args.out)
    if not args.suites:  # a suite runs for minutes: name them, run none
        print("uavplan bench SUITE [SUITE ...] runs these (uavplan bench all runs every one):")
        for name, summary in SUITES.items():
            print(f"  {name:<11} {summary}")
        return 0
    unknown = [suite for suite in args.suites if suite not in SUITES and suite != "all"]
    if unknown:
        parser.error(f"unknown suite {unknown[0]!r} (known: {', '.join(SUITES)}, or all)")
    for suite in list(SUITES) if "all" in args.suites else list(dict.fromkeys(args.suites)):
        started = machine()
        rows = _runner(suite)()
        print_rows(f"{suite}: {SUITES[suite]}", rows)
        write_rows(out / f"{suite}.csv", rows)
        write_run(out / f"{suite}.run.json", suite, rows, started)  # rows with their machine (docs/bench)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

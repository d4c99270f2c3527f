"""GA, GAVNS and gavns+ quality and speed (issue 3): 30 seeds each with the paper's parameters
on dataset 1 (straight and R = 200 m) and dataset 2, plus an ablation of gavns+'s changes."""

from __future__ import annotations

import time

import numpy as np

from .common import dataset, print_rows

SEEDS = 30
CASES = (("dataset 1, straight", 1, 0.0), ("dataset 1, R = 200 m", 1, 200.0), ("dataset 2, straight", 2, 0.0))


def _rows(case: str, comparison) -> list[dict]:
    from uavplan.experiments.compare import SUMMARY_HEADERS, summary_rows

    rows = []
    for row in summary_rows(comparison):
        data = dict(zip(SUMMARY_HEADERS, row))
        rows.append({"case": case, "algorithm": data["algorithm"], "runs": data["runs"], "best_m": data["best (m)"],
                     "mean_m": data["mean (m)"], "worst_m": data["worst (m)"], "gap_best_pct": data["gap best %"],
                     "gap_mean_pct": data["gap mean %"], "gap_worst_pct": data["gap worst %"],
                     "optimum_hits": data["optimum hits"], "seconds_per_run": data["mean time (s)"],
                     "best_generation": data["mean best generation"],
                     "optimum_m": comparison.optimum.length})
    return rows


def run(seeds: int = SEEDS) -> list[dict]:
    from uavplan.experiments.compare import compare
    from uavplan.solvers import make_config, solve

    from uavplan.experiments.campaign import ROOT_SEED, seed_values

    values = seed_values(ROOT_SEED, seeds)  # the seeds of uavplan compare --seeds N, and of campaigns
    rows = []
    for case, number, radius in CASES:
        comparison = compare(dataset(number, radius), values, ("ga", "gavns", "gavns+"), workers=2)
        rows += _rows(case, comparison)
    # One GAVNS run in process, alone on the machine, after warm-up.
    instance = dataset(1)
    solve("gavns", instance, make_config("gavns", generations=5), seed=0)
    start = time.perf_counter()
    solve("gavns", instance, make_config("gavns"), seed=0)
    rows.append({"case": "dataset 1, straight", "algorithm": "gavns (one run alone, in process)",
                 "seconds_per_run": time.perf_counter() - start})
    # Ablation: each change of gavns+ alone, and the options left off.
    variants = {
        "gavns + vns_individuals=10": {"vns_individuals": 10},
        "gavns + growing_blocks": {"growing_blocks": True},
        "gavns + construction_backtracks=1000": {"construction_backtracks": 1000},
        "gavns + vns_moves=best-block": {"vns_moves": "best-block"},
        "gavns+ + exact_local_search": {"exact_local_search": True},
    }
    from uavplan.experiments.runner import Task, run_local
    from uavplan.experiments.statistics import run_statistics
    from uavplan.solvers.exact import solve_exact

    for case, number, radius in CASES[:1]:
        instance = dataset(number, radius)
        optimum = solve_exact(instance).length
        for name, options in variants.items():
            algorithm = "gavns+" if name.startswith("gavns+") else "gavns"
            tasks = [Task(position, instance, algorithm, make_config(algorithm, **options), seed)
                     for position, seed in enumerate(values)]
            results = [result for _, result, _ in run_local(tasks, 2)]
            stats = run_statistics([r.length for r in results], optimum)
            rows.append({"case": case, "algorithm": f"ablation: {name}", "runs": stats["runs"], "best_m": stats["best"],
                         "mean_m": stats["mean"], "worst_m": stats["worst"], "gap_best_pct": stats["gap_best_pct"],
                         "gap_mean_pct": stats["gap_mean_pct"], "gap_worst_pct": stats["gap_worst_pct"],
                         "optimum_hits": stats["optimum_hits"],
                         "seconds_per_run": float(np.mean([r.seconds for r in results])), "optimum_m": optimum})
    return rows


if __name__ == "__main__":
    print_rows("GA / GAVNS / gavns+", run())

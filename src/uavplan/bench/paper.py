"""The paper's experiment read every way its text allows (issue: the paper's own experiment).

30 seeds (``SeedSequence(2019)``, as the ``paper-dataset1`` campaign) on dataset 1 with the
paper's parameters, for GA and GAVNS under each reading of what the paper leaves open, one
setting changed at a time from the readings of uavplan 0.1.0, then combined. Each row: final
best / mean / worst gap to the exact optimum, the median generation of the last improvement,
the share of seeds still improving after generation 100 (the paper's GA "still evolving") and
reaching their best after generation 10 (its GAVNS "converges at around 100 generations"),
the share of distinct genomes in the final population, and the Wilcoxon signed-rank p-value
of GAVNS against the default GA on paired seeds. ``docs/paper-reading.md`` discusses them.
"""

from __future__ import annotations

import numpy as np

SEEDS = 30

#: The readings of uavplan 0.1.0 (each a setting's legacy value).
LEGACY = {"gene_order": "file", "initial_population": "drawn", "replacement": "generational",
          "common_mutation": "gene"}
LEGACY_VNS = {**LEGACY, "vns_moves": "best-block", "vns_result": "replace", "reselect_position": "route"}

# The GA and GAVNS variant tables share their shape (a name, the settings it changes): data, one
# row per reading measured.
GA_VARIANTS = {
    "GA, 0.1.0 readings": {},
    "GA, gene_order=projection": {"gene_order": "projection"},
    "GA, initial_population=feasible": {"initial_population": "feasible"},
    "GA, replacement=plus": {"replacement": "plus"},
    "GA, common_mutation=route": {"common_mutation": "route"},
    "GA, common_mutation=bitflip (jMetal)": {"common_mutation": "bitflip"},
    "GA, projection + feasible": {"gene_order": "projection", "initial_population": "feasible"},
    "GA, projection + feasible + plus": {"gene_order": "projection", "initial_population": "feasible",
                                         "replacement": "plus"},
    "GA, projection + feasible + route": {"gene_order": "projection", "initial_population": "feasible",
                                          "common_mutation": "route"},
}
GAVNS_VARIANTS = {
    "GAVNS, 0.1.0 readings": {},
    "GAVNS, vns_moves=sampled": {"vns_moves": "sampled"},
    "GAVNS, vns_result=add": {"vns_result": "add"},
    "GAVNS, reselect_position=gene": {"reselect_position": "gene"},
    "GAVNS, gene_order=projection": {"gene_order": "projection"},
    "GAVNS, initial_population=feasible": {"initial_population": "feasible"},
    "GAVNS, replacement=plus": {"replacement": "plus"},
    "GAVNS, projection + feasible": {"gene_order": "projection", "initial_population": "feasible"},
    "GAVNS, sampled + projection + feasible": {"vns_moves": "sampled", "gene_order": "projection",
                                               "initial_population": "feasible"},
    "GAVNS, sampled + projection + feasible + add": {"vns_moves": "sampled", "gene_order": "projection",
                                                     "initial_population": "feasible", "vns_result": "add"},
    "GAVNS, sampled + projection + feasible + gene": {"vns_moves": "sampled", "gene_order": "projection",
                                                      "initial_population": "feasible",
                                                      "reselect_position": "gene"},
}


def measure(instance, algorithm: str, settings: dict, seeds, optimum: float, workers: int = 2) -> dict:
    """One row of the ablation (and its final lengths, for paired tests)."""
    from uavplan.experiments.runner import Task, run_local
    from uavplan.solvers import make_config

    config = make_config(algorithm, **settings)
    tasks = [Task(position, instance, algorithm, config, seed) for position, seed in enumerate(seeds)]
    results = {}
    for key, result, error in run_local(tasks, workers):
        if error:
            raise RuntimeError(error)
        results[key] = result
    runs = [results[position] for position in range(len(seeds))]
    lengths = np.array([run.length for run in runs])
    generations = np.array([run.stats["best_generation"] for run in runs])
    improving = [run.history.best_length[-1] < run.history.best_length[min(100, len(run.history) - 1)] - 1e-6
                 for run in runs]
    return {
        "gap_best_pct": 100 * (lengths.min() / optimum - 1), "gap_mean_pct": 100 * (lengths.mean() / optimum - 1),
        "gap_worst_pct": 100 * (lengths.max() / optimum - 1), "median_best_generation": float(np.median(generations)),
        "improving_after_100": float(np.mean(improving)), "best_after_10": float(np.mean(generations > 10)),
        "distinct_share": float(np.mean([run.stats["distinct_share"] for run in runs])),
        "seconds_per_run": float(np.mean([run.seconds for run in runs])), "lengths": lengths,
    }


def run(seeds: int = SEEDS) -> list[dict]:
    from scipy.stats import wilcoxon

    from uavplan.experiments.campaign import ROOT_SEED, seed_values
    from uavplan.solvers import make_config
    from uavplan.solvers.exact import solve_exact

    from .common import dataset

    instance = dataset(1)
    optimum = solve_exact(instance).length
    values = seed_values(ROOT_SEED, seeds)
    rows = []
    default_ga = measure(instance, "ga", {}, values, optimum)
    for label, algorithm, variants, legacy in (("GA", "ga", GA_VARIANTS, LEGACY),
                                               ("GAVNS", "gavns", GAVNS_VARIANTS, LEGACY_VNS)):
        for name, changes in {f"{label}, uavplan defaults": None, **variants}.items():
            settings = {} if changes is None else {**legacy, **changes}
            row = measure(instance, algorithm, settings, values, optimum)
            lengths = row.pop("lengths")
            if algorithm == "gavns":
                difference = default_ga["lengths"] - lengths
                row["wilcoxon_p_vs_default_ga"] = float(wilcoxon(difference).pvalue) if np.any(difference) else 1.0
                row["better_than_default_ga"] = float(np.mean(difference > 0))
            rows.append({"variant": name, **row})
    plus = measure(instance, "gavns+", {}, values, optimum)
    plus.pop("lengths")
    rows.append({"variant": "gavns+, uavplan defaults", **plus})
    # What the defaults are, for the record.
    for algorithm in ("ga", "gavns"):
        config = make_config(algorithm)
        names = LEGACY_VNS if algorithm == "gavns" else LEGACY
        rows.append({"variant": f"{algorithm} defaults: " + ", ".join(f"{name}={getattr(config, name)}"
                                                                     for name in names)})
    return rows


if __name__ == "__main__":
    from .common import print_rows

    print_rows("the paper's experiment, every reading", run())

"""``uavplan compare``: GA and GAVNS side by side on the same seeds, as in the paper's section 4.

Outputs the paper's comparison (best / mean / worst length, gap to the exact optimum, time,
generation the best was found), Figure 6 (population mean length per generation) and
Figure 7 (best length per generation) with the mean and spread over seeds, and the route
tables of the best routes in the shape of Tables 2 and 3.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from ..formats.results import dumps
from ..formats.safe_write import write_text
from ..instance import Instance
from ..solvers import make_config
from ..solvers.result import Result
from .runner import Task, run_local
from .statistics import run_statistics
from .tables import ROUTE_TABLE_HEADERS, markdown_table, route_table, table_csv

__all__ = ["Comparison", "compare", "summary_rows", "paper_rows", "write_comparison", "SUMMARY_HEADERS", "SUMMARY_KEYS",
           "CONSOLE_HEADERS", "PAPER_RESULTS", "PAPER_HEADERS", "PAPER_NOTE"]


@dataclass
class Comparison:
    instance: Instance
    optimum: Result
    seeds: list[int]
    runs: dict[str, list[Result | None]] = field(default_factory=dict)
    errors: dict[str, list[str]] = field(default_factory=dict)


def settings_per_algorithm(algorithms: Sequence[str], options: dict) -> dict[str, dict]:
    """The part of ``options`` each algorithm takes.

    Raises
    ------
    ConfigError
        A setting none of the algorithms takes.
    """
    from ..errors import ConfigError
    from ..solvers.registry import solver

    taken = {algorithm: solver(algorithm).config_class().settings() for algorithm in algorithms}
    for name in options:
        if not any(name in settings for settings in taken.values()):
            import difflib

            close = difflib.get_close_matches(name, [item for settings in taken.values() for item in settings], n=1)
            hint = f" (did you mean {close[0]}?)" if close else ""
            raise ConfigError(f"none of {', '.join(algorithms)} takes a {name} setting{hint}")
    return {algorithm: {key: value for key, value in options.items() if key in taken[algorithm]}
            for algorithm in algorithms}


def compare(instance: Instance, seeds: Sequence[int] | int, algorithms: Sequence[str] = ("ga", "gavns"),
            options: dict | None = None, workers: int | None = None, on_done=None,
            root_seed: int | None = None) -> Comparison:
    """Run every algorithm on every seed (parallel local processes) and the exact solver once.

    ``seeds`` is a count (the runs of ``uavplan compare --seeds N``: seeds spawned from
    ``root_seed``, by default :data:`uavplan.seeds.ROOT_SEED`, as campaigns spawn theirs) or
    the seeds themselves. ``options`` are settings given to every algorithm that takes them (a
    plug-in without a ``generations`` setting runs without it); a setting no algorithm takes is
    an error. It runs from a plain script too, with or without an ``if __name__ == "__main__":``
    guard (:func:`uavplan.processes.start_pool`).

    Raises
    ------
    ConfigError
    """
    from ..solvers.exact import solve_exact

    from ..errors import ConfigError

    if isinstance(seeds, int) and not isinstance(seeds, bool):
        from ..seeds import ROOT_SEED
        from .campaign import seed_values

        seeds = seed_values(ROOT_SEED if root_seed is None else root_seed, seeds)
    elif root_seed is not None:
        raise ConfigError("root_seed spawns the seeds of a count: give seeds as a number, or the seeds alone")

    configs = {algorithm: make_config(algorithm, **settings) for algorithm, settings in
               settings_per_algorithm(algorithms, options or {}).items()}
    comparison = Comparison(instance, solve_exact(instance), list(seeds))
    tasks = [Task((algorithm, position), instance, algorithm, configs[algorithm], seed)
             for algorithm in algorithms for position, seed in enumerate(seeds)]
    for algorithm in algorithms:
        comparison.runs[algorithm] = [None] * len(seeds)
        comparison.errors[algorithm] = []
    for key, result, error in run_local(tasks, workers):
        algorithm, position = key
        comparison.runs[algorithm][position] = result
        if error:
            comparison.errors[algorithm].append(error)
        if on_done:
            on_done(key, result, error)
    return comparison


SUMMARY_HEADERS = ("algorithm", "runs", "best (m)", "mean (m)", "worst (m)", "std (m)", "gap best %", "gap mean %",
                   "gap worst %", "optimum hits", "mean time (s)", "mean best generation")
#: The same columns as JSON keys (``summary.json``) and as narrow console headers.
SUMMARY_KEYS = ("algorithm", "runs", "best_m", "mean_m", "worst_m", "std_m", "gap_best_pct", "gap_mean_pct",
                "gap_worst_pct", "optimum_hits", "mean_seconds", "mean_best_generation")
CONSOLE_HEADERS = ("algorithm", "runs", "best\n(m)", "mean\n(m)", "worst\n(m)", "std\n(m)", "gap\nbest %",
                   "gap\nmean %", "gap\nworst %", "optimum\nhits", "mean\ntime (s)", "best\ngeneration")
#: Keys of summary.json that were renamed (still written, to be removed in 0.3).
DEPRECATED_SUMMARY_KEYS = SUMMARY_HEADERS[2:]


def summary_rows(comparison: Comparison) -> list[list]:
    optimum = comparison.optimum.length if comparison.optimum.feasible else None
    rows = []
    for algorithm, results in comparison.runs.items():
        done = [r for r in results if r is not None]
        stats = run_statistics([r.length for r in done], optimum)
        seconds = float(np.mean([r.seconds for r in done])) if done else math.nan
        # A run without a history (a plug-in) has no generation of its best: none is made up.
        found = [r.stats["best_generation"] for r in done if r.feasible and len(r.history)
                 and r.stats.get("best_generation") is not None]
        generation = float(np.mean(found)) if found else None
        rows.append([algorithm, stats["runs"], stats["best"], stats["mean"], stats["worst"], stats["std"],
                     stats.get("gap_best_pct"), stats.get("gap_mean_pct"), stats.get("gap_worst_pct"),
                     stats.get("optimum_hits"), seconds, generation])
    return rows


#: What the paper reports for dataset 1 (section 4: one run of each, 500 generations, the
#: paper's parameters, straight legs), set beside a comparison on that field.
PAPER_RESULTS = {
    "ga": {"final_best_m": 105_254.1, "route_evaluates_to_m": 104_835.46,
           "convergence": "still evolving at generation 500"},
    "gavns": {"final_best_m": 105_059.9, "route_evaluates_to_m": 105_059.85,
              "convergence": "starts to converge at around generation 100"},
}
PAPER_NOTE = ("The paper's GA route (1-based 1, 504, 201, 81, 238, 283, 599, 562, 449, 486, 613) evaluates to "
              "104,835.46 m, not the 105,254.1 m printed beside it, which makes it shorter than the paper's GAVNS "
              "route (105,059.85 m); its errors match the paper's Table 3. The paper reports one run of each.")
PAPER_HEADERS = ("algorithm", "paper: final best (m)", "paper: its route evaluated (m)", "ours: best (m)",
                 "ours: mean (m)", "paper: convergence", "ours: median generation of the best",
                 "ours: seeds improving after generation 100")


def paper_rows(comparison: Comparison) -> list[list] | None:
    """The paper's numbers beside ours, when the comparison runs on the paper's field (dataset
    1 with its limits, straight legs); None otherwise."""
    from ..datasets import recognise
    from ..instance import preset

    instance = comparison.instance
    found = recognise(instance.ids, instance.kinds, instance.coordinates)
    if found is None or found.name != "gmcm2019-1" or instance.limits != preset("gmcm2019-1") or instance.flight.turning:
        return None
    rows = []
    for algorithm, results in comparison.runs.items():
        paper = PAPER_RESULTS.get(algorithm)
        done = [r for r in results if r is not None and r.feasible]
        if paper is None or not done:
            continue
        lengths = np.array([r.length for r in done])
        generations = [r.stats.get("best_generation", 0) for r in done]
        improving = [r.history.best_length[-1] < r.history.best_length[min(100, len(r.history) - 1)] - 1e-6
                     for r in done]
        rows.append([algorithm, paper["final_best_m"], paper["route_evaluates_to_m"], float(lengths.min()),
                     float(lengths.mean()), paper["convergence"], float(np.median(generations)),
                     f"{sum(improving)} of {len(done)}"])
    return rows


def claim_checks(comparison: Comparison) -> list[tuple[str, int | None, str]]:
    """Every run whose claims uavplan's check did not confirm (a plug-in's length, feasibility
    or optimality; :mod:`uavplan.solvers.plugin_check`): ``(algorithm, seed, what)``."""
    return [(algorithm, result.seed, result.stats["plugin_check"]) for algorithm, results in comparison.runs.items()
            for result in results if result is not None and (result.stats or {}).get("plugin_check")]


def _best(results: list[Result | None]) -> Result | None:
    feasible = [r for r in results if r is not None and r.feasible]
    return min(feasible, key=lambda r: (r.length, r.seed if r.seed is not None else 0)) if feasible else None


def write_comparison(comparison: Comparison, out: str | Path) -> list[Path]:
    """Write figure6.png, figure7.png, route tables (table_<algorithm>.md/.csv), summary.md/.json."""
    from ..plots import convergence_plot, save_figure

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    instance = comparison.instance
    optimum = comparison.optimum.length if comparison.optimum.feasible else None
    written = []
    # Algorithms without a history (plug-ins), or without that curve in it (no population mean),
    # have no line, so they get no legend entry either.
    mean_series = {a: [r.history.mean_length for r in rs if r is not None and len(r.history)
                       and np.isfinite(r.history.mean_length).any()] for a, rs in comparison.runs.items()}
    best_series = {a: [r.history.best_length for r in rs if r is not None and len(r.history)
                       and np.isfinite(r.history.best_length).any()] for a, rs in comparison.runs.items()}
    mean_series = {a: series for a, series in mean_series.items() if series}
    best_series = {a: series for a, series in best_series.items() if series}
    for name, series, title in (
        ("figure6.png", mean_series, "Figure 6: population's average length by generation"),
        ("figure7.png", best_series, "Figure 7: best path's length by generation"),
    ):
        figure = convergence_plot(series, title=f"{title}\n{instance.name}", optimum=optimum)
        save_figure(figure, out / name)
        written.append(out / name)
    summary = summary_rows(comparison)
    lines = [f"# {' vs '.join(comparison.runs)} on {instance.name}\n",
             f"{instance.describe()}; limits {instance.limits.describe()}; "
             f"seeds {comparison.seeds[0]}..{comparison.seeds[-1]} ({len(comparison.seeds)})\n",
             f"Exact optimum: {optimum:,.2f} m\n" if optimum else "No feasible route exists.\n",
             markdown_table(SUMMARY_HEADERS, summary)]
    checks = claim_checks(comparison)
    if checks:
        lines += ["\n## Claims uavplan's check did not confirm\n",
                  markdown_table(("algorithm", "seed", "uavplan's check"), [list(row) for row in checks])]
    paper = paper_rows(comparison)
    if paper:
        lines += ["\n## The paper's numbers beside ours\n", markdown_table(PAPER_HEADERS, paper), f"\n{PAPER_NOTE}\n"]
    for number, (algorithm, results) in enumerate(comparison.runs.items(), start=2):
        best = _best(results)
        if best is None:
            continue
        rows = route_table(instance, best.route)
        stem = f"table_{algorithm.replace('+', 'plus')}"
        write_text(out / f"{stem}.csv", table_csv(ROUTE_TABLE_HEADERS, rows))
        table = markdown_table(ROUTE_TABLE_HEADERS, rows)
        write_text(out / f"{stem}.md", table)
        written += [out / f"{stem}.csv", out / f"{stem}.md"]
        lines.append(f"\n## {algorithm}: best route (seed {best.seed}), {best.length:,.2f} m, "
                     f"{best.corrections} corrections (in the shape of the paper's Tables 2 and 3)\n")
        lines.append(table)
    write_text(out / "summary.md", "\n".join(lines))
    data = {
        "instance": instance.name, "optimum_m": optimum, "seeds": comparison.seeds,
        # snake_case keys; the old "best (m)" spellings stay beside them until 0.3 (deprecated).
        "summary": [{**dict(zip(SUMMARY_KEYS, row)), **dict(zip(SUMMARY_HEADERS, row))} for row in summary],
        "deprecated": {"summary keys": list(DEPRECATED_SUMMARY_KEYS),
                       "note": "use the snake_case keys (best_m, gap_mean_pct, ...); the spaced keys go in uavplan 0.3"},
        "runs": {a: [None if r is None else {"seed": r.seed, "length_m": r.length if r.feasible else None,
                                             "corrections": r.corrections, "route": list(r.route),
                                             "seconds": r.seconds, "best_generation": r.stats.get("best_generation"),
                                             "claimed_optimal": r.stats.get("claimed_optimal"),
                                             "plugin_check": r.stats.get("plugin_check")}
                     for r in rs] for a, rs in comparison.runs.items()},
        "errors": comparison.errors,
        # every setting each algorithm ran with (from its first finished run), as a campaign stores them
        "settings": {a: next((dict(r.settings) for r in rs if r is not None and r.settings), None)
                     for a, rs in comparison.runs.items()},
    }
    if paper:
        data["paper"] = {"rows": [dict(zip(("algorithm", "paper_final_best_m", "paper_route_evaluated_m", "best_m",
                                             "mean_m", "paper_convergence", "median_best_generation",
                                             "improving_after_100"), row)) for row in paper], "note": PAPER_NOTE}
    write_text(out / "summary.json", dumps(data) + "\n")
    written += [out / "summary.md", out / "summary.json"]
    return written

"""Statistics of a campaign: per instance and algorithm summaries, paired Wilcoxon tests with
Holm's correction and Vargha-Delaney A12 effect sizes, a Friedman test over every paired run
with Nemenyi's post-hoc and a critical-difference diagram (Demsar 2006), convergence series.

References
----------
J. Demsar, "Statistical comparisons of classifiers over multiple data sets", JMLR 7, 1-30, 2006.
A. Vargha and H. D. Delaney, "A critique and improvement of the CL common language effect size
statistics of McGraw and Wong", J. Educational and Behavioral Statistics 25(2), 101-132, 2000.
S. Holm, "A simple sequentially rejective multiple test procedure", Scand. J. Statistics 6, 1979.
"""

from __future__ import annotations

import itertools
import math
from collections import defaultdict
from dataclasses import dataclass
from functools import cached_property
from typing import Sequence

import numpy as np

from .store import RunRow, decode_history

__all__ = ["run_statistics", "Group", "group_runs", "summaries", "wilcoxon_pairs", "a12", "holm", "friedman",
           "Friedman", "first_hits", "expected_running_time", "TARGET_GAPS", "SUMMARY_COLUMNS", "WILCOXON_COLUMNS"]


#: The fixed targets (relative gaps to the reference length) of the report's fixed-target view.
TARGET_GAPS = (0.05, 0.02, 0.01, 0.005, 0.0)


def first_hits(history, target: float) -> float:
    """The evaluations at which ``history`` first records a best length within ``target``
    (``inf`` when it never does): the run's fixed-target running time."""
    reached = np.flatnonzero(np.asarray(history.best_length, dtype=float) <= target)
    return float(history.evaluations[reached[0]]) if reached.size else math.inf


def expected_running_time(histories, target: float) -> tuple[float, int]:
    """ERT (Hansen et al., COCO): the evaluations of every run until it reached ``target`` (or
    all of them, for a run that did not), over the number of runs that reached it; ``inf`` when
    none did. Returns (ERT, runs that reached it).

    >>> from uavplan.solvers.result import History
    >>> import numpy as np
    >>> run = lambda best: History(np.array(best), np.array(best), np.ones(2), np.array([10, 20]), np.zeros(2))
    >>> expected_running_time([run([5.0, 1.0]), run([5.0, 5.0])], 1.0)
    (40.0, 1)
    """
    spent, hits = 0.0, 0
    for history in histories:
        hit = first_hits(history, target)
        if math.isfinite(hit):
            spent, hits = spent + hit, hits + 1
        elif len(history):
            spent += float(history.evaluations[-1])
    return (spent / hits if hits else math.inf), hits


def run_statistics(lengths: Sequence[float], optimum: float | None = None) -> dict:
    """Best, mean, worst, standard deviation of final lengths; gaps to ``optimum`` (%);
    success rate (share of runs with a feasible route)."""
    values = np.asarray([v for v in lengths if v is not None], dtype=float)
    finite = values[np.isfinite(values)]
    stats = {
        "runs": int(values.size),
        "success_rate": float(finite.size / values.size) if values.size else 0.0,
        "best": float(finite.min()) if finite.size else math.inf,
        "mean": float(finite.mean()) if finite.size else math.inf,
        "worst": float(finite.max()) if finite.size else math.inf,
        "std": float(finite.std(ddof=1)) if finite.size > 1 else 0.0,
    }
    if optimum is not None and math.isfinite(optimum) and finite.size:
        gaps = (finite / optimum - 1.0) * 100.0
        gaps[(gaps < 0) & (gaps > -1e-9)] = 0.0  # rounding of equal lengths, not a better route
        stats.update({
            "gap_best_pct": float(gaps.min()), "gap_mean_pct": float(gaps.mean()), "gap_worst_pct": float(gaps.max()),
            "optimum_hits": int(np.count_nonzero(np.abs(finite - optimum) <= 1e-6 * optimum)),
        })
    return stats


@dataclass
class Group:
    """The runs of one algorithm (label and settings) on one instance."""

    campaign: str
    instance: str
    algorithm: str
    settings_hash: str
    rows: list[RunRow]

    @property
    def name(self) -> str:
        return self.algorithm

    def by_seed(self) -> dict[int, float]:
        return {row.seed_index: (row.length_m if row.length_m is not None else math.inf)
                for row in self.rows if row.status == "done"}

    def histories(self):
        """The readable histories of the finished runs (see :meth:`unreadable_histories`)."""
        return [item for _, item in self._histories if not isinstance(item, str)]

    def unreadable_histories(self) -> list[str]:
        """One line per finished run whose stored history cannot be read (left out of plots)."""
        return [f"{self.algorithm}, seed {row.seed_index}: {item}" for row, item in self._histories
                if isinstance(item, str)]

    @cached_property
    def _histories(self) -> list[tuple]:
        """(row, its History, or why it cannot be read) for each finished run with a history,
        decoded once (the report asks for both the readable and the unreadable ones)."""
        from ..errors import ConfigError

        found = []
        for row in self.rows:
            if row.status == "done" and row.history:
                try:
                    found.append((row, decode_history(row.history)))
                except ConfigError as error:
                    found.append((row, str(error)))
        return found


def group_runs(rows: list[RunRow], current_settings: dict[str, str] | None = None) -> dict[str, list[Group]]:
    """Groups per instance (in first-seen order). With ``current_settings`` (label -> hash),
    rows of older settings of a label are left out."""
    groups: dict[tuple, Group] = {}
    for row in rows:
        if current_settings is not None and current_settings.get(row.algorithm) not in (None, row.settings_hash):
            continue
        key = (row.campaign, row.instance, row.algorithm, row.settings_hash)
        groups.setdefault(key, Group(*key, []))
        groups[key].rows.append(row)
    by_instance: dict[str, list[Group]] = defaultdict(list)
    labels_per_instance: dict[str, set] = defaultdict(set)
    for group in groups.values():
        by_instance[group.instance].append(group)
        labels_per_instance[group.instance].add(group.algorithm)
    for instance, items in by_instance.items():
        # A label run with two settings into the same folder: tell them apart.
        for group in items:
            if sum(1 for other in items if other.algorithm == group.algorithm) > 1:
                group.algorithm = f"{group.algorithm} [{group.settings_hash[:6]}]"
    return dict(by_instance)


SUMMARY_COLUMNS = ("instance", "algorithm", "runs", "success rate", "best (m)", "mean (m)", "worst (m)", "std (m)",
                   "gap best %", "gap mean %", "gap worst %", "optimum hits", "mean time (s)")


def summaries(groups: dict[str, list[Group]], optima: dict[str, float | None]) -> list[list]:
    rows = []
    for instance, items in groups.items():
        optimum = optima.get(instance)
        for group in items:
            done = [row for row in group.rows if row.status == "done"]
            lengths = [row.length_m if row.length_m is not None else math.inf for row in done]
            stats = run_statistics(lengths, optimum)
            total = len(group.rows)
            success = sum(1 for row in done if row.feasible) / total if total else 0.0
            seconds = float(np.mean([row.seconds for row in done])) if done else math.nan
            rows.append([instance, group.algorithm, total, success, stats["best"], stats["mean"], stats["worst"],
                         stats["std"], stats.get("gap_best_pct"), stats.get("gap_mean_pct"),
                         stats.get("gap_worst_pct"), stats.get("optimum_hits"), seconds])
    return rows


WILCOXON_COLUMNS = ("instance", "algorithm A", "algorithm B", "paired seeds (both feasible)", "median A - B (m)", "A better",
                    "B better", "ties", "statistic", "p-value", "p (Holm)", "A12", "verdict (5 %, Holm)")


def a12(first: Sequence[float], second: Sequence[float]) -> float:
    """Vargha and Delaney's A12: the probability that a run of ``first`` is shorter than a run
    of ``second`` (ties count half); 0.5 is no effect, and 0.56, 0.64, 0.71 are their small,
    medium and large effects. NaN without runs.

    >>> a12([1.0, 2.0], [3.0, 4.0]), a12([1.0], [1.0])
    (1.0, 0.5)
    """
    x, y = np.asarray(first, dtype=float), np.asarray(second, dtype=float)
    if not x.size or not y.size:
        return math.nan
    shorter = (x[:, None] < y[None, :]).sum()
    equal = (x[:, None] == y[None, :]).sum()
    return float((shorter + 0.5 * equal) / (x.size * y.size))


def holm(p_values: Sequence[float]) -> list[float]:
    """Holm's step-down adjustment of a family of p-values (NaN ones are left out of the
    family and stay NaN).

    >>> holm([0.01, 0.04, 0.03])
    [0.03, 0.06, 0.06]
    """
    values = [float(p) for p in p_values]
    order = sorted((p, k) for k, p in enumerate(values) if not math.isnan(p))
    adjusted = [math.nan] * len(values)
    running = 0.0
    for rank, (p, k) in enumerate(order):
        running = max(running, min(1.0, (len(order) - rank) * p))
        adjusted[k] = round(running, 15)
    return adjusted


def wilcoxon_pairs(groups: dict[str, list[Group]]) -> list[list]:
    """Wilcoxon signed-rank test between every pair of algorithms on their paired seeds
    (runs with the same seed index), two-sided. Seeds where either run found no feasible route
    are left out (the summary's success rate shows them). All-equal pairs get p = 1."""
    from scipy.stats import wilcoxon

    rows = []
    for instance, items in groups.items():
        for first, second in itertools.combinations(items, 2):
            a, b = first.by_seed(), second.by_seed()
            seeds = sorted(set(a) & set(b))
            x = np.array([a[s] for s in seeds], dtype=float)
            y = np.array([b[s] for s in seeds], dtype=float)
            finite = np.isfinite(x) & np.isfinite(y)
            x, y = x[finite], y[finite]
            difference = x - y
            nonzero = np.abs(difference) > 1e-9 * np.maximum(np.abs(x), 1.0)
            if x.size == 0:
                statistic = p_value = math.nan
            elif not nonzero.any():
                statistic, p_value = 0.0, 1.0
            else:
                result = wilcoxon(x[nonzero], y[nonzero], alternative="two-sided")
                statistic, p_value = float(result.statistic), float(result.pvalue)
            better_a = int(np.count_nonzero(nonzero & (difference < 0)))
            better_b = int(np.count_nonzero(nonzero & (difference > 0)))
            rows.append([instance, first.algorithm, second.algorithm, int(x.size),
                         float(np.median(difference)) if x.size else math.nan, better_a, better_b,
                         int(x.size - better_a - better_b), statistic, p_value, math.nan, a12(x, y), ""])
    # Holm's correction over the pairs of each instance (one family per instance), then the verdict
    for instance in groups:
        family = [row for row in rows if row[0] == instance]
        for row, adjusted in zip(family, holm([row[9] for row in family])):
            row[10] = adjusted
            if math.isnan(adjusted):
                row[12] = "no paired runs"
            elif adjusted < 0.05:
                row[12] = f"{row[1] if row[5] > row[6] else row[2]} better"
            else:
                row[12] = "no significant difference"
    return rows


@dataclass(frozen=True)
class Friedman:
    """The Friedman test over paired runs: every (instance, seed) where every algorithm found a
    route is a block, the algorithms ranked within it (shortest 1, ties averaged)."""

    algorithms: tuple[str, ...]
    blocks: int
    mean_ranks: tuple[float, ...]
    statistic: float
    p_value: float
    critical_difference: float  # Nemenyi's, at 5 %: mean ranks further apart differ
    lengths: np.ndarray  # (blocks, algorithms), for the post-hoc

    def nemenyi(self):
        """Nemenyi's post-hoc p-values between every pair (a pandas DataFrame, from
        scikit-posthocs)."""
        import pandas as pd
        import scikit_posthocs

        return scikit_posthocs.posthoc_nemenyi_friedman(pd.DataFrame(self.lengths, columns=list(self.algorithms)))


#: Nemenyi's q at 5 % for k = 2..10 algorithms (Demsar 2006, Table 5a).
_NEMENYI_Q05 = (1.960, 2.343, 2.569, 2.728, 2.850, 2.949, 3.031, 3.102, 3.164)


def friedman(groups: dict[str, list[Group]]) -> Friedman | None:
    """The Friedman test of the algorithms over every paired run (None with fewer than three
    algorithms in every instance, or fewer than two complete blocks: the Wilcoxon tests say
    all there is)."""
    from scipy.stats import friedmanchisquare, rankdata

    names = sorted({group.algorithm for items in groups.values() for group in items})
    if len(names) < 3:
        return None
    blocks = []
    for instance, items in groups.items():
        by_name = {group.algorithm: group.by_seed() for group in items}
        if set(by_name) != set(names):
            continue
        seeds = set.intersection(*(set(values) for values in by_name.values()))
        for seed in sorted(seeds):
            row = [by_name[name][seed] for name in names]
            if all(math.isfinite(value) for value in row):
                blocks.append(row)
    if len(blocks) < 2:
        return None
    lengths = np.array(blocks, dtype=float)
    ranks = np.apply_along_axis(rankdata, 1, lengths).mean(axis=0)
    if np.all(lengths == lengths[:, :1]):
        statistic, p_value = 0.0, 1.0
    else:
        result = friedmanchisquare(*lengths.T)
        statistic, p_value = float(result.statistic), float(result.pvalue)
    k, n = len(names), len(blocks)
    q = _NEMENYI_Q05[k - 2] if k - 2 < len(_NEMENYI_Q05) else math.nan
    return Friedman(tuple(names), n, tuple(float(rank) for rank in ranks), statistic, p_value,
                    q * math.sqrt(k * (k + 1) / (6.0 * n)), lengths)

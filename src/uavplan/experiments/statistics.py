"""Statistics of a campaign: per instance and algorithm summaries, paired Wilcoxon tests,
convergence series."""

from __future__ import annotations

import itertools
import math
from collections import defaultdict
from dataclasses import dataclass
from functools import cached_property
from typing import Sequence

import numpy as np

from .store import RunRow, decode_history

__all__ = ["run_statistics", "Group", "group_runs", "summaries", "wilcoxon_pairs", "SUMMARY_COLUMNS", "WILCOXON_COLUMNS"]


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
                    "B better", "ties", "statistic", "p-value", "verdict (5 %)")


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
            if math.isnan(p_value):
                verdict = "no paired runs"
            elif p_value < 0.05:
                verdict = f"{first.algorithm if better_a > better_b else second.algorithm} better"
            else:
                verdict = "no significant difference"
            rows.append([instance, first.algorithm, second.algorithm, int(x.size),
                         float(np.median(difference)) if x.size else math.nan, better_a, better_b,
                         int(x.size - better_a - better_b), statistic, p_value, verdict])
    return rows

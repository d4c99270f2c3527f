"""A leaderboard: algorithms x instances from a campaign store, gaps to the certified optima.

An instance labelled ``NAME.MODEL`` (as ``uavplan library campaign`` writes them) is
measured against the library certificate of NAME under MODEL; any other instance against the
exact optimum the campaign stored. Per algorithm and instance: runs, success rate (runs with a
feasible route, as uavplan evaluated it), best and mean gap (%), mean time (s); a last row per
algorithm averages over the instances it solved.
"""

from __future__ import annotations

import math
from html import escape
from pathlib import Path

import numpy as np

__all__ = ["leaderboard", "HEADERS"]

HEADERS = ("algorithm", "instance", "reference (m)", "runs", "success rate", "best gap %", "mean gap %",
           "mean time (s)")


def _reference(label: str, record: dict | None) -> tuple[float | None, str]:
    from ..errors import ConfigError
    from ..library import read_certificate

    name, _, model = label.rpartition(".")
    if name:
        try:
            data = read_certificate(name, model)
            if "length_m" in data and data["proof"]["status"] == "optimal":
                return float(data["length_m"]), "certificate"
        except ConfigError:
            pass
    if record and record.get("optimum_m") is not None:
        return float(record["optimum_m"]), "campaign's exact solve"
    return None, "none"


def leaderboard(folder, html: bool = False) -> tuple[tuple[str, ...], list[list], str]:
    """The table's headers, rows and text (Markdown, or an HTML page) for the campaign(s) in
    ``folder``.

    Raises
    ------
    ConfigError
        No store, or no runs in it.
    """
    from ..errors import ConfigError
    from .report import current_runs
    from .statistics import group_runs
    from .store import Store
    from .tables import markdown_table

    folder = Path(folder)
    with Store(folder, create=False, readonly=True) as store:
        campaigns = store.campaigns()
        records = {(r["campaign"], r["instance"], r["digest"]): r for r in store.instances()}
        selected = {name: current_runs(campaigns[name], store.runs(name)) for name in campaigns}
    if not any(selected.values()):
        raise ConfigError(f"{folder}: the store holds no runs yet")
    rows, per_algorithm = [], {}
    for name, runs in selected.items():
        digests = {row.instance: row.digest for row in runs}
        for instance, groups in group_runs(runs).items():
            reference, source = _reference(instance, records.get((name, instance, digests[instance])))
            for group in groups:
                done = [row for row in group.rows if row.status == "done"]
                feasible = [row.length_m for row in done if row.feasible and row.length_m is not None]
                gaps = [max(0.0, (length / reference - 1.0) * 100.0) for length in feasible] if reference else []
                seconds = float(np.mean([row.seconds for row in done])) if done else math.nan
                success = len(feasible) / len(group.rows) if group.rows else 0.0
                rows.append([group.algorithm, instance, reference, len(group.rows), success,
                             min(gaps) if gaps else None, float(np.mean(gaps)) if gaps else None, seconds])
                per_algorithm.setdefault(group.algorithm, []).append(rows[-1])
    rows.sort(key=lambda row: (row[0], row[1]))
    for algorithm, items in sorted(per_algorithm.items()):
        best = [row[5] for row in items if row[5] is not None]
        mean = [row[6] for row in items if row[6] is not None]
        rows.append([algorithm, f"all ({len(items)} instances)", None, sum(row[3] for row in items),
                     float(np.mean([row[4] for row in items])), float(np.mean(best)) if best else None,
                     float(np.mean(mean)) if mean else None, float(np.nanmean([row[7] for row in items]))])
    shown = [[_cell(value, column) for column, value in enumerate(row)] for row in rows]
    note = ("Gaps are to the certified optimum (uavplan library; lengths in IEEE double, no rounding "
            "of distances); every route as evaluated by uavplan.")
    if html:
        head = "".join(f"<th>{escape(h)}</th>" for h in HEADERS)
        body = "".join("<tr>" + "".join(f"<td>{escape(cell)}</td>" for cell in row) + "</tr>" for row in shown)
        text = (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>uavplan leaderboard</title></head><body>"
                f"<h1>uavplan leaderboard</h1><table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"
                f"<p>{escape(note)}</p></body></html>\n")
    else:
        text = "# uavplan leaderboard\n\n" + markdown_table(HEADERS, shown) + f"\n{note}\n"
    return HEADERS, shown, text


def _cell(value, column: int) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    if column == 2:
        return f"{value:,.3f}"
    if column == 4:
        return f"{value:.0%}"
    if column in (5, 6):
        return f"{value:.4f}"
    if column == 7:
        return f"{value:.2f}"
    return str(value)

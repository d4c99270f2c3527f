"""The campaign report: one self-contained HTML file (figures embedded, plotly's script inline,
works offline) and Markdown with its figures in ``figures/``.

A report counts exactly the runs of the campaign as last run: the instances' stored digests
(a changed file under an old label is another instance), the seeds of its root seed and seed
count, the algorithms' current settings. The store is only read.
"""

from __future__ import annotations

import base64
import hashlib
import math
import sys
import re
from dataclasses import dataclass, field
from html import escape
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from .tables import ROUTE_TABLE_HEADERS, format_cell, markdown_table, route_table

__all__ = ["write_campaign_report", "current_runs"]


def _slug(text: str) -> str:
    """A file-name stem for ``text``, unique per text: a short digest follows the readable
    part (``ds 1`` and ``ds-1`` must not share figure files)."""
    readable = re.sub(r"[^A-Za-z0-9._-]+", "-", text).strip("-")[:60] or "item"
    return f"{readable}-{hashlib.sha256(text.encode()).hexdigest()[:6]}"


def _markdown_text(text: str) -> str:
    """A label as Markdown text: no raw HTML (a ``<`` escaped), no table breaks; ``>=`` stays
    readable in the file itself."""
    text = str(text).replace("\\", "\\\\")
    for mark in ("<", "|", "*", "_", "`"):
        text = text.replace(mark, "\\" + mark)
    return text


def _html_table(headers: Sequence[str], rows: Iterable[Sequence], digits: int = 2) -> str:
    head = "".join(f"<th>{escape(str(h))}</th>" for h in headers)
    body = []
    for row in rows:
        cells = [f"<td>{escape(format_cell(header, cell, digits))}</td>" for header, cell in zip(headers, row)]
        body.append("<tr>" + "".join(cells) + "</tr>")
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def _markdown_rows(rows: Iterable[Sequence]) -> list[list]:
    return [[_markdown_text(cell) if isinstance(cell, str) else cell for cell in row] for row in rows]


_STYLE = """
body { font-family: system-ui, sans-serif; margin: 2rem auto; max-width: 1200px; color: #222; }
table { border-collapse: collapse; margin: 0.5rem 0 1.5rem; font-size: 0.85rem; }
th, td { border: 1px solid #ccc; padding: 0.25rem 0.5rem; text-align: right; }
th { background: #f0f0f0; }
td:first-child, td:nth-child(2) { text-align: left; }
img { max-width: 100%; border: 1px solid #eee; margin: 0.25rem 0; }
h2 { border-bottom: 1px solid #ddd; padding-bottom: 0.2rem; margin-top: 2.5rem; }
.note { color: #666; font-size: 0.85rem; }
"""


def current_runs(spec: dict, rows: list) -> list:
    """The rows of ``spec`` as last run: its instances' digests, its seeds, its algorithms'
    settings (older rows of the same labels stay in the store but are not counted)."""
    from .campaign import AlgorithmSpec, seed_values

    from ..errors import ConfigError

    settings = {}
    for entry in spec["algorithms"]:
        values = tuple(sorted((k, v) for k, v in entry.items() if k not in ("name", "label")))
        try:
            settings[entry["label"]] = AlgorithmSpec(entry["label"], entry["name"], values).settings_hash
        except ConfigError:  # a plug-in not installed here: its stored runs count, whatever their settings
            settings[entry["label"]] = {row.settings_hash for row in rows if row.algorithm == entry["label"]}
    seeds = seed_values(spec["root_seed"], spec["seeds"])
    digests = spec.get("digests", {})

    def same_settings(row) -> bool:
        wanted = settings.get(row.algorithm)
        return row.settings_hash in wanted if isinstance(wanted, set) else wanted == row.settings_hash

    return [row for row in rows
            if same_settings(row) and row.seed_index < len(seeds)
            and row.seed == seeds[row.seed_index] and digests.get(row.instance, row.digest) == row.digest]


@dataclass
class _Document:
    """The report being written: HTML and Markdown parts, figure files."""

    folder: Path
    html: list = field(default_factory=list)
    markdown: list = field(default_factory=list)
    figures: list = field(default_factory=list)
    plotly_included: bool = False

    def figure(self, stem: str, figure, caption: str) -> None:
        from ..plots import save_figure

        path = self.folder / "figures" / f"{stem}.png"
        path.parent.mkdir(exist_ok=True)
        save_figure(figure, path)
        self.figures.append(path)
        data = base64.b64encode(path.read_bytes()).decode()
        self.html.append(f"<h3>{escape(caption)}</h3><img alt='{escape(caption)}' src='data:image/png;base64,{data}'>")
        self.markdown.append(f"\n### {caption}\n\n![{caption}](figures/{path.name})\n")


def _summary_sections(document: _Document, name: str, spec: dict, groups: dict, optima: dict, rows: list) -> None:
    from .statistics import SUMMARY_COLUMNS, WILCOXON_COLUMNS, summaries, wilcoxon_pairs

    summary = summaries(groups, optima)
    tests = wilcoxon_pairs(groups)
    failed = sum(1 for row in rows if row.status == "failed")
    facts = (f"{len(groups)} instance(s), {spec['seeds']} seeds (root seed {spec['root_seed']}), {len(rows)} runs "
             f"({failed} failed)")
    document.html.append(f"<p>Campaign <b>{escape(name)}</b>: {escape(facts)}.</p>")
    document.markdown.append(f"Campaign **{_markdown_text(name)}**: {facts}.\n")
    document.html.append("<h2>Summary</h2>" + _html_table(SUMMARY_COLUMNS, summary))
    document.markdown.append("## Summary\n\n" + markdown_table(SUMMARY_COLUMNS, _markdown_rows(summary)))
    checked = [[row.instance, row.algorithm, row.seed_index, row.error] for row in rows
               if row.status == "done" and row.error]
    if checked:
        title = "Plug-in results that uavplan's evaluation contradicts"
        headers = ("instance", "algorithm", "seed index", "what was claimed, and what uavplan found")
        document.html.append(f"<h2>{title}</h2>" + _html_table(headers, checked))
        document.markdown.append(f"\n## {title}\n\n" + markdown_table(headers, _markdown_rows(checked)))
    title = "Wilcoxon signed-rank tests (paired seeds, two-sided)"
    document.html.append(f"<h2>{title}</h2>" + (_html_table(WILCOXON_COLUMNS, tests) if tests
                                                else "<p class='note'>One algorithm only.</p>"))
    document.markdown.append(f"\n## {title}\n\n" + (markdown_table(WILCOXON_COLUMNS, _markdown_rows(tests))
                                                    if tests else "One algorithm only.\n"))
    _friedman_section(document, name, groups)


def _fixed_target(document: _Document, slug: str, instance: str, histories: dict, optimum: float | None) -> None:
    """The fixed-target view: ERT to each target within TARGET_GAPS of the optimum (or of the
    best length found, where no optimum is known), and the ECDF of the running times."""
    from ..plots import ecdf_plot
    from .statistics import TARGET_GAPS, expected_running_time

    histories = {name: runs for name, runs in histories.items() if runs}
    if not histories:
        return
    best = min((float(np.nanmin(h.best_length)) for runs in histories.values() for h in runs if len(h)),
               default=math.inf)
    reference = optimum if optimum is not None and math.isfinite(optimum) else best
    if not math.isfinite(reference):
        return
    what = "the exact optimum" if reference == optimum else "the best length any run found"
    targets = [reference * (1 + gap) + 1e-6 * reference for gap in TARGET_GAPS]
    headers = ("algorithm", *[f"ERT to {gap:.1%} (runs)" for gap in TARGET_GAPS])
    rows = []
    for name, runs in histories.items():
        cells = []
        for target in targets:
            ert, hits = expected_running_time(runs, target)
            cells.append(f"{ert:,.0f} ({hits}/{len(runs)})" if math.isfinite(ert) else f"- (0/{len(runs)})")
        rows.append([name, *cells])
    note = (f"Expected running time (evaluations; Hansen et al., COCO) to a best length within each gap of "
            f"{what}, {reference:,.2f} m; in brackets the runs that reached it.")
    document.html.append(f"<h3>Fixed target</h3><p>{escape(note)}</p>" + _html_table(headers, rows))
    document.markdown.append(f"\n### Fixed target\n\n{note}\n\n" + markdown_table(headers, _markdown_rows(rows)))
    document.figure(f"{slug}-ecdf", ecdf_plot(histories, targets, title=f"running times to the targets: {instance}"),
                    "fixed target: ECDF of running times")


def _friedman_section(document: _Document, name: str, groups) -> None:
    """The Friedman test over every paired run, Nemenyi's post-hoc and the critical-difference
    diagram (scikit-posthocs draws it; without it installed, the test and ranks alone)."""
    from .statistics import friedman

    title = "Friedman test over every paired run, with Nemenyi's post-hoc"
    found = friedman(groups)
    if found is None:
        note = ("Three algorithms or more, with runs on the same seeds, are needed; the Wilcoxon tests above "
                "compare two.")
        document.html.append(f"<h2>{title}</h2><p class='note'>{escape(note)}</p>")
        document.markdown.append(f"\n## {title}\n\n{note}\n")
        return
    facts = (f"{found.blocks} blocks (an instance and a seed where every algorithm found a route), "
             f"{len(found.algorithms)} algorithms: chi-square {found.statistic:.4g}, p = {found.p_value:.3g}; "
             f"Nemenyi's critical difference at 5 %: {found.critical_difference:.3f} ranks.")
    ranks = [[algorithm, rank] for algorithm, rank in sorted(zip(found.algorithms, found.mean_ranks),
                                                              key=lambda item: item[1])]
    document.html.append(f"<h2>{title}</h2><p>{escape(facts)}</p>" + _html_table(("algorithm", "mean rank"), ranks))
    document.markdown.append(f"\n## {title}\n\n{facts}\n\n" + markdown_table(("algorithm", "mean rank"),
                                                                              _markdown_rows(ranks)))
    try:
        import scikit_posthocs
    except ImportError:
        note = "The post-hoc and the diagram need scikit-posthocs (pip install 'uavplan[stats]')."
        document.html.append(f"<p class='note'>{escape(note)}</p>")
        document.markdown.append(f"\n{note}\n")
        return
    from ..plots import _pyplot

    pairs = found.nemenyi()
    rows = [[first, second, float(pairs.loc[first, second])] for k, first in enumerate(found.algorithms)
            for second in found.algorithms[k + 1:]]
    headers = ("algorithm A", "algorithm B", "Nemenyi p")
    document.html.append(_html_table(headers, rows))
    document.markdown.append("\n" + markdown_table(headers, _markdown_rows(rows)))
    plt = _pyplot()
    figure, ax = plt.subplots(figsize=(8, 0.6 + 0.35 * len(found.algorithms)))
    scikit_posthocs.critical_difference_diagram(dict(zip(found.algorithms, found.mean_ranks)), pairs, ax=ax)
    ax.set_title(f"critical difference: {name} (mean ranks; a bar joins algorithms not told apart at 5 %)",
                 fontsize=9)
    document.figure(f"{_slug(name)}-critical-difference", figure, "critical-difference diagram")


def _instance_section(document: _Document, name: str, instance: str, items: list, record: dict | None) -> None:
    from ..plots import box_plot, convergence_plot, route_figure_plotly, route_plot_3d
    from .run import rebuild_instance

    optimum = record["optimum_m"] if record else None
    slug = _slug(f"{name}/{instance}")
    document.html.append(f"<h2>{escape(instance)}</h2>")
    document.markdown.append(f"\n## {_markdown_text(instance)}\n")
    if optimum is not None:
        proof = "proven" if record["optimum_proven"] else "not proven"
        document.html.append(f"<p>Exact optimum: {optimum:,.2f} m, {record['optimum_corrections']} corrections "
                             f"({proof}).</p>")
        document.markdown.append(f"Exact optimum: {optimum:,.2f} m, {record['optimum_corrections']} corrections.\n")
    histories = {g.algorithm: g.histories() for g in items}
    unreadable = [line for g in items for line in g.unreadable_histories()]
    if unreadable:  # a damaged store: name the runs, plot the rest
        document.html.append("<p>Runs whose stored history cannot be read (left out of the convergence plots): "
                             + "; ".join(escape(line) for line in unreadable) + ".</p>")
        document.markdown.append("Runs whose stored history cannot be read (left out of the convergence plots): "
                                 + "; ".join(_markdown_text(line) for line in unreadable) + ".\n")
        for line in unreadable:
            print(f"uavplan: note: {instance}: {line}; left out of the convergence plots", file=sys.stderr)
    if any(histories.values()):
        for kind, what in (("best", "best length"), ("mean", "population mean length")):
            # a history without this curve (a plug-in that records no population mean) draws no
            # line, so it gets no legend entry either
            series = {a: [values for values in (getattr(h, f"{kind}_length") for h in hs)
                          if len(values) and np.isfinite(values).any()] for a, hs in histories.items()}
            series = {a: curves for a, curves in series.items() if curves}
            if not series:
                continue
            document.figure(f"{slug}-convergence-{kind}", convergence_plot(
                series, title=f"{what} per generation: {instance}", optimum=optimum), f"convergence: {what}")
    _fixed_target(document, slug, instance, histories, optimum)
    finals = {g.algorithm: [v for v in g.by_seed().values() if math.isfinite(v)] for g in items}
    document.figure(f"{slug}-box", box_plot(finals, title=f"final lengths: {instance}", optimum=optimum),
                    "final lengths")
    candidates = [row for g in items for row in g.rows if row.status == "done" and row.feasible]
    best = min(candidates, key=lambda r: (r.length_m, r.algorithm, r.seed_index)) if candidates else None
    if best is None or record is None:
        return
    field_ = rebuild_instance(record)
    title = f"best route: {best.algorithm}, seed index {best.seed_index} (seed {best.seed}), {best.length_m:,.2f} m"
    document.figure(f"{slug}-route3d", route_plot_3d(field_, best.route, title=title), "best route in 3-D")
    interactive = route_figure_plotly(field_, best.route, title=title)
    document.html.append("<h3>best route, interactive 3-D view</h3>" + interactive.to_html(
        full_html=False, include_plotlyjs=not document.plotly_included, default_width="100%", default_height="600px"))
    document.plotly_included = True
    table = route_table(field_, best.route)
    document.html.append("<h3>best route table</h3>" + _html_table(ROUTE_TABLE_HEADERS, table))
    document.markdown.append(f"\n### best route ({_markdown_text(best.algorithm)}, seed index {best.seed_index}, "
                             f"seed {best.seed})\n\n"
                             + markdown_table(ROUTE_TABLE_HEADERS, table))


def write_campaign_report(folder, campaign: str | None = None) -> list:
    """Write ``report.html`` (self-contained: figures embedded, plotly's script inline) and
    ``report.md`` (with figures in ``figures/``) for the campaign(s) stored in ``folder``.

    Contents, per instance: best / mean / worst / standard deviation of the final length, gap to
    the exact optimum, mean time and success rate per algorithm; Wilcoxon signed-rank tests
    between each pair of algorithms on paired seeds; convergence plots (mean and spread over
    seeds of the best and the population-mean length per generation); box plots of final
    lengths; the best route in 3-D (PNG) and as an interactive view (plotly).

    Raises
    ------
    ConfigError
        No store in ``folder``, an unknown ``campaign``, or no runs to report (nothing is
        written then).
    """
    from ..errors import ConfigError
    from ..formats.safe_write import check_outputs, write_text
    from .statistics import group_runs
    from .store import Store

    folder = Path(folder)
    with Store(folder, create=False, readonly=True) as store:
        campaigns = store.campaigns()
        if campaign is not None and campaign not in campaigns:
            raise ConfigError(f"{folder}: no campaign named {campaign!r} (stored: {', '.join(campaigns)})")
        names = [campaign] if campaign else list(campaigns)
        records = {(r["campaign"], r["instance"], r["digest"]): r for r in store.instances()}
        selected = {name: current_runs(campaigns[name], store.runs(name)) for name in names}
    if not any(selected.values()):
        raise ConfigError(f"{folder}: the store holds no runs of {', '.join(names) or 'any campaign'} yet")
    check_outputs([("report.html", folder / "report.html"), ("report.md", folder / "report.md")])
    document = _Document(folder)
    document.html.append(f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>uavplan campaign report</title>"
                         f"<style>{_STYLE}</style></head><body><h1>uavplan campaign report</h1>")
    document.markdown.append("# uavplan campaign report\n")
    for name in names:
        spec, rows = campaigns[name], selected[name]
        groups = group_runs(rows)
        digests = {row.instance: row.digest for row in rows}
        chosen = {instance: records.get((name, instance, digests[instance])) for instance in groups}
        optima = {instance: record["optimum_m"] for instance, record in chosen.items() if record}
        _summary_sections(document, name, spec, groups, optima, rows)
        for instance, items in groups.items():
            _instance_section(document, name, instance, items, chosen[instance])
    document.html.append("<p class='note'>Generated by uavplan campaign report.</p></body></html>")
    write_text(folder / "report.html", "".join(document.html))
    write_text(folder / "report.md", "\n".join(document.markdown))
    return [folder / "report.html", folder / "report.md", *document.figures]

"""The campaign report: one self-contained HTML file (figures embedded, plotly's script inline,
works offline) and Markdown with its figures in ``figures/``."""

from __future__ import annotations

import math
from typing import Iterable, Sequence

from .tables import ROUTE_TABLE_HEADERS, format_cell, markdown_table, route_table

__all__ = ["write_campaign_report"]


def _slug(text: str) -> str:
    import re

    return re.sub(r"[^A-Za-z0-9._-]+", "-", text).strip("-") or "item"


def _html_table(headers: Sequence[str], rows: Iterable[Sequence], digits: int = 2) -> str:
    from html import escape

    head = "".join(f"<th>{escape(str(h))}</th>" for h in headers)
    body = []
    for row in rows:
        cells = [f"<td>{escape(format_cell(header, cell, digits))}</td>" for header, cell in zip(headers, row)]
        body.append("<tr>" + "".join(cells) + "</tr>")
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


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


def write_campaign_report(folder, campaign: str | None = None) -> list:
    """Write ``report.html`` (self-contained: figures embedded, plotly's script inline) and
    ``report.md`` (with figures in ``figures/``) for the campaign(s) stored in ``folder``.

    Contents, per instance: best / mean / worst / standard deviation of the final length, gap to
    the exact optimum, mean time and success rate per algorithm; Wilcoxon signed-rank tests
    between each pair of algorithms on paired seeds; convergence plots (mean and spread over
    seeds of the best and the population-mean length per generation); box plots of final
    lengths; the best route in 3-D (PNG) and as an interactive view (plotly).
    """
    import base64
    from html import escape
    from pathlib import Path

    from ..errors import UavplanError
    from ..formats.safe_write import write_text
    from ..plots import box_plot, convergence_plot, route_figure_plotly, route_plot_3d, save_figure
    from .campaign import AlgorithmSpec
    from .run import rebuild_instance
    from .statistics import SUMMARY_COLUMNS, WILCOXON_COLUMNS, group_runs, summaries, wilcoxon_pairs
    from .store import DATABASE_NAME, Store

    folder = Path(folder)
    if not (folder / DATABASE_NAME).is_file():
        raise UavplanError(f"{folder}: no campaign results here ({DATABASE_NAME} not found)")
    figures = folder / "figures"
    figures.mkdir(exist_ok=True)
    written = []
    with Store(folder) as store:
        campaigns = store.campaigns()
        if campaign is not None and campaign not in campaigns:
            raise UavplanError(f"{folder}: no campaign named {campaign!r} (stored: {', '.join(campaigns)})")
        names = [campaign] if campaign else list(campaigns)
        records = {(r["campaign"], r["instance"]): r for r in store.instances()}
        all_rows = store.runs()
    if not all_rows:
        raise UavplanError(f"{folder}: the store holds no runs yet")
    html_parts = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>uavplan campaign report</title>"
                  f"<style>{_STYLE}</style></head><body><h1>uavplan campaign report</h1>"]
    markdown = ["# uavplan campaign report\n"]
    plotly_included = False
    for name in names:
        spec = campaigns[name]
        current = {}
        for entry in spec["algorithms"]:
            settings = tuple(sorted((k, v) for k, v in entry.items() if k not in ("name", "label")))
            current[entry["label"]] = AlgorithmSpec(entry["label"], entry["name"], settings).settings_hash
        rows = [row for row in all_rows if row.campaign == name]
        groups = group_runs(rows, current)
        optima = {instance: records[(name, instance)]["optimum_m"] for instance in groups if (name, instance) in records}
        summary = summaries(groups, optima)
        tests = wilcoxon_pairs(groups)
        failed = sum(1 for row in rows if row.status == "failed")
        intro = (f"Campaign <b>{escape(name)}</b>: {len(groups)} instance(s), {spec['seeds']} seeds "
                 f"(root seed {spec['root_seed']}), {len(rows)} stored runs ({failed} failed).")
        html_parts.append(f"<p>{intro}</p>")
        markdown.append(f"Campaign **{name}**: {len(groups)} instance(s), {spec['seeds']} seeds "
                        f"(root seed {spec['root_seed']}), {len(rows)} stored runs ({failed} failed).\n")
        html_parts.append("<h2>Summary</h2>" + _html_table(SUMMARY_COLUMNS, summary))
        markdown.append("## Summary\n\n" + markdown_table(SUMMARY_COLUMNS, summary))
        html_parts.append("<h2>Wilcoxon signed-rank tests (paired seeds, two-sided)</h2>" +
                          (_html_table(WILCOXON_COLUMNS, tests) if tests else "<p class='note'>One algorithm only.</p>"))
        markdown.append("\n## Wilcoxon signed-rank tests (paired seeds, two-sided)\n\n" +
                        (markdown_table(WILCOXON_COLUMNS, tests) if tests else "One algorithm only.\n"))
        for instance, items in groups.items():
            record = records.get((name, instance))
            optimum = optima.get(instance)
            slug = _slug(f"{name}-{instance}")
            section_html = [f"<h2>{escape(instance)}</h2>"]
            section_md = [f"\n## {instance}\n"]
            if optimum is not None:
                section_html.append(f"<p>Exact optimum: {optimum:,.2f} m, {record['optimum_corrections']} corrections "
                                    f"({'proven' if record['optimum_proven'] else 'not proven'}).</p>")
                section_md.append(f"Exact optimum: {optimum:,.2f} m, {record['optimum_corrections']} corrections.\n")
            images = []
            histories = {g.algorithm: g.histories() for g in items}
            if any(histories.values()):
                best = convergence_plot({a: [h.best_length for h in hs] for a, hs in histories.items() if hs},
                                        title=f"best length per generation: {instance}", optimum=optimum)
                mean = convergence_plot({a: [h.mean_length for h in hs] for a, hs in histories.items() if hs},
                                        title=f"population mean length per generation: {instance}", optimum=optimum)
                images += [(f"{slug}-convergence-best.png", best, "convergence: best length"),
                           (f"{slug}-convergence-mean.png", mean, "convergence: population mean length")]
            finals = {g.algorithm: [v for v in g.by_seed().values() if math.isfinite(v)] for g in items}
            images.append((f"{slug}-box.png", box_plot(finals, title=f"final lengths: {instance}", optimum=optimum),
                           "final lengths"))
            candidates = [row for g in items for row in g.rows if row.status == "done" and row.feasible]
            best_row = min(candidates, key=lambda r: (r.length_m, r.algorithm, r.seed_index)) if candidates else None
            field = rebuild_instance(record) if record is not None else None
            if best_row is not None and field is not None:
                title = f"best route: {best_row.algorithm}, seed {best_row.seed_index}, {best_row.length_m:,.2f} m"
                images.append((f"{slug}-route3d.png", route_plot_3d(field, best_row.route, title=title),
                               "best route in 3-D"))
            for file_name, figure, caption in images:
                save_figure(figure, figures / file_name)
                written.append(figures / file_name)
                data = base64.b64encode((figures / file_name).read_bytes()).decode()
                section_html.append(f"<h3>{escape(caption)}</h3><img alt='{escape(caption)}' "
                                    f"src='data:image/png;base64,{data}'>")
                section_md.append(f"\n### {caption}\n\n![{caption}](figures/{file_name})\n")
            if best_row is not None and field is not None:
                interactive = route_figure_plotly(field, best_row.route, title=title)
                section_html.append("<h3>best route, interactive 3-D view</h3>" + interactive.to_html(
                    full_html=False, include_plotlyjs=not plotly_included, default_width="100%",
                    default_height="600px"))
                plotly_included = True
                rows_table = route_table(field, best_row.route)
                section_html.append("<h3>best route table</h3>" + _html_table(ROUTE_TABLE_HEADERS, rows_table))
                section_md.append(f"\n### best route ({best_row.algorithm}, seed {best_row.seed_index})\n\n" +
                                  markdown_table(ROUTE_TABLE_HEADERS, rows_table))
            html_parts += section_html
            markdown += section_md
    html_parts.append("<p class='note'>Generated by uavplan campaign report.</p></body></html>")
    write_text(folder / "report.html", "".join(html_parts))
    write_text(folder / "report.md", "\n".join(markdown))
    return [folder / "report.html", folder / "report.md", *written]

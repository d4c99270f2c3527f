"""The campaign report: every table and figure, with real content."""

from __future__ import annotations

import base64
import re

import pytest

from uavplan.experiments.campaign import load_campaign
from uavplan.experiments.run import run_campaign
from uavplan.experiments.report import write_campaign_report


@pytest.fixture(scope="module")
def report_folder(tmp_path_factory, data_dir):
    from campaigns import campaign_text

    folder = tmp_path_factory.mktemp("report")
    path = folder / "campaign.toml"
    extra = '\n[[instances]]\nlabel = "dense-300"\ngenerate = { points = 300, seed = 4 }\nturn_radius = 200.0\n'
    path.write_text(campaign_text(data_dir, seeds=5, generations=15, extra_instance=extra))
    run_campaign(load_campaign(path), folder / "out", workers=2)
    write_campaign_report(folder / "out")
    return folder / "out"


def _pngs(html: str) -> list[bytes]:
    return [base64.b64decode(data) for data in re.findall(r"src='data:image/png;base64,([^']+)'", html)]


def test_report_tables(report_folder):
    html = (report_folder / "report.html").read_text()
    markdown = (report_folder / "report.md").read_text()
    for text in (html, markdown):
        for header in ("success rate", "best (m)", "mean (m)", "worst (m)", "std (m)", "gap mean %", "mean time (s)",
                       "Wilcoxon signed-rank", "p-value", "paired seeds"):
            assert header in text
        assert "gmcm2019-f-dataset2" in text and "dense-300" in text
    # One summary row per instance and algorithm; one Wilcoxon row per instance (ga vs gavns).
    summary = markdown.split("## Summary", 1)[1].split("##", 1)[0]
    assert len([line for line in summary.splitlines() if line.startswith("| gmcm2019") or line.startswith("| dense")]) == 4
    wilcoxon = markdown.split("## Wilcoxon", 1)[1].split("\n## ", 1)[0]
    rows = [line for line in wilcoxon.splitlines() if line.startswith("| gmcm2019") or line.startswith("| dense")]
    assert len(rows) == 2 and all("| ga | gavns |" in row for row in rows)
    assert any(row.startswith("| gmcm2019-f-dataset2 | ga | gavns | 5 |") for row in rows)
    assert "Exact optimum: 109,342.28 m" in markdown


def test_report_figures(report_folder):
    html = (report_folder / "report.html").read_text()
    images = _pngs(html)
    # Per instance: convergence (best), convergence (mean), box plot, best route in 3-D.
    assert len(images) == 8
    assert all(image[:8] == b"\x89PNG\r\n\x1a\n" and len(image) > 10_000 for image in images)
    for caption in ("convergence: best length", "convergence: population mean length", "final lengths",
                    "best route in 3-D", "best route, interactive 3-D view", "best route table"):
        assert html.count(caption) >= 2
    markdown = (report_folder / "report.md").read_text()
    for link in re.findall(r"\]\((figures/[^)]+)\)", markdown):
        assert (report_folder / link).is_file()
    assert len(re.findall(r"\]\((figures/[^)]+\.png)\)", markdown)) == 8


def test_report_works_offline(report_folder):
    html = (report_folder / "report.html").read_text()
    assert "<script src=\"http" not in html and "<script src='http" not in html
    assert html.count("Plotly.newPlot") == 2  # two interactive views, one embedded copy of plotly.js
    assert len(html) > 3_000_000  # plotly.js itself is inside

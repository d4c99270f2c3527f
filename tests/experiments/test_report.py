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
    # Per instance: convergence (best), convergence (mean), the fixed-target ECDF, box plot, best
    # route in 3-D (two algorithms: no Friedman test, so no critical-difference diagram).
    assert len(images) == 10
    assert all(image[:8] == b"\x89PNG\r\n\x1a\n" and len(image) > 10_000 for image in images)
    for caption in ("convergence: best length", "convergence: population mean length", "final lengths",
                    "fixed target: ECDF of running times", "best route in 3-D", "best route, interactive 3-D view",
                    "best route table"):
        assert html.count(caption) >= 2
    markdown = (report_folder / "report.md").read_text()
    for link in re.findall(r"\]\((figures/[^)]+)\)", markdown):
        assert (report_folder / link).is_file()
    assert len(re.findall(r"\]\((figures/[^)]+\.png)\)", markdown)) == 10


def test_report_works_offline(report_folder):
    html = (report_folder / "report.html").read_text()
    assert "<script src=\"http" not in html and "<script src='http" not in html
    assert html.count("Plotly.newPlot") == 2  # two interactive views, one embedded copy of plotly.js
    assert len(html) > 3_000_000  # plotly.js itself is inside


def test_a_plugin_history_without_a_mean_draws_its_best_curve_and_no_empty_legend(capsys, tmp_path, monkeypatch):
    from commands import run_cli
    from paths import REPOSITORY

    import uavplan.plots as plots

    monkeypatch.syspath_prepend(str(REPOSITORY / "tests"))
    drawn = {}
    real = plots.convergence_plot

    def recording(series, title="", optimum=None):
        drawn[title.split(" per generation")[0]] = sorted(series)
        return real(series, title=title, optimum=optimum)

    monkeypatch.setattr(plots, "convergence_plot", recording)
    out = tmp_path / "c"
    code, _, err = run_cli(capsys, "campaign", "run", "--instance", "gmcm2019-1", "--algorithm",
                           "ga,plugin_fixtures:solve_with_history", "--seeds", "1", "--generations", "2",
                           "--out", out, "--workers", "1", "-q")
    assert code == 0, err
    assert run_cli(capsys, "campaign", "report", out, "-q")[0] == 0
    assert drawn["best length"] == ["ga", "plugin_fixtures:solve_with_history"]
    assert drawn["population mean length"] == ["ga"]


def test_the_report_has_friedman_nemenyi_a12_holm_and_a_critical_difference_diagram(capsys, tmp_path):
    from commands import run_cli

    out = tmp_path / "c"
    code, _, err = run_cli(capsys, "campaign", "run", "--instance", "gmcm2019-1", "--algorithm", "ga,gavns,gavns+",
                           "--seeds", "5", "--generations", "3", "--out", out, "--workers", "1", "-q")
    assert code == 0, err
    assert run_cli(capsys, "campaign", "report", out, "-q")[0] == 0
    report = (out / "report.md").read_text()
    assert "| p (Holm) | A12 | verdict (5 %, Holm) |" in report
    assert "## Friedman test over every paired run, with Nemenyi's post-hoc" in report
    assert "5 blocks (an instance and a seed where every algorithm found a route), 3 algorithms" in report
    assert "| algorithm A | algorithm B | Nemenyi p |" in report
    assert list((out / "figures").glob("*-critical-difference.png")) and "critical-difference diagram" in report
    # the fixed-target view: ERT to each gap of the optimum, and the ECDF of running times
    assert "### Fixed target" in report and "| algorithm | ERT to 5.0% (runs) |" in report
    assert "(5/5)" in report.split("### Fixed target")[1].split("gavns+")[1].split("\n")[0]  # gavns+: every run
    assert list((out / "figures").glob("*-ecdf.png"))


def test_expected_running_time_against_its_definition():
    import numpy as np

    from uavplan.experiments.statistics import expected_running_time, first_hits
    from uavplan.solvers.result import History

    def run(best, evaluations):
        return History(np.array(best), np.array(best), np.ones(len(best)), np.array(evaluations), np.zeros(len(best)))

    runs = [run([9.0, 5.0, 3.0], [10, 20, 30]), run([9.0, 9.0, 9.0], [10, 20, 40]), run([4.0, 4.0], [15, 25])]
    assert first_hits(runs[0], 5.0) == 20 and first_hits(runs[1], 5.0) == float("inf")
    ert, hits = expected_running_time(runs, 5.0)
    assert hits == 2 and ert == (20 + 40 + 15) / 2  # reached at 20 and 15; the miss spent all its 40
    assert expected_running_time(runs, 1.0) == (float("inf"), 0)


def test_holm_a12_and_friedman_against_their_definitions():
    from scipy.stats import friedmanchisquare

    from uavplan.experiments.statistics import Group, a12, friedman, holm
    from uavplan.experiments.store import RunRow

    assert holm([0.01, 0.04, 0.03]) == [0.03, 0.06, 0.06] and holm([0.5, float("nan")])[0] == 0.5
    brute = sum((x < y) + 0.5 * (x == y) for x in [1, 2, 3] for y in [2, 3, 4]) / 9
    assert a12([1, 2, 3], [2, 3, 4]) == brute

    def group(name, lengths):
        rows = [RunRow("c", "i", "d", name, "h", k, 0, "{}", "done", length, None, True, None, None, None, (), None,
                       None) for k, length in enumerate(lengths)]
        return Group("c", "i", name, "h", rows)

    lengths = {"a": [1.0, 2.0, 3.0, 4.0], "b": [2.0, 2.5, 3.5, 5.0], "c": [3.0, 1.0, 4.0, 6.0]}
    found = friedman({"i": [group(name, values) for name, values in lengths.items()]})
    expected = friedmanchisquare(*lengths.values())
    assert found.blocks == 4 and found.p_value == pytest.approx(expected.pvalue)
    assert found.mean_ranks == pytest.approx((1.25, 2.25, 2.5))  # ranks 1,2,1,1 / 2,3,2,2 / 3,1,3,3

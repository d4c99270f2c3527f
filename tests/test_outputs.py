"""The command line and its outputs as people in terminals and notebooks expect: tables that
never cut a figure, one flag vocabulary, flags beside a campaign file that take effect, exit
statuses as documented, every file reported, plots from saved results, exports for pandas,
HTML views that draw in a browser."""

from __future__ import annotations

import argparse
import io
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from rich.console import Console

from paths import REPOSITORY
from commands import run_cli as run
from uavplan.cli import build_parser
from uavplan.output import make_console, print_result, print_table

PAPER_ROUTE = "0,503,69,506,28,183,194,450,594,397,612"


def terminal(width: int) -> tuple[Console, io.StringIO]:
    buffer = io.StringIO()
    return Console(file=buffer, width=width, force_terminal=True, color_system=None, highlight=False), buffer


# -- tables that never cut a figure -------------------------------------------------------------

def _figures(data: dict) -> list[str]:
    """Every figure a points table shows, as printed."""
    figures = []
    for row in data["points"]:
        figures.append(str(row["id"]))
        figures += [f"{row[key]:.2f}" for key in ("vertical_before", "horizontal_before", "vertical_after",
                                                   "horizontal_after")]
        figures += [f"{row['leg_length_m']:,.2f}", f"{row['cumulative_length_m']:,.2f}"]
    return figures


@pytest.mark.parametrize("width", [60, 80, 120, None])
def test_tables_never_cut_a_figure(width, dataset1):
    from uavplan.output import result_to_dict
    from uavplan.solvers import solve

    result = solve("exact", dataset1)
    data = result_to_dict(dataset1, result)
    if width is None:  # piped: plain text as wide as it needs
        buffer = io.StringIO()
        console = make_console(buffer)
    else:
        console, buffer = terminal(width)
    print_result(dataset1, result, console=console)
    text = buffer.getvalue()
    assert "…" not in text
    for figure in _figures(data) + ["103,516.89", "0.512000"]:
        assert re.search(rf"(?<![\d,.]){re.escape(figure)}(?![\d,])", text), (width, figure)
    if width is not None:
        assert max(len(line) for line in text.splitlines()) <= width


@pytest.mark.parametrize("width", [60, 80, 120])
def test_a_wide_table_at_any_width(width):
    headers = ["algorithm", "best (m)", "mean (m)", "worst (m)", "gap mean %", "mean time (s)"]
    rows = [["gavns+", "103,516.89", "104,001.23", "111,435.67", "0.468", "12.345"]] * 3
    console, buffer = terminal(width)
    print_table(console, headers, rows, "paper's comparison")
    text = buffer.getvalue()
    assert "…" not in text and text.count("111,435.67") == 3 and "algorithm" in text


def test_compare_piped_is_uncut(capsys, tmp_path):
    code, out, err = run(capsys, "compare", "gmcm2019-2", "--seeds", "2", "--generations", "5", "--population", "10",
                         "--pool-size", "10", "--workers", "1", "--out", tmp_path / "cmp")
    assert code == 0 and "…" not in out and "algorithm" in out and "gap best %" in out
    summary = json.loads((tmp_path / "cmp" / "summary.json").read_text())
    row = summary["summary"][0]
    assert f"{row['best_m']:,.2f}" in out
    # snake_case keys, the old spellings kept beside them (deprecated)
    assert {"best_m", "mean_m", "gap_mean_pct", "mean_seconds"} <= set(row) and row["best (m)"] == row["best_m"]
    assert "best (m)" in summary["deprecated"]["summary keys"]
    assert err.startswith("wrote ") and "summary.json" in err


def test_a_front_prints_a_compact_table(capsys):
    code, out, _ = run(capsys, "solve", "gmcm2019-1", "--objective", "reliability")
    assert code == 0 and "front of 3 points" in out and out.count("┃ vertical") == 0
    assert "0.512000" in out and "0.800000" in out and "1.000000" in out and "--verbose" in out
    code, verbose, _ = run(capsys, "solve", "gmcm2019-1", "--objective", "reliability", "--verbose")
    assert verbose.count("front point") == 3 and len(verbose.splitlines()) > 3 * len(out.splitlines()) / 2


# -- the flag vocabulary ------------------------------------------------------------------------

def _parsers(parser: argparse.ArgumentParser, prefix: str = "uavplan"):
    yield prefix, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, child in action.choices.items():
                yield from _parsers(child, f"{prefix} {name}")


def test_every_command_help_has_examples_and_one_vocabulary():
    parsers = list(_parsers(build_parser()))
    assert len(parsers) >= 14
    for name, parser in parsers:
        text = parser.format_help()
        assert "examples:\n  uavplan" in text, name
        assert not parser.allow_abbrev, name
        for action in parser._actions:
            if action.help == argparse.SUPPRESS:
                continue
            for option in action.option_strings:
                assert option not in ("--algorithms", "--root-seed"), (name, option)  # deprecated, hidden
            if action.option_strings and action.nargs != 0 and action.metavar is None and not action.choices:
                pytest.fail(f"{name} {action.option_strings[0]} has no metavar")
    for name, parser in parsers:  # a description line longer than the help width is wrapped
        assert all(len(line) <= 100 for line in parser.format_help().splitlines() if not line.startswith("  ")), name


def test_algorithm_lists_and_deprecated_spellings(capsys, tmp_path):
    common = ["gmcm2019-2", "--seeds", "1", "--generations", "2", "--population", "10", "--pool-size", "10",
              "--workers", "1"]
    code, out, err = run(capsys, "compare", *common, "--algorithm", "ga,gavns", "--out", tmp_path / "a")
    assert code == 0 and "deprecated" not in err
    code, out, err = run(capsys, "compare", *common, "--algorithms", "ga,gavns", "--out", tmp_path / "b")
    assert code == 0 and "--algorithms is deprecated" in err and "use --algorithm" in err
    first = json.loads((tmp_path / "a" / "summary.json").read_text())
    second = json.loads((tmp_path / "b" / "summary.json").read_text())
    def outcome(summary):
        return {name: [(run["seed"], run["length_m"], run["route"]) for run in runs]
                for name, runs in summary["runs"].items()}

    assert outcome(first) == outcome(second)
    code, out, err = run(capsys, "campaign", "run", "--instance", "gmcm2019-2", "--algorithm", "ga", "--seeds", "1",
                         "--generations", "2", "--population", "10", "--pool-size", "10", "--root-seed", "4",
                         "--out", tmp_path / "c", "--workers", "1")
    assert code == 0 and "--root-seed is deprecated" in err and "use --seed" in err


def test_quiet_prints_nothing(capsys, tmp_path):
    code, out, err = run(capsys, "solve", "gmcm2019-1", "-q", "--json", tmp_path / "r.json")
    assert code == 0 and out == "" and err == "" and (tmp_path / "r.json").exists()
    code, out, err = run(capsys, "solve", "gmcm2019-1", "--limits", "1,1,1,1,1,1", "--quiet")
    assert code == 1 and out == "" and err == ""


def test_every_file_written_is_reported(capsys, tmp_path):
    code, out, err = run(capsys, "solve", "gmcm2019-1", "--json", tmp_path / "r.json", "--xlsx", tmp_path / "r.xlsx")
    assert code == 0 and err.splitlines() == [f"wrote {tmp_path / 'r.json'}", f"wrote {tmp_path / 'r.xlsx'}"]
    code, out, err = run(capsys, "generate", "--points", "100", "--seed", "1", "--out", tmp_path / "g.csv")
    assert code == 0 and err.startswith(f"wrote {tmp_path / 'g.csv'} (100 points")


def test_standard_input_as_the_field(tmp_path):
    from uavplan.datasets import dataset_path

    for name in ("csv", "xlsx"):
        data = dataset_path("gmcm2019-2", name).read_bytes()
        completed = subprocess.run([sys.executable, "-m", "uavplan", "solve", "-", "--json", "-"], input=data,
                                   capture_output=True, timeout=300)
        assert completed.returncode == 0, completed.stderr
        result = json.loads(completed.stdout)
        assert round(result["length_m"], 2) == 109_342.28 and result["instance"] == "stdin"
        assert result["preset"] == "gmcm2019-2"  # recognised by its content, as from a file
    completed = subprocess.run(f"{sys.executable} -m uavplan generate --points 200 --seed 3 --out - | "
                               f"{sys.executable} -m uavplan solve - --json -", shell=True, capture_output=True,
                               text=True, timeout=300)
    assert completed.returncode == 0 and json.loads(completed.stdout)["points_in_field"] == 200


def test_time_limit_stops_a_run_and_says_so(capsys, tmp_path):
    code, out, err = run(capsys, "solve", "gmcm2019-1", "--algorithm", "gavns", "--generations", "100000",
                         "--time-limit", "1", "--json", tmp_path / "r.json")
    data = json.loads((tmp_path / "r.json").read_text())
    assert code == 0 and data["stats"]["stopped"] == "time limit" and 1 <= data["stats"]["generations"] < 100000
    assert len(data["history"]["best_length_m"]) == data["stats"]["generations"] + 1
    assert data["seconds"] < 30 and "stopped by the time limit" in out
    code, out, err = run(capsys, "solve", "gmcm2019-1", "--algorithm", "ga", "--time-limit", "0")
    assert code == 2 and "positive number of seconds" in err


# -- flags beside a campaign file ---------------------------------------------------------------

CAMPAIGN = """
name = "file-name"
seeds = 4
root_seed = 1

[[instances]]
file = "gmcm2019-2"
label = "ds2"

[[algorithms]]
name = "ga"
generations = 3
population = 10
pool_size = 10

[[algorithms]]
name = "exact"
"""


def test_every_flag_beside_a_campaign_file_changes_the_runs(capsys, tmp_path):
    from uavplan.experiments.campaign import seed_values
    from uavplan.experiments.store import Store

    toml = tmp_path / "c.toml"
    toml.write_text(CAMPAIGN)
    code, out, err = run(capsys, "campaign", "run", toml, "--out", tmp_path / "runs", "--workers", "1",
                         "--seeds", "2", "--seed", "9", "--name", "renamed", "--turn-radius", "200",
                         "--generations", "2", "--population", "12", "--pool-size", "12",
                         "--crossover-probability", "0.7", "--mutation-probability", "0.3", "--time-limit", "100")
    assert code == 0, err
    message = " ".join(err.split())
    assert "campaign renamed: 4 runs" in message and "from the command line: seeds 2, root-seed 9" in message
    assert "generations 2 (ga)" in message
    with Store(tmp_path / "runs", create=False, readonly=True) as store:
        spec = store.campaigns()["renamed"]
        rows = store.runs("renamed")
        instance = store.instances("renamed")[0]
    assert spec["overrides"]["seeds"] == 2 and spec["overrides"]["settings"]["applies_to"] == ["ga"]
    assert sorted({row.seed for row in rows}) == sorted(seed_values(9, 2)) and len(rows) == 4
    settings = {row.algorithm: json.loads(row.settings) for row in rows}
    assert settings["ga"]["generations"] == 2 and settings["ga"]["population"] == 12
    assert settings["ga"]["crossover_probability"] == 0.7 and settings["ga"]["mutation_probability"] == 0.3
    assert settings["ga"]["time_limit"] == 100 and "generations" not in settings["exact"]
    assert instance["spec"]["header"]["flight_model"]["turn_radius_m"] == 200.0


@pytest.mark.parametrize("arguments, message", [
    (["--instance", "gmcm2019-1"], "not both"),
    (["--algorithm", "gavns"], "not both"),
    (["--seeds", "0"], "expected a positive integer"),
    (["--turn-radius", "-3"], "--turn-radius must be a non-negative"),
    (["--generations", "-1"], "generations must be >= 0"),
])
def test_flags_beside_a_campaign_file_that_are_refused(capsys, tmp_path, arguments, message):
    toml = tmp_path / "c.toml"
    toml.write_text(CAMPAIGN)
    code, out, err = run(capsys, "campaign", "run", toml, "--out", tmp_path / "runs", *arguments)
    assert code == 2 and message in err and len(err.splitlines()) == 1 and not (tmp_path / "runs").exists()


def test_metaheuristic_settings_skip_exact_runs(capsys, tmp_path):
    code, out, err = run(capsys, "campaign", "run", "--instance", "gmcm2019-2", "--algorithm", "ga", "--algorithm",
                         "exact", "--generations", "3", "--population", "10", "--pool-size", "10", "--seeds", "1",
                         "--out", tmp_path / "runs", "--workers", "1")
    assert code == 0, err
    exact_only = tmp_path / "exact.toml"
    exact_only.write_text('[[instances]]\nfile = "gmcm2019-2"\n[[algorithms]]\nname = "exact"\n')
    code, out, err = run(capsys, "campaign", "run", exact_only, "--generations", "3", "--out", tmp_path / "e")
    assert code == 2 and "--generations sets a metaheuristic, and the campaign runs none" in err


def test_stderr_is_not_wrapped_when_redirected(tmp_path):
    deep = tmp_path / ("a-long-folder-name-" * 6) / "runs"
    completed = subprocess.run([sys.executable, "-m", "uavplan", "campaign", "run", "--instance", "gmcm2019-2",
                                "--algorithm", "ga", "--seeds", "1", "--generations", "2", "--population", "10",
                                "--pool-size", "10", "--workers", "1", "--out", str(deep)], capture_output=True,
                               text=True, timeout=300)
    assert completed.returncode == 0, completed.stderr
    start = next(line for line in completed.stderr.splitlines() if line.startswith("campaign"))
    assert str(deep) in start


# -- exit statuses ------------------------------------------------------------------------------

def test_exit_statuses_as_documented(capsys, monkeypatch):
    assert run(capsys, "solve", "gmcm2019-1")[0] == 0
    assert run(capsys, "solve", "gmcm2019-1", "--limits", "1,1,1,1,1,1")[0] == 1
    assert run(capsys, "evaluate", "gmcm2019-1", "--route", "0,503,200,612")[0] == 1
    assert run(capsys, "solve", "gmcm2019-1", "--preset", "nope")[0] == 2
    import uavplan.solvers as solvers

    def interrupted(*arguments, **options):
        raise KeyboardInterrupt

    monkeypatch.setattr(solvers, "solve", interrupted)
    code, _, err = run(capsys, "solve", "gmcm2019-1")
    assert code == 130 and err.strip() == "uavplan: interrupted"

    def broken(*arguments, **options):
        raise RuntimeError("a bug")

    monkeypatch.setattr(solvers, "solve", broken)
    code, _, err = run(capsys, "solve", "gmcm2019-1")
    assert code == 70 and "Traceback" in err and "RuntimeError: a bug" in err and "please report it" in err
    readme = (REPOSITORY / "README.md").read_text()
    for status in ("| 0 |", "| 1 |", "| 2 |", "| 70 |", "| 130 |"):
        assert status in readme
    assert "exit statuses: 0 a feasible result" in build_parser().format_help()


# -- the JSON contract --------------------------------------------------------------------------

def test_points_carry_coordinates_and_legs_their_geometry(capsys, dataset2):
    import numpy as np

    code, out, _ = run(capsys, "solve", "gmcm2019-2", "--turn-radius", "200", "--json", "-")
    data = json.loads(out)
    assert code == 0 and len(data["legs"]) == len(data["route"]) - 1
    for row in data["points"]:
        index = dataset2.index_of(row["id"])
        assert [row["x"], row["y"], row["z"]] == list(dataset2.coordinates[index])
    total = 0.0
    for leg in data["legs"][1:]:  # the first leg from A (free heading) is straight
        centre, tangent = np.array(leg["turn_centre"]), np.array(leg["tangent_point"])
        start = dataset2.coordinates[dataset2.index_of(leg["from_id"])]
        end = dataset2.coordinates[dataset2.index_of(leg["to_id"])]
        assert np.linalg.norm(centre - start) == pytest.approx(200.0)
        assert np.linalg.norm(centre - tangent) == pytest.approx(200.0)
        direction = (end - tangent) / np.linalg.norm(end - tangent)
        assert np.allclose(direction, leg["heading_out"])  # the straight piece leaves the arc on its tangent
        assert leg["arc_length_m"] + leg["straight_length_m"] == pytest.approx(leg["length_m"])
        total += leg["length_m"]
    assert data["legs"][0]["turn_centre"] is None
    assert total + data["legs"][0]["length_m"] == pytest.approx(data["length_m"])


def test_arc_points_keep_the_chord_within_the_tolerance(dataset2):
    import numpy as np

    from uavplan.flight import leg_geometries
    from uavplan.solvers import solve

    field = dataset2.with_options(turn_radius=200.0)
    route = solve("exact", field).route
    for leg in leg_geometries(field, field.route_indices(route)):
        if not leg.has_arc:
            continue
        for tolerance in (0.5, 5.0, 50.0):
            points = leg.arc_points(tolerance)
            assert np.allclose(points[0], leg.start) and np.allclose(points[-1], leg.tangent_point)
            middles = (points[1:] + points[:-1]) / 2
            sagitta = 200.0 - np.linalg.norm(middles - leg.turn_centre, axis=1)
            assert sagitta.max() <= tolerance + 1e-9


# -- plots from saved results -------------------------------------------------------------------

def test_plots_from_saved_results(capsys, tmp_path):
    import matplotlib.image

    results = {}
    for name, extra in (("pareto", ["--objective", "pareto"]), ("reliability", ["--objective", "reliability"]),
                        ("run", ["--algorithm", "ga", "--generations", "20", "--seed", "2"]),
                        ("turns", ["--turn-radius", "200"])):
        results[name] = tmp_path / f"{name}.json"
        assert run(capsys, "solve", "gmcm2019-1", *extra, "--json", results[name])[0] == 0
    commands = [
        (["plot", "front", results["pareto"], "--out", tmp_path / "pareto.png"], "pareto.png"),
        (["plot", "front", results["reliability"], "--out", tmp_path / "reliability.png"], "reliability.png"),
        (["plot", "convergence", results["run"], "--out", tmp_path / "convergence.png"], "convergence.png"),
        (["plot", "route", "--result", results["turns"], "--out", tmp_path / "route.png"], "route.png"),
    ]
    for arguments, name in commands:
        code, _, err = run(capsys, *arguments)
        assert code == 0 and err.strip() == f"wrote {tmp_path / name}"
        assert matplotlib.image.imread(tmp_path / name).shape[0] > 300
    code, _, err = run(capsys, "plot", "convergence", results["pareto"], "--out", tmp_path / "x.png")
    assert code == 2 and "has no history" in err
    code, _, err = run(capsys, "plot", "front", results["run"], "--out", tmp_path / "x.png")
    assert code == 2 and "has no front" in err


def test_plot_axes_are_labelled_with_units():
    from uavplan.plots import front_plot, run_convergence_plot

    figure = front_plot([103_516.89, 104_065.88], [0.512, 0.8], "reliability")
    axes = figure.axes[0]
    assert axes.get_xlabel() == "length (km)" and "(0-1)" in axes.get_ylabel()
    figure = front_plot([103_516.89, 104_861.06], [9, 8], "pareto")
    assert figure.axes[0].get_ylabel() == "corrections (count)"
    figure = run_convergence_plot([110_000.0, 105_000.0], [120_000.0, 111_000.0])
    assert figure.axes[0].get_xlabel() == "generation" and figure.axes[0].get_ylabel() == "length (m)"


def test_a_result_replots_with_its_own_model(capsys, tmp_path, dataset1):
    from uavplan.formats import read_json
    from uavplan.formats.results import instance_of_result

    assert run(capsys, "solve", "gmcm2019-1", "--turn-radius", "200", "--json", tmp_path / "r.json")[0] == 0
    instance = instance_of_result(read_json(tmp_path / "r.json"))
    assert instance.turn_radius == 200.0 and instance.n == dataset1.n and instance.preset == "gmcm2019-1"


# -- campaign export ----------------------------------------------------------------------------

@pytest.mark.parametrize("suffix", ["csv", "parquet"])
def test_campaign_export_loads_in_pandas(capsys, tmp_path, suffix):
    pandas = pytest.importorskip("pandas")
    if suffix == "parquet":
        pytest.importorskip("pyarrow")
    from uavplan.experiments.export import COLUMNS

    code, _, err = run(capsys, "campaign", "run", "--instance", "gmcm2019-2", "--algorithm", "ga,gavns", "--seeds",
                       "3", "--generations", "3", "--population", "10", "--pool-size", "10", "--workers", "1",
                       "--out", tmp_path / "runs")
    assert code == 0, err
    out = tmp_path / f"runs.{suffix}"
    code, _, err = run(capsys, "campaign", "export", tmp_path / "runs", "--out", out)
    assert code == 0 and err.strip() == f"wrote {out} (6 runs)"
    frame = pandas.read_csv(out) if suffix == "csv" else pandas.read_parquet(out)
    assert list(frame.columns) == list(COLUMNS) and len(frame) == 6
    assert set(frame.algorithm) == {"ga", "gavns"} and frame.seed.nunique() == 3
    assert (frame.optimum_m.round(2) == 109_342.28).all() and (frame.gap_pct >= 0).all()
    assert frame.length_m.dtype.kind == "f" and frame.seed.dtype.kind == "i"
    documented = (REPOSITORY / "docs" / "json.md").read_text()
    assert all(f"`{column}`" in documented for column in COLUMNS)


# -- HTML views in a browser --------------------------------------------------------------------

def _browser():
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        pytest.skip("Chromium is not installed (apt-get install chromium; .ci/run installs it where it may)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.skip("playwright is not installed (pip install '.[test]')")
    return chromium, sync_playwright


def _check_page(path: Path) -> list[dict]:
    chromium, sync_playwright = _browser()
    errors = []
    home = path.parent / "browser-home"  # Chromium keeps crash reports and dconf under $HOME: the test's folder
    home.mkdir(exist_ok=True)
    environment = dict(os.environ, HOME=str(home), XDG_CONFIG_HOME=str(home / "config"),
                       XDG_CACHE_HOME=str(home / "cache"))
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=chromium, env=environment, args=[
            "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
            "--disable-sync", "--no-first-run", "--use-gl=swiftshader", "--enable-unsafe-swiftshader"])
        try:
            page = browser.new_page()
            page.on("console", lambda message: errors.append(message.text) if message.type == "error" else None)
            page.on("pageerror", lambda error: errors.append(str(error)))
            page.goto(path.as_uri())
            page.wait_for_function("() => { const plots = [...document.querySelectorAll('.js-plotly-plot')];"
                                   " return plots.length > 0 && plots.every(p => p._fullLayout &&"
                                   " (!p._fullLayout.scene || p._fullLayout.scene._scene)); }", timeout=60_000)
            views = page.evaluate("() => [...document.querySelectorAll('.js-plotly-plot')].map(p => ({"
                                  "traces: p.data.length, scene: !!p._fullLayout.scene,"
                                  "canvas: [...p.querySelectorAll('canvas')].filter(c => c.width > 0).length}))")
        finally:
            browser.close()
    assert errors == [], errors
    return views


def test_the_route_view_draws_in_a_browser(capsys, tmp_path):
    html = tmp_path / "route.html"
    code, _, _ = run(capsys, "plot", "route", "gmcm2019-1", "--turn-radius", "200", "--route", PAPER_ROUTE,
                     "--html", html)
    assert code == 0
    text = html.read_text()
    assert "too small to see at this scale" in text and "V correction on route" in text
    views = _check_page(html)
    assert len(views) == 1 and views[0]["scene"] and views[0]["canvas"] >= 1 and views[0]["traces"] >= 8


def test_the_campaign_report_draws_in_a_browser(capsys, tmp_path):
    code, _, err = run(capsys, "campaign", "run", "--instance", "gmcm2019-2", "--algorithm", "ga,gavns", "--seeds",
                       "2", "--generations", "3", "--population", "10", "--pool-size", "10", "--workers", "1",
                       "--out", tmp_path / "runs")
    assert code == 0, err
    assert run(capsys, "campaign", "report", tmp_path / "runs")[0] == 0
    views = _check_page(tmp_path / "runs" / "report.html")
    assert views and all(view["canvas"] >= 1 for view in views if view["scene"])


def test_no_output_is_written_outside_the_named_files(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    run(capsys, "solve", "gmcm2019-1", "--json", "r.json")
    run(capsys, "plot", "route", "gmcm2019-1", "--route", PAPER_ROUTE, "--html", "v.html")
    assert sorted(os.listdir(tmp_path)) == ["r.json", "v.html"]  # --html alone writes no route.png


def test_compare_sets_the_paper_beside_ours(capsys, tmp_path):
    code, out, _ = run(capsys, "compare", "gmcm2019-1", "--seeds", "2", "--generations", "20", "--workers", "1",
                       "--out", tmp_path / "ds1")
    assert code == 0 and "the paper's numbers beside ours" in out and "105,254.10" in out and "105,059.90" in out
    assert "evaluates to 104,835.46 m, not the 105,254.1 m printed" in out
    summary = json.loads((tmp_path / "ds1" / "summary.json").read_text())
    assert [row["algorithm"] for row in summary["paper"]["rows"]] == ["ga", "gavns"]
    assert "104,835.46" in (tmp_path / "ds1" / "summary.md").read_text()
    code, out, _ = run(capsys, "compare", "gmcm2019-1", "--turn-radius", "200", "--seeds", "1", "--generations", "5",
                       "--workers", "1", "--out", tmp_path / "turns")
    assert code == 0 and "the paper's numbers" not in out  # the paper's runs fly straight legs


def test_a_no_route_message_is_printed_whole(capsys):
    # The reason holds ": " itself ("closest to B: point 18, 3,214 m"); the console prints it
    # whole, as the JSON holds it.
    code, out, _ = run(capsys, "solve", "gmcm2019-1", "--turn-radius", "1e6")
    line = next(text for text in out.splitlines() if text.startswith("no feasible route"))
    assert code == 1 and line.startswith("no feasible route in the turn-aware model (R 1e+06 m); ")
    assert "closest to B: point" in line
    code, out, _ = run(capsys, "solve", "gmcm2019-1", "--limits", "1,1,1,1,1,0.001")
    line = next(text for text in out.splitlines() if text.startswith("no feasible route"))
    assert line.startswith("no feasible route: B is farther") and "(1 point reachable;" in line

"""Plug-in solvers: the example package installed into the test environment (a target folder
on PYTHONPATH, so nothing outside the test's folder changes) and run by solve, compare and a
campaign; misbehaving plug-ins reported as such; results always re-evaluated by uavplan."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import pytest

from paths import REPOSITORY
from uavplan import load_instance, solve
from uavplan.errors import ConfigError, PluginError
from uavplan.route import evaluate_route

EXAMPLE = REPOSITORY / "examples" / "uavplan-greedy"


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> dict:
    """The example plug-in installed with pip into a fresh folder; the environment to run in."""
    target = tmp_path_factory.mktemp("site")
    # pip builds in the source folder (build/, *.egg-info): build a copy, never the checkout
    source = tmp_path_factory.mktemp("example") / "uavplan-greedy"
    shutil.copytree(EXAMPLE, source, ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
    command = [sys.executable, "-m", "pip", "install", "--no-deps", "--no-cache-dir", "--quiet", "--target",
               str(target)]
    done = subprocess.run(command + ["--no-build-isolation", str(source)], capture_output=True, text=True)
    if done.returncode != 0:  # no setuptools/wheel here: let pip fetch the build backend
        done = subprocess.run(command + [str(source)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-2000:]
    assert (target / "uavplan_greedy").is_dir()
    paths = [str(target), str(REPOSITORY / "tests")]
    return dict(os.environ, PYTHONPATH=os.pathsep.join(paths + [os.environ.get("PYTHONPATH", "")]))


def uavplan(environment, *arguments, cwd=None):
    done = subprocess.run([sys.executable, "-m", "uavplan", *map(str, arguments)], capture_output=True, text=True,
                          env=environment, cwd=cwd, timeout=600)
    return done.returncode, done.stdout, done.stderr


def test_the_installed_plugin_is_listed_and_solves(installed, tmp_path):
    code, out, err = uavplan(installed, "solvers")
    assert code == 0 and "greedy" in out and "plug-in" in out and "restarts, candidates" in out
    code, out, err = uavplan(installed, "solve", "gmcm2019-1", "--algorithm", "greedy", "--seed", "1", "--json", "-")
    assert code == 0, err
    data = json.loads(out)
    evaluation = evaluate_route(load_instance("gmcm2019-1"), data["route"])
    assert data["feasible"] and data["length_m"] == evaluation.length and data["optimal"] is None
    assert data["stats"]["plugin_check"] is None and data["stats"]["claimed_length_m"] == pytest.approx(
        evaluation.length, abs=1e-6)
    again = json.loads(uavplan(installed, "solve", "gmcm2019-1", "--algorithm", "greedy", "--seed", "1",
                               "--json", "-")[1])
    assert again["route"] == data["route"]  # seeded by uavplan
    # on a turn-aware field its straight-leg lengths are caught
    code, out, err = uavplan(installed, "solve", "gmcm2019-1", "--algorithm", "greedy", "--turn-radius", "200")
    assert "checked by uavplan: claimed" in out and "uavplan measures" in out


def test_compare_and_campaign_with_the_plugin(installed, tmp_path):
    code, out, err = uavplan(installed, "compare", "gmcm2019-2", "--algorithm", "ga,greedy", "--seeds", "2",
                             "--generations", "20", "--out", tmp_path / "compare", "-q")
    assert code == 0, err
    summary = json.loads((tmp_path / "compare" / "summary.json").read_text())
    assert "greedy" in json.dumps(summary)
    campaign = tmp_path / "campaign"
    code, out, err = uavplan(installed, "campaign", "run", "--instance", "gmcm2019-2", "--algorithm",
                             "greedy,plugin_fixtures:solve_mislabelled,plugin_fixtures:solve_infeasible,"
                             "plugin_fixtures:solve_not_a_route", "--seeds", "3", "--out", campaign, "--workers", "2",
                             "-q")
    assert code in (0, 1), err
    code, out, err = uavplan(installed, "campaign", "report", campaign, "-q")
    assert code == 0, err
    report = (campaign / "report.md").read_text()
    greedy = next(line for line in report.splitlines() if line.startswith("| gmcm2019-2") and "| greedy |" in line)
    cells = [cell.strip() for cell in greedy.split("|")]
    assert float(cells[9]) >= 0  # gap best % to the exact optimum
    assert "Plug-in results that uavplan's evaluation contradicts" in report
    assert "uavplan measures" in report and "(+100.000 m)" not in report and "(-100.000 m)" in report
    assert "claimed feasible, uavplan finds it infeasible" in report
    assert "not a route of the field" in report
    assert "| gmcm2019-2 | greedy |" not in report.split("contradicts", 1)[1].split("##", 1)[0]


def test_library_solve_checks_a_plugin(monkeypatch):
    monkeypatch.syspath_prepend(str(REPOSITORY / "tests"))
    field = load_instance("gmcm2019-1")
    result = solve(field, algorithm="plugin_fixtures:solve_mislabelled", seed=3)
    assert result.feasible and result.length == pytest.approx(104_835.455597, abs=1e-5)
    assert result.stats["claimed_length_m"] == 105_254.1 and "claimed 105,254.100 m" in result.stats["plugin_check"]
    assert result.optimal is None and result.seed == 3
    bad = solve(field, algorithm="plugin_fixtures:solve_infeasible")
    assert not bad.feasible and "uavplan finds it infeasible" in bad.message
    with pytest.raises(PluginError, match="the plug-in plugin_fixtures:solve_raises raised ZeroDivisionError: "
                                          "the plug-in's own bug at .*plugin_fixtures.py"):
        solve(field, algorithm="plugin_fixtures:solve_raises")
    with pytest.raises(ConfigError, match="cannot load 'plugin_fixtures:nothing_here'"):
        solve(field, algorithm="plugin_fixtures:nothing_here")
    with pytest.raises(ConfigError, match="unknown algorithm 'nonesuch'"):
        solve(field, algorithm="nonesuch")


def test_a_failing_plugin_is_one_line(installed):
    code, out, err = uavplan(installed, "solve", "gmcm2019-1", "--algorithm", "plugin_fixtures:solve_raises")
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and "raised ZeroDivisionError" in lines[0] and "Traceback" not in err


def test_a_false_claim_of_optimality_is_caught_everywhere(monkeypatch, capsys, tmp_path):
    # An honest route (its length as uavplan measures it) wrongly claimed optimal: the claim is
    # kept, checked against the proven optimum, and reported by the API, solve, compare, a
    # campaign's report and check_solver; a true claim passes.
    from commands import run_cli

    from uavplan.testing import check_solver, small_fields

    monkeypatch.syspath_prepend(str(REPOSITORY / "tests"))
    name = "plugin_fixtures:solve_claims_optimal"
    result = solve(load_instance("gmcm2019-1"), algorithm=name)
    assert result.stats["claimed_optimal"] is True and result.optimal is None
    assert result.stats["optimum_m"] == pytest.approx(103_516.886211, abs=1e-5)
    assert result.stats["plugin_check"] == ("claimed optimality, but the proven optimum is 103,516.886 m: its route "
                                            "is 1,344.179 m (1.299%) longer")
    code, out, err = run_cli(capsys, "solve", "gmcm2019-1", "--algorithm", name)
    assert code == 0 and "checked by uavplan: claimed optimality, but the proven optimum is 103,516.886 m" in out
    code, out, err = run_cli(capsys, "compare", "gmcm2019-1", "--algorithm", f"ga,{name}", "--seeds", "2",
                             "--generations", "3", "--out", tmp_path / "compare", "--workers", "1", "-q")
    assert code == 0 and f"uavplan: warning: {name} seed" in err and "claimed optimality, but" in err
    summary = json.loads((tmp_path / "compare" / "summary.json").read_text())
    assert all(run["claimed_optimal"] is True and "claimed optimality" in run["plugin_check"]
               for run in summary["runs"][name])
    assert "## Claims uavplan's check did not confirm" in (tmp_path / "compare" / "summary.md").read_text()
    campaign = tmp_path / "campaign"
    code, _, err = run_cli(capsys, "campaign", "run", "--instance", "gmcm2019-1", "--algorithm", name, "--seeds", "2",
                           "--out", campaign, "--workers", "1", "-q")
    assert code == 0, err
    assert run_cli(capsys, "campaign", "report", campaign, "-q")[0] == 0
    report = (campaign / "report.md").read_text().split("Plug-in results that uavplan's evaluation contradicts")[1]
    assert "claimed optimality, but the proven optimum is 103,516.886 m" in report
    # check_solver: a field whose front has two points makes the claim false (seed 3), and fails
    report = check_solver(name, fields=small_fields(seeds=(3,)))
    assert not report.passed and any("claimed optimality, but the proven optimum" in failure
                                     for failure in report.failures)
    honest = solve(small_fields(seeds=(12,))[0], algorithm=name)  # a one-point front: the claim holds
    assert honest.stats["claimed_optimal"] is True and honest.stats["plugin_check"] is None

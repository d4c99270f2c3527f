"""Every solver setting is reachable from the command line (--set NAME=VALUE), checked like
the flags (one line, did-you-mean), stored with the run, and reaching a plug-in's own settings
through solve, compare and a campaign."""

from __future__ import annotations

import json

import pytest

from commands import run_cli
from paths import REPOSITORY


def test_a_gavns_setting_runs_and_is_stored(tmp_path, capsys):
    out = tmp_path / "r.json"
    code, _, err = run_cli(capsys, "solve", "gmcm2019-1", "--algorithm", "gavns", "--set", "vns_moves=best-block",
                           "--seed", "3", "--generations", "5", "--json", out, "-q")
    data = json.loads(out.read_text())
    assert code == 0 and data["settings"]["vns_moves"] == "best-block" and data["settings"]["generations"] == 5
    code, _, _ = run_cli(capsys, "solve", "gmcm2019-1", "--algorithm", "gavns", "--seed", "3", "--generations", "5",
                         "--json", out, "-q")
    assert json.loads(out.read_text())["settings"]["vns_moves"] == "sampled"  # the default, as stored


@pytest.mark.parametrize("arguments, message", [
    (["--algorithm", "gavns", "--set", "vns_move=best-block"], "did you mean vns_moves?"),
    (["--algorithm", "gavns", "--set", "vns_moves=nope"], "must be one of best-block, sampled"),
    (["--set", "generations"], "--set needs NAME=VALUE"),
    (["--algorithm", "ga", "--generations", "3", "--set", "generations=4"], "generations is given twice"),
    (["--set", "max_labels=0"], "max_labels must be >= 1"),
])
def test_bad_settings_are_one_line(capsys, tmp_path, monkeypatch, arguments, message):
    monkeypatch.chdir(tmp_path)
    code, _, err = run_cli(capsys, "solve", "gmcm2019-1", *arguments, "--json", "r.json")
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1 and list(tmp_path.iterdir()) == []


def test_a_plugin_setting_reaches_it_through_solve_compare_and_a_campaign(capsys, tmp_path, monkeypatch):
    from uavplan.solvers import registry

    monkeypatch.syspath_prepend(str(REPOSITORY / "examples" / "uavplan-greedy" / "src"))
    plugin = "uavplan_greedy:solve_greedy"
    monkeypatch.setattr(registry, "_REGISTRY", dict(registry._REGISTRY))  # its registration ends with the test
    out = tmp_path / "r.json"
    code, _, err = run_cli(capsys, "solve", "gmcm2019-1", "--algorithm", plugin, "--set", "restarts=3",
                           "--set", "candidates=1", "--json", out, "-q")
    assert code in (0, 1), err
    assert json.loads(out.read_text())["settings"] == {"objective": "length", "restarts": 3, "candidates": 1}
    code, _, err = run_cli(capsys, "compare", "gmcm2019-1", "--algorithm", f"ga,{plugin}", "--seeds", "2",
                           "--generations", "2", "--set", "restarts=3", "--workers", "1", "--out", tmp_path / "c", "-q")
    assert code in (0, 1), err
    summary = json.loads((tmp_path / "c" / "summary.json").read_text())
    assert summary["settings"][plugin]["restarts"] == 3 and summary["settings"]["ga"]["generations"] == 2
    plugin_row = next(row for row in summary["summary"] if row["algorithm"] == plugin)
    assert plugin_row["mean_best_generation"] is None  # no history: no generation made up
    figure_legend = (tmp_path / "c" / "summary.md").read_text()
    assert plugin in figure_legend
    code, _, err = run_cli(capsys, "campaign", "run", "--instance", "gmcm2019-1", "--algorithm", plugin, "--seeds", "1",
                           "--set", "restarts=3", "--workers", "1", "--out", tmp_path / "campaign", "-q")
    assert code in (0, 1), err
    from uavplan.experiments.store import Store

    with Store(tmp_path / "campaign", create=False, readonly=True) as store:
        rows = [row for name in store.campaigns() for row in store.runs(name)]
    assert rows and all(json.loads(row.settings)["restarts"] == 3 for row in rows)
    code, _, err = run_cli(capsys, "compare", "gmcm2019-1", "--algorithm", "ga", "--seeds", "2", "--set",
                           "restart=3", "--out", tmp_path / "d")
    assert code == 2 and "none of ga takes a restart setting" in err


def test_a_campaign_names_only_the_algorithms_a_setting_reaches(capsys, tmp_path, monkeypatch):
    from uavplan.solvers import registry

    monkeypatch.syspath_prepend(str(REPOSITORY / "examples" / "uavplan-greedy" / "src"))
    monkeypatch.setattr(registry, "_REGISTRY", dict(registry._REGISTRY))
    campaign = tmp_path / "c.toml"
    campaign.write_text('name = "mixed"\nseeds = 1\n[[instances]]\nfile = "gmcm2019-1"\n[[algorithms]]\nname = "ga"\n'
                        'population = 6\npool_size = 6\n[[algorithms]]\nname = "uavplan_greedy:solve_greedy"\n'
                        'label = "greedy"\nrestarts = 5\n')
    code, _, err = run_cli(capsys, "campaign", "run", campaign, "--generations", "3", "--set", "restarts=7",
                           "--workers", "1", "--out", tmp_path / "out")
    assert code == 0, err
    assert "generations 3 (ga)" in err and "restarts 7 (greedy)" in err
    from uavplan.experiments.store import Store

    with Store(tmp_path / "out", create=False, readonly=True) as store:
        rows = {row.algorithm: json.loads(row.settings) for name in store.campaigns() for row in store.runs(name)}
    assert rows["ga"]["generations"] == 3 and rows["greedy"]["restarts"] == 7 and "generations" not in rows["greedy"]

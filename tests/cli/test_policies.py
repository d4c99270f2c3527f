"""``solve --objective adaptive`` and ``evaluate --policy``: the JSON contract, round trips and
refusals (one line, exit 2, nothing written)."""

from __future__ import annotations

import json

import pytest

from commands import run_cli


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    folder = tmp_path_factory.mktemp("policy")
    path = folder / "policy.json"
    from uavplan.cli import main

    assert main(["solve", "gmcm2019-1", "--objective", "adaptive", "--json", str(path), "-q"]) == 0
    return path


def test_solve_writes_the_policy_and_evaluate_reads_it_back(saved, capsys, tmp_path):
    data = json.loads(saved.read_text())
    assert data["objective"] == "adaptive" and data["revisits"] == "no revisits" and data["optimal"] is True
    assert data["success_probability"] == 1.0 and round(data["expected_length_m"], 2) == 104_019.50
    assert data["route"][0] == 0 and data["route"][-1] == 612 and round(data["length_m"], 2) == 103_516.89
    assert data["compared_with"]["fixed_route_m"] == pytest.approx(104_827.377, abs=1e-3)
    assert data["policy_nodes"] == len(data["policy"]["nodes"]) == 27 and data["policy_branches"] == 20
    out = tmp_path / "again.json"
    code, stdout, _ = run_cli(capsys, "evaluate", "gmcm2019-1", "--policy", saved, "--json", out)
    assert code == 0 and "104,019.50 m" in stdout
    again = json.loads(out.read_text())
    assert again["expected_length_m"] == pytest.approx(data["expected_length_m"], rel=1e-12)
    assert again["policy"] == data["policy"]


def test_the_console_names_the_model(capsys):
    code, stdout, _ = run_cli(capsys, "solve", "gmcm2019-2", "--objective", "adaptive", "--allow-revisits")
    assert code == 0
    assert "revisits allowed" in stdout and "144,136.64 m" in stdout and "proven optimal" in stdout
    assert "best fixed route at that probability: 161,650.41 m" in stdout


def test_a_policy_not_proven_is_exit_1_in_one_line(capsys, tmp_path):
    out = tmp_path / "p.json"
    code, stdout, stderr = run_cli(capsys, "solve", "gmcm2019-2", "--objective", "adaptive", "--max-labels", "100000",
                                   "--json", out)
    assert not out.exists()
    assert code == 1 and "no policy proven: label limit 100,000 reached" in stderr and "--allow-revisits" in stderr
    # The first relaxations (the revisit model, then some with memory) settled inside the limit,
    # and the tree searches from them (stopped at 500,000 states) raised the lower bound.
    assert "the tree search stopped at its limit of 500,000 states" in stderr
    assert ("between 151,795.15 m (a proven lower bound) and 151,986.44 m (an elementary policy built from its "
            "labels)") in stderr
    # one line, besides the first-run notice when this is the first adaptive solve of the run
    lines = [line for line in stderr.splitlines() if not line.startswith("uavplan: first run: compiling")]
    assert len(lines) == 1 and stdout == ""


def _edited(saved, tmp_path, change):
    data = json.loads(saved.read_text())
    change(data["policy"])
    path = tmp_path / "edited.json"
    path.write_text(json.dumps(data))
    return path


def _cycle(policy):
    policy["nodes"][-1]["success"] = 0


def _unknown_point(policy):
    policy["nodes"][1]["point"] = 99_999


def _missing_child(policy):
    policy["nodes"][1]["success"] = 10_000


def _text_point(policy):
    policy["nodes"][2]["point"] = "503"


@pytest.mark.parametrize("change, message", [
    (_cycle, "own descendant"),
    (_unknown_point, "not in the field"),
    (_missing_child, "not in the table"),
    (_text_point, "not an integer"),
])
def test_broken_policy_files_are_one_line(saved, capsys, tmp_path, change, message):
    path = _edited(saved, tmp_path, change)
    out = tmp_path / "out.json"
    code, stdout, stderr = run_cli(capsys, "evaluate", "gmcm2019-1", "--policy", path, "--json", out)
    assert code == 2 and message in stderr and len(stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_a_policy_from_another_field_fails_its_checks_in_the_open(saved, capsys):
    # Dataset 1's policy on dataset 2: ids beyond dataset 2's points are refused in one line.
    code, _, stderr = run_cli(capsys, "evaluate", "gmcm2019-2", "--policy", saved)
    assert code == 2 and "not in the field" in stderr


@pytest.mark.parametrize("arguments, message", [
    (["--turn-radius", "200", "--allow-revisits"], "drop --allow-revisits"),
    (["--algorithm", "gavns"], "solved exactly"),
    (["--export", "m.plan", "--origin", "30,114"], "a policy is a tree"),
    (["--xlsx", "t.xlsx"], "a policy is a tree"),
    (["--max-labels", "0"], "positive integer"),
    (["--max-labels", "many"], "positive integer"),
    (["--max-labels", "50000001"], "at most 50,000,000"),
])
def test_solve_policy_refusals(capsys, tmp_path, monkeypatch, arguments, message):
    monkeypatch.chdir(tmp_path)
    code, _, stderr = run_cli(capsys, "solve", "gmcm2019-1", "--objective", "adaptive", *arguments)
    assert code == 2 and message in stderr and len(stderr.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("option", [["--allow-revisits"], ["--max-labels", "1000"]])
def test_policy_options_need_the_adaptive_policy(capsys, option):
    code, _, stderr = run_cli(capsys, "solve", "gmcm2019-1", *option)
    assert code == 2 and "--objective adaptive" in stderr


def test_evaluate_takes_one_kind_of_input(saved, capsys):
    code, _, stderr = run_cli(capsys, "evaluate", "gmcm2019-1", "--policy", saved, "--route", "0,503,612")
    assert code == 2 and "one of" in stderr


def test_a_fixed_route_file_is_not_a_policy(capsys, tmp_path):
    route = tmp_path / "route.json"
    assert run_cli(capsys, "solve", "gmcm2019-1", "--json", route, "-q")[0] == 0
    code, _, stderr = run_cli(capsys, "evaluate", "gmcm2019-1", "--policy", route)
    assert code == 2 and "not a policy" in stderr


def test_policy_as_a_choice_of_solve_is_deprecated_for_the_adaptive_objective(capsys, tmp_path):
    # --policy names a policy file (evaluate); solve's --policy adaptive is the objective's old spelling.
    old, new = tmp_path / "old.json", tmp_path / "new.json"
    code, _, stderr = run_cli(capsys, "solve", "gmcm2019-1", "--policy", "adaptive", "--json", str(old))
    assert code == 0
    assert "uavplan: note: solve --policy adaptive is deprecated and will be removed in uavplan 0.3; use " \
           "--objective adaptive" in stderr
    code, _, stderr = run_cli(capsys, "solve", "gmcm2019-1", "--objective", "adaptive", "--json", str(new))
    assert code == 0 and "deprecated" not in stderr
    drop = ("seconds",)
    same = [{key: value for key, value in json.loads(path.read_text()).items() if key not in drop} for path in (old, new)]
    assert same[0] == same[1]
    code, _, stderr = run_cli(capsys, "solve", "gmcm2019-1", "--objective", "adaptive", "--algorithm", "gavns")
    assert code == 2 and "--objective adaptive is solved exactly; --algorithm gavns does not apply" in stderr
    code, _, stderr = run_cli(capsys, "solve", "gmcm2019-1", "--policy", "adaptive", "--objective", "robust")
    assert code == 2 and "its own objective" in stderr.splitlines()[-1]


def test_the_policy_for_an_aircraft_is_planned_with_its_turns_and_limits(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, _ = run_cli(capsys, "solve", "gmcm2019-1", "--objective", "adaptive", "--aircraft", "motorglider",
                           "--json", "policy.json")
    assert code == 0 and "proven optimal" in out and "turn-aware, R = 325 m, level turns" in out
    data = json.loads((tmp_path / "policy.json").read_text())
    assert data["flight_model"]["turn_radius_m"] == 325 and data["optimal"]
    assert data["expected_length_m"] == pytest.approx(105_005.93, abs=0.01)
    code, out, _ = run_cli(capsys, "evaluate", "gmcm2019-1", "--policy", "policy.json", "--aircraft", "motorglider")
    assert code == 0 and "105,005.93 m" in out

"""A policy flown one continuation at a time from the command line: export --outcomes writes
the mission to fly now, evaluate re-checks it from where it starts, and bad input is one line."""

from __future__ import annotations

import json

import pytest

from commands import run_cli
from hostile import refused, snapshot

ORIGIN = ["--origin", "30.5,114.3,50"]


@pytest.fixture(scope="module")
def policies(tmp_path_factory):
    """A folder where each dataset's adaptive policy is solved once (by :func:`_solve`)."""
    return tmp_path_factory.mktemp("policies")


def _solve(capsys, folder, name):
    path = folder / f"{name}.json"
    if not path.exists():
        assert run_cli(capsys, "solve", name, "--objective", "adaptive", "--json", path, "-q")[0] == 0
    return path


def _first_unreliable(policy_file):
    data = json.loads(policy_file.read_text())
    from uavplan import load_instance

    field = load_instance(data["preset"])
    return next(point for point in data["route"][1:-1] if field.unreliable[field.index_of(point)])


def test_dataset_2_first_failure_continuation_is_feasible_when_re_checked(policies, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    policy = _solve(capsys, policies, "gmcm2019-2")
    first = _first_unreliable(policy)
    code, out, err = run_cli(capsys, "export", policy, *ORIGIN, "--outcomes", f"{first}=fail", "--out", "next.plan")
    assert code == 0 and f"the continuation after the failed correction at {first}" in err
    code, out, err = run_cli(capsys, "evaluate", "gmcm2019-2", "--route-file", "next.plan", "--json", "-")
    assert code == 0, err
    data = json.loads(out)
    assert data["feasible"] and data["route"][0] == first and data["route"][-1] == 326
    entry = data["continuation"]
    assert entry["starts_after"] == first and entry["takeover_distance_m"] > 0
    assert entry["takeover_distance_m"] == pytest.approx(entry["extra_length_margin_m"] / 2)
    code, out, _ = run_cli(capsys, "evaluate", "gmcm2019-2", "--route-file", "next.plan")
    assert code == 0 and f"take over within {entry['takeover_distance_m']:,.1f} m past point {first}" in out


def test_the_same_continuation_from_waypoints_needs_its_start_given(policies, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    policy = _solve(capsys, policies, "gmcm2019-1")
    assert run_cli(capsys, "export", policy, *ORIGIN, "--outcomes", "503=fail", "--out", "next.plan",
                   "--out", "next.waypoints", "-q")[0] == 0
    plan = json.loads((tmp_path / "next.plan").read_text())["uavplan"]["continuation"]
    refused(capsys, tmp_path, "evaluate", "gmcm2019-1", "--route-file", "next.waypoints",
            message="a continuation? give --start-after ID --start-errors V,H")
    errors = ",".join(repr(value) for value in plan["start_errors"])
    code, out, _ = run_cli(capsys, "evaluate", "gmcm2019-1", "--route-file", "next.waypoints", "--start-after", "503",
                           "--start-errors", errors, "--json", "-")
    from_plan = run_cli(capsys, "evaluate", "gmcm2019-1", "--route-file", "next.plan", "--json", "-")[1]
    assert code == 0
    assert json.loads(out)["length_m"] == json.loads(from_plan)["length_m"]
    assert json.loads(out)["continuation"] == json.loads(from_plan)["continuation"]


def test_a_policy_that_gives_up_writes_nothing(policies, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    data = json.loads(_solve(capsys, policies, "gmcm2019-1").read_text())
    failing = next(node for node in data["policy"]["nodes"] if node["point"] == 503 and node["failure"] is not None)
    failing["failure"] = None
    (tmp_path / "gives-up.json").write_text(json.dumps(data))
    before = snapshot(tmp_path)
    code, out, err = run_cli(capsys, "export", "gives-up.json", *ORIGIN, "--outcomes", "503=fail", "--out", "n.plan")
    assert code == 1 and "the policy gives up" in err and "Nothing written" in err
    assert snapshot(tmp_path) == before


def test_hostile_outcomes_are_one_line_and_write_nothing(policies, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    policy = _solve(capsys, policies, "gmcm2019-1")
    (tmp_path / "policy.json").write_bytes(policy.read_bytes())
    (tmp_path / "route.json").write_text(json.dumps({"nodes": [{"node": 0, "point": 0}], "root": 7}))
    (tmp_path / "not-json.json").write_text("{")
    export = ["export", "policy.json", *ORIGIN, "--out", "n.plan", "--outcomes"]
    refused(capsys, tmp_path, *export, "999=fail", message="point 999 is not ahead on the nominal mission")
    refused(capsys, tmp_path, *export, "503=fail,503=ok", message="point 503 is not ahead on the continuation after 503")
    refused(capsys, tmp_path, *export, "503=maybe", message="'503=maybe' is not ID=ok or ID=fail")
    refused(capsys, tmp_path, *export, "=fail", message="is not ID=ok or ID=fail")
    refused(capsys, tmp_path, *export, "x=fail", message="is not ID=ok or ID=fail")
    refused(capsys, tmp_path, *export, "503=fail,,200=fail", message="'' is not ID=ok or ID=fail")
    refused(capsys, tmp_path, *export, "612=ok", message="B makes no correction")
    refused(capsys, tmp_path, "export", "route.json", *ORIGIN, "--out", "n.plan", "--outcomes", "503=fail",
            message="route.json")
    refused(capsys, tmp_path, "export", "not-json.json", *ORIGIN, "--out", "n.plan", "--outcomes", "503=fail",
            message="not-json.json")
    refused(capsys, tmp_path, "export", "policy.json", *ORIGIN, "--out", "folder", "--outcomes", "503=fail",
            message="unknown mission type")
    refused(capsys, tmp_path, "export", "policy.json", *ORIGIN, "--out", "-", "--outcomes", "503=fail",
            message="--out needs a file path")
    refused(capsys, tmp_path, "export", "policy.json", *ORIGIN, "--out", "policy.json.plan", "--out", "policy.json",
            "--outcomes", "503=fail", message="policy.json")
    refused(capsys, tmp_path, "export", "policy.json", "--out", "n.plan", "--outcomes", "503=fail",
            message="needs the field's place on the Earth")


def test_hostile_continuation_starts_are_one_line(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    route = ["evaluate", "gmcm2019-1", "--route", "503,294,91,607,540,250,340,277,612"]
    refused(capsys, tmp_path, *route, "--start-after", "503", message="give --start-after ID and --start-errors V,H")
    refused(capsys, tmp_path, *route, "--start-errors", "1,2", message="give --start-after ID and --start-errors")
    for bad in ("1", "a,b", "-1,2", "nan,1", "1,2,3", "inf,0"):
        refused(capsys, tmp_path, *route, "--start-after", "503", "--start-errors", bad, message="--start-errors")
    refused(capsys, tmp_path, *route, "--start-after", "503", "--start-errors", "1,2", "--export", "m.plan",
            *ORIGIN, message="a continuation is written by export POLICY.json --outcomes")
    refused(capsys, tmp_path, *route, message="a continuation? give --start-after ID --start-errors V,H")
    from uavplan import load_instance
    from uavplan.formats.contingency import continuation_mission
    from uavplan.formats.missions import mission_text
    from uavplan.geodesy import Origin
    from uavplan.policy import policy_of_route

    field = load_instance("gmcm2019-1").with_options(origin=Origin(30.5, 114.3, 50.0))
    policy = policy_of_route(field, [0, 503, 200, 80, 237, 170, 278, 369, 214, 397, 612])
    plan = json.loads(mission_text(continuation_mission(field, policy, [(200, False)])[1], ".plan"))
    plan["uavplan"]["continuation"]["start_errors"] = "x"
    (tmp_path / "bad.plan").write_text(json.dumps(plan))
    refused(capsys, tmp_path, "evaluate", "gmcm2019-1", "--route-file", "bad.plan",
            message="its uavplan 'continuation' entry is not a failed point, two start errors and a heading")


def test_no_outcome_yet_is_the_nominal_mission(policies, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    policy = _solve(capsys, policies, "gmcm2019-1")
    code, _, err = run_cli(capsys, "export", policy, *ORIGIN, "--outcomes", "", "--out", "nominal.plan")
    assert code == 0 and "the nominal mission (no correction failed)" in err
    assert run_cli(capsys, "export", policy, *ORIGIN, "--out", "all", "-q")[0] == 0
    assert (tmp_path / "nominal.plan").read_text() == (tmp_path / "all" / "nominal.plan").read_text()


def test_a_turn_aware_continuation_is_re_checked_with_the_heading_it_starts_with(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    glider = ["--aircraft", "motorglider"]
    assert run_cli(capsys, "solve", "gmcm2019-1", "--objective", "adaptive", *glider, "--json", "policy.json",
                   "-q")[0] == 0
    first = _first_unreliable(tmp_path / "policy.json")
    assert run_cli(capsys, "export", "policy.json", *ORIGIN, "--outcomes", f"{first}=fail", "--out", "next.plan",
                   "-q")[0] == 0
    written = json.loads((tmp_path / "next.plan").read_text())["uavplan"]
    assert written["continuation"]["start_heading"] is not None
    code, out, _ = run_cli(capsys, "evaluate", "gmcm2019-1", *glider, "--route-file", "next.plan", "--json", "-")
    assert code == 0
    assert json.loads(out)["length_m"] == pytest.approx(written["planned_length_m"], rel=1e-12)

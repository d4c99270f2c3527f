"""An adaptive policy exported as contingency missions: every branch of the policy flown
through the files (the nominal mission, then the continuation the manifest names after each
failed correction) is the policy's own and feasible, and the manifest's probabilities sum to
the policy's arrival probability."""

from __future__ import annotations

import json
import math

import pytest

from commands import run_cli
from hostile import refused
from uavplan import load_instance, solve
from uavplan.formats.autopilots import MissionOptions
from uavplan.formats.contingency import continuation_mission, contingency_plan, parse_outcomes
from uavplan.formats.missions import mission_text, read_mission_continuation, read_mission_route
from uavplan.geodesy import Origin
from uavplan.policy import evaluate_policy
from uavplan.route import evaluate_route

ORIGIN = Origin(30.5, 114.3, 50.0)


@pytest.fixture(scope="module")
def policy1():
    field = load_instance("gmcm2019-1").with_options(origin=ORIGIN)
    return field, solve(field, "adaptive").root


def test_every_branch_flown_through_the_files_is_the_policys_and_feasible(policy1):
    import numpy as np

    from uavplan.instance import KIND_B, KIND_H, KIND_V, arrival_passes

    field, root = policy1
    plan = contingency_plan(field, root, MissionOptions(autopilot="px4"))
    by_name = {item.name: item for item in plan}
    after = {(item.parent, item.failed_point): item for item in plan if item.parent is not None}
    probability = evaluate_policy(field, root).probability
    assert math.isclose(math.fsum(item.arrive for item in plan), probability, rel_tol=1e-12)
    p, residual, lim = field.p_success, field.fail_residual, field.limits.as_tuple()

    def corrected(kind, errors, failed):
        v, h = errors
        if kind == KIND_V:
            return (min(v, residual), h) if failed else (0.0, h)
        if kind == KIND_H:
            return (v, min(h, residual)) if failed else (v, 0.0)
        return errors

    def flown(node, child, errors):
        leg = float(np.linalg.norm(field.coordinates[field.index_of(child.point)]
                                   - field.coordinates[field.index_of(node.point)]))
        return (errors[0] + leg * lim[5], errors[1] + leg * lim[5])

    arrived, branches = 0.0, 0
    # Every outcome of the policy, flown through the files: (node, file, its position there,
    # probability so far, errors on arrival at the node).
    stack = [(root, by_name["nominal"], 0, 1.0, (0.0, 0.0))]
    while stack:
        node, mission, position, mass, errors = stack.pop()
        row = field.index_of(node.point)
        kind = int(field.kinds[row])
        assert mission.route[position] == node.point  # the file flies the policy's next point
        assert kind == 0 or arrival_passes(kind, errors[0], errors[1], lim)  # every check of every branch passes
        if kind == KIND_B:
            arrived, branches = arrived + mass, branches + 1
            continue
        unreliable = bool(field.unreliable[row])
        success = corrected(kind, errors, False)
        stack.append((node.success, mission, position + 1, mass * (p if unreliable else 1.0),
                      flown(node, node.success, success)))
        if unreliable and node.failure is not None:
            follow = after[(mission.name, node.point)]  # the file the manifest names for this failure
            failure = corrected(kind, errors, True)
            assert follow.route[0] == node.point and np.allclose(follow.start_errors, failure, atol=1e-9)
            stack.append((node.failure, follow, 1, mass * (1 - p), flown(node, node.failure, failure)))
    assert branches >= len(plan) and math.isclose(arrived, probability, rel_tol=1e-12)
    for item in plan:  # each file feasible from the errors it starts with, and within PX4's limits
        start = None if item.parent is None else item.start_errors
        assert evaluate_route(field, item.route, probability=False, start=start).feasible
        assert item.mission.evaluation.feasible and len(item.mission.items()) <= 500


def test_the_cli_writes_the_folder_and_its_manifest(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert run_cli(capsys, "solve", "gmcm2019-1", "--objective", "adaptive", "--json", "policy.json", "-q")[0] == 0
    code, out, err = run_cli(capsys, "export", "policy.json", "--origin", "30.5,114.3,50", "--out", "missions",
                             "--autopilot", "ardupilot", "--at-b", "land")
    assert code == 0 and "every outcome that arrives" in out and "wrote missions" in err
    manifest = json.loads((tmp_path / "missions" / "manifest.json").read_text())
    files = {entry["file"] for entry in manifest["missions"]}
    assert files == {path.name for path in (tmp_path / "missions").glob("*.plan")}
    assert math.isclose(manifest["arrival_probability"], manifest["policy_arrival_probability"], rel_tol=1e-12)
    assert (tmp_path / "missions" / "manifest.txt").read_text().splitlines()[0].startswith("file")
    field = load_instance("gmcm2019-1").with_options(origin=ORIGIN)
    nominal = next(entry for entry in manifest["missions"] if entry["after"] is None)
    assert read_mission_route(tmp_path / "missions" / "nominal.plan", field)[0] == nominal["route"]
    plan = json.loads((tmp_path / "missions" / manifest["missions"][1]["file"]).read_text())
    commands = [item["command"] for item in plan["mission"]["items"]]
    # a continuation: airborne (the speed item first, no take-off), and its landing sequence after B
    assert commands[:2] == [178, 16] and 22 not in commands and commands[-1] == 21 and 189 in commands


def test_hostile_policy_exports_are_one_line(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert run_cli(capsys, "solve", "gmcm2019-1", "--objective", "adaptive", "--json", "policy.json", "-q")[0] == 0
    data = json.loads((tmp_path / "policy.json").read_text())
    data["policy"] = {"nodes": "nope"}
    (tmp_path / "broken.json").write_text(json.dumps(data))
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "keep.txt").write_text("mine")
    origin = ["--origin", "30.5,114.3,50"]
    refused(capsys, tmp_path, "export", "broken.json", *origin, "--out", "m", message="broken.json")
    refused(capsys, tmp_path, "export", "policy.json", *origin, "--out", "full",
            message="holds files already")
    refused(capsys, tmp_path, "export", "policy.json", *origin, "--out", "m.plan",
            message="an adaptive policy is a set of missions")
    refused(capsys, tmp_path, "export", "policy.json", "--out", "m", message="needs the field's place on the Earth")
    refused(capsys, tmp_path, "export", "policy.json", *origin, "--out", "m", "--autopilot", "dji",
            message="--autopilot dji")


@pytest.mark.parametrize("autopilot", ["generic", "px4"])
def test_one_continuation_on_demand_is_the_folders_file_for_its_branch(policy1, autopilot):
    # Every file of the folder, asked for by its outcomes, comes out byte for byte; with every
    # success passed on the way named too, the same.
    field, root = policy1
    options = MissionOptions(autopilot=autopilot, at_b="land" if autopilot == "px4" else "loiter")
    plan = contingency_plan(field, root, options)
    by_name = {item.name: item for item in plan}
    for item in plan:
        outcomes = parse_outcomes(item.outcomes) if item.outcomes else []
        branch, mission = continuation_mission(field, root, outcomes, options)
        assert branch.route == item.route and branch.start_errors == pytest.approx(item.start_errors, abs=1e-12)
        for suffix in (".plan", ".waypoints", ".geojson"):
            assert mission_text(mission, suffix) == mission_text(item.mission, suffix)
        if item.parent is not None:
            parent = by_name[item.parent]
            passed = parent.route[1 if parent.parent is not None else 0:parent.route.index(item.failed_point)]
            named = [(point, True) for point in passed if field.unreliable[field.index_of(point)]]
            earlier = parse_outcomes(parent.outcomes) if parent.outcomes else []
            _, again = continuation_mission(field, root, earlier + named + outcomes[-1:], options)
            assert mission_text(again, ".plan") == mission_text(item.mission, ".plan")


def test_a_continuation_starts_past_its_failed_point(policy1, tmp_path):
    field, root = policy1
    branch, mission = continuation_mission(field, root, [(503, False)], MissionOptions(autopilot="px4"))
    path = tmp_path / "next.plan"
    path.write_text(mission_text(mission, ".plan"))
    plan = json.loads(path.read_text())
    waypoints = [item["uavplan"] for item in plan["mission"]["items"] if item["command"] == 16]
    assert waypoints[0].get("id") == branch.route[1] != 503  # not back to the failed point
    assert all(item["command"] != 22 for item in plan["mission"]["items"])  # in the air: no take-off
    assert read_mission_continuation(path) == (503, pytest.approx(branch.start_errors), None)
    assert read_mission_route(path, field)[0] == list(branch.route[1:])
    entry = plan["uavplan"]["continuation"]
    assert entry["outcomes"] == "503=fail" and entry["first_waypoint"] == branch.route[1]
    assert any("airborne past point 503, whose correction failed" in line for line in plan["uavplan"]["changes"])


@pytest.fixture(scope="module")
def glider_policy():
    """Dataset 1's policy for the motorglider: its turns, climb limits and tracking margin."""
    from uavplan.aircraft import aircraft

    glider = aircraft("motorglider")
    field = load_instance("gmcm2019-1").with_options(
        origin=ORIGIN, turn_radius=glider.turn_radius_m, max_climb=glider.max_climb_deg,
        max_descent=glider.max_descent_deg, tracking_margin=glider.tracking_margin_m)
    return field, solve(field, "adaptive").root


def test_turn_aware_continuations_leave_with_the_heading_their_point_was_passed_with(glider_policy, tmp_path):
    # Each file of the folder is the on-demand one; each flies on from its failed point with the
    # heading the policy's branch passed it with, so its planned length is the branch's.
    from uavplan.flight import fly_leg

    field, root = glider_policy
    options = MissionOptions(autopilot="px4", at_b="land")
    plan = contingency_plan(field, root, options)
    assert len(plan) > 5
    for item in plan:
        outcomes = parse_outcomes(item.outcomes) if item.outcomes else []
        branch, mission = continuation_mission(field, root, outcomes, options)
        assert mission_text(mission, ".plan") == mission_text(item.mission, ".plan")
        if item.parent is None:
            continue
        assert mission.start_heading == pytest.approx(branch.start_heading, abs=1e-15)
        first_leg, _ = fly_leg(field, field.index_of(item.route[0]), field.index_of(item.route[1]),
                               branch.start_heading)
        assert mission.evaluation.rows[1].leg_length == pytest.approx(first_leg, rel=1e-12)
        path = tmp_path / f"{item.name}.plan"
        path.write_text(mission_text(mission, ".plan"))
        point, errors, heading = read_mission_continuation(path)
        assert point == item.failed_point and heading == pytest.approx(branch.start_heading, abs=1e-15)


def test_a_policy_folder_that_cannot_be_written_whole_is_not_written_at_all(tmp_path, capsys, monkeypatch):
    # A file size limit stops the export at its manifest (every mission file fits): no folder,
    # no mission file, no staging folder left; and a dangling link is named as one.
    import os
    import resource
    import subprocess
    import sys

    monkeypatch.chdir(tmp_path)
    assert run_cli(capsys, "solve", "gmcm2019-1", "--objective", "adaptive", "--json", "policy.json", "-q")[0] == 0
    sizes = []
    assert run_cli(capsys, "export", "policy.json", "--origin", "30.5,114.3,50", "--out", "whole", "-q")[0] == 0
    sizes = {path.name: path.stat().st_size for path in (tmp_path / "whole").iterdir()}
    limit = max(size for name, size in sizes.items() if name.endswith(".plan")) + 1
    assert sizes["manifest.json"] > limit  # the limit stops the export at its manifest

    def small_files():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    before = sorted(os.listdir(tmp_path))
    process = subprocess.run([sys.executable, "-m", "uavplan", "export", "policy.json", "--origin", "30.5,114.3,50",
                              "--out", "d"], cwd=tmp_path, preexec_fn=small_files, capture_output=True, text=True)
    assert process.returncode == 2 and process.stderr.count("\n") == 1, process.stderr
    assert "cannot write d/manifest.json (File too large); nothing was written" in process.stderr
    assert sorted(os.listdir(tmp_path)) == before  # no d/, no .d.* staging folder
    (tmp_path / "dangling").symlink_to(tmp_path / "nowhere" / "at" / "all")
    refused(capsys, tmp_path, "export", "policy.json", "--origin", "30.5,114.3,50", "--out", "dangling",
            message="--out dangling: a link to a missing path")


def test_a_policy_folder_may_be_an_empty_folder_or_a_link_to_one(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert run_cli(capsys, "solve", "gmcm2019-1", "--objective", "adaptive", "--json", "policy.json", "-q")[0] == 0
    (tmp_path / "empty").mkdir()
    (tmp_path / "link").symlink_to(tmp_path / "empty")
    assert run_cli(capsys, "export", "policy.json", "--origin", "30.5,114.3,50", "--out", "link", "-q")[0] == 0
    assert (tmp_path / "link").is_symlink() and (tmp_path / "empty" / "manifest.json").is_file()

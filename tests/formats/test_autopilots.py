"""Complete missions for an autopilot: home, takeoff or airborne start, the action at B, the
acceptance radius, long legs split along the same line (--max-leg), each profile's limits
checked (and refused in one line naming the limit), and the fixed-wing shape of the px4 and
ardupilot profiles (take-off, climb-out, speed item, landing sequence)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from commands import run_cli
from hostile import refused
from uavplan import load_instance, solve
from uavplan.errors import InstanceError
from uavplan.formats.autopilots import AUTOPILOTS, MissionOptions
from uavplan.formats.missions import build_mission, mission_text, read_mission_route, write_mission
from uavplan.geodesy import Origin
from uavplan.instance import KIND_A, KIND_B, KIND_H, KIND_V, Instance, preset
from uavplan.route import evaluate_route

ORIGIN = Origin(30.5, 114.3, 50.0)


@pytest.fixture(scope="module")
def turning1():
    field = load_instance("gmcm2019-1").with_options(turn_radius=200.0, origin=ORIGIN)
    return field, list(solve(field).route)


def _earth_legs(mission, in_3d):
    import pymap3d

    lat, lon, h = mission.latitude, mission.longitude, mission.height
    e, n, u = pymap3d.geodetic2enu(lat[1:], lon[1:], h[1:], lat[:-1], lon[:-1], h[:-1])
    return np.sqrt(np.asarray(e) ** 2 + np.asarray(n) ** 2 + (np.asarray(u) ** 2 if in_3d else 0))


@pytest.mark.parametrize("autopilot", ["px4", "ardupilot", "generic"])
def test_dataset_1_at_r200_meets_each_profile_and_reads_back_to_the_millimetre(tmp_path, turning1, autopilot, capsys):
    field, route = turning1
    profile = AUTOPILOTS[autopilot]
    mission = build_mission(field, route, options=MissionOptions(autopilot=autopilot))
    legs = _earth_legs(mission, profile.legs_in_3d)
    if profile.max_leg is not None:
        assert legs.max() <= profile.max_leg and any(point.role == "split" for point in mission.points)
    if profile.max_items is not None:
        assert len(mission.items()) <= profile.max_items
    # The splits lie on the planned legs: the waypoints' path is the plan's (arcs as chords).
    assert abs(mission.path_length - mission.planned_length) <= mission.arc_tolerance
    items = mission.items()
    first, b_point = mission.span
    assert mission.points[first].local == tuple(field.coordinates[field.a_index])
    if profile.fixed_wing:
        # a take-off near home, the speed item, the climb-out and route, and a landing sequence after B
        assert items[0] == (22, 0) and mission.points[0].role == "takeoff" and items[1] == (178, None)
        assert (189, b_point) in items and items[-1] == (21, len(mission.points) - 1)
        assert mission.points[-1].role == "touchdown"
    else:
        # it starts at A's position, ends with the action at B, and flies through every waypoint
        assert items[0] == (22, 0) and items[1] == (16, 0) and items[-1] == (17, len(mission.points) - 1)
    for suffix in (".plan", ".waypoints"):
        path = tmp_path / f"mission{suffix}"
        write_mission(path, mission)
        read, _ = read_mission_route(path, field)
        assert read == route
        code, out, _ = run_cli(capsys, "evaluate", "gmcm2019-1", "--turn-radius", "200", "--origin",
                               "30.5,114.3,50", "--route-file", str(path), "--json", "-", "-q")
        evaluated = json.loads(out)
        planned = evaluate_route(field, route)
        assert code == 0 and evaluated["feasible"] is planned.feasible is True
        assert abs(evaluated["length_m"] - planned.length) < 1e-3


def test_px4_missions_of_older_firmware_split_at_max_leg_and_load_in_pymavlink(tmp_path, turning1):
    from pymavlink import mavwp

    field, route = turning1
    current = build_mission(field, route, options=MissionOptions(autopilot="px4", at_b="land"))
    assert not any(point.role == "split" for point in current.points)  # PX4 1.14 removed MIS_DIST_WPS
    mission = build_mission(field, route, options=MissionOptions(autopilot="px4", at_b="land", max_leg=900.0))
    assert _earth_legs(mission, False).max() <= 900.0 and any(point.role == "split" for point in mission.points)
    path = tmp_path / "px4.waypoints"
    write_mission(path, mission)
    loader = mavwp.MAVWPLoader()
    assert loader.load(str(path)) == len(mission.items()) + 1
    commands = [loader.wp(number).command for number in range(1, loader.count())]
    assert commands[:2] == [22, 178] and commands[-1] == 21 and set(commands[2:-1]) == {16, 189}
    land = loader.wp(loader.count() - 1)
    assert land.z == 0.0  # on the ground: 0 m above home
    assert all(math.isnan(loader.wp(number).param4) for number in range(1, loader.count())
               if loader.wp(number).command in (16, 22, 21))  # yaw: NaN, the autopilot's, as in the .plan


def test_splitting_a_straight_leg_keeps_its_line_length_and_errors():
    field = load_instance("gmcm2019-1").with_options(origin=ORIGIN)
    route = list(solve(field).route)
    plain = build_mission(field, route)
    split = build_mission(field, route, options=MissionOptions(autopilot="px4", max_leg=900.0, start="airborne",
                                                               at_b="loiter"))
    assert len(split.points) > len(plain.points)
    assert abs(split.path_length - plain.path_length) < 1e-6 and abs(split.earth_length - plain.earth_length) < 1e-3
    local = np.array([point.local for point in split.points])
    fields = [number for number, point in enumerate(split.points) if point.point_id is not None]
    for start, end in zip(fields, fields[1:]):
        chord = local[end] - local[start]
        for inner in range(start + 1, end):  # every split point on the chord, in order
            offset = local[inner] - local[start]
            along = float(np.dot(offset, chord) / np.dot(chord, chord))
            assert 0 < along < 1 and np.linalg.norm(offset - along * chord) < 1e-6
    assert [point.point_id for point in split.points if point.point_id is not None] == route


def test_dji_refuses_dataset_1_in_one_line_naming_its_limit(tmp_path, capsys):
    line = refused(capsys, tmp_path, "solve", "gmcm2019-1", "--origin", "30.5,114.3,50", "--export", "d.plan",
                   "--json", "r.json", "--autopilot", "dji", message="60 km per DJI waypoint mission")
    assert "from home and back" in line  # and nothing written: neither the mission nor the JSON


def _small_flat_field():
    # 6 km from A to B at 100-300 m: a field DJI's waypoint missions can fly.
    coordinates = np.array([[0, 0, 100], [1500, 100, 150], [3000, -100, 200], [4500, 50, 250], [6000, 0, 300]], float)
    kinds = [KIND_A, KIND_V, KIND_H, KIND_V, KIND_B]
    return Instance(coordinates, kinds, [0] * 5, np.arange(5), preset("gmcm2019-1"), name="flat", origin=ORIGIN)


def test_dji_missions_split_legs_at_2000_m_and_carry_no_takeoff_or_end_items():
    field = _small_flat_field()
    route = [0, 1, 2, 3, 4]
    assert evaluate_route(field, route).feasible
    mission = build_mission(field, route, options=MissionOptions(autopilot="dji", at_b="rtl"))
    assert [command for command, _ in mission.items()] == [16] * len(mission.points)
    assert len(mission.points) == 5 and _earth_legs(mission, True).max() <= 2000  # 1.5 km legs: none split
    long = build_mission(field, [0, 2, 4], options=MissionOptions(autopilot="dji"))
    assert [point.role for point in long.points] == ["A", "split", "correction", "split", "B"]
    assert any("finish action" in change for change in long.changes)
    plan = json.loads(mission_text(mission, ".plan"))
    assert plan["uavplan"]["at_b"] == "rtl" and plan["uavplan"]["autopilot"] == "dji"


def test_airborne_start_rtl_and_a_given_home():
    field = _small_flat_field()
    route = [0, 1, 2, 3, 4]
    mission = build_mission(field, route, options=MissionOptions(start="airborne", at_b="rtl", acceptance_radius=2))
    assert mission.items()[0] == (16, 0) and mission.items()[-1] == (20, None)
    plan = json.loads(mission_text(mission, ".plan"))
    assert plan["mission"]["items"][-1]["command"] == 20 and plan["mission"]["items"][0]["params"][1] == 2
    far = (30.6, 114.3, 40.0)  # about 11 km north of A
    mission = build_mission(field, route, options=MissionOptions(home=far))
    assert mission.home_position == far
    assert math.isclose(float(mission.relative_altitude[0]), float(mission.height[0]) - 40.0)
    with pytest.raises(InstanceError, match="MIS_DIST_1WP"):
        build_mission(field, route, options=MissionOptions(autopilot="px4", home=far))


def test_too_many_items_for_an_autopilot_is_refused_with_a_hint():
    field = load_instance("gmcm2019-1").with_options(turn_radius=200.0, origin=ORIGIN)
    route = list(solve(field).route)
    with pytest.raises(InstanceError, match="NUM_MISSIONS_SUPPORTED.*arc-tolerance"):
        build_mission(field, route, options=MissionOptions(autopilot="px4", arc_tolerance=0.001))


@pytest.mark.parametrize("arguments, message", [
    (["--autopilot", "inav"], "invalid choice: 'inav'"),
    (["--at-b", "crash"], "invalid choice: 'crash'"),
    (["--acceptance-radius", "-1"], "--acceptance-radius must be a non-negative number of metres"),
    (["--acceptance-radius", "nan"], "--acceptance-radius must be a non-negative number of metres"),
    (["--home", "30,north"], "--home needs numbers"),
    (["--home", "95,0"], "latitude must lie in [-90, 90]"),
])
def test_bad_mission_options_are_one_line(tmp_path, capsys, arguments, message):
    refused(capsys, tmp_path, "solve", "gmcm2019-1", "--origin", "30.5,114.3,50", "--export", "m.plan", *arguments,
            message=message)


def test_the_export_says_what_it_changed(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = run_cli(capsys, "solve", "gmcm2019-1", "--origin", "30.5,114.3,50", "--export", "m.plan",
                           "--autopilot", "px4", "--max-leg", "900")
    assert code == 0 and (tmp_path / "m.plan").exists()
    assert "mission (px4): split 10 legs longer than 900 m into 112 added waypoints on the same straight lines" in err
    assert "home on the ground below A, at the origin's height; takeoff to" in err
    assert "climb-out to A within 5 degrees" in err and "land: DO_LAND_START at B, descent within 5 degrees" in err
    assert "PX4 fixed-wing switches waypoints at its own guidance distance" in err
    assert "flight time" in err and "at 45 m/s" in err


@pytest.mark.parametrize("autopilot, at_b", [("px4", "land"), ("ardupilot", "rtl"), ("generic", "loiter")])
def test_every_profiles_plan_keeps_qgroundcontrols_format(turning1, autopilot, at_b):
    import jsonschema
    from pathlib import Path

    field, route = turning1
    mission = build_mission(field, route, options=MissionOptions(autopilot=autopilot, at_b=at_b))
    schema = json.loads((Path(__file__).parent / "qgc_plan.schema.json").read_text())
    plan = json.loads(mission_text(mission, ".plan"))
    jsonschema.validate(plan, schema)
    assert plan["mission"]["plannedHomePosition"] == list(mission.home_position)

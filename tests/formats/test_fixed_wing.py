"""Missions shaped for a fixed-wing autopilot (px4, ardupilot): take-off to a safe height near
home, climb-out to A and landing descent within the limits (no segment between items steeper,
take-off and landing included), the speed item, DO_LAND_START and NAV_LAND on the ground, home
on the ground at the origin's height, the vehicle's type and speed, the flight time and the
endurance, and bad input refused in one line."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from commands import run_cli
from hostile import refused
from uavplan.geodesy import Origin, to_local

ORIGIN_TEXT = "30.5,114.3,50"
ORIGIN = Origin(30.5, 114.3, 50.0)
ACCEPTANCE = ("solve", "gmcm2019-1", "--turn-radius", "200", "--max-climb", "8", "--max-descent", "8", "--airspeed",
              "40", "--origin", ORIGIN_TEXT, "--at-b", "land")


def _positioned(plan: dict) -> list[tuple[int, float, float, float]]:
    """(command, latitude, longitude, height above home) of every item with a position."""
    return [(item["command"], item["params"][4], item["params"][5], item["params"][6])
            for item in plan["mission"]["items"] if item["command"] in (16, 21, 22)]


def _steepest(plan: dict) -> float:
    """The steepest climb or descent (degrees, the field's frame) from home through every
    positioned item, in order: the take-off's own climb and the landing included."""
    home = plan["mission"]["plannedHomePosition"]
    items = _positioned(plan)
    latitude = [home[0]] + [item[1] for item in items]
    longitude = [home[1]] + [item[2] for item in items]
    height = [home[2]] + [home[2] + item[3] for item in items]
    local = to_local(latitude, longitude, height, ORIGIN)
    steps = np.diff(local, axis=0)
    across = np.hypot(steps[:, 0], steps[:, 1])
    moving = across > 1e-3
    return float(np.degrees(np.arctan2(np.abs(steps[moving, 2]), across[moving])).max())


@pytest.mark.parametrize("autopilot, firmware", [("px4", 12), ("ardupilot", 3)])
def test_a_fixed_wing_mission_takes_off_climbs_out_and_lands_within_the_limits(capsys, here, autopilot, firmware):
    code, out, err = run_cli(capsys, *ACCEPTANCE, "--autopilot", autopilot, "--export", "fw.plan",
                             "--export", "fw.waypoints")
    assert code == 0, err
    plan = json.loads((here / "fw.plan").read_text())
    mission = plan["mission"]
    assert (mission["firmwareType"], mission["vehicleType"], mission["cruiseSpeed"]) == (firmware, 1, 40.0)
    assert mission["plannedHomePosition"][2] == 50.0  # home on the ground, at the origin's height
    commands = [item["command"] for item in mission["items"]]
    assert commands[0] == 22 and commands[1] == 178  # take-off first, then the speed item
    assert mission["items"][1]["params"][:2] == [0, 40.0]  # airspeed (speed type 0), 40 m/s
    assert commands[-1] == 21 and 189 in commands and commands.index(189) < len(commands) - 1
    assert mission["items"][-1]["params"][6] == 0.0  # NAV_LAND on the ground: 0 m above home
    # the take-off's height is the safe height near home, not A's 5 km
    assert 40.0 < mission["items"][0]["params"][6] < 60.0
    assert _steepest(plan) <= 8.0 + 1e-6
    assert "flight time" in err and "at 40 m/s" in err
    # MAVLink readers still load it; the route reads back, and evaluates to the planned length
    from pymavlink import mavwp

    loader = mavwp.MAVWPLoader()
    assert loader.load(str(here / "fw.waypoints")) == len(commands) + 1
    result = run_cli(capsys, *ACCEPTANCE[:10], "--origin", ORIGIN_TEXT, "--json", "-", "-q")
    planned = json.loads(result[1])
    for suffix in ("plan", "waypoints"):
        code, out, err = run_cli(capsys, "evaluate", "gmcm2019-1", "--turn-radius", "200", "--max-climb", "8",
                                 "--max-descent", "8", "--origin", ORIGIN_TEXT, "--route-file", f"fw.{suffix}",
                                 "--json", "-")
        evaluated = json.loads(out)
        assert code == 0 and evaluated["feasible"] and evaluated["route"] == planned["route"]
        assert abs(evaluated["length_m"] - planned["length_m"]) < 1e-3


def test_relative_altitudes_are_heights_above_home_on_the_ground(capsys, here):
    import pymap3d

    assert run_cli(capsys, "solve", "gmcm2019-1", "--origin", ORIGIN_TEXT, "--export", "m.plan", "-q")[0] == 0
    plan = json.loads((here / "m.plan").read_text())
    home = plan["mission"]["plannedHomePosition"]
    assert home[2] == ORIGIN.altitude
    from uavplan import load_instance

    field = load_instance("gmcm2019-1")
    a = field.coordinates[field.a_index]
    _, _, height = pymap3d.enu2geodetic(a[0], a[1], a[2], ORIGIN.latitude, ORIGIN.longitude, ORIGIN.altitude)
    waypoint = next(item for item in plan["mission"]["items"] if item["command"] == 16)
    assert math.isclose(waypoint["params"][6], float(height) - home[2], abs_tol=1e-6)  # A, 5,196.8 m above home
    assert waypoint["params"][6] > 5_190.0


def test_the_flight_time_takes_the_wind_and_the_endurance_refuses(capsys, here):
    code, _, calm = run_cli(capsys, "solve", "gmcm2019-2", "--origin", ORIGIN_TEXT, "--autopilot", "px4",
                            "--export", "m.plan")
    assert code == 0 and "flight time" in calm
    (here / "m.plan").unlink()
    code, _, windy = run_cli(capsys, "solve", "gmcm2019-2", "--origin", ORIGIN_TEXT, "--autopilot", "px4",
                             "--export", "m.plan", "--wind", "12,270")
    line = next(text for text in windy.splitlines() if "flight time" in text)
    assert code == 0 and "in a 12 m/s wind from 270 degrees" in line
    (here / "m.plan").unlink()
    before = set(here.iterdir())
    code, _, err = run_cli(capsys, "solve", "gmcm2019-2", "--origin", ORIGIN_TEXT, "--autopilot", "px4",
                           "--export", "m.plan", "--json", "r.json", "--endurance", "30")
    assert code == 1 and "longer than --endurance 30 min: nothing written" in err
    assert set(here.iterdir()) == before
    code, _, err = run_cli(capsys, "solve", "gmcm2019-2", "--origin", ORIGIN_TEXT, "--export", "m.plan",
                           "--endurance", "600")
    assert code == 0 and (here / "m.plan").exists()


def test_the_tracking_margin_warning_and_the_deprecated_dji_profile(capsys, here):
    code, _, err = run_cli(capsys, "solve", "gmcm2019-1", "--origin", ORIGIN_TEXT, "--autopilot", "ardupilot",
                           "--acceptance-radius", "30", "--export", "a.plan")
    assert code == 0 and "less than twice the acceptance radius (30 m)" in err
    code, _, err = run_cli(capsys, "solve", "gmcm2019-1", "--origin", ORIGIN_TEXT, "--autopilot", "ardupilot",
                           "--acceptance-radius", "30", "--tracking-margin", "60", "--export", "b.plan")
    assert code == 0 and "twice the acceptance radius" not in err
    code, _, err = run_cli(capsys, "evaluate", "field.csv", "--route", "0,1,2,3", "--origin", ORIGIN_TEXT,
                           "--autopilot", "dji", "--export", "d.plan")
    assert "--autopilot dji is deprecated" in err


@pytest.mark.parametrize("arguments, message", [
    (("--airspeed", "0"), "--airspeed must be a number of metres per second in [5, 150]"),
    (("--airspeed", "nan"), "--airspeed"),
    (("--airspeed", "900"), "--airspeed"),
    (("--endurance", "0"), "--endurance must be a positive number of minutes"),
    (("--endurance", "nan"), "--endurance"),
    (("--max-leg", "-1"), "--max-leg must be a number of metres"),
    (("--max-leg", "inf"), "--max-leg"),
    (("--takeoff-height", "0"), "--takeoff-height must be a positive number of metres"),
    (("--autopilot", "ardupilot", "--acceptance-radius", "300"), "ArduPlane's 255 m acceptance radius"),
    (("--wind", "12"), "--wind"),
])
def test_bad_fixed_wing_options_are_one_line(capsys, here, arguments, message):
    refused(capsys, here, "solve", "gmcm2019-1", "--origin", ORIGIN_TEXT, "--export", "m.plan", "--json", "r.json",
            *arguments, message=message)

"""The aircraft's envelopes: the packaged table as uavplan aircraft measure writes it, the
measurement's test flights (quick settings), --aircraft on the commands that plan and fly, and
the flyable-plans acceptance: both official datasets planned for the default aircraft, exported
for PX4 and flown in JSBSim, in calm air and in wind with turbulence, every check kept."""

from __future__ import annotations

import json

import numpy as np
import pytest
from commands import run_cli
from hostile import refused

from uavplan.aircraft import TABLE, Aircraft, aircraft, aircraft_table, default_aircraft
from uavplan.errors import InstanceError

ORIGIN = "30.5,114.3,50"


def test_the_table_is_a_measured_one():
    data = json.loads(TABLE.read_text())
    assert data["format"] == "uavplan aircraft table 1"
    table = aircraft_table()
    assert [item.name for item in table] == ["motorglider", "c172x"] and table[0].default
    assert sum(item.default for item in table) == 1
    for item in table:
        assert item.measured["command"].startswith("uavplan aircraft measure ")
        assert item.measured["flights"] > 20 and item.measured["jsbsim"] and item.measured["machine"]["cores"]
        assert 0 < item.max_climb_deg < 30 and 0 < item.max_descent_deg < 30 and item.turn_radius_m >= 150
    glider = default_aircraft()
    low, high = glider.altitude_band_m
    assert low <= 100 and high >= 10_000  # it fits a field of 0-10 km heights (the band's low end: 50 m above 0)
    # Physics says the tightest 45-degree turn at 45 m/s is 206 m; in a 10 m/s wind the ground
    # speed reaches 55 m/s: the measured radius lies between.
    assert 206 < glider.turn_radius_m < 55.0 ** 2 / 9.80665 * 1.2


def test_an_unknown_aircraft_is_refused_in_words():
    with pytest.raises(InstanceError, match="no aircraft 'glider'.*did you mean motorglider"):
        aircraft("glider")
    with pytest.raises(InstanceError, match="altitude band must run upward"):
        Aircraft("x", "", False, 45, 45, 300, 10, 10, 50, (5000.0, 100.0))


def test_the_measurement_flies_its_test_flights():
    pytest.importorskip("jsbsim")
    from uavplan.simulation.envelope import EnvelopeSettings, measure_envelope

    # One height and a coarse search: the flights, the bisection and the margin, quickly.
    quick = EnvelopeSettings(altitudes=(3_000.0,), resolution=4.0, radii=(300.0, 400.0), radius_step=50.0,
                             height_change=300.0)
    envelope = measure_envelope("motorglider", quick)
    assert envelope["turn_radius_m"] in (300.0, 350.0, 400.0)
    assert 4.0 <= envelope["max_climb_deg"] <= 25.0 and 4.0 <= envelope["max_descent_deg"] <= 25.0
    assert envelope["altitude_band_m"] == [2_850.0, 3_150.0] and envelope["tracking_margin_m"] >= 20.0
    assert envelope["flights"] >= 8


def test_aircraft_lists_the_table(capsys):
    code, out, _ = run_cli(capsys, "aircraft", "--json", "-")
    rows = json.loads(out)
    assert code == 0 and rows[0]["name"] == "motorglider" and rows[0]["default"]
    assert {"name", "default", "airspeed_mps", "turn_radius_m", "max_climb_deg", "max_descent_deg",
            "altitude_band_m", "tracking_margin_m"} <= set(rows[0])
    code, out, _ = run_cli(capsys, "aircraft")
    assert code == 0 and "motorglider (default)" in out and "c172x" in out


def test_solve_for_an_aircraft_takes_its_envelope(capsys):
    glider = default_aircraft()
    code, out, _ = run_cli(capsys, "solve", "gmcm2019-1", "--aircraft", "motorglider", "--json", "-")
    data = json.loads(out)
    flight = data["flight_model"]
    assert code == 0 and data["optimal"]
    assert flight["turn_radius_m"] == glider.turn_radius_m and flight["max_climb_deg"] == glider.max_climb_deg
    assert flight["max_descent_deg"] == glider.max_descent_deg and flight["tracking_margin_m"] == glider.tracking_margin_m
    # Flags beside it take its place, within what it can fly.
    code, out, _ = run_cli(capsys, "solve", "gmcm2019-1", "--aircraft", "motorglider", "--turn-radius", "500",
                           "--max-climb", "5", "--json", "-")
    flight = json.loads(out)["flight_model"]
    assert code == 0 and flight["turn_radius_m"] == 500 and flight["max_climb_deg"] == 5
    assert flight["max_descent_deg"] == glider.max_descent_deg


@pytest.mark.parametrize("arguments, message", [
    (("--aircraft", "zeppelin"), "--aircraft: no aircraft 'zeppelin'"),
    (("--aircraft", "motorglider", "--turn-radius", "150"), "is below the motorglider's turning radius"),
    (("--aircraft", "motorglider", "--max-climb", "40"), "cannot climb more steeply"),
])
def test_what_the_aircraft_cannot_fly_is_refused(capsys, here, arguments, message):
    refused(capsys, here, "solve", "gmcm2019-1", *arguments, "--json", "out.json", message=message)


def test_export_refuses_a_result_the_aircraft_cannot_fly(capsys, here):
    code, _, err = run_cli(capsys, "solve", "gmcm2019-1", "--turn-radius", "200", "--json", "r200.json", "-q")
    assert code == 0, err
    refused(capsys, here, "export", "r200.json", "--aircraft", "motorglider", "--origin", ORIGIN, "--out", "m.plan",
            message="planned with a turning radius of 200 m")


@pytest.mark.slow
@pytest.mark.parametrize("dataset", ["gmcm2019-1", "gmcm2019-2"])
def test_a_plan_for_the_default_aircraft_is_flown_with_every_check_kept(capsys, here, dataset):
    pytest.importorskip("jsbsim")
    name = default_aircraft().name
    code, _, err = run_cli(capsys, "solve", dataset, "--aircraft", name, "--origin", ORIGIN, "--autopilot", "px4",
                           "--export", "m.plan", "-q")
    assert code == 0, err
    plan = json.loads((here / "m.plan").read_text())
    assert plan["mission"]["items"]
    for weather, report_file in (((), "calm.json"), (("--wind", "8,270", "--turbulence", "light", "--seed", "1"),
                                                      "windy.json")):
        code, out, err = run_cli(capsys, "simulate", dataset, "m.plan", "--aircraft", name, "--origin", ORIGIN,
                                 *weather, "--json", report_file, "-q")
        report = json.loads((here / report_file).read_text())
        assert code == 0, (report["check"]["violation"], err)
        assert report["aircraft"] == name and report["flight"]["status"] == "finished"
        check = report["check"]
        assert check["feasible"] and check["worst_pass_m"] < 50.0
        # every leg flown within the tracking margin it was planned with
        extra = max(point["extra_m"] for point in check["points"])
        assert extra < aircraft(name).tracking_margin_m
    calm = json.loads((here / "calm.json").read_text())
    windy = json.loads((here / "windy.json").read_text())
    assert calm["flight"]["samples"] != windy["flight"]["samples"] or \
        calm["flight"]["worst_cross_track_m"] != windy["flight"]["worst_cross_track_m"]  # the wind acts
    assert np.isfinite(windy["check"]["flown_length_m"])


@pytest.mark.parametrize("arguments, message", [
    (("aircraft", "measure", "zeppelin", "--out", "table.json"), "aircraft 'zeppelin'"),
    (("aircraft", "measure", "motorglider", "--default", "c172x", "--out", "table.json"), "--default c172x"),
    (("aircraft", "measure", "motorglider", "--out", "."), "--out"),
    (("aircraft", "--json", "."), "--json"),
])
def test_the_aircraft_command_refuses_bad_input_before_any_flight(capsys, here, arguments, message):
    refused(capsys, here, *arguments, message=message)


def _stub_flights(height_error):
    """Test flights whose every flight is one synthetic track along the climb path: its height
    error as given (planned minus flown), everything else kept."""
    from types import SimpleNamespace

    from uavplan.simulation.envelope import EnvelopeSettings

    class Flights:
        settings = EnvelopeSettings(altitudes=(3_000.0,))
        frame = SimpleNamespace(airspeed=45.0)
        recorded = []

        def fly(self, path):
            count = len(height_error)
            progress = np.linspace(0.0, float(np.sum(np.linalg.norm(np.diff(path[:, :2], axis=0), axis=1))), count)
            return SimpleNamespace(status="finished", progress=progress, height_error=np.asarray(height_error),
                                   airspeed=np.full(count, 45.0), cross_track=np.zeros(count))

        def record(self, *arguments):
            self.recorded.append(arguments)

    return Flights()


def test_a_climb_falling_behind_in_its_steady_half_is_not_kept():
    from uavplan.simulation.envelope import _keeps

    samples = np.linspace(0.0, 1.0, 4_000)
    swinging = 3.0 * np.sin(40.0 * samples)  # a phugoid: 3 m each way, no trend
    falling = 20.0 * samples  # 20 m behind at the end (within the 25 m tolerance), 5 m over the steady half
    for height_error, angle, kept in ((swinging, 10.0, True), (falling, 10.0, False), (-falling, -10.0, False),
                                      (-falling, 10.0, True)):  # ahead of a climb is kept
        assert _keeps(_stub_flights(height_error), 3_000.0, angle, 0.0) is kept, (angle, kept)

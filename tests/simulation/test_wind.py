"""Wind and turbulence act in the flight check, from the first second: a crosswind drifts an
uncorrected flight by the wind triangle's amount, a seed gives the same gusts and another seed
other gusts, and calm and windy flights of one mission differ."""

from __future__ import annotations

import math
import tempfile

import numpy as np
import pytest

from uavplan.geodesy import Origin, to_local
from uavplan.simulation import FlightSettings, fly_path
from uavplan.simulation.aircraft import FEET, InnerLoops, _start
from uavplan.simulation.airframes import airframe

jsbsim = pytest.importorskip("jsbsim")

ORIGIN = Origin(30.5, 114.3, 50.0)
PATH = np.array([[0.0, 0.0, 3_000.0], [4_000.0, 0.0, 3_000.0], [8_000.0, 1_500.0, 3_100.0]])


def _drift_holding_heading(aircraft: str, settings: FlightSettings, scratch: str) -> np.ndarray:
    """Where the aircraft goes from 10 s to 70 s holding its first heading, with no path
    following (the run is dropped on return, closing its files before ``scratch`` goes)."""
    fdm = _start(jsbsim, PATH, ORIGIN, settings, scratch)
    assert fdm["atmosphere/wind-north-fps"] * FEET == pytest.approx(-10.0)  # set after run_ic: it holds
    loops = InnerLoops(airframe(aircraft), fdm.get_delta_t(), float(fdm["fcs/throttle-cmd-norm[0]"]))
    heading = fdm["attitude/psi-rad"]
    marks = {}
    while fdm.get_sim_time() < 70.0:
        for mark in (10.0, 70.0):
            if mark not in marks and fdm.get_sim_time() >= mark - 1e-9:
                marks[mark] = to_local(fdm["position/lat-geod-deg"], fdm["position/long-gc-deg"],
                                       fdm["position/h-sl-ft"] * FEET, ORIGIN)[0]
        air = np.array([fdm["velocities/v-east-fps"], fdm["velocities/v-north-fps"],
                        -fdm["velocities/v-down-fps"]]) * FEET
        turn = math.remainder(heading - fdm["attitude/psi-rad"], 2.0 * math.pi)
        loops.apply(fdm, max(-0.3, min(0.3, 2.0 * turn)), 0.0, 45.0, air)  # a heading hold, no path
        fdm.run()
    marks.setdefault(70.0, to_local(fdm["position/lat-geod-deg"], fdm["position/long-gc-deg"],
                                    fdm["position/h-sl-ft"] * FEET, ORIGIN)[0])
    return marks[70.0] - marks[10.0]


@pytest.mark.parametrize("aircraft", ["motorglider", "c172x"])
def test_a_crosswind_drifts_an_uncorrected_flight_by_the_wind_triangle(aircraft):
    # Holding its heading east with no path following, a 10 m/s wind from the north carries
    # the aircraft south at 10 m/s: in 60 s (once the air mass carries it, after 10 s), 600 m,
    # whatever its airspeed.
    settings = FlightSettings(aircraft=aircraft, wind_speed=10.0, wind_from_deg=0.0)
    with tempfile.TemporaryDirectory(prefix="uavplan-test-") as scratch:
        drift = _drift_holding_heading(aircraft, settings, scratch)
    assert drift[1] == pytest.approx(-600.0, rel=0.08)
    assert drift[0] > 2_000.0  # and it went east meanwhile


def test_a_seed_gives_the_same_gusts_and_another_seed_others():
    def flown(seed, **weather):
        return fly_path(PATH, ORIGIN, FlightSettings(seed=seed, **weather)).positions

    gusty = {"wind_speed": 12.0, "wind_from_deg": 0.0, "turbulence": "moderate"}
    first, again, other = flown(1, **gusty), flown(1, **gusty), flown(2, **gusty)
    calm = flown(1)
    assert np.array_equal(first, again)
    assert not np.array_equal(first, other)
    # calm and windy flights of the one mission differ, from the first seconds
    length = min(len(calm), len(first))
    assert not np.array_equal(calm[:length], first[:length])
    assert np.abs(calm[:100] - first[:100]).max() > 0.5
    assert math.isfinite(float(np.abs(first).max()))


def test_the_command_line_flies_one_mission_calm_and_in_wind_differently(capsys, here):
    from commands import run_cli

    (here / "gentle.csv").write_text("id,x,y,z,kind,unreliable\n0,0,0,1000,A,0\n1,4000,300,1080,V,0\n"
                                     "2,8000,-200,1150,H,0\n3,12000,200,1080,V,0\n4,16000,0,1000,B,0\n")
    assert run_cli(capsys, "evaluate", "gentle.csv", "--preset", "gmcm2019-1", "--route", "0,1,2,3,4", "--origin",
                   "30.5,114.3,50", "--export", "gentle.plan", "-q")[0] == 0
    reports = []
    for weather in ((), ("--wind", "12,0", "--turbulence", "moderate", "--seed", "1")):
        code, _, err = run_cli(capsys, "simulate", "gentle.csv", "gentle.plan", "--preset", "gmcm2019-1", *weather,
                               "--json", "flight.json", "-q")
        import json

        reports.append(json.loads((here / "flight.json").read_text()))
        (here / "flight.json").unlink()
        assert code in (0, 1), err
    calm, windy = reports
    assert calm["wind"]["speed_m_s"] == 0 and windy["wind"]["speed_m_s"] == 12.0
    assert (calm["flight"]["samples"], calm["flight"]["worst_cross_track_m"]) != \
        (windy["flight"]["samples"], windy["flight"]["worst_cross_track_m"])

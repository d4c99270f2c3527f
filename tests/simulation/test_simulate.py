"""Missions flown in JSBSim (``uavplan simulate``): a small, gently climbing field that the
default aircraft (the motorglider) flies within a few metres, the same mission with a correction
point moved 2 km, dataset 1's mission at R = 200 (the competition's plan, not made for an
aircraft), determinism per seed, and hostile input."""

from __future__ import annotations

import json

import numpy as np
import pytest
from commands import run_cli
from hostile import refused

from uavplan.geodesy import Origin
from uavplan.simulation import FlightSettings, fly_path

pytest.importorskip("jsbsim")

ORIGIN = Origin(30.5, 114.3, 50.0)
#: A, V, H, V, B: 16 km of gentle legs (climbs under 2 degrees, turns under 15), errors well inside
#: every limit of gmcm2019-1, so the route holds with a few metres of tracking error.
GENTLE = "id,x,y,z,kind,unreliable\n0,0,0,1000,A,0\n1,4000,300,1080,V,0\n2,8000,-200,1150,H,0\n" \
         "3,12000,200,1080,V,0\n4,16000,0,1000,B,0\n"
GENTLE_ROUTE = [0, 1, 2, 3, 4]


@pytest.fixture
def gentle_mission(capsys, here):
    (here / "gentle.csv").write_text(GENTLE)
    code, _, err = run_cli(capsys, "evaluate", "gentle.csv", "--preset", "gmcm2019-1", "--route", "0,1,2,3,4",
                           "--origin", "30.5,114.3,50", "--export", "gentle.plan", "-q")
    assert code == 0, err
    return here


def _simulate(capsys, *arguments):
    return run_cli(capsys, "simulate", *arguments)


def test_a_gentle_mission_flies_within_the_capture_radius(capsys, gentle_mission):
    before = {path.name for path in gentle_mission.iterdir()}
    code, out, err = _simulate(capsys, "gentle.csv", "gentle.plan", "--preset", "gmcm2019-1", "--json", "flight.json",
                               "--plot", "flight.png")
    report = json.loads((gentle_mission / "flight.json").read_text())
    assert code == 0, out + err
    assert report["route"] == GENTLE_ROUTE and report["flight"]["status"] == "finished"
    assert report["check"]["feasible"] and report["check"]["worst_pass_m"] < 15.0
    assert abs(report["check"]["flown_length_m"] - report["check"]["planned_length_m"]) < 50.0
    assert (gentle_mission / "flight.png").stat().st_size > 10_000
    assert "flown route: feasible" in out
    assert {path.name for path in gentle_mission.iterdir()} - before == {"flight.json", "flight.png"}  # nothing else


def test_a_correction_point_moved_two_km_off_the_flown_path_fails(capsys, gentle_mission):
    plan = json.loads((gentle_mission / "gentle.plan").read_text())
    items = plan["mission"]["items"]
    moved = next(item for item in items if (item.get("uavplan") or {}).get("id") == 2)
    moved["params"][4] += 2000.0 / 111_000.0  # 2 km north: the mission now flies 2 km from point 2
    (gentle_mission / "moved.plan").write_text(json.dumps(plan))
    code, out, err = _simulate(capsys, "gentle.csv", "moved.plan", "--preset", "gmcm2019-1", "--json", "moved.json")
    report = json.loads((gentle_mission / "moved.json").read_text())
    assert code == 1, out + err
    assert not report["check"]["feasible"]
    assert report["check"]["violation"].startswith("point 2 (H) passed")
    passes = {item["id"]: item["pass_distance_m"] for item in report["check"]["points"]}
    # the aircraft cuts the sharp corner the moved waypoint makes, so it passes the point a little
    # nearer than 2 km, and far outside the capture radius; the point before is passed as planned
    assert 1_000 < passes[2] < 2_001 and passes[1] < 15.0
    assert "FAILS its check" in out


def test_the_flight_is_deterministic_for_a_seed(gentle_mission):
    path = np.loadtxt(gentle_mission / "gentle.csv", delimiter=",", skiprows=1, usecols=(1, 2, 3))[:3]
    first = fly_path(path, ORIGIN, FlightSettings(turbulence="moderate", wind_speed=6.0, seed=3))
    again = fly_path(path, ORIGIN, FlightSettings(turbulence="moderate", wind_speed=6.0, seed=3))
    other = fly_path(path, ORIGIN, FlightSettings(turbulence="moderate", wind_speed=6.0, seed=4))
    assert np.array_equal(first.positions, again.positions)
    assert not np.array_equal(first.positions, other.positions)


def test_dataset_one_at_r200_is_flown_and_reported(capsys, here):
    code, _, err = run_cli(capsys, "solve", "gmcm2019-1", "--turn-radius", "200", "--origin", "30.5,114.3,50",
                                 "--export", "d1.plan", "--autopilot", "px4", "-q")
    assert code == 0, err
    code, out, err = _simulate(capsys, "gmcm2019-1", "d1.plan", "--turn-radius", "200", "--json", "d1.json",
                               "--plot", "d1.png")
    report = json.loads((here / "d1.json").read_text())
    assert report["flight"]["status"] == "finished"
    assert report["check"]["flown_length_m"] > 100_000 and report["check"]["worst_pass_m"] > 0
    assert (here / "d1.png").exists()
    assert "flown " in out and "worst pass" in out
    # the aircraft keeps the track laterally; the plan's 25-degree descent is beyond any of them
    assert report["flight"]["worst_cross_track_m"] < 100.0
    assert code == (0 if report["check"]["feasible"] else 1)


# -- hostile input ------------------------------------------------------------------------------

def test_a_mission_for_another_field_is_refused(capsys, gentle_mission):
    refused(capsys, gentle_mission, "simulate", "gmcm2019-1", "gentle.plan", "--json", "x.json",
            message="another field")


def test_a_file_that_is_not_a_mission_is_refused(capsys, gentle_mission):
    (gentle_mission / "notes.plan").write_text("{\"fileType\": \"Notes\"}")
    refused(capsys, gentle_mission, "simulate", "gentle.csv", "notes.plan", "--preset", "gmcm2019-1",
            message="not a QGroundControl plan")


@pytest.mark.parametrize("option, value, message", [
    ("--capture-radius", "-1", "--capture-radius"),
    ("--airspeed", "500", "airspeed"),
    ("--wind", "fast", "--wind"),
    ("--turbulence", "hurricane", "--turbulence"),
])
def test_bad_flight_settings_are_refused(capsys, gentle_mission, option, value, message):
    refused(capsys, gentle_mission, "simulate", "gentle.csv", "gentle.plan", "--preset", "gmcm2019-1", option, value,
            "--json", "x.json", message=message)


def test_the_flight_reports_its_progress_along_the_path(gentle_mission):
    path = np.loadtxt(gentle_mission / "gentle.csv", delimiter=",", skiprows=1, usecols=(1, 2, 3))
    heard = []
    fly_path(path, ORIGIN, progress=lambda done, total: heard.append((done, total)))
    total = heard[0][1]
    assert total == pytest.approx(float(np.hypot(*np.diff(path, axis=0)[:, :2].T).sum()))
    assert len(heard) > 100 and all(later[0] >= earlier[0] - 1.0 for earlier, later in zip(heard, heard[1:]))
    assert heard[-1][0] >= 0.99 * total  # heard once a simulated second, to the end


def test_sigterm_during_a_flight_cleans_up_as_an_interrupt_does(gentle_mission):
    # JSBSim's scratch folder lives in TMPDIR while it flies: SIGTERM (exit 143) removes it.
    import os
    import signal
    import subprocess
    import sys
    import time

    scratch = gentle_mission / "tmp"
    scratch.mkdir()
    process = subprocess.Popen([sys.executable, "-m", "uavplan", "simulate", "gentle.csv", "gentle.plan", "--preset",
                                "gmcm2019-1", "-q"], cwd=gentle_mission, env={**os.environ, "TMPDIR": str(scratch)},
                               stderr=subprocess.PIPE, text=True)
    for _ in range(1200):  # until the flight has started
        if any(scratch.iterdir()) or process.poll() is not None:
            break
        time.sleep(0.05)
    assert process.poll() is None and any(scratch.iterdir()), "the flight should be under way"
    process.send_signal(signal.SIGTERM)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 143 and err.strip() == "uavplan: terminated"
    assert list(scratch.iterdir()) == []

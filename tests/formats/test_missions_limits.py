"""Missions of plans made within climb and descent limits: the helix of a steep leg is written as
waypoints on lines tangent to it, and no exported segment, for any autopilot profile, is steeper
than the limits; the mission's length stays within the arc tolerance of the plan."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uavplan.formats.autopilots import AUTOPILOTS, MissionOptions
from uavplan.formats.missions import build_mission, read_mission_waypoints, write_mission
from uavplan.geodesy import Origin
from uavplan.instance import KIND_A, KIND_B, KIND_H, KIND_V, PRESETS, Instance

ORIGIN = Origin(30.5, 114.3, 50.0)
ROUTE = [0, 503, 200, 80, 237, 170, 278, 369, 214, 397, 612]  # 503 -> 200 descends at 24.9 degrees


def _steepest(points: np.ndarray) -> tuple[float, float]:
    """The steepest climb and descent (degrees) between consecutive points with horizontal extent."""
    steps = np.diff(points, axis=0)
    across = np.hypot(steps[:, 0], steps[:, 1])
    moving = across > 1e-3
    angles = np.degrees(np.arctan2(steps[moving, 2], across[moving]))
    return float(angles.max()), float(-angles.min())


@pytest.mark.parametrize("autopilot", ["generic", "px4", "ardupilot"])
@pytest.mark.parametrize("suffix", [".plan", ".waypoints"])
def test_no_exported_segment_of_dataset1_is_steeper_than_the_limits(tmp_path, dataset1, autopilot, suffix):
    field = dataset1.with_options(turn_radius=200.0, max_climb=10.0, max_descent=10.0, origin=ORIGIN)
    mission = build_mission(field, ROUTE, options=MissionOptions(autopilot=autopilot))
    assert sum(point.role == "helix" for point in mission.points) > 0  # the steep leg's helix is written
    assert abs(mission.earth_length - mission.planned_length) <= 1.0 + 1e-6  # within the arc tolerance
    path = tmp_path / f"mission{suffix}"
    write_mission(path, mission)
    local, _, _ = read_mission_waypoints(path, field, ORIGIN)
    climb, descent = _steepest(local)
    assert climb <= 10.0 + 1e-6 and descent <= 10.0 + 1e-6
    # Without the limits the same route is exported as planned, 24.9 degrees down.
    free = build_mission(dataset1.with_options(turn_radius=200.0, origin=ORIGIN), ROUTE,
                         options=MissionOptions(autopilot=autopilot))
    assert _steepest(np.array([point.local for point in free.points]))[1] > 24.0


def test_a_dji_mission_within_the_limits_is_no_steeper():
    # DJI's limits (500 m of altitude, 60 km) fit a small field: a steep climb of 300 m in 600 m.
    coordinates = np.array([[0.0, 0.0, 100.0], [2_000.0, 0.0, 100.0], [2_600.0, 0.0, 400.0],
                            [5_000.0, 500.0, 380.0], [9_000.0, 0.0, 150.0]])
    kinds = [KIND_A, KIND_V, KIND_H, KIND_V, KIND_B]
    field = Instance(coordinates, kinds, np.zeros(5, bool), np.arange(5), PRESETS["gmcm2019-1"], origin=ORIGIN,
                     turn_radius=150.0, max_climb=8.0, max_descent=8.0)
    mission = build_mission(field, [0, 1, 2, 3, 4], options=MissionOptions(autopilot="dji", at_b="land"))
    climb, descent = _steepest(np.array([point.local for point in mission.points]))
    assert climb <= 8.0 + 1e-6 and descent <= 8.0 + 1e-6
    assert any(point.role == "helix" for point in mission.points)
    assert "dji" in AUTOPILOTS


def test_the_helix_waypoints_come_back_over_the_point_they_start_from(dataset1):
    field = dataset1.with_options(turn_radius=200.0, max_climb=10.0, max_descent=10.0, origin=ORIGIN)
    mission = build_mission(field, ROUTE)
    roles = [point.role for point in mission.points]
    first = roles.index("helix")
    start = np.array(mission.points[first - 1].local)  # point 503, where the helix starts
    assert mission.points[first - 1].point_id == 503
    last = first
    while roles[last + 1] == "helix":  # the helix's run of waypoints
        last += 1
    end = np.array(mission.points[last].local)
    assert math.hypot(*(end - start)[:2]) < 1e-6 and end[2] < start[2]  # whole turns: back over 503, lower
    assert "level turns and helices as" in " ".join(mission.changes)

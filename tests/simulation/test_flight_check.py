"""The flight check's pure parts: the guidance law, and the route's checks on synthetic tracks."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from uavplan.errors import ConfigError, RouteError
from uavplan.instance import KIND_A, KIND_B, KIND_V, PRESETS, Instance
from uavplan.simulation import FlightSettings, GuidanceLaw, PathFollower, check_flight



def _field() -> Instance:
    coordinates = np.array([[0.0, 0, 0], [5000.0, 0, 0], [10000.0, 0, 0]])
    return Instance(coordinates, np.array([KIND_A, KIND_V, KIND_B]), np.zeros(3, bool), np.arange(3),
                    PRESETS["gmcm2019-1"])


def _line(offset: float = 0.0, samples: int = 1001) -> np.ndarray:
    return np.column_stack([np.linspace(0, 10000, samples), np.full(samples, offset), np.zeros(samples)])


# -- guidance ---------------------------------------------------------------------------------

def test_guidance_banks_towards_the_path_and_follows_its_climb():
    follower = PathFollower(np.array([[0.0, 0, 0], [1000.0, 0, 100.0]]), GuidanceLaw())
    left_of_line = follower.command(np.array([100.0, 30.0, 10.0]), np.array([40.0, 0.0, 0.0]))
    right_of_line = PathFollower(follower.points, GuidanceLaw()).command(np.array([100.0, -30.0, 10.0]),
                                                                         np.array([40.0, 0.0, 0.0]))
    assert left_of_line.bank_rad > 0 > right_of_line.bank_rad
    assert left_of_line.cross_track_m == pytest.approx(30.0)
    on_line = PathFollower(follower.points, GuidanceLaw()).command(np.array([100.0, 0.0, 10.0]),
                                                                   np.array([40.0, 0.0, 4.0]))
    assert on_line.bank_rad == pytest.approx(0.0, abs=1e-12)
    assert on_line.climb_rad == pytest.approx(np.arctan2(100.0, 1000.0))  # on the profile: the path's climb
    assert not on_line.finished


def test_guidance_settings_are_validated():
    with pytest.raises(ConfigError, match="l1_distance"):
        GuidanceLaw(l1_distance=0.0)
    with pytest.raises(ConfigError, match="turbulence"):
        FlightSettings(turbulence="hurricane")
    with pytest.raises(ConfigError, match="two or more"):
        PathFollower(np.zeros((1, 3)), GuidanceLaw())


# -- the checks on a flown track -----------------------------------------------------------------

def test_a_track_on_the_route_keeps_the_plan():
    check = check_flight(_field(), [0, 1, 2], _line(3.0), capture_radius=50.0)
    assert check.feasible and check.violation is None
    assert check.worst_pass_m == pytest.approx(3.0)
    assert check.flown_length_m == pytest.approx(10000.0)
    assert [item.flown_leg_m for item in check.passes] == pytest.approx([0.0, 5000.0, 5000.0])
    assert check.passes[2].vertical_before == pytest.approx(5.0)  # corrected at V: 5 km since
    assert check.passes[2].horizontal_before == pytest.approx(10.0)  # never corrected: 10 km


def test_a_point_passed_beyond_the_capture_radius_does_not_correct():
    check = check_flight(_field(), [0, 1, 2], _line(60.0), capture_radius=50.0)
    assert not check.feasible
    assert check.violation.startswith("point 1 (V) passed 60.0 m away")
    assert not check.passes[1].corrected


def test_errors_grow_along_the_length_flown_not_the_plan():
    # a detour of 2 x 12 km before V: 29 km flown to V, whose vertical limit is 25 (gmcm2019-1)
    detour = np.array([[0.0, 0, 0], [2500.0, 12000, 0], [5000.0, 0, 0], [10000.0, 0, 0]])
    track = np.vstack([np.linspace(detour[i], detour[i + 1], 500) for i in range(3)])
    check = check_flight(_field(), [0, 1, 2], track, capture_radius=50.0)
    assert check.passes[1].flown_leg_m > 24_000
    assert not check.feasible and "fail its check" in check.violation


def test_the_pass_is_searched_near_the_point_along_the_path():
    # the track passes V at 40 m, then comes back over it at 1 m much later: with the path's
    # progress, the first pass is V's; without it, the closer, later one
    out = np.column_stack([np.linspace(0, 10000, 1001), np.full(1001, 40.0), np.zeros(1001)])
    back = np.column_stack([np.linspace(10000, 5000, 501), np.full(501, 1.0), np.zeros(501)])
    track = np.vstack([out, back, back[::-1][1:]])
    progress = np.concatenate([out[:, 0], 10000 + (10000 - back[:, 0]), 15000 + (back[::-1][1:, 0] - 5000)])
    windowed = check_flight(_field(), [0, 1, 2], track, 50.0, progress=progress, point_progress=[0, 5000, 10000])
    assert windowed.passes[1].pass_distance_m == pytest.approx(40.0)


def test_a_bad_track_is_refused():
    with pytest.raises(RouteError, match="finite"):
        check_flight(_field(), [0, 1, 2], np.array([[0.0, 0, 0], [np.nan, 0, 0]]), 50.0)


def test_without_jsbsim_the_command_says_how_to_install_it(capsys, here, monkeypatch):
    import sys

    from hostile import refused

    monkeypatch.setitem(sys.modules, "jsbsim", None)  # import jsbsim now raises ImportError
    (here / "m.plan").write_text("{}")
    refused(capsys, here, "simulate", "gmcm2019-1", "m.plan", "--json", "x.json", message="pip install")


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), shuffle=st.integers(0, 10_000), offset=st.sampled_from([0.0, 0.0, 1.0, 40.0]))
def test_a_track_along_the_route_gives_the_planners_verdict(seed, shuffle, offset):
    # any route of a small field (feasible or not), flown exactly along its straight legs and
    # sideways by less than the capture radius: the flight check agrees with evaluate_route
    from oracle import all_routes, small_instance

    from uavplan.route import evaluate_route

    field = small_instance(seed, corrections=5)
    rng = np.random.default_rng(shuffle)
    feasible = all_routes(field)
    if feasible and shuffle % 2 == 0:  # half the cases a feasible route (the brute force's), half any
        route = feasible[shuffle // 2 % len(feasible)][2]
    else:
        middle = [int(point) for point in rng.permutation(field.ids[1:-1])[: rng.integers(0, 6)]]
        route = [int(field.ids[field.a_index]), *middle, int(field.ids[field.b_index])]
    corners = field.coordinates[[field.index_of(point) for point in route]]
    track = np.vstack([np.linspace(corners[i], corners[i + 1], 200, endpoint=False) for i in range(len(route) - 1)]
                      + [corners[-1:]])
    track[:, 2] += offset  # flown a little high, never farther than the radius from a point
    planned = evaluate_route(field, route)
    check = check_flight(field, route, track, capture_radius=50.0)
    assert check.worst_pass_m <= offset + 1e-9
    if offset == 0.0:  # on the route itself: the planner's lengths and verdict, exactly
        assert check.feasible == planned.feasible
        assert check.flown_length_m == pytest.approx(planned.length, rel=1e-12)
        assert [item.flown_leg_m for item in check.passes] == pytest.approx([row.leg_length for row in planned.rows])
    else:  # a pass near a corner may fall on the neighbouring leg, moving the leg ends by less than the offset
        assert abs(check.flown_length_m - planned.length) <= 2 * offset

"""Climb and descent limits (docs/model.md, "Climb and descent limits"): the leg model against a
second implementation written from the geometry, the properties every bound relies on, the
solvers against brute force, and the official datasets."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from oracle import brute_force, small_instance
from oracles.limits import limited_leg
from uavplan import _core, evaluate_route, solve
from uavplan.errors import InstanceError
from uavplan.flight import candidate_legs, leg_geometries, level_leg, straight_length
from uavplan.model import FlightModel

coordinate = st.floats(-4000, 4000, allow_nan=False)
point = st.tuples(coordinate, coordinate, st.floats(-2500, 2500))
angle = st.floats(0.5, 60.0)
radius = st.sampled_from([0.0, 50.0, 200.0, 700.0])


@settings(max_examples=400, deadline=None)
@given(heading=st.tuples(st.floats(-1, 1), st.floats(-1, 1)), free=st.booleans(), p=point, q=point, radius=radius,
       climb=angle, descent=angle)
def test_the_leg_agrees_with_the_geometric_construction(heading, free, p, q, radius, climb, descent):
    if math.hypot(*heading) < 1e-3:
        free = True
    length, flat, helix, turn, hx, hy, side = level_leg(*heading, free, *p, *q, radius, climb, descent)
    expected, arrival = limited_leg(None if free else heading, p, q, radius, climb, descent)
    if math.isinf(expected) or math.isinf(length):
        # q on the turning circle's rim: either side of the rounding
        centre_gap = abs(math.isinf(expected) - math.isinf(length))
        assert centre_gap == 0 or math.hypot(q[0] - p[0], q[1] - p[1]) < 2 * radius + 1e-6
        return
    assert length == pytest.approx(expected, rel=1e-9, abs=1e-6)
    if arrival is not None and math.hypot(q[0] - p[0], q[1] - p[1]) > 1e-3:
        assert (hx, hy) == pytest.approx(arrival, abs=1e-6)


@settings(max_examples=400, deadline=None)
@given(heading=st.tuples(st.floats(-1, 1), st.floats(-1, 1)), p=point, q=point, radius=radius, climb=angle,
       descent=angle)
def test_every_leg_is_at_least_its_straight_length_and_never_steeper_than_the_limit(heading, p, q, radius, climb,
                                                                                    descent):
    # The bounds of every exact method rest on this: a leg flown with turns and helices is no
    # shorter than the candidate leg's length, the chord or |dz| / sin(limit).
    free = math.hypot(*heading) < 1e-3
    length, flat, helix, *_ = level_leg(*heading, free, *p, *q, radius, climb, descent)
    chord = np.subtract(q, p)
    floor = straight_length(chord, climb, descent)
    assert floor >= float(np.linalg.norm(chord)) * (1 - 1e-15)
    if math.isfinite(length):
        assert length >= floor * (1 - 1e-12)
        dz = q[2] - p[2]
        limit = climb if dz > 0 else descent
        if flat + helix > 0:
            assert abs(dz) / (flat + helix) <= math.tan(math.radians(limit)) * (1 + 1e-12)
        else:
            assert dz == 0
        if helix:
            assert helix >= 2 * math.pi * radius * (1 - 1e-12)  # whole turns of radius R at least


def test_a_leg_within_the_limits_is_the_chord_to_the_bit():
    chord = (9_000.0, 1_200.0, 700.0)  # 4.4 degrees
    assert straight_length(chord, 10.0, 10.0) == straight_length(chord) == math.sqrt(sum(c * c for c in chord))
    assert level_leg(0, 0, True, 0, 0, 0, *chord, 0.0, 10.0, 10.0)[0] == straight_length(chord)
    # The 24.9 degree descent of dataset 1's optimum (503 -> 200) is flown at 10 degrees: |dz| / sin(10).
    assert straight_length((784.5, 0.0, -364.5), 10.0, 10.0) == pytest.approx(364.5 / math.sin(math.radians(10)))
    # With a turning radius, a helix of whole turns: one turn of 2 pi R at least, and exactly the
    # missing distance beyond that.
    length, flat, helix, *_ = level_leg(1, 0, False, 0, 0, 0, 784.5, 0, -364.5, 200.0, 10.0, 10.0)
    assert flat == 784.5 and helix == pytest.approx(364.5 / math.tan(math.radians(10)) - 784.5)
    length, flat, helix, *_ = level_leg(1, 0, False, 0, 0, 0, 1000, 0, -190.0, 200.0, 10.0, 10.0)
    assert helix == pytest.approx(2 * math.pi * 200) and length == pytest.approx(math.hypot(1000 + helix, 190))
    # Climb and descent limits apart: a climb at the climb limit, a descent at the descent limit.
    assert straight_length((1000.0, 0.0, 500.0), 10.0, 45.0) == pytest.approx(500 / math.sin(math.radians(10)))
    assert straight_length((1000.0, 0.0, -500.0), 10.0, 45.0) == pytest.approx(math.hypot(1000, 500))


def test_candidate_legs_are_the_legs_flown_straight_within_the_limits():
    field = small_instance(2, corrections=9).with_options(max_climb=6.0, max_descent=6.0)
    legs = candidate_legs(field)
    coordinates = field.coordinates
    for i in range(field.n):
        for j, length in zip(*legs.neighbours(i)):
            assert length == straight_length(coordinates[j] - coordinates[i], 6.0, 6.0)
            assert length <= field.limits.leg_radius(int(field.kinds[j]))
    unlimited = candidate_legs(field.with_options(max_climb=None, max_descent=None))
    assert legs.count < unlimited.count  # steep legs grow too long to be used


@pytest.mark.parametrize("value", [0, -5, 90, 95, float("nan"), float("inf"), "steep", True])
def test_a_flight_model_refuses_a_bad_limit(value):
    with pytest.raises(InstanceError, match="limit must be an angle in degrees above 0 and below 90"):
        FlightModel(max_climb=value)
    with pytest.raises(InstanceError, match="descent limit"):
        FlightModel(max_descent=value)


def test_limits_refuse_the_eq6_approximation_and_a_vertical_heading():
    with pytest.raises(InstanceError, match="does not combine with climb and descent limits"):
        FlightModel(200, approximate_turns=True, max_climb=10)
    with pytest.raises(InstanceError, match="horizontal part"):
        FlightModel(200, (0, 0, 1), max_descent=10)
    assert FlightModel(200, (3, 4, 5), max_climb=10).initial_heading == pytest.approx((3 / 50 ** 0.5, 4 / 50 ** 0.5,
                                                                                        5 / 50 ** 0.5))


def test_the_core_checks_the_limits_it_is_given():
    field = small_instance(1)
    from uavplan.solvers.field import field_arrays

    f = field_arrays(field)
    arguments = (f.coords, f.kinds, f.unreliable, f.lim, int(f.a), int(f.b), 200.0, False, f.heading0,
                 f.has_heading0, f.fail_residual, f.p_success, f.indptr, f.indices, f.chords, f.reverse_indptr,
                 f.reverse_indices, f.reverse_chords)
    for bad in (0.0, -1.0, 91.0, math.nan):
        with pytest.raises(ValueError, match="climb_limit_deg"):
            _core.Field(*arguments, climb_limit_deg=bad)
        with pytest.raises(ValueError, match="descent_limit_deg"):
            _core.level_leg(1, 0, False, 0, 0, 0, 1, 1, 1, 200.0, 10.0, bad)
    assert _core.Field(*arguments, climb_limit_deg=10.0).limited and not _core.Field(*arguments).limited
    with pytest.raises(ValueError, match="approximation"):
        _core.Field(*arguments[:7], True, *arguments[8:], descent_limit_deg=10.0)


@pytest.mark.parametrize("radius", [0.0, 200.0])
@pytest.mark.parametrize("objective", ["length", "corrections", "pareto", "robust", "reliability"])
def test_the_exact_solver_matches_brute_force_where_the_limits_bind(radius, objective):
    changed = 0
    for seed in range(12):
        field = small_instance(seed, corrections=9, length=35_000.0, height=2_000.0, radius=radius)
        limited = field.with_options(max_climb=5.0, max_descent=6.0)
        expected = brute_force(limited, objective)
        found = solve(limited, objective=objective)
        assert found.feasible == expected.feasible
        if not expected.feasible:
            continue
        assert found.optimal and found.length == pytest.approx(expected.length, rel=1e-9)
        assert found.corrections == expected.corrections
        assert len(found.front) == len(expected.front)
        for ours, theirs in zip(found.front, expected.front):
            assert ours.length == pytest.approx(theirs.length, rel=1e-9)
        free = brute_force(field, objective)
        changed += not free.feasible or not math.isclose(free.length, expected.length, rel_tol=1e-9)
    assert changed >= 2  # the limits bind: the test would fail a solver that ignored them


def test_dataset1_within_10_degrees_is_proven_and_longer_than_without(dataset1):
    limited = dataset1.with_options(max_climb=10.0, max_descent=10.0)
    found = solve(limited)
    assert found.optimal and found.length == pytest.approx(103_894.658, abs=1e-3)
    assert found.route == (0, 503, 69, 80, 237, 170, 278, 369, 214, 397, 612)
    assert evaluate_route(limited, found.route).length == found.length
    # The straight optimum's 503 -> 200 descends at 24.9 degrees: flown at 10, it is longer.
    straight_optimum = (0, 503, 200, 80, 237, 170, 278, 369, 214, 397, 612)
    assert evaluate_route(limited, straight_optimum).length > found.length > solve(dataset1).length


def test_dataset2_within_10_degrees_is_its_straight_optimum(dataset2):
    # No leg of dataset 2's straight optimum is steeper than 10 degrees (the steepest is 6.9), so
    # the limits change nothing: the same route, the same length to the bit.
    free = solve(dataset2)
    limited = solve(dataset2.with_options(max_climb=10.0, max_descent=10.0))
    angles = [leg.flight_path_angle for leg in leg_geometries(dataset2, dataset2.route_indices(free.route))]
    assert max(abs(value) for value in angles) < 7.0
    assert limited.optimal and limited.route == free.route and limited.length == free.length


def test_dataset1_at_r200_within_10_degrees_is_proven_and_no_shorter_than_either_alone(dataset1):
    both = solve(dataset1.with_options(turn_radius=200.0, max_climb=10.0, max_descent=10.0))
    turns = solve(dataset1.with_options(turn_radius=200.0))
    limits = solve(dataset1.with_options(max_climb=10.0, max_descent=10.0))
    assert both.optimal and turns.optimal and limits.optimal
    assert both.length >= turns.length and both.length >= limits.length
    assert both.length == pytest.approx(105_140.107, abs=1e-3)


def test_a_limited_leg_drawn_as_a_polyline_never_exceeds_its_angle(dataset1):
    field = dataset1.with_options(turn_radius=200.0, max_climb=10.0, max_descent=10.0)
    route = (0, 503, 200, 80, 237, 170, 278, 369, 214, 397, 612)
    legs = leg_geometries(field, field.route_indices(route))
    assert any(leg.helix > 0 for leg in legs) and any(leg.has_arc for leg in legs)
    for leg in legs:
        pieces = leg.helix_length + leg.arc_length + leg.straight_length
        assert pieces == pytest.approx(leg.length, rel=1e-9)
        points = leg.path_points(1.0)
        assert np.allclose(points[0], leg.start) and np.allclose(points[-1], leg.end)
        steps = np.diff(points, axis=0)
        slopes = np.degrees(np.arctan2(np.abs(steps[:, 2]), np.hypot(steps[:, 0], steps[:, 1])))
        assert slopes.max() <= abs(leg.flight_path_angle) + 1e-9 <= 10.0 + 1e-9
        if leg.helix:
            assert leg.helix_radius >= 200.0 and leg.helix_turns >= 1
            back = leg.helix_point(2 * math.pi * leg.helix_turns)
            assert back[:2] == pytest.approx(leg.start[:2], abs=1e-6)  # whole turns: back over the start

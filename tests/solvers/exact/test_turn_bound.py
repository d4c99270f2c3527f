"""The turn-aware cost-to-go: its turn floors never exceed a flown turn, the bound never exceeds
any completion of any partial route (brute force), it is much closer to the turn-aware optimum
than the straight cost-to-go, and a long corridor that the straight bound could not close is
proven."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from oracle import all_routes, small_instance
from uavplan.experiments.generate import generate_field
from uavplan.flight import turn_leg
from uavplan.instance import KIND_V
from uavplan.solvers.exact import solve_exact
from uavplan.solvers.exact.bound import SLACK_TOLERANCE, straight_bound
from uavplan.solvers.exact.turn_aware import QUICK_PROOF
from uavplan.solvers.exact.turn_bound import turn_bound, uses_turn_floors
from uavplan.solvers.exact.turn_bound_kernel import (cone_floor, excess_floor, excess_of_turn, four_point_floor,
                                                     turn_lookup)

lengths = st.floats(50.0, 20_000.0)
angles = st.floats(0.0, math.pi)


def _fly(heading, start, end, radius):
    """Length and arrival heading of one leg (``heading`` None: straight)."""
    if heading is None:
        chord = end - start
        return float(np.linalg.norm(chord)), chord / np.linalg.norm(chord)
    length, _, hx, hy, hz, *_ = turn_leg(*heading, *start, *end, radius, False)
    return length, np.array([hx, hy, hz])


@settings(max_examples=300, deadline=None)
@given(chord=lengths, angle=angles, radius=st.sampled_from([50.0, 200.0, 1500.0]))
def test_excess_of_turn_is_the_flown_excess(chord, angle, radius):
    flown = turn_leg(1.0, 0.0, 0.0, 0.0, 0.0, 0.0, chord * math.cos(angle), chord * math.sin(angle), 0.0, radius,
                     False)[0]
    assume(math.isfinite(flown))
    assert excess_of_turn(chord, angle, radius) == pytest.approx(flown - chord, abs=1e-6)


@settings(max_examples=300, deadline=None)
@given(chord=lengths, angle=angles, more=st.floats(0.0, math.pi), radius=st.sampled_from([200.0, 1500.0]))
def test_excess_floor_is_below_every_larger_angle_that_can_be_flown(chord, angle, more, radius):
    """Legs shorter than 2R cannot be flown for some angles: the floor jumps over that gap,
    never above a leg that can be flown at an angle at least as large."""
    flown_angle = min(math.pi, angle + more)
    flown = turn_leg(1.0, 0.0, 0.0, 0.0, 0.0, 0.0, chord * math.cos(flown_angle), chord * math.sin(flown_angle), 0.0,
                     radius, False)[0]
    assume(math.isfinite(flown))
    assert excess_floor(chord, angle, radius) <= flown - chord + 1e-9


def _point(draw, previous, low=100.0, high=20_000.0):
    direction = draw(st.tuples(*[st.floats(-1.0, 1.0)] * 3))
    norm = math.sqrt(sum(c * c for c in direction))
    assume(norm > 0.1)
    distance = draw(st.floats(low, high))
    return previous + np.array(direction) / norm * distance


@st.composite
def four_points(draw):
    """o -> p -> m -> s in 3-D, legs of 100 m to 20 km (some shorter than 2R), and a heading
    at o (None: o is A without an initial heading)."""
    o = np.zeros(3)
    p = _point(draw, o)
    m = _point(draw, p)
    s = _point(draw, m, low=draw(st.sampled_from([100.0, 2_000.0])))
    free = draw(st.booleans())
    heading = None
    if not free:
        raw = np.array(draw(st.tuples(*[st.floats(-1.0, 1.0)] * 3)))
        assume(np.linalg.norm(raw) > 0.1)
        heading = raw / np.linalg.norm(raw)
    return np.vstack([o, p, m, s]), heading


@settings(max_examples=1500, deadline=None)
@given(points=four_points(), radius=st.sampled_from([200.0, 1000.0]))
def test_turn_floors_never_exceed_the_flown_turn(points, radius):
    coords, heading = points
    lengths_flown = []
    for k in range(3):
        length, heading = _fly(heading, coords[k], coords[k + 1], radius)
        assume(math.isfinite(length))
        lengths_flown.append(length)
    excess = lengths_flown[2] - float(np.linalg.norm(coords[3] - coords[2]))
    cone, pending = cone_floor(coords, 1, 2, 3, radius)
    four = four_point_floor(coords, 0, 1, 2, 3, radius)
    assert cone <= excess + 1e-9
    assert four <= excess + 1e-9
    assert four <= cone + pending  # what the search may still add is capped soundly
    # The turn at p (leg p -> m), knowing only o: the cone floor.
    assert cone_floor(coords, 0, 1, 2, radius)[0] <= lengths_flown[1] - np.linalg.norm(coords[2] - coords[1]) + 1e-9


def _lookup(bound, instance, point, heading, residual):
    field_coords = instance.coordinates
    use_heading = heading is not None
    hx, hy, hz = heading if use_heading else (0.0, 0.0, 0.0)
    return turn_lookup(bound.table, field_coords, instance.limits.delta, instance.turn_radius, False, point, hx, hy,
                       hz, use_heading, residual, SLACK_TOLERANCE)


def _states(instance, route_rows):
    """(point, prefix length, heading, uncorrected error) after every correction of a route."""
    coords = instance.coordinates
    delta = instance.limits.delta
    heading = None
    length = vertical = horizontal = 0.0
    for previous, point in zip(route_rows, route_rows[1:]):
        leg, heading = _fly(heading, coords[previous], coords[point], instance.turn_radius)
        length += leg
        vertical += leg * delta
        horizontal += leg * delta
        if point == instance.b_index:
            return
        if instance.kinds[point] == KIND_V:
            vertical, residual = 0.0, horizontal
        else:
            horizontal, residual = 0.0, vertical
        yield point, length, heading, residual


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 100_000), radius=st.sampled_from([200.0, 1500.0, 4000.0]))
def test_the_bound_never_exceeds_any_completion_brute_force(seed, radius):
    """For every feasible route and every partial route of it: the prefix length plus the
    bound at its end (its heading, its uncorrected error) is at most the route's length."""
    instance = small_instance(seed, corrections=7, length=40_000.0, width=12_000.0, height=3_000.0, radius=radius)
    routes = all_routes(instance)
    assume(routes)
    rows = {int(i): k for k, i in enumerate(instance.ids)}
    cut = max(length for length, _, _ in routes) * (1 + 1e-9) + 1.0
    bound = turn_bound(instance, straight_bound(instance, upper_bound=cut), cut)
    assert bound.table.use
    at_a = _lookup(bound, instance, instance.a_index, None, 0.0)
    assert at_a <= min(routes)[0] + 1e-6
    for length, _, ids in routes:
        for point, prefix, heading, residual in _states(instance, [rows[int(i)] for i in ids]):
            assert prefix + _lookup(bound, instance, point, heading, residual) <= length + 1e-6


def test_the_bound_is_close_to_the_turn_aware_optimum_where_the_straight_one_is_not():
    """A 3,000-point corridor at R = 200 m: the turn-aware optimum is 194 m (0.04 %) above the
    straight one; the turn floors recover at least 90 % of that at A."""
    field = generate_field(3000, 1, layout="corridor").instance.with_options(turn_radius=200.0)
    result = solve_exact(field)
    assert result.optimal
    cut = result.length * (1 + 1e-9) + 1e-6
    straight = straight_bound(field, upper_bound=cut)
    at_a_straight = straight.lookup(field.a_index)
    at_a = _lookup(turn_bound(field, straight, cut), field, field.a_index, None, 0.0)
    assert at_a_straight < at_a <= result.length + 1e-6
    assert at_a - at_a_straight >= 0.9 * (result.length - at_a_straight)


def test_a_long_corridor_the_straight_bound_could_not_close_is_proven():
    """30,000 points along 4,910 km: with the straight cost-to-go alone the proof stopped at
    its 5,000,000 partial routes; after the quick pass with the straight bound alone, the turn
    floors close it in under 10,000 more."""
    field = generate_field(30000, 1, layout="corridor").instance.with_options(turn_radius=200.0)
    result = solve_exact(field)
    assert result.optimal and result.lower_bound == result.length
    assert result.length == pytest.approx(5_078_466.732027411, rel=1e-9)
    assert result.stats["turn_bound_labels"] > 0
    assert result.stats["partial_routes_expanded"] < QUICK_PROOF + 10_000


def test_a_proof_that_closes_quickly_builds_no_turn_floors(dataset1):
    result = solve_exact(dataset1.with_options(turn_radius=200.0))
    assert result.optimal and result.stats["partial_routes_expanded"] == 10
    assert result.stats["turn_bound_labels"] == 0


def test_the_paper_approximation_keeps_the_straight_bound():
    field = small_instance(3, radius=200.0)
    assert uses_turn_floors(field)
    assert not uses_turn_floors(field.with_options(approximate_turns=True))
    assert not uses_turn_floors(field.with_options(turn_radius=0.0))
    cut = 1e9
    assert not turn_bound(field.with_options(approximate_turns=True), straight_bound(field, upper_bound=cut),
                          cut).table.use


@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize("radius", [200.0, 1e6])
def test_coincident_points_and_huge_radii_match_brute_force(seed, radius):
    """Two correction points at one place (no direction between them) and a radius every
    leg is shorter than twice: the floors stay defined and the proof equals brute force."""
    from uavplan.instance import Instance

    base = small_instance(seed, corrections=7, length=40_000.0, width=12_000.0, height=3_000.0)
    coordinates = base.coordinates.copy()
    coordinates[2] = coordinates[1]
    coordinates[4] = coordinates[3] + 1e-9
    field = Instance(coordinates, base.kinds, base.unreliable, base.ids, base.limits, name="coincident",
                     turn_radius=radius)
    routes = all_routes(field)
    result = solve_exact(field)
    assert result.feasible == bool(routes)
    if routes:
        assert result.optimal and result.length == pytest.approx(min(routes)[0], rel=1e-12)
        cut = min(routes)[0] * (1 + 1e-9) + 1.0
        bound = turn_bound(field, straight_bound(field, upper_bound=cut), cut)
        assert _lookup(bound, field, field.a_index, None, 0.0) <= min(routes)[0] + 1e-6

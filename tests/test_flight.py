"""Leg geometry and candidate legs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from uavplan.flight import candidate_legs, distance_matrix, leg_length, turn_leg
from uavplan.experiments.generate import generate_field

unit = st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)).filter(lambda v: np.linalg.norm(v) > 0.1)
offset = st.tuples(st.floats(-5000, 5000), st.floats(-5000, 5000), st.floats(-5000, 5000))


@settings(max_examples=300, deadline=None)
@given(heading=unit, target=offset, radius=st.floats(1.0, 800.0))
def test_turn_leg_solves_the_turn_equation(heading, target, radius):
    u = np.array(heading) / np.linalg.norm(heading)
    q = np.array(target)
    chord = float(np.linalg.norm(q))
    if chord < 1.0:
        return
    length, angle, hx, hy, hz, nx, ny, nz = turn_leg(*u, 0.0, 0.0, 0.0, *q, radius, False)
    w = math.atan2(float(np.linalg.norm(np.cross(u, q))), float(u @ q))  # acos loses digits near 0
    tangent_squared = chord * chord - 2 * radius * chord * math.sin(w)
    if tangent_squared < -1e-6 * chord * chord:
        assert length == math.inf
        return
    if tangent_squared <= 1e-6 * chord * chord or w < 1e-6 or w > math.pi - 1e-6:
        return  # degenerate: target on the circle, dead ahead or straight behind
    assert length < math.inf
    # The equation L sin(t - w) = R (1 - cos t) holds at the returned angle ...
    assert chord * math.sin(angle - w) == pytest.approx(radius * (1 - math.cos(angle)), abs=1e-6 * chord)
    # ... which is the root just above w that a bracketing root finder finds.
    g = lambda t: chord * math.sin(t - w) - radius * (1 - math.cos(t))  # noqa: E731
    grid = np.linspace(w + 1e-12, w + math.pi, 20001)
    positive = np.flatnonzero([g(t) > 0 for t in grid])
    if positive.size == 0:
        return  # tangent within rounding of zero
    root = brentq(g, grid[max(positive[0] - 1, 0)], grid[positive[0]]) if positive[0] > 0 else w
    assert angle == pytest.approx(root, abs=1e-8)
    assert length == pytest.approx(radius * angle + math.sqrt(tangent_squared), rel=1e-12)
    assert length >= chord - 1e-9
    # The arrival heading points from the tangent point to q.
    tangent_point = radius * math.sin(angle) * u + radius * (1 - math.cos(angle)) * np.array([nx, ny, nz])
    direction = (q - tangent_point) / np.linalg.norm(q - tangent_point)
    np.testing.assert_allclose([hx, hy, hz], direction, atol=1e-7)


def test_turn_leg_special_cases():
    # Dead ahead: a straight leg.
    length, angle, *heading = turn_leg(1, 0, 0, 0, 0, 0, 1000, 0, 0, 200.0, False)[:5]
    assert length == 1000 and angle == 0 and heading == [1, 0, 0]
    # A right angle at distance L: t = pi/2 + asin(R / (L - R)).
    length, angle = turn_leg(1, 0, 0, 0, 0, 0, 0, 1000, 0, 200.0, False)[:2]
    assert angle == pytest.approx(math.pi / 2 + math.asin(200 / 800))
    assert length == pytest.approx(200 * angle + math.sqrt(1000**2 - 2 * 200 * 1000))
    # Inside the turning circle: impossible.
    assert turn_leg(1, 0, 0, 0, 0, 0, 0, 300, 0, 200.0, False)[0] == math.inf
    # The paper's Eq. (6) takes t = w: shorter than the exact leg.
    approximate = turn_leg(1, 0, 0, 0, 0, 0, 0, 1000, 0, 200.0, True)[0]
    assert approximate == pytest.approx(200 * math.pi / 2 + math.sqrt(1000**2 - 400 * 1000))
    assert approximate < length
    # Radius 0 is the chord.
    assert turn_leg(0, 1, 0, 0, 0, 0, 3, 4, 0, 0.0, False)[0] == 5.0


def test_leg_length_wrapper():
    length, heading = leg_length([0, 0, 0], [3, 4, 0])
    assert length == 5.0 and np.allclose(heading, [0.6, 0.8, 0])


def test_distance_matrix_matches_norms():
    points = np.random.default_rng(0).uniform(0, 1000, size=(20, 3))
    expected = np.linalg.norm(points[:, None] - points[None, :], axis=2)
    np.testing.assert_allclose(distance_matrix(points), expected, rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("points, seed", [(300, 1), (1500, 2)])
def test_candidate_legs_kdtree_equals_matrix(points, seed):
    instance = generate_field(points, seed, ensure_feasible=False).instance
    matrix = candidate_legs(instance, "matrix")
    kdtree = candidate_legs(instance, "kdtree")
    for name in ("indptr", "indices", "lengths", "reverse_indptr", "reverse_indices", "reverse_lengths"):
        np.testing.assert_array_equal(getattr(matrix, name), getattr(kdtree, name))


def test_candidate_legs_respect_radii(dataset1):
    legs = candidate_legs(dataset1)
    radii = np.array([dataset1.limits.leg_radius(int(k)) for k in dataset1.kinds])
    rows = np.repeat(np.arange(dataset1.n), np.diff(legs.indptr))
    assert np.all(legs.lengths <= radii[legs.indices])
    assert not np.any(legs.indices == dataset1.a_index)
    assert not np.any(rows == dataset1.b_index)
    # Every leg within the radius is there: compare with the full matrix.
    distances = distance_matrix(dataset1.coordinates)
    wanted = (distances <= radii[None, :]) & ~np.eye(dataset1.n, dtype=bool)
    wanted[:, dataset1.a_index] = False
    wanted[dataset1.b_index, :] = False
    assert legs.count == int(wanted.sum())

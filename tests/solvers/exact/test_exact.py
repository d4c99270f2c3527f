"""The exact solver: acceptance values on the competition data, brute force on small fields."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from oracle import all_routes, decimal_length, pareto_front, small_instance
from uavplan.config import ExactConfig
from uavplan.formats import load_instance
from uavplan.route import evaluate_route
from uavplan.solvers.exact import solve_exact, straight_bound

Q1_ROUTE = (0, 503, 200, 80, 237, 170, 278, 369, 214, 397, 612)
Q1_FEWEST = (0, 503, 294, 91, 607, 540, 250, 340, 277, 612)
Q2_ROUTE = (0, 163, 114, 8, 309, 305, 123, 45, 160, 92, 93, 61, 292, 326)


@pytest.mark.parametrize("suffix", ["csv", "xlsx"])
def test_dataset1_length(data_dir, suffix):
    instance = load_instance(data_dir / f"gmcm2019-f-dataset1.{suffix}")
    result = solve_exact(instance, ExactConfig(objective="length"))
    assert result.optimal is True and result.feasible
    assert round(result.length, 2) == 103_516.89
    assert result.corrections == 9
    assert result.route == Q1_ROUTE
    assert result.length == pytest.approx(float(decimal_length(instance, Q1_ROUTE)), rel=1e-14)


@pytest.mark.parametrize("suffix", ["csv", "xlsx"])
def test_dataset1_corrections_and_pareto(data_dir, suffix):
    instance = load_instance(data_dir / f"gmcm2019-f-dataset1.{suffix}")
    fewest = solve_exact(instance, ExactConfig(objective="corrections"))
    assert fewest.corrections == 8 and fewest.route == Q1_FEWEST and fewest.optimal
    # PROBLEM.md prints 104,861.07 m. The route's length in 50-digit arithmetic is
    # 104,861.06498 m: the printed figure is that value rounded twice (to .065, then .07).
    # We check the exact value strictly and the printed figure to its last digit.
    assert fewest.length == pytest.approx(float(decimal_length(instance, Q1_FEWEST)), rel=1e-14)
    assert round(fewest.length, 3) == 104_861.065 and abs(fewest.length - 104_861.07) < 0.01
    pareto = solve_exact(instance, ExactConfig(objective="pareto"))
    assert [entry.corrections for entry in pareto.front] == [9, 8]
    assert [entry.route for entry in pareto.front] == [Q1_ROUTE, Q1_FEWEST]
    assert round(pareto.front[0].length, 2) == 103_516.89
    assert pareto.front[1].length == fewest.length


@pytest.mark.parametrize("suffix", ["csv", "xlsx"])
def test_dataset2(data_dir, suffix):
    instance = load_instance(data_dir / f"gmcm2019-f-dataset2.{suffix}")
    for objective in ("length", "corrections"):
        result = solve_exact(instance, ExactConfig(objective=objective))
        assert round(result.length, 2) == 109_342.28 and result.corrections == 12
        assert result.route == Q2_ROUTE
    pareto = solve_exact(instance, ExactConfig(objective="pareto"))
    assert [(e.corrections, round(e.length, 2)) for e in pareto.front] == [(12, 109_342.28)]


def test_solver_route_evaluates_to_its_length(dataset1, dataset2):
    for instance in (dataset1, dataset2):
        result = solve_exact(instance)
        evaluation = evaluate_route(instance, result.route)
        assert evaluation.feasible and evaluation.length == result.length


def test_backward_bound_agrees_with_forward(dataset1, dataset2):
    for instance in (dataset1, dataset2):
        bound = straight_bound(instance)
        assert bound.lookup(instance.a_index) == pytest.approx(solve_exact(instance).length, rel=1e-12)


@pytest.mark.parametrize("which", [1, 2])
def test_turn_aware_official_optimum_is_proven(dataset1, dataset2, which):
    instance = (dataset1 if which == 1 else dataset2).with_options(turn_radius=200.0)
    straight = solve_exact(dataset1 if which == 1 else dataset2)
    result = solve_exact(instance)
    assert result.optimal is True
    assert result.lower_bound == result.length
    assert result.length >= straight.length
    # A few dozen partial routes at most, with the exact straight cost-to-go as bound.
    assert result.stats["partial_routes_expanded"] <= 60
    evaluation = evaluate_route(instance, result.route)
    assert evaluation.feasible and evaluation.length == pytest.approx(result.length, rel=1e-12)
    # The same route flown with R = 0 is its straight length: the chords, summed in 50 digits.
    flown_straight = evaluate_route(instance.with_options(turn_radius=0.0), result.route).length
    assert flown_straight == pytest.approx(float(decimal_length(instance, result.route)), rel=1e-14)
    assert flown_straight < result.length
    assert result.length - straight.length < 200  # a few arcs of R = 200 m


def test_turn_aware_values_recorded(dataset1, dataset2):
    """Values measured by this solver (proven optimal), kept as regression values."""
    one = solve_exact(dataset1.with_options(turn_radius=200.0))
    two = solve_exact(dataset2.with_options(turn_radius=200.0))
    assert round(one.length, 2) == 103_563.19 and one.route == Q1_ROUTE
    assert round(two.length, 2) == 109_467.71 and two.route == Q2_ROUTE
    pareto = solve_exact(dataset1.with_options(turn_radius=200.0), ExactConfig(objective="pareto"))
    assert [(e.corrections, round(e.length, 2)) for e in pareto.front] == [(9, 103_563.19), (8, 104_876.18)]
    assert pareto.optimal is True


def test_infeasible_instance_says_why():
    instance = small_instance(1, corrections=3, length=200_000.0)
    result = solve_exact(instance)
    assert not result.feasible and result.route == () and math.isinf(result.length)
    assert "B is farther than theta/delta = 30,000 m from every point that can be reached" in result.message
    assert result.optimal is True  # infeasibility is proven


def _check_against_brute_force(instance):
    routes = all_routes(instance)
    result = solve_exact(instance)
    if not routes:
        assert not result.feasible
        return
    best = min(routes)
    assert result.feasible
    assert result.length == pytest.approx(best[0], rel=1e-12)
    assert result.optimal is True
    assert evaluate_route(instance, result.route).feasible
    if instance.turn_radius == 0:
        front = solve_exact(instance, ExactConfig(objective="pareto")).front
        expected = pareto_front(routes)
        assert [(e.corrections) for e in front] == [c for c, _ in expected]
        for entry, (_, length) in zip(front, expected):
            assert entry.length == pytest.approx(length, rel=1e-12)
        fewest = solve_exact(instance, ExactConfig(objective="corrections"))
        assert (fewest.corrections, pytest.approx(fewest.length, rel=1e-12)) == expected[-1]


@settings(max_examples=120, deadline=None)
@given(seed=st.integers(0, 100_000))
def test_exact_matches_brute_force_straight(seed):
    _check_against_brute_force(small_instance(seed, corrections=8, length=40_000.0, width=12_000.0, height=3_000.0))


@settings(max_examples=80, deadline=None)
@given(seed=st.integers(0, 100_000), radius=st.sampled_from([200.0, 1500.0, 4000.0]))
def test_exact_matches_brute_force_turn_aware(seed, radius):
    _check_against_brute_force(small_instance(seed, corrections=7, length=40_000.0, width=12_000.0, height=3_000.0,
                                              radius=radius))


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 100_000))
def test_turn_aware_pareto_matches_brute_force(seed):
    instance = small_instance(seed, corrections=7, length=40_000.0, width=12_000.0, height=3_000.0, radius=1500.0)
    expected = pareto_front(all_routes(instance))
    result = solve_exact(instance, ExactConfig(objective="pareto"))
    got = [(e.corrections, e.length) for e in result.front] if result.feasible else []
    assert [c for c, _ in got] == [c for c, _ in expected]
    assert all(a == pytest.approx(b, rel=1e-12) for (_, a), (_, b) in zip(got, expected))


@pytest.mark.parametrize("seed", [731, 1025])
def test_elementarity_is_enforced(seed):
    """Fields where the relaxed label setting returns a route through a point twice: seed 731
    has a shorter elementary route, seed 1025 none at all."""
    instance = small_instance(seed, corrections=8, length=40_000.0, width=12_000.0, height=3_000.0)
    result = solve_exact(instance)
    assert result.stats["critical_points"] >= 1
    routes = all_routes(instance)
    if routes:
        assert result.length == pytest.approx(min(routes)[0], rel=1e-12)
        assert len(set(result.route)) == len(result.route)
    else:
        assert not result.feasible


def test_matrix_and_kdtree_give_the_same_optimum(dataset1, dataset2):
    for instance in (dataset1, dataset2):
        matrix = solve_exact(instance, ExactConfig(legs="matrix"))
        kdtree = solve_exact(instance, ExactConfig(legs="kdtree"))
        assert matrix.route == kdtree.route and matrix.length == kdtree.length

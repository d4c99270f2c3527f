"""Unreliable correction points: exact probabilities, robust planning, the reliability front."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from oracle import all_routes, small_instance, success_probability_by_enumeration
from uavplan.cli import main
from uavplan.config import ExactConfig
from uavplan.route import evaluate_route
from uavplan.solvers import make_config, solve
from uavplan.solvers.exact import solve_exact
from uavplan.probability import all_fail_feasible, success_probability

Q1_ROUTE = [0, 503, 200, 80, 237, 170, 278, 369, 214, 397, 612]


def _random_route(instance, data):
    middle = data.draw(st.permutations(list(range(1, instance.n - 1))))
    size = data.draw(st.integers(0, instance.n - 2))
    return [0, *middle[:size], instance.n - 1]


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(0, 100_000), p=st.sampled_from([0.8, 0.5, 0.95]), residual=st.sampled_from([5.0, 0.5, 12.0]),
       radius=st.sampled_from([0.0, 1500.0]), data=st.data())
def test_exact_probability_equals_enumeration(seed, p, residual, radius, data):
    instance = small_instance(seed, corrections=8, length=40_000.0, width=12_000.0, height=3_000.0, radius=radius,
                              unreliable_share=0.6).with_options(p_success=p, fail_residual=residual)
    route = _random_route(instance, data)
    assert success_probability(instance, route) == pytest.approx(success_probability_by_enumeration(instance, route),
                                                                 abs=1e-12)


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(0, 100_000), data=st.data())
def test_probability_one_exactly_when_all_fail_is_feasible(seed, data):
    instance = small_instance(seed, corrections=8, length=40_000.0, width=12_000.0, height=3_000.0,
                              unreliable_share=0.6)
    route = _random_route(instance, data)
    probability = success_probability(instance, route)
    assert (probability == pytest.approx(1.0, abs=1e-12)) == all_fail_feasible(instance, route)
    assert (probability > 0) == evaluate_route(instance, route, probability=False).feasible


def test_q1_route_probability(dataset1):
    assert success_probability(dataset1, Q1_ROUTE) == pytest.approx(0.512, abs=1e-12)
    assert evaluate_route(dataset1, Q1_ROUTE).success_probability == pytest.approx(0.512, abs=1e-12)
    # Three unreliable points on the route can fail fatally: 0.8 ** 3.
    assert solve_exact(dataset1).success_probability == pytest.approx(0.512, abs=1e-12)


def test_probability_without_unreliable_points_is_one(dataset1):
    reliable = dataset1.with_options(unreliable=np.zeros(dataset1.n, dtype=bool))
    assert solve_exact(reliable).success_probability is None  # no unreliable points: not computed
    from uavplan.output import result_to_dict

    assert result_to_dict(reliable, solve_exact(reliable))["success_probability"] == 1.0


@settings(max_examples=100, deadline=None)
@given(seed=st.integers(0, 100_000), radius=st.sampled_from([0.0, 0.0, 1500.0]))
def test_robust_optimum_equals_brute_force(seed, radius):
    instance = small_instance(seed, corrections=8 if radius == 0 else 7, length=40_000.0, width=12_000.0,
                              height=3_000.0, radius=radius, unreliable_share=0.5)
    routes = all_routes(instance, robust=True)
    result = solve_exact(instance, ExactConfig(objective="robust"))
    fewest = solve_exact(instance, ExactConfig(objective="robust-corrections"))
    if not routes:
        assert not result.feasible and not fewest.feasible
        return
    assert result.length == pytest.approx(min(routes)[0], rel=1e-12) and result.optimal
    assert result.success_probability == pytest.approx(1.0) or not instance.has_unreliable
    expected = min(routes, key=lambda r: (r[1], r[0]))
    assert (fewest.corrections, fewest.length) == (expected[1], pytest.approx(expected[0], rel=1e-12))


@pytest.mark.parametrize("which", [1, 2])
@pytest.mark.parametrize("radius", [0.0, 200.0])
def test_robust_routes_on_the_official_datasets(dataset1, dataset2, which, radius):
    instance = (dataset1 if which == 1 else dataset2).with_options(turn_radius=radius)
    nominal = solve_exact(instance)
    robust = solve_exact(instance, ExactConfig(objective="robust"))
    assert robust.optimal and robust.success_probability == pytest.approx(1.0, abs=1e-12)
    assert all_fail_feasible(instance, robust.route)
    assert robust.length >= nominal.length


def _front_by_enumeration(instance):
    front = []
    for length, _, route in sorted(all_routes(instance), key=lambda r: (r[0], r[1])):
        probability = success_probability(instance, route)
        if not front or probability > front[-1][0] + 1e-12:
            front.append((probability, length))
    return front


def _assert_front_equals(result, expected):
    """The result's (probability, length) front is ``expected``, point by point."""
    got = [(entry.success_probability, entry.length) for entry in result.front] if result.feasible else []
    assert len(got) == len(expected)
    for (p_got, l_got), (p_expected, l_expected) in zip(got, expected):
        assert p_got == pytest.approx(p_expected, abs=1e-12) and l_got == pytest.approx(l_expected, rel=1e-12)


@settings(max_examples=80, deadline=None)
@given(seed=st.integers(0, 100_000), p=st.sampled_from([0.8, 0.6]), residual=st.sampled_from([5.0, 1.0]))
def test_reliability_front_equals_exhaustive_search(seed, p, residual):
    instance = small_instance(seed, corrections=8, length=40_000.0, width=12_000.0, height=3_000.0,
                              unreliable_share=0.6).with_options(p_success=p, fail_residual=residual)
    expected = _front_by_enumeration(instance)
    result = solve_exact(instance, ExactConfig(objective="reliability"))
    _assert_front_equals(result, expected)


def test_official_fronts(dataset1, dataset2):
    one = solve_exact(dataset1, ExactConfig(objective="reliability"))
    assert [(round(e.success_probability, 6), round(e.length, 2)) for e in one.front] == [
        (0.512, 103_516.89), (0.8, 104_065.88), (1.0, 104_827.38)]
    two = solve_exact(dataset2, ExactConfig(objective="reliability"))
    assert len(two.front) > 10
    probabilities = [e.success_probability for e in two.front]
    lengths = [e.length for e in two.front]
    assert np.all(np.diff(probabilities) > 0) and np.all(np.diff(lengths) > 0)
    assert two.front[0].length == pytest.approx(solve_exact(dataset2).length, rel=1e-12)
    assert two.front[-1].length == pytest.approx(solve_exact(dataset2, ExactConfig(objective="robust")).length,
                                                 rel=1e-12)
    assert two.success_probability == 1.0 and two.route == two.front[-1].route


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 100_000), radius=st.sampled_from([200.0, 2_000.0, 5_000.0]),
       p=st.sampled_from([0.8, 0.6]))
def test_turn_aware_front_equals_exhaustive_search(seed, radius, p):
    instance = small_instance(seed, corrections=8, length=40_000.0, width=12_000.0, height=3_000.0,
                              unreliable_share=0.6, radius=radius).with_options(p_success=p)
    expected = _front_by_enumeration(instance)
    result = solve_exact(instance, ExactConfig(objective="reliability"))
    _assert_front_equals(result, expected)
    if result.feasible:
        assert result.optimal and all(entry.route[0] == 0 for entry in result.front)


def test_turn_aware_fronts_on_the_official_datasets(dataset1, dataset2):
    for instance, first in ((dataset1, (0.512, 103_563.19)), (dataset2, (0.107374, 109_467.71))):
        turning = instance.with_options(turn_radius=200.0)
        front = solve_exact(turning, ExactConfig(objective="reliability"))
        assert front.optimal and (round(front.front[0].success_probability, 6), round(front.front[0].length, 2)) == first
        assert front.front[0].length == pytest.approx(solve_exact(turning).length, rel=1e-12)
        robust = solve_exact(turning, ExactConfig(objective="robust"))
        assert front.front[-1].success_probability == 1.0
        assert front.front[-1].length == pytest.approx(robust.length, rel=1e-12)
        for entry in front.front:  # each point re-evaluated in the turn-aware model
            assert success_probability(turning, entry.route) == pytest.approx(entry.success_probability, abs=1e-12)
    assert len(solve_exact(dataset2.with_options(turn_radius=200.0), ExactConfig(objective="reliability")).front) == 17


@pytest.mark.parametrize("seed", [3, 11, 29])
def test_turn_aware_front_at_radius_zero_is_the_straight_front(seed, dataset1):
    from uavplan.solvers.exact.front import _search, _turn_aware_search

    for instance in (small_instance(seed, corrections=8, length=40_000.0, width=12_000.0, height=3_000.0,
                                    unreliable_share=0.6), dataset1):
        config = ExactConfig(objective="reliability")
        straight = _search(instance, config)
        branch = _turn_aware_search(instance, config)
        values = [(float(straight[0]["length"][label]), float(straight[0]["probability"][label]))
                  for _, label in straight[1]]
        again = [(float(branch[0]["length"][label]), float(branch[0]["probability"][label])) for _, label in branch[1]]
        assert len(values) == len(again) and branch[2]
        for (l1, p1), (l2, p2) in zip(values, again):
            assert l1 == pytest.approx(l2, rel=1e-12) and p1 == pytest.approx(p2, abs=1e-12)


def test_metaheuristics_accept_the_reliability_objective(dataset1):
    exact = solve_exact(dataset1, ExactConfig(objective="robust"))
    result = solve("gavns+", dataset1, make_config("gavns+", objective="reliability"), seed=0)
    assert result.success_probability == pytest.approx(1.0) and result.length == pytest.approx(exact.length, rel=1e-12)
    assert result.history.best_probability is not None and result.history.best_probability[-1] == pytest.approx(1.0)
    for algorithm in ("ga", "gavns"):
        run = solve(algorithm, dataset1, make_config(algorithm, objective="reliability", generations=60), seed=1)
        plain = solve(algorithm, dataset1, make_config(algorithm, generations=60), seed=1)
        assert run.feasible and run.success_probability >= plain.success_probability
        assert run.success_probability == pytest.approx(success_probability(dataset1, run.route), abs=1e-12)


def test_p_success_and_fail_residual_change_the_answer(dataset1):
    assert success_probability(dataset1.with_options(p_success=0.5), Q1_ROUTE) == pytest.approx(0.125)
    assert success_probability(dataset1.with_options(p_success=1.0), Q1_ROUTE) == 1.0
    lenient = dataset1.with_options(fail_residual=0.0)  # a failure leaves no error: always harmless
    assert success_probability(lenient, Q1_ROUTE) == 1.0


def test_cli_reliability(capsys, data_dir):
    code = main(["solve", str(data_dir / "gmcm2019-f-dataset2.csv"), "--objective", "reliability", "--json", "-"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and len(data["front"]) > 10
    assert all("success_probability" in entry for entry in data["front"])
    assert data["success_probability"] == 1.0
    code = main(["solve", str(data_dir / "gmcm2019-f-dataset1.csv"), "--objective", "robust", "--json", "-",
                 "--p-success", "0.9", "--fail-residual", "5"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and data["success_probability"] == 1.0 and data["unreliable_model"]["p_success"] == 0.9
    code = main(["evaluate", str(data_dir / "gmcm2019-f-dataset1.csv"), "--route", ",".join(map(str, Q1_ROUTE)),
                 "--p-success", "0.5"])
    assert code == 0 and "success probability: 0.125" in capsys.readouterr().out
    code = main(["solve", str(data_dir / "gmcm2019-f-dataset1.csv"), "--p-success", "1.5"])
    assert code == 2 and "success probability must lie in [0, 1]" in capsys.readouterr().err


@pytest.mark.parametrize("seed, points", [(67, 3), (143, 3), (242, 4)])
def test_multi_point_fronts_equal_exhaustive_search(seed, points):
    instance = small_instance(seed, corrections=8, length=40_000.0, width=12_000.0, height=3_000.0,
                              unreliable_share=0.6)
    expected = _front_by_enumeration(instance)
    result = solve_exact(instance, ExactConfig(objective="reliability"))
    assert len(result.front) == len(expected) == points
    for entry, (probability, length) in zip(result.front, expected):
        assert entry.success_probability == pytest.approx(probability, abs=1e-12)
        assert entry.length == pytest.approx(length, rel=1e-12)


@pytest.mark.parametrize("seed", [385, 1482])
def test_front_search_ends_on_fields_with_relaxation_cycles(seed):
    """Seed 385 once looped for ever: a cycle through reliable points keeps the probability
    and its error states need not be dominated. The depth bound ends the search and the cycle
    points become elementary; the front still equals exhaustive search."""
    instance = small_instance(seed, corrections=8, length=40_000.0, width=12_000.0, height=3_000.0,
                              unreliable_share=0.6)
    result = solve_exact(instance, ExactConfig(objective="reliability"))
    expected = _front_by_enumeration(instance)
    assert [(round(e.success_probability, 12), round(e.length, 6)) for e in result.front] == [
        (round(p, 12), round(length, 6)) for p, length in expected]
    assert result.optimal is True

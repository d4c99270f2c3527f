"""The adaptive policy with a turning radius (and climb and descent limits): brute force over
every policy on small fields, the official dataset 1 at R = 200 and for the motorglider, and
what it does not search (policies that may not arrive)."""

from __future__ import annotations

import math

import pytest

from oracle import best_policy_by_brute_force, small_instance
from uavplan import load_instance, solve
from uavplan.config import AdaptiveConfig
from uavplan.errors import ConfigError
from uavplan.policy import evaluate_policy
from uavplan.solvers.exact.adaptive import optimal_turning_policy

STRAIGHT_POLICY_D1 = 104_019.50  # dataset 1's straight-leg adaptive policy (test_adaptive)
ROUTE_R200_D1 = 103_563.19  # dataset 1's shortest route at R = 200 (the library's certificate)


def _small(seed, p, residual, limits=None, margin=0.0, heading=None):
    instance = small_instance(seed, corrections=6, length=40_000.0, width=12_000.0, height=3_000.0,
                              unreliable_share=0.6, radius=200.0)
    if limits is not None:
        instance = instance.with_options(max_climb=limits[0], max_descent=limits[1])
    return instance.with_options(p_success=p, fail_residual=residual, tracking_margin=margin,
                                 initial_heading=heading)


CASES = [(seed, p, residual, limits) for seed in range(24) for p, residual in ((0.5, 1.0), (0.8, 5.0))
         for limits in (None, (8.0, 8.0))]


def test_the_turn_aware_policy_is_the_best_of_every_policy_on_small_fields():
    proven = 0
    for seed, p, residual, limits in CASES:
        instance = _small(seed, p, residual, limits)
        found = optimal_turning_policy(instance)
        probability, weighted = best_policy_by_brute_force(instance)
        if found.root is None:
            # it searches the policies that always arrive: none, or it would have found it
            assert not found.complete and probability < 1.0 - 1e-12, (seed, p, residual, limits)
            continue
        proven += 1
        flown = evaluate_policy(instance, found.root)
        assert found.complete and probability == pytest.approx(1.0, abs=1e-12)
        assert flown.probability == pytest.approx(1.0, abs=1e-12) and not flown.revisits
        assert flown.expected_length == pytest.approx(weighted, rel=1e-9), (seed, p, residual, limits)
        assert flown.expected_length == pytest.approx(found.expected_weighted, rel=1e-12)
    assert proven >= 25  # of the 96 cases: enough to mean something (measured: 31)


@pytest.mark.parametrize("margin, heading", [(150.0, None), (0.0, (0.0, 1.0, 0.0)), (60.0, (-1.0, 0.0, 0.0))])
def test_a_tracking_margin_and_an_initial_heading_are_flown_as_brute_force_flies_them(margin, heading):
    proven = 0
    for seed in range(16):
        instance = _small(seed, 0.5, 1.0, margin=margin, heading=heading)
        found = optimal_turning_policy(instance)
        probability, weighted = best_policy_by_brute_force(instance)
        if found.root is None:
            assert probability < 1.0 - 1e-12
            continue
        proven += 1
        assert evaluate_policy(instance, found.root).expected_length == pytest.approx(weighted, rel=1e-9)
    assert proven >= 3


def test_dataset_1_at_r_200_is_proven_and_above_both_bounds():
    field = load_instance("gmcm2019-1").with_options(turn_radius=200.0)
    found = solve(field, "adaptive")
    assert found.optimal and found.evaluation.probability == 1.0 and not found.evaluation.revisits
    expected = found.evaluation.expected_length
    assert expected >= STRAIGHT_POLICY_D1 and expected >= ROUTE_R200_D1
    assert expected == pytest.approx(104_065.97, abs=0.01)
    assert found.lower_bound == pytest.approx(expected, rel=1e-12)
    # the straight optimum's policy flown with turns is a policy of this model: no shorter
    straight = solve(load_instance("gmcm2019-1"), "adaptive").root
    flown = evaluate_policy(field, straight)
    assert flown.probability < 1.0 or flown.expected_length >= expected * (1 - 1e-12)


def test_dataset_1_for_the_motorglider_is_proven():
    from uavplan.aircraft import aircraft

    glider = aircraft("motorglider")
    field = load_instance("gmcm2019-1").with_options(
        turn_radius=glider.turn_radius_m, max_climb=glider.max_climb_deg, max_descent=glider.max_descent_deg,
        tracking_margin=glider.tracking_margin_m)
    found = solve(field, "adaptive")
    assert found.optimal and found.evaluation.probability == 1.0
    assert found.evaluation.expected_length == pytest.approx(105_005.93, abs=0.01)


def test_no_probability_1_policy_is_said_not_proven():
    # Some policy arrives, none always does: the turn-aware search does not cover it, and says so.
    case = next((seed, p, residual, limits) for seed, p, residual, limits in CASES
                if 0.0 < best_policy_by_brute_force(_small(seed, p, residual, limits))[0] < 1.0 - 1e-12)
    found = solve(_small(*case), "adaptive")
    assert found.root is None and not found.optimal
    assert "searched among policies that always arrive" in found.message


def test_a_field_where_nothing_arrives_is_proven_to_have_no_policy():
    # No route reaches B even with every correction succeeding: that is proven, and said.
    case = next((seed, p, residual, limits) for seed, p, residual, limits in CASES
                if best_policy_by_brute_force(_small(seed, p, residual, limits))[0] == 0.0)
    found = solve(_small(*case), "adaptive")
    assert found.root is None and found.optimal
    assert found.message.startswith("no route reaches B even when every correction succeeds: ")


def test_revisits_with_a_turning_radius_are_refused():
    with pytest.raises(ConfigError, match="drop --allow-revisits"):
        solve(load_instance("gmcm2019-1").with_options(turn_radius=200.0), "adaptive",
              config=AdaptiveConfig(allow_revisits=True))


def test_a_stopped_tree_search_says_so_and_keeps_its_bound():
    field = load_instance("gmcm2019-1").with_options(turn_radius=200.0)
    found = optimal_turning_policy(field, max_states=50)
    assert found.root is None and not found.complete and "limit of 50 states" in found.reason
    assert 0 < found.lower_bound <= 104_065.98 and math.isfinite(found.lower_bound)

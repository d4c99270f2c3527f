"""The tracking margin: every solver plans so that each check holds when every leg is flown up
to M metres longer, against the brute-force oracle (which adds M to each leg itself), and a
margin of 0 changes nothing."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from oracle import all_routes, best_policy_by_brute_force, small_instance
from uavplan import load_instance, solve
from uavplan.config import ExactConfig
from uavplan.errors import InstanceError
from uavplan.instance import KIND_B, KIND_H, KIND_V, arrival_passes
from uavplan.model import FlightModel
from uavplan.route import evaluate_route
from uavplan.solvers.exact import solve_exact


def _lengthened_flight_passes(instance, route, margin):
    """Every check of ``route`` with each leg ``margin`` metres longer, written out here."""
    legs = evaluate_route(instance.with_options(tracking_margin=0.0), route).leg_lengths
    lim = instance.limits.as_tuple()
    vertical = horizontal = 0.0
    for leg, point in zip(legs, route[1:]):
        vertical += (leg + margin) * lim[5]
        horizontal += (leg + margin) * lim[5]
        kind = int(instance.kinds[instance.index_of(point)])
        if not arrival_passes(kind, vertical, horizontal, lim):
            return False
        if kind == KIND_V:
            vertical = 0.0
        elif kind == KIND_H:
            horizontal = 0.0
        elif kind == KIND_B:
            break
    return True


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 100_000), margin=st.sampled_from([0.0, 500.0, 2_000.0, 5_000.0]),
       radius=st.sampled_from([0.0, 2_000.0]))
def test_the_exact_optimum_with_a_margin_is_the_oracles(seed, margin, radius):
    instance = small_instance(seed, radius=radius).with_options(tracking_margin=margin)
    routes = all_routes(instance)
    found = solve_exact(instance)
    if not routes:
        assert not found.feasible
        return
    best = min(routes)[0]
    assert found.feasible and found.optimal and math.isclose(found.length, best, rel_tol=1e-9)
    assert _lengthened_flight_passes(instance, list(found.route), margin)


def test_a_margin_of_zero_changes_nothing_and_margins_cost_length():
    field = load_instance("gmcm2019-1")
    plain = solve(field)
    assert solve(field.with_options(tracking_margin=0.0)).route == plain.route
    planned = solve(field.with_options(tracking_margin=200.0))
    assert planned.length > plain.length and planned.optimal
    assert _lengthened_flight_passes(field, list(planned.route), 200.0)
    assert not _lengthened_flight_passes(field, list(plain.route), 200.0)  # the plain optimum breaks a check
    assert not evaluate_route(field.with_options(tracking_margin=200.0), plain.route).feasible


@pytest.mark.parametrize("algorithm", ["ga", "gavns", "gavns+"])
def test_metaheuristics_plan_with_the_margin(algorithm):
    field = load_instance("gmcm2019-1").with_options(tracking_margin=200.0)
    found = solve(field, algorithm, seed=3, generations=30)
    assert found.feasible and _lengthened_flight_passes(field, list(found.route), 200.0)


@pytest.mark.parametrize("objective", ["robust", "reliability"])
def test_robust_routes_and_fronts_plan_with_the_margin(objective):
    field = load_instance("gmcm2019-2").with_options(tracking_margin=500.0)
    found = solve_exact(field, ExactConfig(objective=objective))
    routes = [entry.route for entry in found.front] if found.front else [found.route]
    assert routes and all(_lengthened_flight_passes(field, list(route), 500.0) for route in routes)


@pytest.mark.parametrize("seed, margin", [(192, 100.0), (248, 300.0), (784, 200.0)])
def test_the_adaptive_policy_with_a_margin_is_the_oracles(seed, margin):
    from uavplan.policy import evaluate_policy

    instance = small_instance(seed, corrections=6, length=40_000.0, unreliable_share=0.6).with_options(
        tracking_margin=margin)
    found = solve(instance, "adaptive")
    probability, weighted = best_policy_by_brute_force(instance)
    assert found.optimal
    if found.root is None:
        assert probability == 0.0
        return
    outcome = evaluate_policy(instance, found.root)
    assert outcome.probability == pytest.approx(probability, abs=1e-12)
    if probability > 0:
        assert outcome.expected_length == pytest.approx(weighted / probability, rel=1e-9)


@pytest.mark.parametrize("margin", [-1.0, float("nan"), float("inf"), "far"])
def test_a_bad_margin_is_refused(margin):
    with pytest.raises(InstanceError, match="tracking margin must be a non-negative number"):
        FlightModel(0.0, tracking_margin=margin)


def test_the_cli_plans_records_and_checks_with_the_margin(tmp_path, capsys, monkeypatch):
    import json

    from commands import run_cli

    monkeypatch.chdir(tmp_path)
    code, out, _ = run_cli(capsys, "solve", "gmcm2019-1", "--tracking-margin", "200", "--json", "-")
    data = json.loads(out)
    assert code == 0 and round(data["length_m"], 2) == 103_830.19
    assert data["flight_model"]["tracking_margin_m"] == 200.0
    (tmp_path / "run.json").write_text(out)
    code, out, _ = run_cli(capsys, "evaluate", "gmcm2019-1", "--route", ",".join(map(str, data["route"])),
                           "--tracking-margin", "500", "--json", "-")
    assert code == 0 and json.loads(out)["feasible"] is True
    code, _, err = run_cli(capsys, "solve", "gmcm2019-1", "--tracking-margin", "-5")
    assert code == 2 and "--tracking-margin must be a non-negative number of metres" in err
    assert np.isfinite(data["length_m"])

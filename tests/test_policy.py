"""A policy in flight: the mission to fly after the outcomes seen so far (policy_branch), against
an independent walk of every outcome of small policies; and what it refuses."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from oracle import small_instance
from uavplan import load_instance
from uavplan.errors import RouteError
from uavplan.instance import KIND_B, KIND_H, KIND_V
from uavplan.policy import PolicyNode, policy_branch, policy_of_route
from uavplan.solvers.exact.adaptive import solve_adaptive


def _failure_events(instance, root):
    """Every failed correction some flight of ``root`` meets, walked outcome by outcome (no
    code of uavplan.policy; with a turning radius each leg flown from the heading its branch
    arrived with): (outcomes so far, the failed node, errors it leaves, probability, heading)."""
    from uavplan.flight import fly_leg

    lim = instance.limits.as_tuple()
    p, residual = instance.p_success, instance.fail_residual
    turning = instance.flight.turning
    events = []
    # (the point just left, the node flown to next, outcomes so far, errors leaving, probability,
    # the heading leaving)
    stack = [(root.point, root.success, (), (0.0, 0.0), 1.0, instance.initial_heading)]
    while stack:
        left, node, outcomes, (v, h), mass, heading = stack.pop()
        if turning:
            d, heading = fly_leg(instance, instance.index_of(left), instance.index_of(node.point), heading)
        else:
            d = float(np.linalg.norm(instance.coordinates[instance.index_of(node.point)]
                                     - instance.coordinates[instance.index_of(left)]))
        v, h = v + (d + instance.tracking_margin) * lim[5], h + (d + instance.tracking_margin) * lim[5]
        row = instance.index_of(node.point)
        kind = int(instance.kinds[row])
        if kind == KIND_B:
            continue
        unreliable = bool(instance.unreliable[row])
        good = (0.0, h) if kind == KIND_V else (v, 0.0)
        stack.append((node.point, node.success, outcomes + (((node.point, True),) if unreliable else ()), good,
                      mass * (p if unreliable else 1.0), heading))
        if unreliable and node.failure is not None:
            bad = (min(v, residual), h) if kind == KIND_V else (v, min(h, residual))
            failed = outcomes + ((node.point, False),)
            events.append((failed, node, bad, mass * (1 - p), heading))
            stack.append((node.point, node.failure, failed, bad, mass * (1 - p), heading))
    return events


def _chain(node):
    route = []
    while node is not None:
        route.append(node.point)
        node = node.success
    return tuple(route)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 100_000), p=st.sampled_from([0.8, 0.5]), residual=st.sampled_from([5.0, 12.0]))
def test_every_failure_of_a_small_policy_leads_to_its_branch(seed, p, residual):
    instance = small_instance(seed, corrections=6, length=40_000.0, width=12_000.0, height=3_000.0,
                              unreliable_share=0.6).with_options(p_success=p, fail_residual=residual)
    found = solve_adaptive(instance)
    if found.root is None:
        return
    for outcomes, node, errors, mass, _ in _failure_events(instance, found.root):
        expected_route = (node.point,) + _chain(node.failure)
        failures_only = [(point, ok) for point, ok in outcomes if not ok]
        for given_outcomes in (list(outcomes), failures_only):
            branch = policy_branch(instance, found.root, given_outcomes)
            assert branch.route == expected_route and branch.start == node.point
            assert branch.failures == tuple(point for point, _ in failures_only)
            assert branch.start_errors == pytest.approx(errors, abs=1e-9)
            if given_outcomes is not failures_only:
                assert branch.probability == pytest.approx(mass, rel=1e-12)
            assert branch.evaluation.feasible  # the solver's policies only fly on where they arrive


def test_no_outcome_is_the_nominal_mission():
    field = load_instance("gmcm2019-1")
    route = [0, 503, 200, 80, 237, 170, 278, 369, 214, 397, 612]
    branch = policy_branch(field, policy_of_route(field, route), [])
    assert branch.route == tuple(route) and not branch.continuation and branch.probability == 1.0
    assert branch.evaluation.length == pytest.approx(103_516.886, abs=1e-3)


def test_outcomes_off_the_branch_are_refused_by_name():
    field = load_instance("gmcm2019-1")
    policy = policy_of_route(field, [0, 503, 200, 80, 237, 170, 278, 369, 214, 397, 612])
    cases = [([(999, False)], "point 999 is not ahead on the nominal mission"),
             ([(200, False), (503, True)], "point 503 is not ahead on the continuation after 200"),
             ([(200, False), (200, False)], "point 200 is not ahead on the continuation after 200"),
             ([(170, False)], "point 170 is reliable; its correction does not fail"),
             ([(612, True)], "B makes no correction"),
             ([(503, False), (80, True)], "fails its check at point 80")]
    for outcomes, message in cases:
        with pytest.raises(RouteError, match=message):
            policy_branch(field, policy, outcomes)


def test_an_outcome_after_giving_up_is_refused():
    field = load_instance("gmcm2019-1")
    b = PolicyNode(612)
    gives_up = PolicyNode(0, PolicyNode(200, PolicyNode(80, PolicyNode(237, PolicyNode(170, PolicyNode(278, PolicyNode(
        369, PolicyNode(214, PolicyNode(397, b)))))))))  # 200 fails: no continuation
    branch = policy_branch(field, gives_up, [(200, False)])
    assert branch.gives_up and branch.evaluation is None and math.isclose(branch.probability, 0.2)
    with pytest.raises(RouteError, match="gives up after the failed correction at 200"):
        policy_branch(field, gives_up, [(200, False), (80, True)])


def test_with_a_turning_radius_a_continuation_leaves_with_the_heading_it_passed_its_point_with():
    from uavplan.aircraft import aircraft

    glider = aircraft("motorglider")
    field = load_instance("gmcm2019-1").with_options(
        turn_radius=glider.turn_radius_m, max_climb=glider.max_climb_deg, max_descent=glider.max_descent_deg,
        tracking_margin=glider.tracking_margin_m)
    root = solve_adaptive(field).root
    events = _failure_events(field, root)
    assert len(events) >= 10
    for outcomes, node, errors, mass, heading in events:
        branch = policy_branch(field, root, list(outcomes))
        assert branch.route == (node.point,) + _chain(node.failure)
        assert branch.start_errors == pytest.approx(errors, abs=1e-9)
        assert branch.start_heading == pytest.approx(heading, abs=1e-12)
        assert branch.probability == pytest.approx(mass, rel=1e-12) and branch.evaluation.feasible


def test_a_kind_h_failure_keeps_the_vertical_error():
    # 200 is H: its failure caps the horizontal error at the residual, the vertical one stays.
    field = load_instance("gmcm2019-1")
    assert int(field.kinds[field.index_of(200)]) == KIND_H
    policy = policy_of_route(field, [0, 503, 200, 80, 237, 170, 278, 369, 214, 397, 612])
    branch = policy_branch(field, policy, [(200, False)])
    arrival = branch.evaluation.rows[0]
    assert branch.start_errors == (arrival.vertical_before, min(arrival.horizontal_before, field.fail_residual))


def test_every_failure_of_the_dataset_1_policy_leads_to_its_branch():
    field = load_instance("gmcm2019-1")
    root = solve_adaptive(field).root
    events = _failure_events(field, root)
    assert len(events) >= 19  # one per continuation of its export, at least
    for outcomes, node, errors, mass, _ in events:
        branch = policy_branch(field, root, list(outcomes))
        assert branch.route == (node.point,) + _chain(node.failure)
        assert branch.start_errors == pytest.approx(errors, abs=1e-9)
        assert branch.probability == pytest.approx(mass, rel=1e-12) and branch.evaluation.feasible

"""Route evaluation: the paper's route, violations, and properties of the error bookkeeping."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from oracle import small_instance
from uavplan.errors import RouteError
from uavplan.formats import parse_route
from uavplan.route import evaluate_route

PAPER_ROUTE = [0, 503, 69, 506, 28, 183, 194, 450, 594, 397, 612]
# Paper Table 2, with its error columns put the right way round (PROBLEM.md): (vertical, horizontal) before.
PAPER_TABLE_BEFORE = [(0.00, 0.00), (13.39, 13.39), (8.81, 22.20), (16.68, 7.87), (6.00, 13.86), (17.32, 11.33),
                      (13.61, 24.94), (19.59, 5.98), (18.05, 24.03), (21.11, 3.06), (16.97, 20.03)]


def test_paper_route_dataset1(dataset1):
    evaluation = evaluate_route(dataset1, PAPER_ROUTE)
    assert evaluation.feasible and evaluation.violation is None
    assert round(evaluation.length, 2) == 105_059.85
    assert evaluation.corrections == 9
    for row, (vertical, horizontal) in zip(evaluation.rows, PAPER_TABLE_BEFORE):
        assert round(row.vertical_before, 2) == vertical
        assert round(row.horizontal_before, 2) == horizontal
    # Cumulative length is the running sum of legs.
    assert evaluation.rows[-1].cumulative_length == evaluation.length
    assert sum(row.leg_length for row in evaluation.rows) == pytest.approx(evaluation.length, rel=1e-15)


def test_paper_ga_route_dataset1(dataset1):
    """The paper's GA route reproduces its Table 3 errors (columns swapped back), but its
    length is 104,835.46 m, not the 105,254.1 m printed beside it: the paper's own table
    (B reached with errors 23.57 / 29.30) fixes the last leg and so the total."""
    route = [0, 503, 200, 80, 237, 282, 598, 561, 448, 485, 612]
    table3 = [(0.00, 0.00), (13.39, 13.39), (0.87, 14.25), (16.61, 15.75), (21.24, 4.63), (13.68, 18.31),
              (24.79, 11.11), (10.96, 22.06), (16.11, 5.15), (21.84, 5.73), (23.57, 29.30)]
    evaluation = evaluate_route(dataset1, route)
    assert evaluation.feasible
    for row, (vertical, horizontal) in zip(evaluation.rows, table3):
        assert abs(row.vertical_before - vertical) <= 0.011 and abs(row.horizontal_before - horizontal) <= 0.011
    assert round(evaluation.length, 2) == 104_835.46


def test_first_violation_is_named(dataset1):
    # Dropping 506 from the paper's route: at 28 (an H point) the vertical error is too large.
    evaluation = evaluate_route(dataset1, [0, 503, 69, 28, 183, 194, 450, 594, 397, 612])
    assert not evaluation.feasible
    assert evaluation.violation == "point 28 (H): vertical 22.27 > beta1 20"
    assert evaluation.violation_id == 28
    # Straight from A to B breaks theta at B.
    evaluation = evaluate_route(dataset1, [0, 612])
    assert evaluation.violation.startswith("point 612 (B): vertical 100.5 >= theta 30")


def test_violation_at_v_point_horizontal(dataset1):
    # 503 is a V point 13.4 km from A: horizontal 13.39 <= alpha2 15, fine; 200 next is H.
    evaluation = evaluate_route(dataset1, [0, 503, 80, 612])
    assert not evaluation.feasible
    assert evaluation.violation.startswith("point 80 (H):")


def test_turn_aware_evaluation(dataset1):
    straight = evaluate_route(dataset1, PAPER_ROUTE)
    turning = evaluate_route(dataset1.with_options(turn_radius=200.0), PAPER_ROUTE)
    approximate = evaluate_route(dataset1.with_options(turn_radius=200.0, approximate_turns=True), PAPER_ROUTE)
    assert turning.length > approximate.length > straight.length
    # The paper: Eq. (6) underestimates a route by 2-30 m.
    assert 2 <= turning.length - approximate.length <= 30
    assert evaluate_route(dataset1.with_options(turn_radius=0.0), PAPER_ROUTE).length == straight.length


def test_impossible_turn_is_a_violation(dataset1):
    evaluation = evaluate_route(dataset1.with_options(turn_radius=5000.0), [0, 503, 200, 80, 612])
    assert not evaluation.feasible
    assert "inside the turning circle" in evaluation.violation


@pytest.mark.parametrize("route, message", [
    ([0], "at least A and B"),
    ([0, 99999, 612], "unknown point id 99999"),
    ([0, 503, 503, 612], "appears twice"),
    ([503, 0, 612], "must start at A"),
    ([0, 503], "must end at B"),
])
def test_malformed_routes(dataset1, route, message):
    with pytest.raises(RouteError, match=message):
        evaluate_route(dataset1, route)


def test_parse_route():
    assert parse_route("0, 503,612") == [0, 503, 612]
    assert parse_route("0->503->612") == [0, 503, 612]
    with pytest.raises(RouteError):
        parse_route("0,x,612")
    with pytest.raises(RouteError):
        parse_route("")


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(0, 10_000), radius=st.sampled_from([0.0, 200.0, 2000.0]), data=st.data())
def test_error_bookkeeping_properties(seed, radius, data):
    instance = small_instance(seed, corrections=8, radius=radius)
    middle = data.draw(st.permutations(list(range(1, 9))))
    size = data.draw(st.integers(0, 8))
    route = [0, *middle[:size], 9]
    evaluation = evaluate_route(instance, route, probability=False)
    delta = instance.limits.delta
    rows = evaluation.rows
    assert rows[0].vertical_before == rows[0].horizontal_before == 0
    for previous, row in zip(rows, rows[1:]):
        if not math.isfinite(row.leg_length):
            break
        # Both errors grow by delta times the leg.
        assert row.vertical_before == pytest.approx(previous.vertical_after + row.leg_length * delta)
        assert row.horizontal_before == pytest.approx(previous.horizontal_after + row.leg_length * delta)
        # A V point zeroes vertical and keeps horizontal; H the other way round.
        if row.kind == "V":
            assert row.vertical_after == 0 and row.horizontal_after == row.horizontal_before
        elif row.kind == "H":
            assert row.horizontal_after == 0 and row.vertical_after == row.vertical_before
        assert row.leg_length >= np.linalg.norm(
            instance.coordinates[instance.index_of(row.id)] - instance.coordinates[instance.index_of(previous.id)]
        ) - 1e-9
    assert evaluation.corrections == size
    # Feasible exactly when no check fails; the violation names a point on the route.
    if evaluation.feasible:
        assert evaluation.violation is None
    else:
        assert evaluation.violation_id in route


@settings(max_examples=60, deadline=None)
@given(cut=st.integers(0, 8), vertical=st.floats(0, 15), horizontal=st.floats(0, 15))
def test_the_extra_length_margin_is_where_the_continuation_stops_being_feasible(dataset1, cut, vertical,
                                                                                  horizontal):
    # A continuation of the paper's route from one of its points, with given start errors: metres
    # added before its first correction add delta each to both errors, which is a start state
    # raised by them; the margin is exactly where that state stops being feasible.
    from uavplan.route import extra_length_margin

    route = PAPER_ROUTE[1 + cut % (len(PAPER_ROUTE) - 2):]
    evaluation = evaluate_route(dataset1, route, start=(vertical, horizontal))
    margin = extra_length_margin(dataset1, evaluation)
    if not evaluation.feasible:
        assert margin == 0.0
        return
    delta = dataset1.limits.delta

    def feasible(extra):
        return evaluate_route(dataset1, route, start=(vertical + extra * delta, horizontal + extra * delta)).feasible

    assert feasible(margin * (1 - 1e-9))
    assert not feasible(margin * (1 + 1e-9) + 1e-6)

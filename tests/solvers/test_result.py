"""The Result: its JSON round trip, short reprs, and no trap next to ``feasible``."""

from __future__ import annotations

import math

import pytest

from uavplan.output import result_to_dict
from uavplan.solvers import solve
from uavplan.solvers.result import History, Result


def test_round_trip_of_every_kind_of_result(dataset1):
    for result in (solve("exact", dataset1, {"objective": "pareto"}),
                   solve("gavns", dataset1, {"generations": 5}, seed=2),
                   Result.infeasible("exact", "length", "no route", optimal=True)):
        again = Result.from_dict(result.to_dict())
        assert again.route == result.route and again.front == result.front
        assert (again.length == result.length) or (math.isinf(again.length) and math.isinf(result.length))
        assert again.history == result.history and again.optimal == result.optimal
        # A whole `uavplan solve --json` document reads back too.
        assert Result.from_dict(result_to_dict(dataset1, result)).route == result.route


def test_short_reprs(dataset1):
    result = solve("gavns", dataset1, {"generations": 30}, seed=0)
    assert len(repr(result)) < 150 and "heuristic" in repr(result)
    assert repr(result.history).startswith("History(30 generations")
    assert repr(History.empty()) == "History(empty)"


def test_infeasible_is_not_reachable_from_a_result(dataset1):
    result = solve("exact", dataset1)
    with pytest.raises(AttributeError, match="use result.feasible"):
        result.infeasible
    assert not Result.infeasible("exact", "length", "none").feasible


@pytest.mark.parametrize("arguments", [
    ["gmcm2019-1"],
    ["gmcm2019-1", "--objective", "pareto"],
    ["gmcm2019-2", "--turn-radius", "200", "--objective", "reliability"],
    ["gmcm2019-1", "--algorithm", "gavns", "--generations", "4", "--seed", "2"],
    ["gmcm2019-1", "--limits", "1,1,1,1,1,0.001"],  # no route
])
def test_the_json_of_solve_round_trips_key_for_key(tmp_path, capsys, arguments):
    import json

    from commands import run_cli
    from uavplan import Result, load_instance

    out = tmp_path / "r.json"
    assert run_cli(capsys, "solve", *arguments, "--json", out, "-q")[0] in (0, 1)
    data = json.loads(out.read_text())
    result = Result.from_dict(data)
    assert result.to_dict() == data  # the field's context kept, every key back
    assert {"points", "legs", "instance", "limits"} <= set(data)
    field = load_instance(arguments[0])
    if "--turn-radius" in arguments:
        field = field.with_options(turn_radius=200.0)
    if "--limits" in arguments:
        from uavplan.formats import parse_limits

        field = field.with_options(limits=parse_limits(arguments[-1]))
    rebuilt = result.to_dict(field, data["preset"])  # the one builder, from the result and its field
    assert {key: value for key, value in rebuilt.items() if key != "limits_origin"} == \
        {key: value for key, value in data.items() if key != "limits_origin"}


def test_a_front_result_puts_the_documented_entry_at_its_top_level(dataset1):
    # docs/json.md: pareto's top level is its shortest entry, reliability's its most reliable one
    pareto = solve("exact", dataset1, {"objective": "pareto"})
    assert pareto.route == pareto.front[0].route and pareto.length == min(entry.length for entry in pareto.front)
    reliability = solve("exact", dataset1, {"objective": "reliability"})
    assert reliability.route == reliability.front[-1].route
    assert reliability.success_probability == max(entry.success_probability or 1.0 for entry in reliability.front)


@pytest.mark.parametrize("data, message", [
    (None, "a result must be a JSON object, got null"),
    ([], "a result must be a JSON object, got a list"),
    ({}, "missing: route, length_m, feasible"),
    ({"route": "abc"}, "missing: length_m, feasible"),
    ({"route": "abc", "length_m": 1.0, "feasible": False}, "route must be a list"),
    ({"route": [0, 1e20], "length_m": 1.0, "feasible": True}, "route must be a list of point ids"),
    ({"route": [0, 1.5], "length_m": 1.0, "feasible": True}, "route must be a list of point ids"),
    ({"route": [0, 1], "length_m": "nan", "feasible": True}, "length_m must be a finite number"),
    ({"route": [0, 1], "length_m": 3.0, "feasible": "no"}, "feasible must be true or false"),
    ({"route": [0, 1], "length_m": -3.0, "feasible": True}, "a feasible result needs a route and a length >= 0"),
    ({"route": [], "length_m": 3.0, "feasible": True}, "a feasible result needs a route"),
    ({"route": [0, 1], "length_m": None, "feasible": True}, "a feasible result needs a route and a length"),
    ({"route": [0, 1], "length_m": 3.0, "feasible": True, "history": 5}, "history must be an object"),
    ({"route": [0, 1], "length_m": 3.0, "feasible": True, "history": {"best_length_m": [1, "x"]}},
     "history.best_length_m must be a list of numbers"),
    ({"route": [0, 1], "length_m": 3.0, "feasible": True, "history": {"best_length_m": [1.0, 2.0],
                                                                     "evaluations": [1]}}, "one entry per generation"),
    ({"route": [0, 1], "length_m": 3.0, "feasible": True, "success_probability": 1.5}, "must lie in [0, 1]"),
    ({"route": [0, 1], "length_m": 3.0, "feasible": True, "optimal": "yes"}, "optimal must be true or false"),
    ({"route": [0, 1], "length_m": 3.0, "feasible": True, "evaluations": -1}, "evaluations must be a whole number"),
    ({"route": [0, 1], "length_m": 3.0, "feasible": True, "front": [{"route": [0]}]}, "missing: length_m"),
])
def test_what_is_not_a_result_is_refused_in_the_packages_words(data, message):
    from uavplan.errors import ResultError, UavplanError

    with pytest.raises(ResultError, match=message.replace("(", r"\(").replace("[", r"\[")) as raised:
        Result.from_dict(data)
    assert isinstance(raised.value, UavplanError) and isinstance(raised.value, ValueError)


def test_an_infeasible_result_reads_back_without_a_length():
    result = Result.from_dict({"route": [], "length_m": None, "feasible": False, "message": "no route"})
    assert not result.feasible and math.isinf(result.length) and result.message == "no route"

"""The conformance suite (uavplan.testing.check_solver): every built-in passes it, against
brute force where it claims optimality; deliberately broken solvers fail it."""

from __future__ import annotations

import sys
import types

import pytest

from oracle import brute_force
from paths import REPOSITORY
from uavplan.solvers import Result, solve
from uavplan.solvers.registry import _REGISTRY, SolverSpec, register
from uavplan.testing import check_solver, small_fields

QUICK = {"generations": 8, "population": 12, "pool_size": 12}


@pytest.mark.parametrize("name", ["exact", "adaptive"])
def test_the_exact_solvers_conform_against_brute_force(name):
    report = check_solver(name, oracle=brute_force).raise_for_failures()
    # four fields, every objective and model declared (adaptive: both models now), each without and with
    # climb and descent limits
    assert report.runs == 2 * 4 * (2 if name == "adaptive" else 12)


@pytest.mark.parametrize("name", ["gavns", "ga", "gavns+"])
def test_the_metaheuristics_conform(name):
    assert check_solver(name, settings=QUICK, fields=small_fields(seeds=(3, 5))).raise_for_failures().runs == 32


@pytest.fixture
def module():
    """A module of solvers registered for one test, removed after it."""
    created = types.ModuleType("conformance_test_solvers")
    sys.modules[created.__name__] = created
    names = []

    def add(name, function, **spec):
        setattr(created, function.__name__, function)
        register(SolverSpec(name, f"{created.__name__}:{function.__name__}", "uavplan.config:ExactConfig",
                            "test solver", **spec))
        names.append(name)

    yield add
    for name in names:
        _REGISTRY.pop(name, None)
    sys.modules.pop(created.__name__, None)


def test_a_solver_claiming_a_false_optimum_fails(module):
    def solve_too_short(instance, config, rng):
        best = solve("exact", instance)
        return best.with_changes(length=best.length - 100.0, algorithm="too-short")

    module("too-short", solve_too_short, exact=True)
    report = check_solver("too-short", oracle=brute_force, fields=small_fields(seeds=(3,)))
    assert not report.passed and any("shorter than the oracle's optimum" in line for line in report.failures)
    assert any("the route is" in line for line in report.failures)
    with pytest.raises(AssertionError, match="fails .* conformance check"):
        report.raise_for_failures()


def test_a_solver_ignoring_the_robust_objective_fails(module):
    def solve_nominal(instance, config, rng):
        return solve("exact", instance).with_changes(objective=config.objective)

    module("nominal", solve_nominal, exact=True, objective_names=("length", "robust"))
    report = check_solver("nominal", oracle=brute_force, fields=small_fields(seeds=(3, 5, 12)))
    assert any("robust" in line and "uavplan's evaluation does not" in line for line in report.failures)


def test_the_registry_refuses_what_a_solver_does_not_declare(module):
    def solve_anything(instance, config, rng):
        return solve("exact", instance)

    module("no-turns", solve_anything, exact=True, flight_model_names=("straight",))
    report = check_solver("no-turns", oracle=brute_force, fields=small_fields(seeds=(3,)))
    assert report.passed and report.runs == 2  # straight legs only (with and without limits): turning is refused


def test_a_solver_whose_answer_changes_between_runs_fails(module):
    calls = []

    def solve_flipping(instance, config, rng):
        calls.append(1)
        found = solve("exact", instance)
        if len(calls) % 2:
            return found
        return Result.infeasible("flipping", "length", "gave up")

    module("flipping", solve_flipping, exact=True)
    report = check_solver("flipping", fields=small_fields(seeds=(3,)))
    assert any("same seed gives another answer" in line for line in report.failures)


def test_the_example_plugin_is_held_to_its_claims(monkeypatch):
    # The example measures chords; on a turning field, and where climb and descent limits
    # lengthen steep legs, uavplan's check of its claimed length fails, and the conformance
    # report says so (it passes everything else: straight legs without limits).
    monkeypatch.syspath_prepend(str(REPOSITORY / "examples" / "uavplan-greedy" / "src"))
    report = check_solver("uavplan_greedy:solve_greedy", fields=small_fields(seeds=(3, 5)))
    _REGISTRY.pop("uavplan_greedy:solve_greedy", None)
    assert report.runs == 16 and report.failures
    assert all((", turning" in line or "degree limits" in line) and "uavplan's check of its claim: claimed" in line
               for line in report.failures)
    assert any("degree limits" in line and ", straight," in line for line in report.failures)

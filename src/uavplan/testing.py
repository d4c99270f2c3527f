"""Conformance checks for solvers: :func:`check_solver` holds a registry entry to what it
declares.

For every objective and flight model a solver declares (:mod:`uavplan.solvers.registry`), the
check runs it on small fields, with and without climb and descent limits, and verifies:

- the result contract: a :class:`~uavplan.solvers.result.Result` (a policy for a policy
  method) whose JSON form is serialisable and reads back to the same result, with the
  objective asked for;
- feasibility: a route it calls feasible passes uavplan's own evaluation, with the length and
  corrections it states (for the robust objectives, with every unreliable correction failing);
  a plug-in's claims are checked by uavplan, so a claim that did not hold is a failure;
- the claimed optimality: where it says ``optimal``, its value equals the oracle's; a route
  it finds is never shorter than the oracle's optimum; a front equals the oracle's front;
- determinism: the same seed gives the same answer;
- the refusals: an objective or a flight model it does not declare is refused with a
  :class:`~uavplan.errors.ConfigError`.

The default oracle is uavplan's exact solver (and its adaptive policy search). uavplan's own
suite checks its exact methods against brute-force enumeration instead (``oracle=``).

Examples
--------
>>> from uavplan.testing import check_solver
>>> report = check_solver("gavns", settings={"generations": 5, "population": 10, "pool_size": 10},
...                       fields=small_fields(seeds=(3,)))
>>> report.passed, report.runs > 0
(True, True)

Plug-in authors call it in their own tests (see docs/plugins.md)::

    def test_my_solver_conforms():
        check_solver("mypackage.solver:solve_mine").raise_for_failures()
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from .errors import ConfigError
from .instance import FLIGHT_MODELS, KIND_A, KIND_B, KIND_H, KIND_V, Instance, Limits
from .objectives import OBJECTIVES, objective as objective_named

__all__ = ["check_solver", "ConformanceReport", "small_fields", "TOLERANCE", "PATH_LIMITS"]

#: Relative and absolute tolerance (metres) of length comparisons.
TOLERANCE = 1e-6
_LIMITS = Limits(25, 15, 20, 25, 30, 0.001)


def small_fields(seeds: Sequence[int] = (3, 5, 6, 12), corrections: int = 8) -> list[Instance]:
    """Small random fields (A and B 38 km apart, ``corrections`` points between, some of them
    unreliable) on which brute force is quick; straight legs (the checks add the radius). The
    default seeds give two-point Pareto and reliability fronts (3, 5), a field without any
    route (6) and one without a robust route (12)."""
    fields = []
    for seed in seeds:
        rng = np.random.default_rng(seed)
        points = rng.uniform(0, 1, size=(corrections, 3)) * np.array([38_000.0, 12_000.0, 3_000.0])
        coordinates = np.vstack([[0.0, 6_000.0, 1_500.0], points, [38_000.0, 6_000.0, 1_500.0]])
        kinds = np.concatenate([[KIND_A], rng.choice([KIND_V, KIND_H], size=corrections), [KIND_B]])
        flags = np.concatenate([[False], rng.uniform(size=corrections) < 0.4, [False]])
        fields.append(Instance(coordinates, kinds, flags, np.arange(corrections + 2), _LIMITS,
                               name=f"conformance-{seed}"))
    return fields


@dataclass
class ConformanceReport:
    """What :func:`check_solver` found: the runs made and every failure, in words."""

    solver: str
    runs: int = 0
    failures: list[str] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        return not self.failures

    def raise_for_failures(self) -> "ConformanceReport":
        """Raise AssertionError listing the failures, if any; else return the report."""
        if self.failures:
            raise AssertionError(f"{self.solver} fails {len(self.failures)} conformance check(s):\n- "
                                 + "\n- ".join(self.failures))
        return self


def _default_oracle(instance: Instance, objective: str):
    from .solvers import solve

    return solve("adaptive" if objective_named(objective).policy else "exact", instance,
                 {"objective": objective})


def _close(a: float, b: float) -> bool:
    return math.isclose(a, b, rel_tol=TOLERANCE, abs_tol=TOLERANCE)


def _robust(objective: str) -> bool:
    return objective_named(objective).failing


def _check_route(instance: Instance, entry, objective: str, where: str, failures: list[str]) -> None:
    from .route import evaluate_route

    if not entry.feasible:
        return
    try:
        failing = [point for point in entry.route if instance.unreliable[instance.index_of(point)]] \
            if _robust(objective) else []
        evaluation = evaluate_route(instance, entry.route, failures=failing, probability=False)
    except Exception as error:  # a route that is not a route of the field
        failures.append(f"{where}: its route {list(entry.route)} cannot be evaluated ({error})")
        return
    if not evaluation.feasible:
        failures.append(f"{where}: it calls route {list(entry.route)} feasible; uavplan's evaluation does not "
                        f"({evaluation.violation})")
    elif not _close(evaluation.length, entry.length):
        failures.append(f"{where}: it states {entry.length:.6f} m; the route is {evaluation.length:.6f} m")
    elif evaluation.corrections != entry.corrections:
        failures.append(f"{where}: it states {entry.corrections} corrections; the route has "
                        f"{evaluation.corrections}")


def _front_pairs(result, objective: str) -> list[tuple[float, float]]:
    if objective_named(objective).front == "reliability":
        return [(round(entry.success_probability or 1.0, 9), entry.length) for entry in result.front]
    return [(float(entry.corrections), entry.length) for entry in result.front]


def _check_optimality(result, best, objective: str, where: str, failures: list[str]) -> None:
    """``result`` against the oracle's ``best`` for ``objective``."""
    if not best.feasible:
        if result.feasible:
            failures.append(f"{where}: it finds a route where the oracle proves there is none")
        return
    if not result.feasible:
        if result.optimal:
            failures.append(f"{where}: it proves there is no route; the oracle has one of {best.length:.2f} m")
        return
    item = objective_named(objective)
    if item.front:
        if result.optimal:
            ours, theirs = _front_pairs(result, objective), _front_pairs(best, objective)
            if len(ours) != len(theirs) or not all(a[0] == b[0] and _close(a[1], b[1]) for a, b in zip(ours, theirs)):
                failures.append(f"{where}: its proven front {ours} differs from the oracle's {theirs}")
        return
    if item.counts and result.corrections < best.corrections:
        failures.append(f"{where}: {result.corrections} corrections, fewer than the oracle's optimum "
                        f"{best.corrections}")
    elif not item.counts and result.length < best.length - max(TOLERANCE, TOLERANCE * best.length):
        failures.append(f"{where}: {result.length:.6f} m, shorter than the oracle's optimum {best.length:.6f} m")
    elif (result.optimal or (result.stats or {}).get("claimed_optimal")) and not (
            _close(result.length, best.length) and result.corrections == best.corrections):
        # a plug-in's claim is kept in stats (its result proves nothing itself)
        failures.append(f"{where}: it claims optimality at {result.length:.6f} m ({result.corrections} corrections); "
                        f"the optimum is {best.length:.6f} m ({best.corrections} corrections)")


def _check_contract(result, objective: str, where: str, failures: list[str]) -> None:
    from .solvers.result import Result

    if not isinstance(result, Result):
        failures.append(f"{where}: it returned a {type(result).__name__}, not a Result")
        return
    if result.objective != objective:
        failures.append(f"{where}: the result says objective {result.objective!r}")
    try:
        data = json.loads(json.dumps(result.to_dict()))
    except (TypeError, ValueError) as error:
        failures.append(f"{where}: its JSON form cannot be written ({error})")
        return
    if Result.from_dict(data).to_dict() != result.to_dict():
        failures.append(f"{where}: its JSON form does not read back to the same result")
    claim = (result.stats or {}).get("plugin_check")
    if claim:
        failures.append(f"{where}: uavplan's check of its claim: {claim}")


def _check_policy(instance: Instance, found, best, where: str, failures: list[str]) -> None:
    from .policy import evaluate_policy

    if found.root is None:
        if found.optimal and best.root is not None:
            failures.append(f"{where}: it proves no policy arrives; the oracle has one")
        return
    flown = evaluate_policy(instance, found.root)
    if not (_close(flown.probability, found.evaluation.probability)
            and _close(flown.expected_length, found.evaluation.expected_length)):
        failures.append(f"{where}: its policy flies (P {flown.probability}, W {flown.expected_length}), not what it "
                        f"states")
    if found.optimal and best.evaluation is not None and not (
            _close(flown.probability, best.evaluation.probability)
            and _close(flown.expected_length, best.evaluation.expected_length)):
        failures.append(f"{where}: it claims optimality at (P {flown.probability:.9f}, W {flown.expected_length:.6f}); "
                        f"the oracle has (P {best.evaluation.probability:.9f}, W "
                        f"{best.evaluation.expected_length:.6f})")


def _refusals(spec, report: ConformanceReport, fields: Sequence[Instance]) -> None:
    from .solvers import solve

    for name in OBJECTIVES:
        if name in spec.objectives():
            for model in FLIGHT_MODELS:
                declared = any(method.solves(name, model) for method in spec.all_methods())
                if declared:
                    continue
                instance = fields[0].with_options(turn_radius=200.0 if model == "turning" else 0.0)
                try:
                    solve(spec.name, instance, {"objective": name})
                except ConfigError:
                    continue
                report.failures.append(f"{name}, {model}: not declared, yet not refused")
            continue
        try:
            spec.make_config(name)
        except ConfigError:
            continue
        report.failures.append(f"objective {name}: not declared, yet its config is made")


#: The climb and descent limits (degrees) the limited runs of :func:`check_solver` fly: steep
#: enough to bind on many legs of :func:`small_fields`.
PATH_LIMITS = (8.0, 8.0)


def _variants(field_: Instance, model: str, radius: float, path_limits):
    """The field flown in ``model``, then (with ``path_limits``) within those limits."""
    base = field_.with_options(turn_radius=radius if model == "turning" else 0.0)
    yield base, ""
    if path_limits is not None:
        climb, descent = path_limits
        yield base.with_options(max_climb=climb, max_descent=descent, approximate_turns=False), \
            f", climb {climb:g} and descent {descent:g} degree limits"


def check_solver(name: str, *, oracle: Callable[[Instance, str], Any] | None = None,
                 fields: Sequence[Instance] | None = None, seeds: Sequence[int] = (0, 1),
                 settings: dict | None = None, radius: float = 200.0,
                 path_limits: tuple[float, float] | None = PATH_LIMITS) -> ConformanceReport:
    """Run the conformance checks on the solver registered as ``name``.

    Parameters
    ----------
    name : str
        A registered solver, an entry-point plug-in, or ``module:function``.
    oracle : callable, optional
        ``oracle(instance, objective)`` gives the optimum to hold claims against (a Result, or
        an AdaptivePolicy for a policy objective); default uavplan's exact solvers.
    fields : sequence of Instance, optional
        Straight-leg fields to run on (default :func:`small_fields`); the turning model flies
        them with ``radius``.
    seeds : sequence of int
        Seeds of the runs (a seeded solver is run twice with the first, for determinism).
    settings : dict, optional
        Settings of the solver's config for every run (say, fewer generations).
    radius : float
        The turning radius (m) of the turning model's runs.
    path_limits : (climb, descent) or None
        Every run is repeated on the field flown within these flight-path limits (degrees;
        default :data:`PATH_LIMITS`); None runs without limits only.

    Returns
    -------
    ConformanceReport
        ``failures`` lists what failed; :meth:`ConformanceReport.raise_for_failures` raises.

    Raises
    ------
    ConfigError
        An unknown solver, or settings it does not take.
    """
    from .solvers import solve, solver

    spec = solver(name)
    oracle = oracle or _default_oracle
    fields = list(fields) if fields is not None else small_fields()
    report = ConformanceReport(spec.name)
    run_seeds = [None] if spec.exact else list(seeds)
    for objective in spec.objectives():
        spec.make_config(objective, **dict(settings or {}))  # settings it does not take are the caller's error
        for model in FLIGHT_MODELS:
            if not any(method.solves(objective, model) for method in spec.all_methods()):
                continue
            for field_, (instance, limited) in ((field_, variant) for field_ in fields
                                                for variant in _variants(field_, model, radius, path_limits)):
                best = oracle(instance, objective)
                for seed in run_seeds:
                    where = (f"{objective}, {model}{limited}, {instance.name}"
                             + (f", seed {seed}" if seed is not None else ""))
                    config = {**dict(settings or {}), "objective": objective}
                    try:
                        result = solve(spec.name, instance, config, seed=seed)
                    except Exception as error:
                        report.failures.append(f"{where}: it raised {type(error).__name__}: {error}")
                        continue
                    report.runs += 1
                    if objective_named(objective).policy:
                        _check_policy(instance, result, best, where, report.failures)
                        continue
                    _check_contract(result, objective, where, report.failures)
                    if report.failures and report.failures[-1].startswith(f"{where}: it returned"):
                        continue
                    for entry in (result, *result.front):
                        _check_route(instance, entry, objective, where, report.failures)
                    _check_optimality(result, best, objective, where, report.failures)
                    again = solve(spec.name, instance, config, seed=seed)
                    differs = (tuple(again.route) != tuple(result.route) or not _close(again.length, result.length)
                               if result.feasible else again.feasible)
                    if differs:
                        report.failures.append(f"{where}: a second run with the same seed gives another answer")
    _refusals(spec, report, fields)
    return report

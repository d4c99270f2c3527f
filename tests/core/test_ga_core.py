"""The GA's compiled kernels against the numba kernels they replaced (tests/oracles/ga.py), to
the bit: the same populations, values, routes and evaluation counts, and the caller's
generator left in the same state (the core draws from it with numpy's own algorithms)."""

from __future__ import annotations

import types

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from oracle import small_instance
from oracles import ga as oracle

from uavplan import load_instance
from uavplan.config import GAVNS_PLUS_DEFAULTS, GAConfig, GAVNSConfig
from uavplan.objectives import EVALUATION_ALL_FAIL, EVALUATION_DISTRIBUTION, EVALUATION_NOMINAL
from uavplan.solvers.field import compiled_field, field_arrays
from uavplan.solvers.heuristics import construction, encoding, ga, operators, vns
from uavplan.solvers.heuristics.ga import solve_ga
from uavplan.solvers.heuristics.gavns import solve_gavns, solve_gavns_plus
from uavplan.solvers.heuristics.neighbourhoods import GROWING, PAPER, shapes

PENALTY = 1e7
MODES = (EVALUATION_NOMINAL, EVALUATION_ALL_FAIL, EVALUATION_DISTRIBUTION)


def _instance(seed: int, radius: float = 0.0):
    """40 correction points, 40 % of them unreliable (succeeding with probability 0.8)."""
    return small_instance(seed, corrections=40, length=60_000.0, width=15_000.0, height=3_000.0,
                          radius=radius).with_options(p_success=0.8, fail_residual=5.0)


def _state(rng: np.random.Generator):
    return rng.bit_generator.state


def _oracle_population(f, rng, size, backtracks, feasible=False):
    return oracle.initial_population(f, rng, size, backtracks, feasible)


# Built in each test, not at import: a field held by a module global outlives the core at exit.
FIELDS = {"dataset 1": lambda: load_instance("gmcm2019-1"),
          "dataset 2 R=200": lambda: load_instance("gmcm2019-2").with_options(turn_radius=200.0),
          "small R=1500": lambda: _instance(3, radius=1_500.0),
          "small unreliable": lambda: _instance(5)}


@pytest.mark.parametrize("name", FIELDS)
def test_construction_evaluation_and_mutations_are_the_oracles(name):
    instance = FIELDS[name]()
    mine_field, their_field = compiled_field(instance), field_arrays(instance)
    for backtracks, feasible in ((0, False), (0, True), (200, True)):
        mine_rng, their_rng = np.random.default_rng(11), np.random.default_rng(11)
        mine = construction.initial_population(mine_field, mine_rng, 24, backtracks, feasible)
        theirs = _oracle_population(their_field, their_rng, 24, backtracks, feasible)
        assert mine.tobytes() == theirs.tobytes()
        assert _state(mine_rng) == _state(their_rng)
        for mode in MODES:
            assert all(np.array_equal(a, b) for a, b in zip(
                encoding.evaluate_population(mine_field, mode, PENALTY, mine),
                oracle.evaluate_population(their_field, mode, PENALTY, theirs)))
        for any_gene in (False, True):
            chosen = np.flatnonzero(mine_rng.random(24) < 0.7)
            their_rng.random(24)
            mine_children, their_children = mine.copy(), theirs.copy()
            outcomes = operators.reselect_rows(mine_field, mine_rng, mine_children, chosen, any_gene)
            their_outcomes = [oracle.reselect_mutation(their_field, their_rng, their_children[row], any_gene)
                              for row in chosen]
            assert outcomes.tolist() == their_outcomes
            assert mine_children.tobytes() == their_children.tobytes()
            assert _state(mine_rng) == _state(their_rng)
        mine_children, their_children = mine.copy(), theirs.copy()
        operators.route_point_mutation(mine_field, mine_children, 0.8, mine_rng)
        oracle._remove_route_points(their_field, their_rng, their_children,
                                    np.flatnonzero(their_rng.random(24) < 0.8))
        assert mine_children.tobytes() == their_children.tobytes()
        assert _state(mine_rng) == _state(their_rng)


def _their_route(f, genes):
    route = np.empty(genes.shape[0] + 2, np.int64)
    return route[:oracle.decode(f, genes, route)].copy()


@pytest.mark.parametrize("name", FIELDS)
def test_vns_is_the_oracles(name):
    instance = FIELDS[name]()
    mine_field, their_field = compiled_field(instance), field_arrays(instance)
    population = _oracle_population(their_field, np.random.default_rng(2), 6, 300, feasible=True)
    for genes in population:
        route = _their_route(their_field, genes)
        assert encoding.decode(mine_field, genes).tolist() == route.tolist()
        for mode in (EVALUATION_NOMINAL, EVALUATION_DISTRIBUTION):
            length, probability, value, _ = oracle.route_value(their_field, mode, PENALTY, route, route.shape[0],
                                                               oracle.new_states(2, 8))
            assert encoding.route_value(mine_field, mode, PENALTY, route) == (length, probability, value)
            for names in (PAPER, GROWING):
                mine = vns.vns_improve(mine_field, mode, PENALTY, route, shapes(names))
                theirs = oracle.vns_improve(their_field, mode, PENALTY, route, route.shape[0], shapes(names))
                assert (mine[0].tolist(), mine[1], mine[2]) == (theirs[0][:theirs[1]].tolist(), theirs[2], theirs[3])
                mine_rng, their_rng = np.random.default_rng(7), np.random.default_rng(7)
                mine = vns.vns_sample(mine_field, mode, PENALTY, route, shapes(names), mine_rng, 20)
                theirs = oracle.vns_sample(their_field, mode, PENALTY, route, route.shape[0], shapes(names), their_rng,
                                           np.int64(20))
                assert (mine[0].tolist(), mine[1], mine[2]) == (theirs[0][:theirs[1]].tolist(), theirs[2], theirs[3])
                assert _state(mine_rng) == _state(their_rng)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), radius=st.sampled_from([0.0, 1_500.0]), data=st.data())
def test_random_chromosomes_evaluate_and_improve_as_the_oracle(seed, radius, data):
    instance = _instance(seed, radius=radius)
    mine_field, their_field = compiled_field(instance), field_arrays(instance)
    genes = np.array(data.draw(st.lists(st.integers(0, 1), min_size=instance.n, max_size=instance.n)), np.uint8)
    genes[instance.a_index] = genes[instance.b_index] = 1
    rows = genes[None, :]
    for mode in MODES:
        assert all(np.array_equal(a, b) for a, b in zip(encoding.evaluate_population(mine_field, mode, PENALTY, rows),
                                                        oracle.evaluate_population(their_field, mode, PENALTY, rows)))
    route = _their_route(their_field, genes)
    mine = vns.vns_improve(mine_field, EVALUATION_DISTRIBUTION, PENALTY, route, shapes(GROWING))
    theirs = oracle.vns_improve(their_field, EVALUATION_DISTRIBUTION, PENALTY, route, route.shape[0], shapes(GROWING))
    assert (mine[0].tolist(), mine[1], mine[2]) == (theirs[0][:theirs[1]].tolist(), theirs[2], theirs[3])


# -- whole runs, every kernel call of the generational loop sent to the oracle ----------------

def _oracle_core():
    """A stand-in for ``uavplan._core``'s GA functions, backed by the numba oracle (the
    "capsule" it is handed is the Generator itself, see ``_on_the_oracle``)."""

    def initial_population(f, rng, rows, backtracks, draws):
        population = np.zeros((rows, f.coords.shape[0]), np.uint8)
        for row in range(rows):
            for _ in range(draws):
                if oracle.construct_individual(f, rng, population[row], np.int64(backtracks)):
                    break
        return population

    def route_value(f, mode, penalty, route):
        return oracle.route_value(f, mode, penalty, route, route.shape[0], oracle.new_states(2, 8))[:3]

    def reselect_rows(f, rng, population, chosen, any_gene):
        return np.array([oracle.reselect_mutation(f, rng, population[row], any_gene) for row in chosen], np.int64)

    def vns_improve(f, mode, penalty, route, shapes_):
        improved, count, value, evaluations = oracle.vns_improve(f, mode, penalty, route, route.shape[0], shapes_)
        return improved[:count], value, evaluations

    def vns_sample(f, mode, penalty, route, shapes_, rng, attempts):
        improved, count, value, evaluations = oracle.vns_sample(f, mode, penalty, route, route.shape[0], shapes_, rng,
                                                                np.int64(attempts))
        return improved[:count], value, evaluations

    functions = dict(decode=_their_route, route_value=route_value, evaluate_population=oracle.evaluate_population,
                     initial_population=initial_population, reselect_rows=reselect_rows,
                     remove_route_points=oracle._remove_route_points, vns_improve=vns_improve, vns_sample=vns_sample)
    calls = {name: 0 for name in functions}

    def counted(name, function):
        def call(*arguments):
            calls[name] += 1
            return function(*arguments)

        return call

    return types.SimpleNamespace(calls=calls, **{name: counted(name, function) for name, function in functions.items()})


class _Generator:
    """drawing_from for the oracle: the Generator itself (numba draws from it directly)."""

    def __init__(self, rng):
        self.rng = rng

    def __enter__(self):
        return self.rng

    def __exit__(self, *exception):
        return False


@pytest.fixture
def on_the_oracle(monkeypatch):
    switched = []

    def switch():
        core = _oracle_core()
        switched.append(core)
        for module in (encoding, construction, operators, vns):
            monkeypatch.setattr(module, "_core", core)
        for module in (construction, operators, vns):
            monkeypatch.setattr(module, "drawing_from", _Generator)
        monkeypatch.setattr(ga, "compiled_field", field_arrays)

    switch.calls = lambda: switched[0].calls
    return switch


RUNS = [
    ("ga gene", solve_ga, GAConfig(generations=40)),
    ("ga route", solve_ga, GAConfig(generations=40, common_mutation="route")),
    ("ga bitflip", solve_ga, GAConfig(generations=40, common_mutation="bitflip")),
    ("gavns", solve_gavns, GAVNSConfig(generations=40)),
    ("gavns gene position", solve_gavns, GAVNSConfig(generations=40, reselect_position="gene")),
    ("gavns+", solve_gavns_plus, GAVNSConfig(**{**GAVNS_PLUS_DEFAULTS, "generations": 15})),
]
RUN_FIELDS = {"gmcm2019-1": lambda: load_instance("gmcm2019-1"),
              "gmcm2019-2 R=200": lambda: load_instance("gmcm2019-2").with_options(turn_radius=200.0),
              "small unreliable": lambda: _instance(5)}
CASES = [(name, solver, config, field) for name, solver, config in RUNS for field in RUN_FIELDS]
CASES += [("gavns reliability", solve_gavns, GAVNSConfig(generations=20, objective="reliability"), "small unreliable"),
          ("gavns best-block reliability", solve_gavns,
           GAVNSConfig(generations=20, vns_moves="best-block", objective="reliability"), "small unreliable")]


@pytest.mark.parametrize("name, solver, config, field", CASES, ids=[f"{name}, {field}" for name, _, _, field in CASES])
def test_whole_runs_are_the_oracles(name, solver, config, field, on_the_oracle):
    instance = RUN_FIELDS[field]()
    mine = solver(instance, config, np.random.default_rng(3))
    on_the_oracle()
    theirs = solver(instance, config, np.random.default_rng(3))
    assert (mine.route, mine.length, mine.evaluations, mine.success_probability) == (
        theirs.route, theirs.length, theirs.evaluations, theirs.success_probability)
    assert mine.history.best_length.tobytes() == theirs.history.best_length.tobytes()
    assert mine.history.mean_length.tobytes() == theirs.history.mean_length.tobytes()
    assert mine.stats == theirs.stats
    calls = on_the_oracle.calls()  # the second run did go through the oracle
    assert calls["initial_population"] == 1 and calls["evaluate_population"] > config.generations // 2
    if solver is not solve_ga:
        assert calls["reselect_rows"] > 0 and calls["vns_improve"] + calls["vns_sample"] > 0

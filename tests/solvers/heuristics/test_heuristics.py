"""GAVNS, the plain GA and their operators."""

from __future__ import annotations


import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from oracle import small_instance
from uavplan.config import GAConfig, GAVNSConfig
from uavplan.errors import ConfigError
from uavplan.instance import KIND_H, KIND_V
from uavplan.route import evaluate_route
from uavplan.objectives import EVALUATION_NOMINAL
from uavplan.solvers import make_config, solve
from uavplan.solvers.exact import solve_exact
from uavplan.solvers.field import compiled_field, field_arrays
from uavplan.solvers.heuristics import construction, encoding, operators, vns
from uavplan.solvers.heuristics.ga import solve_ga
from uavplan.solvers.heuristics.gavns import solve_gavns, solve_gavns_plus
from uavplan.solvers.heuristics.neighbourhoods import GROWING, PAPER, shapes

PENALTY = 1e7


def _length_and_feasible(field, route):
    length, probability, _ = encoding.route_value(field, EVALUATION_NOMINAL, PENALTY, route)
    return length, probability > 0


def _vns(field, route, names):
    return vns.vns_improve(field, EVALUATION_NOMINAL, PENALTY, route, shapes(names))


def _field(seed: int, corrections: int = 30, radius: float = 0.0):
    instance = small_instance(seed, corrections=corrections, length=60_000.0, width=15_000.0, height=3_000.0,
                              radius=radius)
    return instance, compiled_field(instance)


@settings(max_examples=100, deadline=None)
@given(seed=st.integers(0, 10_000), data=st.data())
def test_decoding_orders_by_projection(seed, data):
    instance, field = _field(seed)
    genes = np.array(data.draw(st.lists(st.integers(0, 1), min_size=instance.n, max_size=instance.n)), np.uint8)
    genes[instance.a_index] = genes[instance.b_index] = 1
    route = encoding.decode(field, genes)
    assert route[0] == instance.a_index and route[-1] == instance.b_index
    middle = route[1:-1]
    assert sorted(middle.tolist()) == sorted(np.flatnonzero(genes[1:-1]) + 1)
    axis = instance.coordinates[instance.b_index] - instance.coordinates[instance.a_index]
    projection = (instance.coordinates[middle] - instance.coordinates[instance.a_index]) @ axis
    assert np.all(np.diff(projection) >= 0)
    # The kernel's length and feasibility are the reference evaluation's.
    length, feasible = _length_and_feasible(field, route)
    reference = evaluate_route(instance, [int(instance.ids[p]) for p in route], probability=False)
    assert feasible == reference.feasible and length == pytest.approx(reference.length, rel=1e-12)


def _population(field, seed, size=40, backtracks=0):
    return construction.initial_population(field, np.random.default_rng(seed), size, backtracks)


def _keeps_shape_and_ends(population, instance, shape):
    assert population.shape == shape and population.dtype == np.uint8
    assert np.all(population[:, instance.a_index] == 1) and np.all(population[:, instance.b_index] == 1)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), radius=st.sampled_from([0.0, 200.0]))
def test_operators_keep_length_and_end_genes(seed, radius):
    instance, field = _field(seed, radius=radius)
    rng = np.random.default_rng(seed)
    population = _population(field, seed)
    shape = population.shape
    _keeps_shape_and_ends(population, instance, shape)
    children = operators.single_point_crossover(population, 1.0, rng)
    _keeps_shape_and_ends(children, instance, shape)
    children = operators.single_point_crossover(population, 1.0, rng, field_arrays(instance).order)
    _keeps_shape_and_ends(children, instance, shape)
    corrections = np.flatnonzero((instance.kinds == KIND_V) | (instance.kinds == KIND_H))
    operators.common_mutation(children, 1.0, corrections, rng)
    _keeps_shape_and_ends(children, instance, shape)
    for row in children:
        operators.reselect_mutation(field, rng, row)
    _keeps_shape_and_ends(children, instance, shape)
    pool = operators.linear_rank_selection(rng.random(shape[0]), 25, rng)
    assert pool.shape == (25,) and pool.min() >= 0 and pool.max() < shape[0]


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000), radius=st.sampled_from([0.0, 200.0]))
def test_reselected_mutation_follows_table_1(seed, radius):
    instance, field = _field(seed, radius=radius)
    rng = np.random.default_rng(seed + 1)
    population = _population(field, seed, size=10)
    reselected = 0
    for genes in population:
        before = genes.copy()
        outcome = operators.reselect_mutation(field, rng, genes)
        changed = np.flatnonzero(before != genes)
        if outcome == 1:
            # position1 1 -> 0, position2 0 -> 1, same type: the type's count is kept.
            reselected += 1
            assert changed.size == 2
            first, second = changed
            assert instance.kinds[first] == instance.kinds[second]
            assert {int(before[first]), int(before[second])} == {0, 1}
            for kind in (KIND_V, KIND_H):
                mask = instance.kinds == kind
                assert before[mask].sum() == genes[mask].sum()
        else:
            assert changed.size == 1  # the common mutation flips one gene
    assert reselected + (len(population) - reselected) == len(population)


def test_reselected_mutation_mostly_reselects(dataset1):
    field = compiled_field(dataset1)
    population = construction.initial_population(field, np.random.default_rng(0), 100, 0)
    rng = np.random.default_rng(1)
    outcomes = [operators.reselect_mutation(field, rng, genes) for genes in population]
    assert np.mean(outcomes) > 0.8


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000), radius=st.sampled_from([0.0, 200.0]),
       neighbourhoods=st.sampled_from([PAPER, PAPER + GROWING]))
def test_vns_never_returns_a_worse_route(seed, radius, neighbourhoods):
    instance, field = _field(seed, radius=radius)
    population = _population(field, seed, size=8, backtracks=100)
    for genes in population:
        route = encoding.decode(field, genes)
        length, feasible = _length_and_feasible(field, route)
        improved, new_length, _ = _vns(field, route, neighbourhoods)
        if not feasible:
            # The fitness, and the route, returned unchanged.
            assert new_length == length + PENALTY and improved.tolist() == route.tolist()
            continue
        assert new_length <= length
        check = evaluate_route(instance, [int(instance.ids[p]) for p in improved], probability=False)
        assert check.feasible and check.length == pytest.approx(new_length, rel=1e-12)


def test_vns_from_initial_routes_on_dataset1(dataset1):
    field = compiled_field(dataset1)
    population = construction.initial_population(field, np.random.default_rng(0), 30, 0)
    lengths, probabilities, _ = encoding.evaluate_population(field, EVALUATION_NOMINAL, PENALTY, population)
    feasible = probabilities > 0
    for genes, length, ok in zip(population, lengths, feasible):
        _, new_length, _ = _vns(field, encoding.decode(field, genes), PAPER)
        assert new_length <= length if ok else new_length == length + PENALTY
        if ok:
            assert new_length >= 103_516.886 - 1e-6  # never below the exact optimum


@pytest.mark.parametrize("algorithm", ["ga", "gavns", "gavns+"])
def test_same_seed_same_result(dataset1, algorithm):
    config = make_config(algorithm, generations=60)
    one = solve(algorithm, dataset1, config, seed=7)
    two = solve(algorithm, dataset1, config, seed=7)
    other = solve(algorithm, dataset1, config, seed=8)
    assert one.route == two.route and one.length == two.length and one.evaluations == two.evaluations
    for name in ("best_length", "mean_length", "feasible_share", "evaluations"):
        np.testing.assert_array_equal(getattr(one.history, name), getattr(two.history, name))
    assert one.seed == 7
    assert not np.array_equal(one.history.mean_length, other.history.mean_length)


def test_history_is_recorded(dataset1):
    result = solve_gavns(dataset1, GAVNSConfig(generations=40), np.random.default_rng(0))
    history = result.history
    assert len(history) == 41
    assert np.all(np.diff(history.best_length) <= 0)  # elitism: the best never gets lost
    assert np.all(np.diff(history.evaluations) > 0) and np.all(np.diff(history.seconds) >= 0)
    assert np.all((history.feasible_share >= 0) & (history.feasible_share <= 1))
    assert history.best_length[-1] == result.length
    assert np.all(history.mean_length[np.isfinite(history.mean_length)] >= history.best_length[-1] - 1e-6)
    assert evaluate_route(dataset1, result.route).length == pytest.approx(result.length, rel=1e-12)
    assert result.optimal is None and 0 <= result.stats["best_generation"] <= 40


def _representable(instance, route) -> bool:
    field = field_arrays(instance)
    projection = field.projection[[instance.index_of(point) for point in route]]
    return bool(np.all(np.diff(projection) > 0))


SMALL_SEEDS = range(40)


def test_gavns_reaches_the_exact_optimum_on_small_fields():
    """Fields of 12 correction points: wherever the encoding can represent the optimum (it
    moves forward along AB), faithful GAVNS reaches it, except where the paper's construction,
    which has no backtracking, never builds a feasible individual (it then finds none)."""
    reached = unbuilt = 0
    for seed in SMALL_SEEDS:
        instance = small_instance(seed, corrections=12, length=45_000.0, width=15_000.0, height=3_000.0)
        exact = solve_exact(instance)
        if not exact.feasible or not _representable(instance, exact.route):
            continue
        result = solve_gavns(instance, GAVNSConfig(), np.random.default_rng(seed))
        if result.feasible:
            assert result.length == pytest.approx(exact.length, rel=1e-12), seed
            reached += 1
        else:
            unbuilt += 1
    assert reached >= 28 and unbuilt <= 3


@pytest.mark.parametrize("corrections, radius", [(12, 0.0), (30, 0.0), (30, 200.0)])
def test_gavns_plus_reaches_the_exact_optimum_on_small_fields(corrections, radius):
    checked = 0
    for seed in range(15):
        instance = small_instance(seed, corrections=corrections, length=45_000.0 if corrections == 12 else 60_000.0,
                                  width=15_000.0, height=3_000.0, radius=radius)
        exact = solve_exact(instance)
        if not exact.feasible or not _representable(instance, exact.route):
            continue
        result = solve_gavns_plus(instance, rng=np.random.default_rng(seed))
        assert result.feasible and result.length == pytest.approx(exact.length, rel=1e-12), seed
        checked += 1
    assert checked >= 10


def test_gavns_plus_finds_the_dataset_optima(dataset1, dataset2):
    for instance in (dataset1, dataset2, dataset1.with_options(turn_radius=200.0)):
        exact = solve_exact(instance)
        result = solve("gavns+", instance, seed=0)
        assert result.length == pytest.approx(exact.length, rel=1e-12)


def test_configs_are_validated():
    with pytest.raises(ConfigError, match="crossover_probability must be <= 1"):
        GAConfig(crossover_probability=1.5)
    with pytest.raises(ConfigError, match="population must be >= 2"):
        GAVNSConfig(population=1)
    with pytest.raises(ConfigError, match="gene_order must be one of"):
        GAConfig(gene_order="random")
    with pytest.raises(ConfigError, match="no generations setting"):
        make_config("exact", generations=3)
    with pytest.raises(ConfigError, match="supports the objectives"):
        make_config("gavns", objective="pareto")


def test_plain_ga_uses_common_mutation_without_vns(dataset1):
    config = GAConfig(generations=30)
    ga = solve_ga(dataset1, config, np.random.default_rng(3))
    gavns = solve_gavns(dataset1, GAVNSConfig(generations=30), np.random.default_rng(3))
    # Same initial population (same seed, same construction), different evolution.
    assert ga.history.best_length[0] == gavns.history.best_length[0]
    assert gavns.length <= ga.length


def test_neighbourhoods_are_a_setting(dataset2):
    from uavplan.solvers.heuristics.neighbourhoods import NEIGHBOURHOODS, neighbourhood_names

    assert neighbourhood_names(make_config("gavns")) == PAPER
    assert neighbourhood_names(make_config("gavns+")) == PAPER + GROWING
    chosen = make_config("gavns", neighbourhoods=["N4", "N1"], generations=10)
    assert neighbourhood_names(chosen) == ("N4", "N1") and set(chosen.neighbourhoods) <= set(NEIGHBOURHOODS)
    assert solve("gavns", dataset2, chosen, seed=1).feasible
    with pytest.raises(ConfigError, match="unknown neighbourhood 'N10'"):
        make_config("gavns", neighbourhoods=["N1", "N10"])
    assert make_config("gavns", neighbourhoods="N1,N4").neighbourhoods == ("N1", "N4")  # --set's text form
    with pytest.raises(ConfigError, match="must be a list of names"):
        make_config("gavns", neighbourhoods=5)

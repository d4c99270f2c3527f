"""The readings of the paper's open points (docs/paper-reading.md): each setting does what it
says, 0.1.0's readings reproduce 0.1.0's runs, and the paper's experiment reaches the targets
it reaches (the ones it does not are reported in docs/paper-reading.md, not asserted)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from oracle import small_instance
from uavplan.config import GAConfig, GAVNSConfig
from uavplan.experiments.campaign import AlgorithmSpec
from uavplan.objectives import EVALUATION_NOMINAL
from uavplan.route import evaluate_route
from uavplan.solvers import make_config, solve
from uavplan.solvers.field import compiled_field
from uavplan.solvers.heuristics import construction, encoding, operators, vns
from uavplan.solvers.heuristics.ga import _replace
from uavplan.solvers.heuristics.population import Population
from uavplan.solvers.heuristics.neighbourhoods import PAPER, shapes

PENALTY = 1e7
#: uavplan 0.1.0's readings.
LEGACY = {"gene_order": "file", "initial_population": "drawn", "vns_moves": "best-block"}


def _field(seed: int, radius: float = 0.0):
    instance = small_instance(seed, corrections=30, length=60_000.0, width=15_000.0, height=3_000.0, radius=radius)
    return instance, compiled_field(instance)


def _feasible(field, population):
    _, probabilities, _ = encoding.evaluate_population(field, EVALUATION_NOMINAL, PENALTY, population)
    return probabilities > 0


def test_legacy_readings_reproduce_0_1_0(dataset1):
    """Values computed by uavplan 0.1.0 (commit 5e551e1) with its defaults."""
    gavns = solve("gavns", dataset1, make_config("gavns", **LEGACY), seed=3)
    assert gavns.length == 105_152.65219439719 and gavns.stats["best_generation"] == 1
    ga = solve("ga", dataset1, make_config("ga", gene_order="file", initial_population="drawn"), seed=3)
    assert ga.length == 111_538.39590000003 and ga.stats["best_generation"] == 0


def test_legacy_readings_keep_old_run_identities():
    old = AlgorithmSpec("gavns", "gavns", tuple(LEGACY.items()))
    new = AlgorithmSpec("gavns", "gavns", ())
    assert "vns_moves" not in old.settings_json and "initial_population" not in old.settings_json
    assert '"vns_moves": "sampled"' in new.settings_json and old.settings_hash != new.settings_hash


def test_a_feasible_initial_population(dataset1):
    field = compiled_field(dataset1)
    drawn = construction.initial_population(field, np.random.default_rng(0), 100, 0)
    feasible = construction.initial_population(field, np.random.default_rng(0), 100, 0, feasible=True)
    assert 0.3 < 1 - _feasible(field, drawn).mean() < 0.6  # about 40 % of the paper's draws meet a dead end
    assert _feasible(field, feasible).all()


def test_replacement_readings():
    config = GAConfig(population=3, elitism=1)
    genes = np.arange(9, dtype=np.uint8).reshape(3, 3)
    parents = Population(genes, np.array([1.0, 2.0, 3.0]), np.zeros(3), np.ones(3, bool), np.ones(3))
    children = Population(genes + 100, np.array([1.5, 9.0, 0.5]), np.zeros(3), np.ones(3, bool), np.ones(3))
    survivors = _replace(config, parents, children)
    assert survivors.fitness.tolist() == [0.5, 1.0, 1.5]  # children and one elite, the worst child dropped
    survivors = _replace(GAConfig(population=3, replacement="plus"), parents, children)
    assert survivors.fitness.tolist() == [0.5, 1.0, 1.5] and survivors.genes[1].tolist() == genes[0].tolist()
    survivors = _replace(GAConfig(population=3, elitism=0), parents, children)
    assert survivors.fitness.tolist() == [0.5, 1.5, 9.0]  # generational without elites: the children only
    assert survivors.genes.tolist() == [(genes + 100)[2].tolist(), (genes + 100)[0].tolist(), (genes + 100)[1].tolist()]


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_common_mutation_readings(seed):
    instance, field = _field(seed)
    rng = np.random.default_rng(seed)
    population = construction.initial_population(field, rng, 20, 0)
    corrections = np.flatnonzero(np.isin(instance.kinds, (1, 2)))
    removed = population.copy()
    chosen = operators.route_point_mutation(field, removed, 1.0, rng)
    assert chosen.size == 20
    for before, after in zip(population, removed):  # one route point gone, nothing added
        assert before.sum() - after.sum() == (1 if before.sum() > 2 else 0) and np.all(after <= before)
    flipped = population.copy()
    operators.bit_flip_mutation(flipped, 0.25, corrections, rng)
    share = (flipped != population).sum() / (population.shape[0] * corrections.size)
    assert 0.15 < share < 0.35 and np.all(flipped[:, [instance.a_index, instance.b_index]] == 1)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), radius=st.sampled_from([0.0, 200.0]))
def test_reselection_of_any_gene_follows_table_1(seed, radius):
    instance, field = _field(seed, radius)
    rng = np.random.default_rng(seed + 7)
    population = construction.initial_population(field, rng, 10, 100, feasible=True)
    swapped = 0
    for genes in population:
        before = genes.copy()
        outcome = operators.reselect_mutation(field, rng, genes, True)
        changed = np.flatnonzero(before != genes)
        if outcome == 1:  # a swap: one point in, one out, of one type
            swapped += 1
            assert changed.size == 2 and instance.kinds[changed[0]] == instance.kinds[changed[1]]
            assert before.sum() == genes.sum()
        else:  # the common mutation flipped position1
            assert changed.size == 1
    assert swapped <= len(population)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), radius=st.sampled_from([0.0, 200.0]), attempts=st.sampled_from([1, 5, 50]))
def test_sampled_vns_never_returns_a_worse_route(seed, radius, attempts):
    instance, field = _field(seed, radius)
    population = construction.initial_population(field, np.random.default_rng(seed), 6, 100, feasible=True)
    rng = np.random.default_rng(seed)
    for genes in population:
        route = encoding.decode(field, genes)
        length, probability, value = encoding.route_value(field, EVALUATION_NOMINAL, PENALTY, route)
        improved, new_value, evaluations = vns.vns_sample(field, EVALUATION_NOMINAL, PENALTY, route, shapes(PAPER), rng,
                                                          attempts)
        assert new_value <= value and evaluations >= 1
        if probability > 0:
            check = evaluate_route(instance, [int(instance.ids[p]) for p in improved], probability=False)
            assert check.feasible and check.length == pytest.approx(new_value, rel=1e-12)
            assert improved[0] == instance.a_index and improved[-1] == instance.b_index


def test_sampled_vns_draws_at_random(dataset1):
    field = compiled_field(dataset1)
    population = construction.initial_population(field, np.random.default_rng(4), 1, 0, feasible=True)
    route = encoding.decode(field, population[0])
    results = {round(vns.vns_sample(field, EVALUATION_NOMINAL, PENALTY, route, shapes(PAPER),
                                    np.random.default_rng(seed), 50)[1], 6) for seed in range(6)}
    enumerated = vns.vns_improve(field, EVALUATION_NOMINAL, PENALTY, route, shapes(PAPER))[1]
    assert len(results) > 1 and min(results) >= 103_516.886 - 1e-6 and enumerated >= 103_516.886 - 1e-6


def test_vns_result_added_keeps_the_searched_individual(dataset2):
    config = make_config("gavns", vns_result="add", generations=5, population=20, pool_size=20)
    result = solve("gavns", dataset2, config, seed=2)
    assert result.feasible and np.all(np.diff(result.history.best_length) <= 0)


def test_readings_are_validated():
    from uavplan.errors import ConfigError

    for setting, value in (("initial_population", "random"), ("replacement", "steady"), ("common_mutation", "swap"),
                           ("vns_moves", "all"), ("vns_result", "keep"), ("reselect_position", "any")):
        with pytest.raises(ConfigError, match=f"{setting} must be one of"):
            GAVNSConfig(**{setting: value})
    assert GAConfig().gene_order == "projection" and GAVNSConfig().vns_moves == "sampled"
    assert make_config("gavns+").vns_moves == "best-block"


@pytest.mark.slow
def test_the_paper_experiment_reaches_what_it_reaches(dataset1):
    """30 seeds as the paper-dataset1 campaign: the targets the defaults reach (docs/paper-reading.md
    lists the ones they do not reach, with the ablation)."""
    from scipy.stats import wilcoxon

    from uavplan.experiments.campaign import seed_values
    from uavplan.experiments.runner import Task, run_local

    seeds = seed_values(2019, 30)
    runs = {}
    for algorithm in ("ga", "gavns", "gavns+"):
        tasks = [Task(k, dataset1, algorithm, make_config(algorithm), seed) for k, seed in enumerate(seeds)]
        results = {key: result for key, result, _ in run_local(tasks, 2)}
        runs[algorithm] = [results[k] for k in range(len(seeds))]
    optimum = 103_516.886
    gavns = np.array([run.length for run in runs["gavns"]])
    ga = np.array([run.length for run in runs["ga"]])
    after_10 = np.mean([run.stats["best_generation"] > 10 for run in runs["gavns"]])
    assert after_10 >= 0.5  # GAVNS converges later than generation 10 in at least half the seeds
    # Better than GA on the paired seeds (28 of 30 here, p = 4.8e-06).
    assert np.mean(gavns < ga) >= 0.9 and wilcoxon(ga - gavns).pvalue < 0.001
    assert all(abs(run.length - optimum) < 0.01 for run in runs["gavns+"])  # gavns+: the optimum on every seed


def test_the_operators_are_chosen_once_from_the_config(dataset1):
    from uavplan.config import GAVNSConfig
    from uavplan.errors import ConfigError
    from uavplan.solvers.heuristics.ga import Evaluation, operators_for

    field = compiled_field(dataset1)
    corrections = np.flatnonzero(np.isin(dataset1.kinds, (1, 2)))
    plain = operators_for(GAConfig(), field, Evaluation(field, GAConfig()), corrections, reselect=False, vns=False)
    assert plain.improve is None and plain.construction_backtracks == 0 and plain.stall_generations == 0
    config = GAVNSConfig(vns_moves="best-block", stall_generations=7, construction_backtracks=3)
    gavns = operators_for(config, field, Evaluation(field, config), corrections, reselect=True, vns=True)
    assert gavns.improve is not None and gavns.remember_searched  # an enumerating VNS is deterministic
    assert (gavns.construction_backtracks, gavns.stall_generations) == (3, 7)
    sampled = GAVNSConfig()
    assert not operators_for(sampled, field, Evaluation(field, sampled), corrections, reselect=True,
                             vns=True).remember_searched
    with pytest.raises(ConfigError, match="take a GAVNSConfig"):
        operators_for(GAConfig(), field, Evaluation(field, GAConfig()), corrections, reselect=True, vns=False)
    # The mutation chosen is the one the setting names: bitflip flips every gene with probability 1.
    flip = operators_for(GAConfig(common_mutation="bitflip", mutation_probability=1.0), field,
                         Evaluation(field, GAConfig()), corrections, reselect=False, vns=False)
    genes = np.zeros((2, dataset1.n), np.uint8)
    flip.mutate(field, genes, np.random.default_rng(0))
    assert genes[:, corrections].all() and genes.sum() == 2 * corrections.size

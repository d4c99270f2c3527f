"""The plain genetic algorithm (the paper's "general GA") and the generational loop it shares
with GAVNS."""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ...config import GAConfig, GAVNSConfig
from ...errors import ConfigError
from ...instance import KIND_H, KIND_V, Instance
from ...objectives import EVALUATION_DISTRIBUTION, objective as objective_named
from ..field import compiled_field, field_arrays
from ..result import History, Result
from . import encoding, operators
from .construction import initial_population
from .neighbourhoods import neighbourhood_names, shapes
from .population import Population
from .vns import vns_improve, vns_sample

__all__ = ["solve_ga", "evolve", "check_memory", "Evaluation", "Operators", "operators_for", "ProgressCallback"]

ProgressCallback = Callable[[int, int, float], None]


class Evaluation:
    """How the run's objective evaluates individuals (one kernel for every objective: the
    objective's evaluation mode selects the arithmetic)."""

    def __init__(self, field, config: GAConfig) -> None:
        self.field = field
        self.penalty = float(config.penalty)
        self.mode = objective_named(config.objective).evaluation

    @property
    def records_probability(self) -> bool:
        return self.mode == EVALUATION_DISTRIBUTION

    def evaluate(self, genes: np.ndarray) -> Population:
        """The individuals ``genes`` scored; feasible: every check passes when every correction
        succeeds (P > 0)."""
        lengths, probabilities, fitness = encoding.evaluate_population(self.field, self.mode, self.penalty, genes)
        return Population(genes, fitness, lengths, probabilities > 0.0, probabilities)


@dataclass(frozen=True)
class Operators:
    """What one run applies, chosen once from its validated config (pymoo's operator objects,
    the kernels underneath): the mutation, the VNS (None: none), whether the VNS remembers the
    genomes it searched, the construction's backtracks and the stall rule."""

    mutate: Callable[[object, np.ndarray, np.random.Generator], None]
    improve: Callable | None
    remember_searched: bool
    construction_backtracks: int
    stall_generations: int


def operators_for(config: GAConfig, field, evaluation: Evaluation, correction_genes: np.ndarray, *, reselect: bool,
                  vns: bool) -> Operators:
    """The operators of a run: the plain GA's (a :class:`~uavplan.config.GAConfig`: its common
    mutation, no VNS) or GAVNS's (a :class:`~uavplan.config.GAVNSConfig`: the reselected
    mutation where ``reselect``, the VNS its settings name where ``vns``)."""
    probability = config.mutation_probability
    if reselect or vns:
        if not isinstance(config, GAVNSConfig):
            raise ConfigError(f"the reselected mutation and the VNS take a GAVNSConfig, got {type(config).__name__}")
    if reselect:
        mutate = functools.partial(_reselect_children, probability=probability,
                                   any_gene=config.reselect_position == "gene")
    else:
        mutate = functools.partial(_COMMON_MUTATIONS[config.common_mutation], probability=probability,
                                   correction_genes=correction_genes)
    improve = None
    if vns:
        neighbourhood_shapes = shapes(neighbourhood_names(config))
        if config.vns_moves == "sampled":
            improve = functools.partial(_sampled_vns, field, evaluation.mode, evaluation.penalty, neighbourhood_shapes,
                                        np.int64(config.vns_attempts))
        else:
            improve = functools.partial(_enumerating_vns, field, evaluation.mode, evaluation.penalty,
                                        neighbourhood_shapes)
    extended = isinstance(config, GAVNSConfig)
    return Operators(mutate, improve,
                     # A sampled VNS draws at random: the same genome may improve on another try.
                     remember_searched=improve is not None and config.vns_moves != "sampled",
                     construction_backtracks=config.construction_backtracks if extended else 0,
                     stall_generations=config.stall_generations if extended else 0)


def _reselect_children(field, children, rng, *, probability, any_gene):
    operators.reselect_rows(field, rng, children, np.flatnonzero(rng.random(children.shape[0]) < probability), any_gene)


def _gene_flip(field, children, rng, *, probability, correction_genes):
    operators.common_mutation(children, probability, correction_genes, rng)


def _route_point(field, children, rng, *, probability, correction_genes):
    operators.route_point_mutation(field, children, probability, rng)


def _bit_flip(field, children, rng, *, probability, correction_genes):
    operators.bit_flip_mutation(children, probability, correction_genes, rng)


#: The plain GA's common mutations, by the ``common_mutation`` setting.
_COMMON_MUTATIONS = {"gene": _gene_flip, "route": _route_point, "bitflip": _bit_flip}


def _sampled_vns(field, mode, penalty, neighbourhood_shapes, attempts, route, rng):
    return vns_sample(field, mode, penalty, route, neighbourhood_shapes, rng, attempts)


def _enumerating_vns(field, mode, penalty, neighbourhood_shapes, route, rng):
    return vns_improve(field, mode, penalty, route, neighbourhood_shapes)


@dataclass
class _Record:
    """The per-generation record of a run and its best individual so far."""

    generations: int
    records_probability: bool

    def __post_init__(self) -> None:
        size = self.generations + 1
        self.best_length = np.full(size, math.inf)
        self.best_probability = np.zeros(size)
        self.mean_length = np.full(size, math.inf)
        self.feasible_share = np.zeros(size)
        self.evaluations = np.zeros(size, np.int64)
        self.seconds = np.zeros(size)
        self.best_route = np.zeros(0, np.int64)
        self.best_value = math.inf
        self.best_generation = 0
        self.length = math.inf
        self.probability = 0.0
        self.stall = 0

    def note(self, generation: int, field, population: Population, evaluations: int, seconds: float) -> None:
        index = int(np.argmin(population.fitness))
        if population.feasible[index] and population.fitness[index] < self.best_value:
            self.best_value = float(population.fitness[index])
            self.best_route = encoding.decode(field, population.genes[index])
            self.best_generation = generation
            self.length = float(population.lengths[index])
            self.probability = float(population.probabilities[index])
            self.stall = 0
        else:
            self.stall += 1
        feasible = population.feasible
        self.best_length[generation] = self.length
        self.best_probability[generation] = self.probability
        self.mean_length[generation] = float(population.lengths[feasible].mean()) if feasible.any() else math.inf
        self.feasible_share[generation] = float(feasible.mean())
        self.evaluations[generation] = evaluations
        self.seconds[generation] = seconds

    def history(self, completed: int) -> History:
        end = completed + 1
        return History(self.best_length[:end], self.mean_length[:end], self.feasible_share[:end],
                       self.evaluations[:end], self.seconds[:end],
                       self.best_probability[:end] if self.records_probability else None)


def _vary(field, population: Population, config: GAConfig, chosen: Operators, rng, gene_order) -> np.ndarray:
    """Selection, crossover and mutation: the children's genes of one generation."""
    pool = operators.linear_rank_selection(population.fitness, config.pool_size, rng)
    children = operators.single_point_crossover(population.genes[pool], config.crossover_probability, rng, gene_order)
    chosen.mutate(field, children, rng)
    return children


def _replace(config: GAConfig, population: Population, children: Population) -> Population:
    """The next population: the children plus the ``elitism`` best parents, the best
    ``population`` of them surviving (``replacement="generational"``, jMetal 5's), or the best
    of parents and children together (``"plus"``)."""
    kept = (np.arange(len(population)) if config.replacement == "plus"
            else np.argsort(population.fitness, kind="stable")[: config.elitism])
    merged = children.joined(population.rows(kept))
    return merged.rows(np.argsort(merged.fitness, kind="stable")[: config.population])


def check_memory(config: GAConfig, points: int) -> None:
    """Refuse a population whose chromosomes would not fit the memory limit, before any work.

    Raises
    ------
    ConfigError
        When population (or pool) times ``points`` times three (population, pool, children)
        exceeds :data:`uavplan.config.MAX_POPULATION_BYTES`.

    Examples
    --------
    >>> from uavplan.config import GAConfig
    >>> check_memory(GAConfig(population=100), 1_000)
    >>> check_memory(GAConfig(population=100_000, pool_size=100_000), 30_000)
    Traceback (most recent call last):
    ...
    uavplan.errors.ConfigError: population 100,000 (pool 100,000) x 30,000 points needs 8.4 GiB of ...
    """
    from ...config import MAX_POPULATION_BYTES

    needed = max(config.population, config.pool_size) * points * 3  # population, pool, children
    if needed > MAX_POPULATION_BYTES:
        raise ConfigError(f"population {config.population:,} (pool {config.pool_size:,}) x {points:,} points needs "
                          f"{needed / 2**30:,.1f} GiB of chromosomes; the most is {MAX_POPULATION_BYTES / 2**30:,.0f} "
                          f"GiB")


def evolve(instance: Instance, config: GAConfig, rng: np.random.Generator, *, reselect: bool, vns: bool,
           algorithm: str, local_search: Callable | None = None, progress: ProgressCallback | None = None) -> Result:
    """The generational loop of GA and GAVNS.

    Each generation: linear-rank selection of ``pool_size`` parents, single-point crossover of
    pairs with probability Pc, mutation of each child with probability Pm (reselected or
    common), evaluation with penalty, replacement by the children plus the ``elitism`` best
    parents (jMetal 5's generational GA, the paper's framework, keeps two), then (GAVNS) the
    variable neighbourhood search on the best individual, and (gavns+) ``local_search``.
    """
    check_memory(config, instance.n)
    start = time.perf_counter()
    field = compiled_field(instance)
    correction_genes = np.flatnonzero((instance.kinds == KIND_V) | (instance.kinds == KIND_H))
    gene_order = field_arrays(instance).order if config.gene_order == "projection" else None
    evaluation = Evaluation(field, config)
    chosen = operators_for(config, field, evaluation, correction_genes, reselect=reselect, vns=vns)
    population = evaluation.evaluate(initial_population(field, rng, config.population, chosen.construction_backtracks,
                                                        config.initial_population == "feasible"))
    evaluations = config.population
    generations = config.generations
    record = _Record(generations, evaluation.records_probability)
    searched: set[bytes] = set()  # genomes already through VNS (deterministic: no second try)

    def note(generation: int) -> None:
        record.note(generation, field, population, evaluations, time.perf_counter() - start)
        if progress is not None:
            progress(generation, generations, record.length)

    note(0)
    stall_limit = chosen.stall_generations
    completed, stopped = generations, "generations"
    for generation in range(1, generations + 1):
        children = evaluation.evaluate(_vary(field, population, config, chosen, rng, gene_order))
        evaluations += len(children)
        population = _replace(config, population, children)
        if chosen.improve is not None:
            evaluations += _vns_step(evaluation, chosen, population, searched, config, rng)
        if local_search is not None:
            evaluations += local_search(field, population)
        note(generation)
        if stall_limit and record.stall >= stall_limit:
            completed, stopped = generation, "stall"
            break
        if config.time_limit and time.perf_counter() - start >= config.time_limit:
            completed, stopped = generation, "time limit"
            break
    distinct = len({row.tobytes() for row in population.genes}) / len(population)
    return _result(instance, config, algorithm, record, completed, evaluations, time.perf_counter() - start, stopped,
                   distinct)


def _result(instance, config, algorithm, record: _Record, completed, evaluations, elapsed, stopped,
            distinct) -> Result:
    history = record.history(completed)
    stats = {"best_generation": record.best_generation, "generations": completed, "stopped": stopped,
             "distinct_share": distinct}
    if not record.best_route.size:
        return Result.infeasible(algorithm, config.objective, "no feasible individual was found", history=history,
                                 evaluations=evaluations, seconds=elapsed, stats=stats)
    ids = tuple(int(instance.ids[point]) for point in record.best_route)
    kinds = instance.kinds[record.best_route]
    corrections = int(np.count_nonzero((kinds == KIND_V) | (kinds == KIND_H)))
    return Result(route=ids, length=record.length, corrections=corrections, feasible=True, history=history,
                  evaluations=evaluations, seconds=elapsed, algorithm=algorithm, objective=config.objective,
                  optimal=None, stats=stats,
                  success_probability=record.probability if record.records_probability else None)


def _vns_step(evaluation: Evaluation, chosen: Operators, population: Population, searched: set[bytes],
              config: GAVNSConfig, rng) -> int:
    """VNS on the best ``vns_individuals`` feasible individuals not searched before (the paper:
    the best one); an improvement takes the searched individual's place (``vns_result=
    "replace"``) or the worst individual's (``"add"``). Returns evaluations."""
    individuals = config.vns_individuals
    adding = config.vns_result == "add"
    remember = chosen.remember_searched
    genes = population.genes
    evaluations = 0
    done = 0
    for index in np.argsort(population.fitness, kind="stable"):
        if done >= individuals or not population.feasible[index]:
            break
        key = genes[index].tobytes()
        if remember and key in searched:
            if individuals == 1:
                break  # the paper searches the best only: nothing new to do
            continue
        route, value, used = chosen.improve(encoding.decode(evaluation.field, genes[index]), rng)
        evaluations += int(used)
        if remember:
            searched.add(key)
        if value < population.fitness[index]:
            target = int(np.argmax(population.fitness)) if adding else index
            encoding.route_to_genes(route, genes[target])
            population.rescore(target, evaluation.evaluate(genes[target:target + 1]))
            if remember:
                searched.add(genes[target].tobytes())
        done += 1
    return evaluations


def solve_ga(instance: Instance, config: GAConfig | None = None, rng: np.random.Generator | None = None,
             progress: ProgressCallback | None = None) -> Result:
    """The paper's plain GA: GAVNS's encoding, initialisation, selection and crossover, with the
    common bit-flip mutation and no VNS.

    Parameters
    ----------
    instance : Instance
    config : GAConfig, optional
        Paper defaults: population 100, pool 100, 500 generations, Pc 0.8, Pm 0.25.
    rng : numpy.random.Generator, optional
        Every random choice of the run; the same seed gives the same result bit for bit.

    Returns
    -------
    Result
        ``optimal`` is None (no claim); ``history`` has one row per generation.

    Notes
    -----
    See :mod:`.operators` and :mod:`.construction` for the operators and the points the paper
    leaves open. The common mutation flips one correction gene of an individual chosen with
    probability Pm; most flips add a far point and make the individual infeasible, which is
    why the plain GA converges slowly.
    """
    config = config or GAConfig()
    rng = rng if rng is not None else np.random.default_rng()
    return evolve(instance, config, rng, reselect=False, vns=False, algorithm="ga", progress=progress)

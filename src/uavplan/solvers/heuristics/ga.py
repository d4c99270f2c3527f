"""The plain genetic algorithm (the paper's "general GA") and the generational loop it shares
with GAVNS."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ...config import GAConfig
from ...errors import ConfigError
from ...instance import KIND_H, KIND_V, Instance
from ...objectives import EVALUATION_DISTRIBUTION, objective as objective_named
from ..field import field_arrays
from ..result import History, Result
from . import encoding, operators
from .construction import initial_population
from .neighbourhoods import neighbourhood_names, shapes
from .vns import vns_improve, vns_sample

__all__ = ["solve_ga", "evolve", "ProgressCallback"]

ProgressCallback = Callable[[int, int, float], None]


class Evaluation:
    """How the run's objective evaluates individuals, and its VNS (one kernel for every
    objective: the objective's evaluation mode selects the arithmetic)."""

    def __init__(self, field, config: GAConfig, neighbourhoods: tuple[str, ...]) -> None:
        self.field = field
        self.penalty = float(config.penalty)
        self.mode = objective_named(config.objective).evaluation
        self.shapes = shapes(neighbourhoods)
        self.sampled = getattr(config, "vns_moves", "best-block") == "sampled"
        self.attempts = np.int64(getattr(config, "vns_attempts", 1))

    @property
    def records_probability(self) -> bool:
        return self.mode == EVALUATION_DISTRIBUTION

    def evaluate(self, population):
        """``(lengths, feasible, fitness, probabilities)``; feasible: every check passes when
        every correction succeeds (P > 0)."""
        lengths, probabilities, fitness = encoding.evaluate_population(self.field, self.mode, self.penalty, population)
        return lengths, probabilities > 0.0, fitness, probabilities

    def improve(self, route, count, rng=None):
        """VNS; returns ``(route, count, fitness, evaluations)``."""
        if self.sampled:
            return vns_sample(self.field, self.mode, self.penalty, route, count, self.shapes, rng, self.attempts)
        return vns_improve(self.field, self.mode, self.penalty, route, count, self.shapes)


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

    def note(self, generation, field, population, fitness, lengths, feasible, probabilities, evaluations, seconds,
             route_buffer) -> None:
        index = int(np.argmin(fitness))
        if feasible[index] and fitness[index] < self.best_value:
            self.best_value = float(fitness[index])
            count = encoding.decode(field, population[index], route_buffer)
            self.best_route = route_buffer[:count].copy()
            self.best_generation = generation
            self.length = float(lengths[index])
            self.probability = float(probabilities[index])
            self.stall = 0
        else:
            self.stall += 1
        self.best_length[generation] = self.length
        self.best_probability[generation] = self.probability
        self.mean_length[generation] = float(lengths[feasible].mean()) if feasible.any() else math.inf
        self.feasible_share[generation] = float(feasible.mean())
        self.evaluations[generation] = evaluations
        self.seconds[generation] = seconds

    def history(self, completed: int) -> History:
        end = completed + 1
        return History(self.best_length[:end], self.mean_length[:end], self.feasible_share[:end],
                       self.evaluations[:end], self.seconds[:end],
                       self.best_probability[:end] if self.records_probability else None)


def _vary(field, population, fitness, config: GAConfig, rng, reselect: bool, correction_genes, gene_order):
    """Selection, crossover and mutation: the children of one generation."""
    pool = operators.linear_rank_selection(fitness, config.pool_size, rng)
    children = operators.single_point_crossover(population[pool], config.crossover_probability, rng, gene_order)
    if reselect:
        any_gene = getattr(config, "reselect_position", "route") == "gene"
        for child in np.flatnonzero(rng.random(children.shape[0]) < config.mutation_probability):
            operators.reselect_mutation(field, rng, children[child], any_gene)
    elif config.common_mutation == "route":
        operators.route_point_mutation(field, children, config.mutation_probability, rng)
    elif config.common_mutation == "bitflip":
        operators.bit_flip_mutation(children, config.mutation_probability, correction_genes, rng)
    else:
        operators.common_mutation(children, config.mutation_probability, correction_genes, rng)
    return children


def _replace(config: GAConfig, population, scores, children, child_scores):
    """The next population: the children plus the ``elitism`` best parents, the best
    ``population`` of them surviving (``replacement="generational"``, jMetal 5's), or the best
    of parents and children together (``"plus"``). ``scores`` are ``(fitness, lengths,
    feasible, probabilities)``."""
    fitness = scores[0]
    kept = (np.arange(fitness.shape[0]) if config.replacement == "plus"
            else np.argsort(fitness, kind="stable")[: config.elitism])
    merged_fitness = np.concatenate([child_scores[0], fitness[kept]])
    keep = np.argsort(merged_fitness, kind="stable")[: config.population]
    survivors = np.vstack([children, population[kept]])[keep]
    merged = [merged_fitness[keep]] + [np.concatenate([child, parent[kept]])[keep]
                                        for child, parent in zip(child_scores[1:], scores[1:])]
    return survivors, merged


def evolve(instance: Instance, config: GAConfig, rng: np.random.Generator, *, reselect: bool, vns: bool,
           algorithm: str, local_search: Callable | None = None, progress: ProgressCallback | None = None) -> Result:
    """The generational loop of GA and GAVNS.

    Each generation: linear-rank selection of ``pool_size`` parents, single-point crossover of
    pairs with probability Pc, mutation of each child with probability Pm (reselected or
    common), evaluation with penalty, replacement by the children plus the ``elitism`` best
    parents (jMetal 5's generational GA, the paper's framework, keeps two), then (GAVNS) the
    variable neighbourhood search on the best individual, and (gavns+) ``local_search``.
    """
    from ...config import MAX_POPULATION_BYTES

    needed = max(config.population, config.pool_size) * instance.n * 3  # population, pool, children
    if needed > MAX_POPULATION_BYTES:
        raise ConfigError(f"population {config.population:,} (pool {config.pool_size:,}) x {instance.n:,} points needs "
                          f"{needed / 2**30:,.1f} GiB of chromosomes; the most is {MAX_POPULATION_BYTES / 2**30:,.0f} "
                          f"GiB")
    start = time.perf_counter()
    field = field_arrays(instance)
    correction_genes = np.flatnonzero((instance.kinds == KIND_V) | (instance.kinds == KIND_H))
    gene_order = field.order if config.gene_order == "projection" else None
    evaluation = Evaluation(field, config, neighbourhood_names(config))
    population = initial_population(field, rng, config.population, getattr(config, "construction_backtracks", 0),
                                    config.initial_population == "feasible")
    lengths, feasible, fitness, probabilities = evaluation.evaluate(population)
    evaluations = config.population
    generations = config.generations
    record = _Record(generations, evaluation.records_probability)
    searched: set[bytes] = set()  # genomes already through VNS (deterministic: no second try)
    route_buffer = np.empty(instance.n + 2, np.int64)

    def note(generation: int) -> None:
        record.note(generation, field, population, fitness, lengths, feasible, probabilities, evaluations,
                    time.perf_counter() - start, route_buffer)
        if progress is not None:
            progress(generation, generations, record.length)

    note(0)
    stall_limit = getattr(config, "stall_generations", 0)
    completed, stopped = generations, "generations"
    for generation in range(1, generations + 1):
        children = _vary(field, population, fitness, config, rng, reselect, correction_genes, gene_order)
        child_lengths, child_feasible, child_fitness, child_probabilities = evaluation.evaluate(children)
        evaluations += children.shape[0]
        population, (fitness, lengths, feasible, probabilities) = _replace(
            config, population, (fitness, lengths, feasible, probabilities), children,
            (child_fitness, child_lengths, child_feasible, child_probabilities))
        if vns:
            evaluations += _vns_step(evaluation, population, fitness, lengths, feasible, probabilities, searched,
                                     config, route_buffer, rng)
        if local_search is not None:
            evaluations += local_search(field, population, fitness, lengths, feasible)
        note(generation)
        if stall_limit and record.stall >= stall_limit:
            completed, stopped = generation, "stall"
            break
        if config.time_limit and time.perf_counter() - start >= config.time_limit:
            completed, stopped = generation, "time limit"
            break
    distinct = len({row.tobytes() for row in population}) / population.shape[0]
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


def _vns_step(evaluation: Evaluation, population, fitness, lengths, feasible, probabilities, searched,
              config, route_buffer, rng) -> int:
    """VNS on the best ``vns_individuals`` feasible individuals not searched before (the paper:
    the best one); an improvement takes the searched individual's place (``vns_result=
    "replace"``) or the worst individual's (``"add"``). Returns evaluations."""
    individuals = config.vns_individuals
    adding = config.vns_result == "add"
    # A sampled VNS draws at random: the same genome may improve on another try.
    remember = not evaluation.sampled
    evaluations = 0
    done = 0
    for index in np.argsort(fitness, kind="stable"):
        if done >= individuals or not feasible[index]:
            break
        key = population[index].tobytes()
        if remember and key in searched:
            if individuals == 1:
                break  # the paper searches the best only: nothing new to do
            continue
        count = encoding.decode(evaluation.field, population[index], route_buffer)
        route, count, value, used = evaluation.improve(route_buffer, count, rng)
        evaluations += int(used)
        if remember:
            searched.add(key)
        if value < fitness[index]:
            target = int(np.argmax(fitness)) if adding else index
            encoding.route_to_genes(evaluation.field, route, count, population[target])
            row_lengths, _, row_fitness, row_probabilities = evaluation.evaluate(population[target:target + 1])
            fitness[target] = row_fitness[0]
            lengths[target] = row_lengths[0]
            feasible[target] = row_probabilities[0] > 0.0
            probabilities[target] = row_probabilities[0]
            if remember:
                searched.add(population[target].tobytes())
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

"""The plain genetic algorithm (the paper's "general GA") and the evolutionary loop it shares
with GAVNS."""

from __future__ import annotations

import math
import time
from typing import Callable

import numpy as np

from ..config import GAConfig
from ..instance import KIND_H, KIND_V, Instance
from . import operators
from .base import History, Result

__all__ = ["solve_ga", "evolve"]

ProgressCallback = Callable[[int, int, float], None]


def _mean_feasible(lengths: np.ndarray, feasible: np.ndarray) -> float:
    return float(lengths[feasible].mean()) if feasible.any() else math.inf


class _Objective:
    """Evaluation and local search of one objective: ``length`` (fitness = length, + M if
    infeasible) or ``reliability`` (fitness = length + (1 - P) M)."""

    def __init__(self, field, config, neighbourhoods: int) -> None:
        self.field = field
        self.penalty = config.penalty
        self.neighbourhoods = neighbourhoods
        self.reliability = config.objective == "reliability"

    def evaluate(self, population):
        """``(lengths, feasible, fitness, probabilities)``; feasible: every check passes when
        every correction succeeds (P > 0)."""
        if self.reliability:
            from . import reliability

            lengths, probabilities, fitness = reliability.evaluate_population_reliability(self.field, population,
                                                                                        self.penalty)
            return lengths, probabilities > 0.0, fitness, probabilities
        lengths, feasible, fitness = operators.evaluate_population(self.field, population, self.penalty)
        return lengths, feasible, fitness, feasible.astype(float)

    def improve(self, route, count):
        """VNS; returns ``(route, count, fitness, evaluations)``."""
        if self.reliability:
            from . import reliability

            return reliability.vns_improve_reliability(self.field, route, count, self.neighbourhoods, self.penalty)
        return operators.vns_improve(self.field, route, count, self.neighbourhoods)


def evolve(instance: Instance, config: GAConfig, rng: np.random.Generator, *, reselect: bool, vns: bool,
           algorithm: str, local_search: Callable | None = None, progress: ProgressCallback | None = None) -> Result:
    """The generational loop of GA and GAVNS.

    Each generation: linear-rank selection of ``pool_size`` parents, single-point crossover of
    pairs with probability Pc, mutation of each child with probability Pm (reselected or
    common), evaluation with penalty, replacement by the children plus the ``elitism`` best
    parents (jMetal 5's generational GA, the paper's framework, keeps two), then (GAVNS) the
    variable neighbourhood search on the best individual, and (gavns+) ``local_search``.
    """
    start = time.perf_counter()
    field = operators.field_arrays(instance)
    correction_genes = np.flatnonzero((instance.kinds == KIND_V) | (instance.kinds == KIND_H))
    gene_order = field.order if config.gene_order == "projection" else None
    objective = _Objective(field, config, 9 if getattr(config, "growing_blocks", False) else 6)
    population = operators.initial_population(field, rng, config.population,
                                              getattr(config, "construction_backtracks", 0))
    lengths, feasible, fitness, probabilities = objective.evaluate(population)
    evaluations = config.population
    generations = config.generations
    best_length = np.full(generations + 1, math.inf)
    best_probability = np.zeros(generations + 1)
    mean_length = np.full(generations + 1, math.inf)
    feasible_share = np.zeros(generations + 1)
    evaluation_counts = np.zeros(generations + 1, np.int64)
    seconds = np.zeros(generations + 1)
    best_route = np.zeros(0, np.int64)
    best_value = math.inf
    best_generation = 0
    searched: set[bytes] = set()  # genomes already through VNS (deterministic: no second try)
    route_buffer = np.empty(instance.n + 2, np.int64)
    stall = 0
    current = {"length": math.inf, "probability": 0.0}

    def record(generation: int) -> None:
        nonlocal best_value, best_route, best_generation, stall
        index = int(np.argmin(fitness))
        if feasible[index] and fitness[index] < best_value:
            best_value = float(fitness[index])
            count = operators.decode(field, population[index], route_buffer)
            best_route = route_buffer[:count].copy()
            best_generation = generation
            current["length"] = float(lengths[index])
            current["probability"] = float(probabilities[index])
            stall = 0
        else:
            stall += 1
        best_length[generation] = current["length"]
        best_probability[generation] = current["probability"]
        mean_length[generation] = _mean_feasible(lengths, feasible)
        feasible_share[generation] = float(feasible.mean())
        evaluation_counts[generation] = evaluations
        seconds[generation] = time.perf_counter() - start
        if progress is not None:
            progress(generation, generations, current["length"])

    record(0)
    stall_limit = getattr(config, "stall_generations", 0)
    completed = generations
    for generation in range(1, generations + 1):
        pool = operators.linear_rank_selection(fitness, config.pool_size, rng)
        children = operators.single_point_crossover(population[pool], config.crossover_probability, rng,
                                                    gene_order)
        if reselect:
            for child in np.flatnonzero(rng.random(children.shape[0]) < config.mutation_probability):
                operators.reselect_mutation(field, rng, children[child])
        else:
            operators.common_mutation(children, config.mutation_probability, correction_genes, rng)
        child_lengths, child_feasible, child_fitness, child_probabilities = objective.evaluate(children)
        evaluations += children.shape[0]
        # Replacement: children plus the elite parents, best `population` of them survive.
        elite = np.argsort(fitness, kind="stable")[: config.elitism]
        merged = np.vstack([children, population[elite]])
        merged_fitness = np.concatenate([child_fitness, fitness[elite]])
        keep = np.argsort(merged_fitness, kind="stable")[: config.population]
        population = merged[keep]
        fitness = merged_fitness[keep]
        lengths = np.concatenate([child_lengths, lengths[elite]])[keep]
        feasible = np.concatenate([child_feasible, feasible[elite]])[keep]
        probabilities = np.concatenate([child_probabilities, probabilities[elite]])[keep]
        if vns:
            evaluations += _vns_step(objective, population, fitness, lengths, feasible, probabilities, searched,
                                     config.vns_individuals, route_buffer)
        if local_search is not None:
            evaluations += local_search(field, population, fitness, lengths, feasible)
        record(generation)
        if stall_limit and stall >= stall_limit:
            completed = generation
            break
    history = History(best_length[: completed + 1], mean_length[: completed + 1], feasible_share[: completed + 1],
                      evaluation_counts[: completed + 1], seconds[: completed + 1],
                      best_probability[: completed + 1] if objective.reliability else None)
    elapsed = time.perf_counter() - start
    stats = {"best_generation": best_generation, "generations": completed}
    if not best_route.size:
        return Result.infeasible(algorithm, config.objective, "no feasible individual was found", history=history,
                                 evaluations=evaluations, seconds=elapsed, stats=stats)
    ids = tuple(int(instance.ids[point]) for point in best_route)
    kinds = instance.kinds[best_route]
    corrections = int(np.count_nonzero((kinds == KIND_V) | (kinds == KIND_H)))
    return Result(route=ids, length=current["length"], corrections=corrections, feasible=True, history=history,
                  evaluations=evaluations, seconds=elapsed, algorithm=algorithm, objective=config.objective,
                  optimal=None, stats=stats,
                  success_probability=current["probability"] if objective.reliability else None)


def _vns_step(objective: _Objective, population, fitness, lengths, feasible, probabilities, searched,
              individuals, route_buffer) -> int:
    """VNS on the best ``individuals`` feasible individuals not searched before (the paper:
    the best one); improvements are written back into the population. Returns evaluations."""
    evaluations = 0
    done = 0
    for index in np.argsort(fitness, kind="stable"):
        if done >= individuals or not feasible[index]:
            break
        key = population[index].tobytes()
        if key in searched:
            if individuals == 1:
                break  # the paper searches the best only: nothing new to do
            continue
        count = operators.decode(objective.field, population[index], route_buffer)
        route, count, value, used = objective.improve(route_buffer, count)
        evaluations += int(used)
        searched.add(key)
        if value < fitness[index]:
            operators.route_to_genes(objective.field, route, count, population[index])
            row_lengths, _, row_fitness, row_probabilities = objective.evaluate(population[index:index + 1])
            fitness[index] = row_fitness[0]
            lengths[index] = row_lengths[0]
            probabilities[index] = row_probabilities[0]
            searched.add(population[index].tobytes())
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
    See :mod:`uavplan.solvers.operators` for the operators and the points the paper leaves
    open. The common mutation flips one correction gene of an individual chosen with
    probability Pm; most flips add a far point and make the individual infeasible, which is
    why the plain GA converges slowly (the paper's Figures 6 and 7).
    """
    config = config or GAConfig()
    rng = rng if rng is not None else np.random.default_rng()
    return evolve(instance, config, rng, reselect=False, vns=False, algorithm="ga", progress=progress)

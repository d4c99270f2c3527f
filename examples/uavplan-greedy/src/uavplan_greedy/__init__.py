"""A random-restart greedy construction for uavplan, as a plug-in solver.

Each restart walks from A: among the points reachable with the current errors (a correction
point whose limits the errors on arrival meet, or B within theta), it takes one of the
``candidates`` with the least detour ``|p - q| + |q - B|``, chosen at random, until it
reaches B or is stuck. The shortest route over ``restarts`` restarts is returned, with its
straight-leg length.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uavplan.config import Settings, setting
from uavplan.instance import KIND_V
from uavplan.solvers import Result

__all__ = ["solve_greedy", "GreedyConfig"]


@dataclass(frozen=True)
class GreedyConfig(Settings):
    """Settings of the greedy plug-in."""

    objective: str = setting("length", choices=("length",), help="length")
    restarts: int = setting(200, low=1, high=1_000_000, integer=True, help="constructions tried")
    candidates: int = setting(3, low=1, high=100, integer=True, help="best detours drawn from at each step")


def _construct(coordinates, kinds, limits, a, b, to_b, rng, candidates):
    """One randomised greedy walk from A: the route's rows, or None when stuck."""
    delta = limits.delta
    vertical_limit = np.where(kinds == KIND_V, limits.alpha1, limits.beta1)
    horizontal_limit = np.where(kinds == KIND_V, limits.alpha2, limits.beta2)
    vertical_limit[b] = horizontal_limit[b] = limits.theta
    visited = np.zeros(len(kinds), dtype=bool)
    visited[a] = True
    current, vertical, horizontal, route = a, 0.0, 0.0, [a]
    while current != b:
        legs = np.linalg.norm(coordinates - coordinates[current], axis=1)
        arriving_vertical, arriving_horizontal = vertical + delta * legs, horizontal + delta * legs
        reachable = ~visited & (arriving_vertical <= vertical_limit) & (arriving_horizontal <= horizontal_limit)
        if reachable[b]:
            route.append(b)
            return route
        options = np.flatnonzero(reachable)
        if options.size == 0:
            return None
        detour = legs[options] + to_b[options]
        best = options[np.argsort(detour, kind="stable")[:candidates]]
        chosen = int(best[rng.integers(best.size)])
        route.append(chosen)
        visited[chosen] = True
        vertical, horizontal = arriving_vertical[chosen], arriving_horizontal[chosen]
        if kinds[chosen] == KIND_V:
            vertical = 0.0
        else:
            horizontal = 0.0
        current = chosen
    return route


def solve_greedy(instance, config: GreedyConfig, rng: np.random.Generator) -> Result:
    """Random-restart greedy construction (an example plug-in)."""
    coordinates, kinds = instance.coordinates, instance.kinds
    a, b = instance.a_index, instance.b_index
    to_b = np.linalg.norm(coordinates - coordinates[b], axis=1)
    best_rows, best_length, tried = None, np.inf, 0
    for _ in range(config.restarts):
        rows = _construct(coordinates, kinds, instance.limits, a, b, to_b, rng, config.candidates)
        tried += 1
        if rows is None:
            continue
        length = float(np.sum(np.linalg.norm(np.diff(coordinates[rows], axis=0), axis=1)))
        if length < best_length:
            best_rows, best_length = rows, length
    if best_rows is None:
        return Result.infeasible("greedy", config.objective, f"no route in {tried} restarts")
    route = tuple(int(instance.ids[row]) for row in best_rows)
    return Result(route=route, length=best_length, corrections=len(route) - 2, feasible=True, algorithm="greedy",
                  objective=config.objective, evaluations=tried)


solve_greedy.config = GreedyConfig
solve_greedy.objectives = ("length",)

"""Unreliable correction points: the exact success probability of a route.

PROBLEM.md: a correction at an unreliable point succeeds with probability ``p`` (0.8); when it
fails the corrected error becomes ``min(e, fail_residual)`` (5) instead of 0. Outcomes are
independent, the route cannot change, and the success probability is the probability that
every check along the route passes.

:func:`success_probability` propagates the distribution of the error state ``(v, h)`` along
the route, merging equal states: after a correction of one kind the state keeps only the last
outcome of each kind (and ``min(e, 5)`` often equals 5), so a route with k unreliable points
carries a handful of states, not 2^k. States whose check fails are dropped with their mass.
"""

from __future__ import annotations

from itertools import product
from typing import Sequence

import numpy as np

from .flight import flown_legs
from .instance import KIND_B, KIND_H, KIND_V, Instance

__all__ = [
    "success_probability",
    "success_probability_by_enumeration",
    "all_fail_feasible",
]


def _passes(kind: int, vertical: float, horizontal: float, limits) -> bool:
    if kind == KIND_V:
        return vertical <= limits.alpha1 and horizontal <= limits.alpha2
    if kind == KIND_H:
        return vertical <= limits.beta1 and horizontal <= limits.beta2
    if kind == KIND_B:
        return vertical < limits.theta and horizontal < limits.theta
    return True


def success_probability(instance: Instance, route: Sequence[int]) -> float:
    """Exact probability that every check on ``route`` (ids, A to B) passes.

    Returns 0 for a route that is infeasible even when every correction succeeds, and 1 for a
    route whose unreliable points may all fail.
    """
    from .route import route_indices

    indices = route_indices(instance, route)
    legs = flown_legs(instance, indices)
    limits = instance.limits
    delta = limits.delta
    p = instance.p_success
    residual = instance.fail_residual
    states: dict[tuple[float, float], float] = {(0.0, 0.0): 1.0}
    for position in range(1, len(indices)):
        index = int(indices[position])
        kind = int(instance.kinds[index])
        step = float(legs.lengths[position - 1]) * delta
        if not np.isfinite(step):
            return 0.0
        unreliable = bool(instance.unreliable[index])
        merged: dict[tuple[float, float], float] = {}
        for (vertical, horizontal), mass in states.items():
            vertical = vertical + step
            horizontal = horizontal + step
            if not _passes(kind, vertical, horizontal, limits):
                continue
            if kind == KIND_V:
                outcomes = [((0.0, horizontal), p), ((min(vertical, residual), horizontal), 1.0 - p)] if unreliable else [((0.0, horizontal), 1.0)]
            elif kind == KIND_H:
                outcomes = [((vertical, 0.0), p), ((vertical, min(horizontal, residual)), 1.0 - p)] if unreliable else [((vertical, 0.0), 1.0)]
            else:
                outcomes = [((vertical, horizontal), 1.0)]
            for state, weight in outcomes:
                if weight > 0.0:
                    merged[state] = merged.get(state, 0.0) + mass * weight
        states = merged
        if not states:
            return 0.0
    return float(min(1.0, sum(states.values())))


def success_probability_by_enumeration(instance: Instance, route: Sequence[int]) -> float:
    """The same probability by enumerating all 2^k outcomes (k unreliable points on the
    route); the oracle for tests, exponential by design."""
    from .route import evaluate_route

    unreliable = [int(point) for point in route if instance.unreliable[instance.index_of(point)]]
    p = instance.p_success
    total = 0.0
    for outcome in product((False, True), repeat=len(unreliable)):
        failures = [point for point, fails in zip(unreliable, outcome) if fails]
        weight = float(np.prod([1.0 - p if fails else p for fails in outcome])) if outcome else 1.0
        if weight > 0 and evaluate_route(instance, route, failures=failures, probability=False).feasible:
            total += weight
    return total


def all_fail_feasible(instance: Instance, route: Sequence[int]) -> bool:
    """Whether ``route`` stays feasible when every unreliable correction on it fails, which
    (failures never lower an error) is exactly when its success probability is 1."""
    from .route import evaluate_route

    failures = [int(point) for point in route if instance.unreliable[instance.index_of(point)]]
    return evaluate_route(instance, route, failures=failures, probability=False).feasible

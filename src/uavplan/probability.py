"""Unreliable correction points: the exact success probability of a route.

docs/model.md: a correction at an unreliable point succeeds with probability ``p`` (0.8); when
it fails the corrected error becomes ``min(e, fail_residual)`` (5) instead of 0. Outcomes are
independent, the route cannot change, and the success probability is the probability that
every check along the route passes.

:func:`success_probability` propagates the distribution of the error state ``(v, h)`` along
the route, merging equal states: after a correction of one kind the state keeps only the last
outcome of each kind (and ``min(e, 5)`` often equals 5), so a route with k unreliable points
carries a handful of states, not 2^k. States whose check fails are dropped with their mass.

Examples
--------
>>> from uavplan import load_instance
>>> from uavplan.probability import success_probability
>>> field = load_instance("gmcm2019-1")
>>> round(success_probability(field, [0, 503, 200, 80, 237, 170, 278, 369, 214, 397, 612]), 6)
0.512
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from .instance import KIND_H, KIND_V, Instance, arrival_passes

__all__ = ["success_probability", "all_fail_feasible"]


def _outcomes(kind: int, unreliable: bool, vertical: float, horizontal: float, p: float, residual: float):
    """The states after the correction at a point, with their weights."""
    if kind == KIND_V:
        if unreliable:
            return [((0.0, horizontal), p), ((min(vertical, residual), horizontal), 1.0 - p)]
        return [((0.0, horizontal), 1.0)]
    if kind == KIND_H:
        if unreliable:
            return [((vertical, 0.0), p), ((vertical, min(horizontal, residual)), 1.0 - p)]
        return [((vertical, 0.0), 1.0)]
    return [((vertical, horizontal), 1.0)]


def success_probability(instance: Instance, route: Sequence[int]) -> float:
    """Exact probability that every check on ``route`` (ids, A to B) passes.

    Returns 0 for a route that is infeasible even when every correction succeeds, and 1 for a
    route whose unreliable points may all fail.

    Raises
    ------
    RouteError
        A malformed route.
    """
    indices = instance.route_indices(route)

    from .flight import flown_legs

    legs = flown_legs(instance, indices)
    lim = instance.limits.as_tuple()
    delta = lim[5]
    p = instance.p_success
    residual = instance.fail_residual
    states: dict[tuple[float, float], float] = {(0.0, 0.0): 1.0}
    for position in range(1, len(indices)):
        index = int(indices[position])
        kind = int(instance.kinds[index])
        step = (float(legs.lengths[position - 1]) + instance.tracking_margin) * delta
        if not np.isfinite(step):
            return 0.0
        unreliable = bool(instance.unreliable[index])
        merged: dict[tuple[float, float], float] = {}
        for (vertical, horizontal), mass in states.items():
            vertical = vertical + step
            horizontal = horizontal + step
            if not arrival_passes(kind, vertical, horizontal, lim):
                continue
            for state, weight in _outcomes(kind, unreliable, vertical, horizontal, p, residual):
                if weight > 0.0:
                    merged[state] = merged.get(state, 0.0) + mass * weight
        states = merged
        if not states:
            return 0.0
    return float(min(1.0, sum(states.values())))


def all_fail_feasible(instance: Instance, route: Sequence[int]) -> bool:
    """Whether ``route`` stays feasible when every unreliable correction on it fails, which
    (failures never lower an error) is exactly when its success probability is 1: the route's
    success probability when unreliable corrections never succeed."""
    return success_probability(instance.with_options(p_success=0.0), route) == 1.0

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
    "solve_reliability_front",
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


def solve_reliability_front(instance: Instance, config=None):
    """The exact front of (success probability, length): every achievable probability level
    with the shortest route reaching it, in the straight model.

    Returns a :class:`~uavplan.solvers.base.Result` whose ``front`` lists the front in
    increasing length (and probability); the main fields are its most probable entry (the
    reliability objective: maximum probability, then length).

    Notes
    -----
    A single best-first label setting does the work of walking the levels one by one: labels
    carry the distribution of their error states and reach B in increasing length, so each
    label at B more probable than all before it is the shortest route for its level. A label
    is pruned when its probability so far is no higher than the best reached at B (the
    probability that every check so far passes only falls as a route grows), or when a
    permanent label at its point is no longer and gives every down-set of error states at
    least as much mass (then it passes every continuation at least as often). The key is the
    length plus the straight cost-to-go of the label's most permissive state, the bound the
    turn-aware proof uses. Repeated points are made elementary as in the length objective.
    The dominance compares suffixes flown identically, which holds for straight legs only; the
    turn-aware model is refused with a clear message.
    """
    import math
    import time

    import numpy as np

    from .config import ExactConfig
    from .errors import ConfigError
    from .solvers import reliability
    from .solvers.base import Result
    from .solvers.exact import _SLACK_TOLERANCE, _corrections, _limits_array, _path, _repeated, legs_for, \
        straight_bound

    config = config or ExactConfig(objective="reliability")
    if instance.turn_aware and instance.turn_radius > 0:
        raise ConfigError("the reliability front is exact for straight legs; with a turning radius use "
                          "--objective robust (success probability 1) or drop --turn-radius")
    start = time.perf_counter()
    legs = legs_for(instance, config.legs)
    bound = straight_bound(instance, config=config)
    critical: list[int] = []
    created_total = expanded_total = 0
    cycle_abort = 20_000  # labels; then points of relaxation cycles are made elementary
    while True:
        bits = np.full(instance.n, -1, dtype=np.int64)
        for bit, point in enumerate(critical):
            bits[point] = bit
        room = len(critical) < config.max_critical
        (node, parent, lengths, probabilities, front, created, expanded, status,
         cycle_points) = reliability.reliability_front(
            instance.coordinates, instance.kinds, instance.unreliable, _limits_array(instance),
            float(instance.p_success), float(instance.fail_residual), legs.indptr, legs.indices, legs.lengths,
            instance.a_index, instance.b_index, bound.pointer, bound.length, bound.slack, bound.count, bits,
            bool(critical), int(config.max_labels), _SLACK_TOLERANCE,
            cycle_abort if room else np.iinfo(np.int64).max)
        created_total += int(created)
        expanded_total += int(expanded)
        paths = [_path(node, parent, int(label)) for label in front]
        if status == reliability.STATUS_CYCLES:
            # Make the points of the cycles seen elementary (most needed first: all of them,
            # up to the room left), and search again.
            new = [int(p) for p in np.flatnonzero(cycle_points) if int(p) not in critical]
            critical.extend(new[: config.max_critical - len(critical)])
            cycle_abort *= 2
            continue
        repeated = set().union(*(_repeated(path) for path in paths)) if paths else set()
        new = sorted(repeated - set(critical))
        if status != 0 or not new or len(critical) + len(new) > config.max_critical:
            break
        critical.extend(new)
    complete = status == 0 and not new
    stats = {"labels_created": created_total, "labels_expanded": expanded_total, "critical_points": len(critical)}
    paths_and_labels = [(path, label) for path, label in zip(paths, front) if not _repeated(path)]
    if not paths_and_labels:
        from .solvers.exact import _infeasible_reason

        if not complete:
            return Result.infeasible("exact", "reliability", f"label limit {config.max_labels} reached before a front",
                                     optimal=False, stats=stats, seconds=time.perf_counter() - start)
        return Result.infeasible("exact", "reliability", _infeasible_reason(instance, False), optimal=complete,
                                 stats=stats, seconds=time.perf_counter() - start)
    entries = []
    for path, label in paths_and_labels:
        ids = tuple(int(instance.ids[point]) for point in path)
        probability = success_probability(instance, ids)
        if not math.isclose(probability, float(probabilities[int(label)]), rel_tol=1e-9, abs_tol=1e-12):
            raise AssertionError(f"front probability {probabilities[int(label)]} differs from the route's {probability}")
        entries.append(Result(route=ids, length=float(lengths[int(label)]), corrections=_corrections(instance, path),
                              feasible=True, algorithm="exact", objective="reliability", optimal=complete,
                              lower_bound=float(lengths[int(label)]) if complete else None,
                              success_probability=probability))
    best = entries[-1]
    return best.with_changes(front=tuple(entries), stats=stats, evaluations=created_total,
                             seconds=time.perf_counter() - start)

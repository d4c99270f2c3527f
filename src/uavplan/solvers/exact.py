"""Exact solver: label setting over the resource-constrained shortest path, and a best-first
branch and bound that proves optimality in the turn-aware model.

Objectives: ``length`` (shortest route), ``corrections`` (fewest corrections, then shortest),
``pareto`` (every non-dominated (corrections, length) pair with a route), ``robust`` and
``robust-corrections`` (the same with every unreliable point allowed to fail: success
probability 1), ``reliability`` (the exact (success probability, length) front; see
:mod:`uavplan.unreliable`).
"""

from __future__ import annotations

import math
import time
import weakref
from dataclasses import dataclass

import numpy as np

from ..config import ExactConfig
from ..flight import CandidateLegs, candidate_legs
from ..instance import KIND_H, KIND_V, Instance
from . import _kernels
from .base import Result

__all__ = ["solve_exact", "legs_for", "straight_bound", "StraightBound", "restricted_instance"]

_LEGS_CACHE: "weakref.WeakKeyDictionary[Instance, dict]" = weakref.WeakKeyDictionary()
_SLACK_TOLERANCE = 1e-9  # error units; keeps the cost-to-go bound below true costs under rounding


def legs_for(instance: Instance, method: str = "auto") -> CandidateLegs:
    """Candidate legs of ``instance``, built once per instance and method."""
    cache = _LEGS_CACHE.setdefault(instance, {})
    if method not in cache:
        cache[method] = candidate_legs(instance, method)
    return cache[method]


def _limits_array(instance: Instance) -> np.ndarray:
    return np.array(instance.limits.as_tuple(), dtype=np.float64)


def _heading(instance: Instance) -> tuple[np.ndarray, bool]:
    if instance.initial_heading is None:
        return np.zeros(3), False
    return np.asarray(instance.initial_heading, dtype=np.float64), True


def _corrections(instance: Instance, indices) -> int:
    kinds = instance.kinds[np.asarray(indices, dtype=np.int64)]
    return int(np.count_nonzero((kinds == KIND_V) | (kinds == KIND_H)))


def _path(label_node: np.ndarray, label_parent: np.ndarray, label: int) -> list[int]:
    path = []
    while label >= 0:
        path.append(int(label_node[label]))
        label = int(label_parent[label])
    return path[::-1]


def _repeated(path: list[int]) -> set[int]:
    seen, repeated = set(), set()
    for point in path:
        (repeated if point in seen else seen).add(point)
    return repeated


@dataclass(frozen=True)
class _Search:
    """Outcome of the forward label setting (after making it elementary)."""

    paths: list[list[int]]  # row indices, one per front entry (one for the length objective)
    lengths: list[float]
    created: int
    expanded: int
    complete: bool
    critical: int
    runs: int


def _forward(instance: Instance, config: ExactConfig, track_count: bool, robust: bool,
             radius: float = 0.0, upper_bound: float = math.inf) -> _Search:
    """Forward label setting, made elementary by decremental state-space relaxation.

    The label setting lets points repeat (a relaxation). When a route it returns repeats a
    point, that point becomes *critical*: labels record which critical points they visited and
    may not visit them again. Repeat until every returned route is elementary; then it is
    optimal for the elementary problem too (Righini and Salani's DSSR).
    """
    legs = legs_for(instance, config.legs)
    limits = _limits_array(instance)
    heading, has_heading = _heading(instance)
    n = instance.n
    critical: list[int] = []
    created_total = expanded_total = runs = 0
    while True:
        bits = np.full(n, -1, dtype=np.int64)
        for bit, point in enumerate(critical):
            bits[point] = bit
        node, parent, lengths, _, front, created, expanded, status = _kernels.forward_search(
            instance.coordinates, instance.kinds, instance.unreliable, limits,
            legs.indptr, legs.indices, legs.lengths, instance.a_index, instance.b_index,
            float(radius), bool(instance.approximate_turns), heading, has_heading,
            bool(track_count), bool(robust), float(instance.fail_residual), bits, bool(critical),
            float(upper_bound), int(config.max_labels),
        )
        runs += 1
        created_total += int(created)
        expanded_total += int(expanded)
        paths = [_path(node, parent, int(label)) for label in front]
        values = [float(lengths[int(label)]) for label in front]
        repeated = set().union(*(_repeated(path) for path in paths)) if paths else set()
        new = sorted(repeated - set(critical))
        if status != _kernels.STATUS_DONE or not new or radius > 0:
            return _Search(paths, values, created_total, expanded_total, status == _kernels.STATUS_DONE and not new,
                           len(critical), runs)
        if len(critical) + len(new) > config.max_critical:
            return _Search(paths, values, created_total, expanded_total, False, len(critical), runs)
        critical.extend(new)


@dataclass(frozen=True)
class StraightBound:
    """The straight-model cost-to-go of every point, from :func:`straight_bound`.

    For point p and the error r that p's correction did not zero, :meth:`lookup` gives the
    shortest straight, relaxed suffix from p to B that admits r: a lower bound on every
    continuation from p in both flight models.
    """

    pointer: np.ndarray
    length: np.ndarray
    slack: np.ndarray
    count: np.ndarray
    with_count: bool
    labels: int

    def lookup(self, point: int, residual: float = 0.0, corrections_left: int | None = None) -> float:
        left = np.iinfo(np.int32).max if corrections_left is None else int(corrections_left)
        return float(_kernels.bound_lookup(self.pointer, self.length, self.slack, self.count, int(point),
                                           float(residual), left, self.with_count, _SLACK_TOLERANCE))


def straight_bound(instance: Instance, with_count: bool = False, upper_bound: float = math.inf,
                   config: ExactConfig | None = None) -> StraightBound:
    """Backward label setting from B over straight legs: the cost-to-go bound of every point.

    Points whose every route through them is at least ``upper_bound`` long get no labels.
    """
    config = config or ExactConfig()
    legs = legs_for(instance, config.legs)
    node, length, slack, count, created, status = _kernels.backward_search(
        instance.coordinates, instance.kinds, _limits_array(instance),
        legs.reverse_indptr, legs.reverse_indices, legs.reverse_lengths,
        instance.a_index, instance.b_index, bool(with_count), float(upper_bound), int(config.max_labels),
        _SLACK_TOLERANCE,
    )
    if status != _kernels.STATUS_DONE:
        raise MemoryError(f"the straight bound needs more than {config.max_labels} labels")
    order = np.lexsort((length, node))
    node, length, slack, count = node[order], length[order], slack[order], count[order]
    pointer = np.zeros(instance.n + 1, dtype=np.int64)
    np.cumsum(np.bincount(node, minlength=instance.n), out=pointer[1:])
    return StraightBound(pointer, np.ascontiguousarray(length), np.ascontiguousarray(slack),
                         np.ascontiguousarray(count, dtype=np.int32), bool(with_count), int(created))


def _branch_and_bound(instance: Instance, config: ExactConfig, bound: StraightBound, robust: bool,
                      upper_bound: float, max_corrections: int | None = None):
    legs = legs_for(instance, config.legs)
    heading, has_heading = _heading(instance)
    limit = instance.n + 1 if max_corrections is None else int(max_corrections)
    return _kernels.branch_and_bound(
        instance.coordinates, instance.kinds, instance.unreliable, _limits_array(instance),
        legs.indptr, legs.indices, legs.lengths, instance.a_index, instance.b_index,
        float(instance.turn_radius), bool(instance.approximate_turns), heading, has_heading,
        bool(robust), float(instance.fail_residual),
        bound.pointer, bound.length, bound.slack, bound.count, bool(bound.with_count and max_corrections is not None),
        limit, float(upper_bound), int(config.max_partial_routes), _SLACK_TOLERANCE,
    )


def _route_result(instance: Instance, path, length: float, objective: str, optimal: bool | None,
                  lower_bound: float | None, **extra) -> Result:
    ids = tuple(int(instance.ids[point]) for point in path)
    return Result(route=ids, length=float(length), corrections=_corrections(instance, path), feasible=True,
                  algorithm="exact", objective=objective, optimal=optimal, lower_bound=lower_bound, **extra)


def _infeasible_reason(instance: Instance, robust: bool) -> str:
    """Explain why no route exists: which points can be reached, and how far B is from them."""
    config = ExactConfig()
    legs = legs_for(instance)
    heading, has_heading = _heading(instance)
    node, _, _, _, _, _, _, _ = _kernels.forward_search(
        instance.coordinates, instance.kinds, instance.unreliable, _limits_array(instance),
        legs.indptr, legs.indices, legs.lengths, instance.a_index, instance.b_index,
        0.0, False, heading, has_heading, False, bool(robust), float(instance.fail_residual),
        np.full(instance.n, -1, dtype=np.int64), False, math.inf, config.max_labels,
    )
    reached = np.unique(node)
    reached = reached[reached != instance.b_index]
    distances = np.linalg.norm(instance.coordinates[reached] - instance.coordinates[instance.b_index], axis=1)
    closest = int(np.argmin(distances))
    limit = instance.limits.theta / instance.limits.delta
    where = f"point {int(instance.ids[reached[closest]])}, {distances[closest]:,.0f} m"
    scenario = " with every unreliable correction failing" if robust else ""
    if distances[closest] >= limit:
        return (f"no feasible route{scenario}: B is farther than theta/delta = {limit:,.0f} m from every point "
                f"that can be reached ({int(reached.size)} points reachable; closest to B: {where})")
    if instance.turn_aware:
        return (f"no feasible route{scenario} in the turn-aware model (R {instance.turn_radius:g} m); "
                f"{int(reached.size)} points are reachable with straight legs, closest to B: {where}")
    return (f"no feasible route{scenario}: the points within theta/delta = {limit:,.0f} m of B can only be "
            f"reached with an uncorrected error too large to arrive below theta ({int(reached.size)} points reachable)")


def restricted_instance(instance: Instance, upper_bound: float) -> Instance:
    """The sub-field of the points p with ``|A - p| + |p - B| <= upper_bound`` (A and B kept):
    by the triangle inequality, every route no longer than the bound stays inside it.
    Ids are kept, so routes read the same in both."""
    coordinates = instance.coordinates
    a = coordinates[instance.a_index]
    b = coordinates[instance.b_index]
    detour = np.linalg.norm(coordinates - a, axis=1) + np.linalg.norm(coordinates - b, axis=1)
    keep = np.flatnonzero(detour <= upper_bound * (1 + 1e-12) + 1e-6)
    keep = np.union1d(keep, [instance.a_index, instance.b_index])
    return Instance(coordinates[keep], instance.kinds[keep], instance.unreliable[keep], instance.ids[keep],
                    instance.limits, name=instance.name, turn_radius=instance.turn_radius,
                    initial_heading=instance.initial_heading, approximate_turns=instance.approximate_turns,
                    p_success=instance.p_success, fail_residual=instance.fail_residual, source=instance.source)


_RESTRICT_FROM = 2000  # points; below, building all legs is cheaper than the retries


def _solve_restricted(instance: Instance, config: ExactConfig) -> Result | None:
    """Solve inside growing ellipsoids around A-B; None when the ellipsoid covers the field.

    A route found inside the ellipsoid of bound U with length L <= U is optimal for the whole
    field: every shorter route lies inside the same ellipsoid. With no such route, U grows
    fourfold in excess over |AB| and the search repeats, until the ellipsoid would hold half
    the field (long corridors: at once), where the field itself is solved.
    """
    chord = float(np.linalg.norm(instance.coordinates[instance.b_index] - instance.coordinates[instance.a_index]))
    coordinates = instance.coordinates
    detour = (np.linalg.norm(coordinates - coordinates[instance.a_index], axis=1)
              + np.linalg.norm(coordinates - coordinates[instance.b_index], axis=1))
    widest = float(detour.max())
    excess = 0.002
    attempts = 0
    while True:
        bound = chord * (1.0 + excess)
        if bound >= widest or np.count_nonzero(detour <= bound) > instance.n // 2:
            return None  # the ellipsoid holds most of the field: solve the field itself
        sub = restricted_instance(instance, bound)
        attempts += 1
        result = solve_exact(sub, config.replace(restrict="never"))
        if result.feasible and result.length <= bound:
            stats = dict(result.stats, restricted_points=sub.n, restricted_bound_m=bound, restricted_attempts=attempts)
            return result.with_changes(stats=stats)
        excess *= 4.0


def solve_exact(instance: Instance, config: ExactConfig | None = None, rng: np.random.Generator | None = None) -> Result:
    """Exact route planning by label setting (straight model) and branch and bound (turn-aware).

    Parameters
    ----------
    instance : Instance
        The field, its limits and flight model (``turn_radius`` 0: straight legs).
    config : ExactConfig, optional
        ``objective`` selects length, corrections, pareto, robust, robust-corrections or
        reliability.
    rng : numpy.random.Generator, optional
        Unused (the solver is deterministic); accepted for the common solver signature.

    Returns
    -------
    Result
        ``optimal`` is True when optimality is proven; for the Pareto objectives ``front``
        holds every non-dominated result in increasing length and the main fields are the
        shortest of them. An instance without a feasible route gives ``feasible=False`` and a
        ``message`` saying why.

    Notes
    -----
    *Straight model.* A label at a correction point p is (length, vertical, horizontal error
    after p's correction[, corrections]). Labels are expanded best-first by length plus the
    straight distance to B, an admissible and consistent bound (A*), so a label is dominated
    as soon as an earlier permanent label at p has no larger errors (and no more
    corrections). Candidate legs come from :func:`uavplan.flight.candidate_legs`. The first
    label popped at B is the shortest route; with corrections as a resource, the labels at B
    with fewer corrections than all earlier ones form the Pareto front. Points may repeat in
    the relaxation; repeated points are made elementary by decremental state-space relaxation
    until every answer is elementary.

    *Turn-aware model.* The leg length depends on the heading, which depends on the whole
    route so far, so labels cannot be compared soundly. A label setting that carries headings
    but compares labels as if straight gives a good route; the straight optimum flown
    turn-aware gives another. The better is the incumbent of a best-first branch and bound
    over elementary partial routes whose key is the flown length plus the exact straight
    cost-to-go of the last point given its uncorrected error (a backward label setting from
    B). The bound holds in both models, so the search proves optimality when the smallest
    key reaches the incumbent; no dominance between partial routes is used. If the partial
    route limit stops it first, ``optimal`` is False and ``lower_bound`` the proven bound.

    *Unreliable points.* ``robust`` lets every unreliable correction fail (the error becomes
    ``min(e, fail_residual)``): routes feasible so have success probability 1. Both errors are
    then resources of the labels.
    """
    config = config or ExactConfig()
    start = time.perf_counter()
    objective = config.objective
    if objective == "reliability":
        from ..unreliable import solve_reliability_front

        return solve_reliability_front(instance, config)
    robust = objective in ("robust", "robust-corrections")
    track_count = objective in ("corrections", "pareto", "robust-corrections")
    if objective in ("length", "robust") and (
            config.restrict == "always" or (config.restrict == "auto" and instance.n >= _RESTRICT_FROM)):
        result = _solve_restricted(instance, config)
        if result is not None:
            return result.with_changes(seconds=time.perf_counter() - start)
    if instance.turn_aware and instance.turn_radius > 0:
        result = _solve_turn_aware(instance, config, objective, robust, track_count)
    else:
        result = _solve_straight(instance, config, objective, robust, track_count)
    result = _with_probability(instance, result)
    return result.with_changes(seconds=time.perf_counter() - start)


def _with_probability(instance: Instance, result: Result) -> Result:
    if not instance.has_unreliable or not result.feasible:
        return result
    from ..unreliable import success_probability

    front = tuple(entry.with_changes(success_probability=success_probability(instance, entry.route))
                  for entry in result.front)
    return result.with_changes(success_probability=success_probability(instance, result.route), front=front)


def _solve_straight(instance, config, objective, robust, track_count) -> Result:
    search = _forward(instance, config, track_count=track_count, robust=robust)
    stats = {"labels_created": search.created, "labels_expanded": search.expanded,
             "critical_points": search.critical, "label_runs": search.runs}
    if not search.paths:
        if not search.complete:
            return Result.infeasible("exact", objective, f"label limit {config.max_labels} reached before any route",
                                     optimal=False, evaluations=search.created, stats=stats)
        return Result.infeasible("exact", objective, _infeasible_reason(instance, robust),
                                 optimal=True, evaluations=search.created, stats=stats)
    optimal = search.complete
    entries = [
        _route_result(instance, path, length, objective, optimal, length if optimal else None)
        for path, length in zip(search.paths, search.lengths)
    ]
    if not track_count:
        return entries[0].with_changes(evaluations=search.created, stats=stats)
    # Front entries come in increasing length with decreasing corrections.
    shortest = entries[0]
    fewest = entries[-1]
    chosen = fewest if objective in ("corrections", "robust-corrections") else shortest
    front = tuple(sorted(entries, key=lambda r: r.length)) if objective == "pareto" else ()
    return chosen.with_changes(front=front, evaluations=search.created, stats=stats)


def _solve_turn_aware(instance, config, objective, robust, track_count) -> Result:
    """Incumbent from two heuristics, then the branch-and-bound proof (per correction budget
    for the corrections and Pareto objectives)."""

    stats: dict = {}
    straight = instance.with_options(turn_radius=0.0, initial_heading=None)

    def incumbent(max_corrections: int | None):
        # Candidate 1: the turn-aware label setting (headings carried, compared as if straight).
        best_path, best_length = None, math.inf
        if max_corrections is None:
            heuristic = _forward(instance, config, track_count=False, robust=robust, radius=instance.turn_radius)
            stats["heuristic_labels"] = heuristic.created
            for path in heuristic.paths:
                if not _repeated(path):
                    evaluation = _evaluate_indices(instance, path, robust)
                    if evaluation is not None and evaluation < best_length:
                        best_path, best_length = path, evaluation
        # Candidate 2: the straight optimum (under the budget) flown turn-aware.
        straight_search = _forward(straight, config, track_count=max_corrections is not None, robust=robust)
        for path in straight_search.paths:
            if max_corrections is not None and _corrections(instance, path) > max_corrections:
                continue
            evaluation = _evaluate_indices(instance, path, robust)
            if evaluation is not None and evaluation < best_length:
                best_path, best_length = path, evaluation
        return best_path, best_length

    if not track_count:
        path, upper = incumbent(None)
        bound = straight_bound(instance, upper_bound=upper * (1 + 1e-9) + 1e-6 if math.isfinite(upper) else math.inf,
                               config=config)
        route, best, lower, expanded, nodes, status = _branch_and_bound(instance, config, bound, robust, upper)
        stats.update({"bound_labels": bound.labels, "partial_routes_expanded": int(expanded),
                      "partial_routes_created": int(nodes), "incumbent_m": upper})
        if route.size:
            path, upper = list(route), float(best)
        proven = status == _kernels.STATUS_DONE
        if path is None:
            if proven:
                return Result.infeasible("exact", objective, _infeasible_reason(instance, robust), optimal=True,
                                         stats=stats)
            return Result.infeasible("exact", objective, "partial-route limit reached before any route",
                                     optimal=False, lower_bound=float(lower), stats=stats)
        return _route_result(instance, path, upper, objective, proven, upper if proven else float(lower),
                             stats=stats, evaluations=int(nodes))

    # Corrections and Pareto objectives: one proof per correction budget, from the straight
    # model's fewest corrections upwards, until the budget allows the unconstrained optimum.
    straight_front = _forward(straight, config, track_count=True, robust=robust)
    if not straight_front.paths:
        return Result.infeasible("exact", objective, _infeasible_reason(instance, robust), optimal=True)
    fewest_straight = min(_corrections(instance, p) for p in straight_front.paths)  # a lower bound
    unconstrained = _solve_turn_aware(instance, config, "robust" if robust else "length", robust, False)
    if not unconstrained.feasible:
        return unconstrained.with_changes(objective=objective)
    budgets = range(fewest_straight, unconstrained.corrections)
    incumbents = {budget: incumbent(budget) for budget in budgets}
    # The bound may drop suffixes only above the longest length any budget still needs.
    needed = [length for _, length in incumbents.values()]
    ceiling = max(needed + [unconstrained.length]) if all(map(math.isfinite, needed)) else math.inf
    bound = straight_bound(instance, with_count=True,
                           upper_bound=ceiling * (1 + 1e-9) + 1e-6 if math.isfinite(ceiling) else math.inf,
                           config=config)
    entries: list[Result] = []
    all_proven = bool(unconstrained.optimal)
    expanded_total = int(unconstrained.stats.get("partial_routes_expanded", 0))
    for budget in list(budgets) + [unconstrained.corrections]:
        if budget == unconstrained.corrections:
            entry = unconstrained.with_changes(objective=objective)
        else:
            path, upper = incumbents[budget]
            route, best, lower, expanded, nodes, status = _branch_and_bound(
                instance, config, bound, robust, upper if path is not None else math.inf, budget)
            expanded_total += int(expanded)
            if route.size:
                path, upper = list(route), float(best)
            proven = status == _kernels.STATUS_DONE
            all_proven &= proven
            if path is None:
                continue
            entry = _route_result(instance, path, upper, objective, proven, upper if proven else float(lower))
        if not entries or entry.length < entries[-1].length - 1e-9:
            entries.append(entry)
        if objective in ("corrections", "robust-corrections"):
            break
    stats.update({"partial_routes_expanded": expanded_total, "bound_labels": bound.labels})
    if objective in ("corrections", "robust-corrections"):
        return entries[0].with_changes(stats=stats)
    front = tuple(sorted((e.with_changes(optimal=all_proven and e.optimal) for e in entries), key=lambda r: r.length))
    return front[0].with_changes(front=front, stats=stats, optimal=all_proven)


def _evaluate_indices(instance: Instance, path, robust: bool) -> float | None:
    """Flown length of a path of row indices if feasible (all unreliable failing if robust)."""
    from ..route import evaluate_route

    ids = [int(instance.ids[p]) for p in path]
    failures = [i for i, p in zip(ids, path) if robust and instance.unreliable[p]]
    evaluation = evaluate_route(instance, ids, failures=failures, probability=False)
    return evaluation.length if evaluation.feasible else None

"""The exact (success probability, length) front: every achievable probability level with the
shortest route reaching it, with straight legs (kernel: :mod:`.front_kernel`) and with a
turning radius (one kernel for both: :mod:`.front_kernel`)."""

from __future__ import annotations

import math
import time

import numpy as np

from ...config import ExactConfig
from ...instance import Instance
from ...objectives import objective as objective_named
from ...probability import success_probability
from ..field import compiled_field
from ..status import STATUS_CYCLES, STATUS_DONE
from ..result import Result
from .bound import straight_bound
from .front_kernel import reliability_front
from .search import corrections_of, critical_bits, infeasible_reason, path_of, repeated

__all__ = ["solve_reliability_front", "solve_turn_aware_reliability_front"]

#: Labels after which a run that met relaxation cycles stops to make their points elementary.
_CYCLE_ABORT = 20_000


#: Labels the first, unrestricted run may create before the search turns to elementary points.
_FIRST_RUN_LABELS = 2_000_000


def _search(instance: Instance, config: ExactConfig):
    """Run the front kernel: first once with revisits allowed (a relaxation; when every front
    route it finds is elementary, that is the front), else making repeated and cycle points
    elementary until every front route is elementary (or the room for critical points is
    spent)."""
    field = compiled_field(instance, config.legs)
    bound = straight_bound(instance, config=config).table()
    labels, front, created, expanded, status, _ = reliability_front(
        field, bound, critical_bits(instance.n, []), False, int(min(config.max_labels, _FIRST_RUN_LABELS)),
        np.iinfo(np.int64).max)
    paths = [path_of(labels["node"], labels["parent"], int(label)) for label in front]
    if status == STATUS_DONE and not any(repeated(path) for path in paths):
        stats = {"labels_created": int(created), "labels_expanded": int(expanded), "critical_points": 0}
        return labels, [(path, int(label)) for path, label in zip(paths, front)], True, stats
    critical: list[int] = []
    created_total = expanded_total = 0
    cycle_abort = _CYCLE_ABORT
    while True:
        room = len(critical) < config.max_critical
        labels, front, created, expanded, status, cycle_points = reliability_front(
            field, bound, critical_bits(instance.n, critical), bool(critical), int(config.max_labels),
            cycle_abort if room else np.iinfo(np.int64).max)
        created_total += int(created)
        expanded_total += int(expanded)
        paths = [path_of(labels["node"], labels["parent"], int(label)) for label in front]
        if status == STATUS_CYCLES:
            # Make the points of the cycles seen elementary (up to the room left), and search again.
            new = [int(p) for p in np.flatnonzero(cycle_points) if int(p) not in critical]
            critical.extend(new[: config.max_critical - len(critical)])
            cycle_abort *= 2
            continue
        twice = set().union(*(repeated(path) for path in paths)) if paths else set()
        new = sorted(twice - set(critical))
        if status != STATUS_DONE or not new or len(critical) + len(new) > config.max_critical:
            break
        critical.extend(new)
    complete = status == STATUS_DONE and not new
    stats = {"labels_created": created_total, "labels_expanded": expanded_total, "critical_points": len(critical)}
    chosen = [(path, int(label)) for path, label in zip(paths, front) if not repeated(path)]
    return labels, chosen, complete, stats


def _turn_aware_search(instance: Instance, config: ExactConfig):
    """Run the turn-aware front kernel (a branch and bound over elementary partial routes)."""
    from .front_kernel import turn_aware_front

    field = compiled_field(instance, config.legs)
    bound = straight_bound(instance.with_options(turn_radius=0.0, initial_heading=None), config=config).table()
    labels, front, created, expanded, status = turn_aware_front(field, bound, int(config.max_labels))
    paths = [path_of(labels["node"], labels["parent"], int(label)) for label in front]
    stats = {"labels_created": int(created), "labels_expanded": int(expanded), "critical_points": 0}
    return labels, [(path, int(label)) for path, label in zip(paths, front)], status == STATUS_DONE, stats


def solve_reliability_front(instance: Instance, config: ExactConfig, rng: np.random.Generator | None = None
                            ) -> Result:
    """The exact front of (success probability, length) with straight legs (the registry's
    ``reliability-front``; ``rng`` is unused).

    Returns a result whose ``front`` lists the front in increasing length (and probability);
    the main fields are its most probable entry (maximum probability, then length).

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

    See Also
    --------
    solve_turn_aware_reliability_front : the same front with a turning radius.
    """
    return _front(instance, config, _search)


def solve_turn_aware_reliability_front(instance: Instance, config: ExactConfig,
                                       rng: np.random.Generator | None = None) -> Result:
    """The exact front of (success probability, length) with a turning radius (the registry's
    ``turn-aware-reliability-front``; ``rng`` is unused).

    Notes
    -----
    With a turning radius the dominance of :func:`solve_reliability_front` is unsound (a
    suffix is flown differently from another heading), so :func:`.front_kernel.turn_aware_front` runs the
    same best-first search over elementary partial routes carrying their heading, without
    dominance: the key and the probability cut keep it exact, and it stops at the first route
    of probability 1.
    """
    return _front(instance, config, _turn_aware_search)


def _front(instance: Instance, config: ExactConfig, search) -> Result:
    """The front's result from ``search`` (one of the two kernels' drivers)."""
    start = time.perf_counter()
    name = objective_named(config.objective).name
    labels, chosen, complete, stats = search(instance, config)
    elapsed = time.perf_counter() - start
    if not chosen:
        if not complete:
            return Result.infeasible("exact", name, f"label limit {config.max_labels} reached before a front",
                                     optimal=False, stats=stats, seconds=elapsed)
        return Result.infeasible("exact", name, infeasible_reason(instance, False), optimal=complete, stats=stats,
                                 seconds=elapsed)
    entries = []
    for path, label in chosen:
        ids = tuple(int(instance.ids[point]) for point in path)
        probability = success_probability(instance, ids)
        if not math.isclose(probability, float(labels["probability"][label]), rel_tol=1e-9, abs_tol=1e-12):
            raise AssertionError(f"front probability {labels['probability'][label]} differs from the route's "
                                 f"{probability}")
        length = float(labels["length"][label])
        entries.append(Result(route=ids, length=length, corrections=corrections_of(instance, path), feasible=True,
                              algorithm="exact", objective=name, optimal=complete,
                              lower_bound=length if complete else None, success_probability=probability))
    return entries[-1].with_changes(front=tuple(entries), stats=stats, evaluations=stats["labels_created"],
                                    seconds=time.perf_counter() - start)

"""The label-setting objectives (length, corrections, pareto, robust, robust-corrections): the
forward label setting in the straight model (:mod:`.search`), the branch-and-bound proof with
a turning radius (:mod:`.turn_aware`)."""

from __future__ import annotations

from ...config import ExactConfig
from ...instance import Instance
from ...objectives import Objective
from ..result import Result
from .search import forward, infeasible_reason, route_result

__all__ = ["solve_labels"]


def solve_labels(instance: Instance, config: ExactConfig, objective: Objective) -> Result:
    """The label-setting objectives, in either flight model (see :func:`..solve_exact`)."""
    if instance.turn_aware and instance.turn_radius > 0:
        from .turn_aware import solve_turn_aware

        return solve_turn_aware(instance, config, objective)
    return _solve_straight(instance, config, objective)


def _solve_straight(instance: Instance, config: ExactConfig, objective: Objective) -> Result:
    name = objective.name
    search = forward(instance, config, track_count=objective.counts, robust=objective.failing)
    stats = {"labels_created": search.created, "labels_expanded": search.expanded,
             "critical_points": search.critical, "label_runs": search.runs}
    if not search.paths:
        if not search.complete:
            return Result.infeasible("exact", name, f"label limit {config.max_labels} reached before any route",
                                     optimal=False, evaluations=search.created, stats=stats)
        return Result.infeasible("exact", name, infeasible_reason(instance, objective.failing),
                                 optimal=True, evaluations=search.created, stats=stats)
    optimal = search.complete
    entries = [route_result(instance, path, length, name, optimal, length if optimal else None)
               for path, length in zip(search.paths, search.lengths)]
    if not objective.counts:
        return entries[0].with_changes(evaluations=search.created, stats=stats)
    # Front entries come in increasing length with decreasing corrections.
    chosen = entries[-1] if objective.prefer == "corrections" else entries[0]
    front = tuple(sorted(entries, key=lambda r: r.length)) if objective.front else ()
    return chosen.with_changes(front=front, evaluations=search.created, stats=stats)

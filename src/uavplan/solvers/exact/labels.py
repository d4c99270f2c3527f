"""The label-setting objectives (length, corrections, pareto, robust, robust-corrections) with
straight legs: the forward label setting of :mod:`.search` (the registry's ``label-setting``
method; with a turning radius the ``branch-and-bound`` of :mod:`.turn_aware` solves them)."""

from __future__ import annotations

import numpy as np

from ...config import ExactConfig
from ...instance import Instance
from ...objectives import objective as objective_named
from ..result import Result
from .restrict import restricting
from .search import forward, infeasible_reason, route_result

__all__ = ["solve_label_setting"]


@restricting
def solve_label_setting(instance: Instance, config: ExactConfig, rng: np.random.Generator | None = None) -> Result:
    """The label-setting objectives with straight legs (see :func:`uavplan.solvers.exact.solve_exact`).

    ``rng`` is unused (the method is deterministic); it is taken for the one solver shape.

    See Also
    --------
    uavplan.solvers.exact.search.forward : the label setting and its DSSR loop.
    uavplan.solvers.exact.turn_aware.solve_branch_and_bound : the same objectives with turns.
    """
    objective = objective_named(config.objective)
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

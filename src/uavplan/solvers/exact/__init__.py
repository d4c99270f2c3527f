"""Exact solvers: label setting over the resource-constrained shortest path, a best-first
branch and bound that proves optimality in the turn-aware model, and the exact reliability
front.

=======================  ======================================================================
module                   what it holds
=======================  ======================================================================
``labels``               the label-setting objectives, straight and turn-aware
``search``               forward label setting made elementary (DSSR), shared helpers
``label_kernel``         its numba kernel
``bound``                the backward label setting: straight cost-to-go of every point
``bound_kernel``         its numba kernel
``turn_aware``           incumbent and proof for turning radii
``turn_bound``           the turn-aware cost-to-go: the straight one plus a floor on every turn
``turn_bound_kernel``    its numba kernels (turn floors, prefix search, backward search over legs)
``branch_kernel``        the branch and bound over partial routes
``front``                the exact (success probability, length) front
``front_kernel``         its numba kernel over error-state distributions
``adaptive``             the optimal adaptive policy (backward search over subtrees, DSSR)
``adaptive_kernel``      its numba kernel at probability 1
``restrict``             ellipsoids around A-B for large fields
``dominance``            per-point sets of permanent labels (staircase, scan)
=======================  ======================================================================

Examples
--------
>>> from uavplan import load_instance
>>> from uavplan.config import ExactConfig
>>> from uavplan.solvers.exact import solve_exact
>>> result = solve_exact(load_instance("gmcm2019-1"))
>>> round(result.length, 2), result.corrections, result.optimal
(103516.89, 9, True)
>>> [(entry.corrections, round(entry.length, 2))
...  for entry in solve_exact(load_instance("gmcm2019-1"), ExactConfig(objective="pareto")).front]
[(9, 103516.89), (8, 104861.06)]
"""

from __future__ import annotations

import time

import numpy as np

from ...config import ExactConfig
from ...instance import Instance
from ...objectives import objective as objective_named
from ..result import Result
from .bound import StraightBound, straight_bound
from .restrict import RESTRICT_FROM, restricted_instance, solve_restricted

__all__ = ["solve_exact", "straight_bound", "StraightBound", "restricted_instance"]


def _with_probability(instance: Instance, result: Result) -> Result:
    if not instance.has_unreliable or not result.feasible or result.success_probability is not None:
        return result
    from ...probability import success_probability

    front = tuple(entry.with_changes(success_probability=success_probability(instance, entry.route))
                  for entry in result.front)
    return result.with_changes(success_probability=success_probability(instance, result.route), front=front)


def _restricts(instance: Instance, config: ExactConfig) -> bool:
    objective = objective_named(config.objective)
    shortest = objective.exact.endswith(":solve_labels") and not objective.counts
    return shortest and (config.restrict == "always" or (config.restrict == "auto" and instance.n >= RESTRICT_FROM))


def solve_exact(instance: Instance, config: ExactConfig | None = None, rng: np.random.Generator | None = None) -> Result:
    """Exact route planning by label setting (straight model) and branch and bound (turn-aware).

    Parameters
    ----------
    instance : Instance
        The field, its limits and flight model (``turn_radius`` 0: straight legs).
    config : ExactConfig, optional
        ``objective`` selects one of :data:`uavplan.objectives.OBJECTIVES`.
    rng : numpy.random.Generator, optional
        Unused (the solver is deterministic); accepted for the common solver signature.

    Returns
    -------
    Result
        ``optimal`` is True when optimality is proven; for the front objectives ``front``
        holds every non-dominated result in increasing length. An instance without a feasible
        route gives ``feasible=False`` and a ``message`` saying why.

    Raises
    ------
    ConfigError
        An objective the exact method cannot prove in this flight model.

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

    *Turn-aware model.* See :mod:`uavplan.solvers.exact.turn_aware`: an incumbent, then a
    best-first branch and bound keyed by length plus the larger of the straight cost-to-go and
    the turn-aware one of :mod:`uavplan.solvers.exact.turn_bound` (a floor on every turn).

    *Unreliable points.* ``robust`` lets every unreliable correction fail (the error becomes
    ``min(e, fail_residual)``): routes feasible so have success probability 1. Both errors are
    then resources of the labels. ``reliability`` is :mod:`uavplan.solvers.exact.front`.
    """
    config = config or ExactConfig()
    start = time.perf_counter()
    objective = objective_named(config.objective)
    method = objective.exact_method()
    result = None
    if _restricts(instance, config):
        result = solve_restricted(instance, config, lambda sub, sub_config: solve_exact(sub, sub_config))
    if result is None:
        result = method(instance, config, objective)
    return _with_probability(instance, result).with_changes(seconds=time.perf_counter() - start)

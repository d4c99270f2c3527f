"""Exact solvers: label setting over the resource-constrained shortest path, a best-first
branch and bound that proves optimality in the turn-aware model, and the exact reliability
front.

=======================  ======================================================================
module                   what it holds
=======================  ======================================================================
``labels``               the label-setting objectives with straight legs
``search``               forward label setting made elementary (DSSR), shared helpers
``label_kernel``         its kernel (compiled core, labels.cpp)
``bound``                the backward label setting: straight cost-to-go of every point
``bound_kernel``         its kernel (compiled core, bound.cpp)
``turn_aware``           the same objectives with a turning radius: incumbent and proof
``turn_bound``           the turn-aware cost-to-go: the straight one plus a floor on every turn
``turn_bound_kernel``    its kernels (turn floors, prefix search, backward search over legs)
``branch_kernel``        the branch and bound over partial routes (compiled core, branch.cpp)
``front``                the exact (success probability, length) fronts, straight and turning
``front_kernel``         its kernel over error-state distributions (compiled core, front.cpp)
``adaptive``             the optimal adaptive policy (backward search over subtrees, DSSR)
``adaptive_kernel``      its kernels (compiled core, adaptive.cpp); ``policy_tree_kernel`` the tree search
``restrict``             ellipsoids around A-B for large fields (a wrapper of both label methods)
=======================  ======================================================================

Which module solves which objective in which flight model is declared in the solver
registry (:mod:`uavplan.solvers.registry`), the one table :func:`solve_exact` reads.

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

import numpy as np

from ...config import AdaptiveConfig, ExactConfig
from ...instance import Instance
from ..registry import solver
from ..result import Result
from .bound import StraightBound, straight_bound
from .restrict import restricted_instance

__all__ = ["solve_exact", "solve_adaptive", "straight_bound", "StraightBound", "restricted_instance"]


def solve_exact(instance: Instance, config: ExactConfig | None = None, rng: np.random.Generator | None = None) -> Result:
    """Exact route planning by label setting (straight model) and branch and bound (turn-aware).

    Parameters
    ----------
    instance : Instance
        The field, its limits and flight model (``turn_radius`` 0: straight legs).
    config : ExactConfig, optional
        ``objective`` selects one of :func:`uavplan.objectives.route_objectives`.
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
        An objective the exact methods cannot prove in this flight model.

    See Also
    --------
    uavplan.solvers.registry : which method solves which objective in which flight model.
    solve_adaptive : the optimal adaptive policy.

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
    until every answer is elementary [1]_.

    *Turn-aware model.* See :mod:`uavplan.solvers.exact.turn_aware`: an incumbent, then a
    best-first branch and bound keyed by length plus the larger of the straight cost-to-go and
    the turn-aware one of :mod:`uavplan.solvers.exact.turn_bound` (a floor on every turn).

    *Unreliable points.* ``robust`` lets every unreliable correction fail (the error becomes
    ``min(e, fail_residual)``): routes feasible so have success probability 1. Both errors are
    then resources of the labels. ``reliability`` is :mod:`uavplan.solvers.exact.front`.

    References
    ----------
    .. [1] G. Righini and M. Salani, "New dynamic programming algorithms for the resource
       constrained elementary shortest path problem", Networks 51(3), 155-170, 2008.
    """
    return solver("exact").run(instance, config or ExactConfig(), rng)


def solve_adaptive(instance: Instance, allow_revisits: bool = False, max_labels: int = 4_000_000,
                   config: AdaptiveConfig | None = None):
    """The optimal adaptive policy of ``instance`` (straight legs): the registry's
    ``adaptive`` solver, :mod:`uavplan.solvers.exact.adaptive`.

    Returns
    -------
    AdaptivePolicy
        ``root`` the decision tree (None when no policy was proven or none arrives),
        ``evaluation`` its numbers flown through every outcome, ``optimal`` whether it is
        proven, ``lower_bound`` what a search that stopped proved.

    Raises
    ------
    ConfigError
        A turning radius (the heading is not part of the policy's state), or settings out of
        range.

    Examples
    --------
    >>> from uavplan import load_instance
    >>> found = solve_adaptive(load_instance("gmcm2019-1"))
    >>> found.optimal, round(found.evaluation.probability, 6), round(found.evaluation.expected_length, 2)
    (True, 1.0, 104019.5)
    """
    if config is None:
        config = AdaptiveConfig(allow_revisits=bool(allow_revisits), max_labels=max_labels)
    return solver("adaptive").run(instance, config)

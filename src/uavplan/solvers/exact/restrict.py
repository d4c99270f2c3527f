"""Large fields: solve inside growing ellipsoids around A-B (exact, see :func:`solve_restricted`)."""

from __future__ import annotations

from typing import Callable

import numpy as np

from ...config import ExactConfig
from ...instance import Instance
from ..result import Result

__all__ = ["restricted_instance", "solve_restricted", "restricting", "RESTRICT_FROM"]

#: Points from which ``restrict="auto"`` solves inside ellipsoids; below, building all legs is
#: cheaper than the retries.
RESTRICT_FROM = 2000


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
    return instance.subset(keep)


def solve_restricted(instance: Instance, config: ExactConfig, solve: Callable[[Instance, ExactConfig], Result]
                     ) -> Result | None:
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
        result = solve(sub, config.replace(restrict="never"))
        if result.feasible and result.length <= bound:
            stats = dict(result.stats, restricted_points=sub.n, restricted_bound_m=bound, restricted_attempts=attempts)
            return result.with_changes(stats=stats)
        excess *= 4.0


def restricting(method: Callable) -> Callable:
    """``method`` (a label-setting method, ``(instance, config, rng) -> Result``) solving the
    shortest-route objectives of large fields inside ellipsoids first (``config.restrict``:
    ``auto`` from :data:`RESTRICT_FROM` points, ``always``, ``never``)."""
    from functools import wraps

    from ...objectives import objective as objective_named

    @wraps(method)
    def solve(instance: Instance, config: ExactConfig, rng=None) -> Result:
        shortest = not objective_named(config.objective).counts
        if shortest and (config.restrict == "always" or (config.restrict == "auto" and instance.n >= RESTRICT_FROM)):
            result = solve_restricted(instance, config, lambda sub, sub_config: solve(sub, sub_config))
            if result is not None:
                return result
        return method(instance, config, rng)

    return solve

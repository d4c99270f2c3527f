"""The forward label setting, made elementary by decremental state-space relaxation, and the
helpers every exact method shares (routes from labels, results, why no route exists)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...config import ExactConfig
from ...instance import KIND_H, KIND_V, Instance
from ..field import compiled_field
from ..status import STATUS_DONE
from ..result import Result
from .label_kernel import LabelOptions, forward_search

__all__ = ["Search", "forward", "route_result", "path_of", "repeated", "corrections_of", "critical_bits",
           "infeasible_reason"]


def corrections_of(instance: Instance, indices) -> int:
    """Correction points among the row ``indices``."""
    kinds = instance.kinds[np.asarray(indices, dtype=np.int64)]
    return int(np.count_nonzero((kinds == KIND_V) | (kinds == KIND_H)))


def path_of(nodes: np.ndarray, parents: np.ndarray, label: int) -> list[int]:
    """Row indices of the route that ends with ``label``."""
    path = []
    while label >= 0:
        path.append(int(nodes[label]))
        label = int(parents[label])
    return path[::-1]


def repeated(path: list[int]) -> set[int]:
    """Points that appear more than once on ``path``."""
    seen, twice = set(), set()
    for point in path:
        (twice if point in seen else seen).add(point)
    return twice


@dataclass(frozen=True)
class Search:
    """Outcome of the forward label setting (after making it elementary)."""

    paths: list[list[int]]  # row indices, one per front entry (one for the length objective)
    lengths: list[float]
    created: int
    expanded: int
    complete: bool
    critical: int
    runs: int


def critical_bits(n: int, critical: list[int]) -> np.ndarray:
    """Point -> bit of the critical points (-1 for the others)."""
    bits = np.full(n, -1, dtype=np.int64)
    for bit, point in enumerate(critical):
        bits[point] = bit
    return bits


def forward(instance: Instance, config: ExactConfig, track_count: bool, robust: bool,
            upper_bound: float = math.inf) -> Search:
    """Forward label setting in the instance's flight model, made elementary by decremental
    state-space relaxation (straight model only: with turns the search is a heuristic).

    The label setting lets points repeat (a relaxation). When a route it returns repeats a
    point, that point becomes *critical*: labels record which critical points they visited and
    may not visit them again. Repeat until every returned route is elementary; then it is
    optimal for the elementary problem too (Righini and Salani's DSSR).
    """
    field = compiled_field(instance, config.legs)
    critical: list[int] = []
    created_total = expanded_total = runs = 0
    turning = instance.flight_model == "turning"
    while True:
        options = LabelOptions(bool(track_count), bool(robust), bool(critical), critical_bits(instance.n, critical),
                               float(upper_bound), int(config.max_labels))
        labels, front, created, expanded, status = forward_search(field, options)
        runs += 1
        created_total += int(created)
        expanded_total += int(expanded)
        paths = [path_of(labels["node"], labels["parent"], int(label)) for label in front]
        values = [float(labels["length"][int(label)]) for label in front]
        twice = set().union(*(repeated(path) for path in paths)) if paths else set()
        new = sorted(twice - set(critical))
        if status != STATUS_DONE or not new or turning:
            return Search(paths, values, created_total, expanded_total, status == STATUS_DONE and not new,
                          len(critical), runs)
        if len(critical) + len(new) > config.max_critical:
            return Search(paths, values, created_total, expanded_total, False, len(critical), runs)
        critical.extend(new)


def route_result(instance: Instance, path, length: float, objective: str, optimal: bool | None,
                 lower_bound: float | None, **extra) -> Result:
    """The result of the route through the row indices ``path``."""
    ids = tuple(int(instance.ids[point]) for point in path)
    return Result(route=ids, length=float(length), corrections=corrections_of(instance, path), feasible=True,
                  algorithm="exact", objective=objective, optimal=optimal, lower_bound=lower_bound, **extra)


def _straight_labels(instance: Instance, robust: bool) -> np.ndarray:
    """Every label of the straight-leg relaxation (points may repeat): what can be reached at all."""
    straight = instance.with_options(turn_radius=0.0, initial_heading=None)
    options = LabelOptions(False, bool(robust), False, critical_bits(instance.n, []), math.inf,
                           int(ExactConfig().max_labels))
    labels, _, _, _, _ = forward_search(compiled_field(straight), options)
    return labels


def reaches_b(instance: Instance) -> bool:
    """Whether any route reaches B with every correction succeeding, in the straight model and
    with points allowed to repeat: a relaxation of every route and of every policy's branch (a
    turn or a failed correction only makes a leg longer or an error larger), so False means
    that nothing arrives, in any flight model."""
    return bool(np.any(_straight_labels(instance, False)["node"] == instance.b_index))


def infeasible_reason(instance: Instance, robust: bool) -> str:
    """Explain why no route exists: which points can be reached, and how far B is from them."""
    reached = np.unique(_straight_labels(instance, robust)["node"])
    reached = reached[reached != instance.b_index]
    distances = np.linalg.norm(instance.coordinates[reached] - instance.coordinates[instance.b_index], axis=1)
    closest = int(np.argmin(distances))
    limit = instance.limits.theta / instance.limits.delta
    where = f"point {int(instance.ids[reached[closest]])}, {distances[closest]:,.0f} m"
    scenario = " with every unreliable correction failing" if robust else ""
    count = int(reached.size)
    points = f"{count} point{'s' if count != 1 else ''}"
    if distances[closest] >= limit:
        return (f"no feasible route{scenario}: B is farther than theta/delta = {limit:,.0f} m from every point "
                f"that can be reached ({points} reachable; closest to B: {where})")
    if instance.flight_model == "turning":
        return (f"no feasible route{scenario} in the turn-aware model (R {instance.turn_radius:g} m); "
                f"{points} {'are' if count != 1 else 'is'} reachable with straight legs, closest to B: {where}")
    return (f"no feasible route{scenario}: the points within theta/delta = {limit:,.0f} m of B can only be "
            f"reached with an uncorrected error too large to arrive below theta ({points} reachable)")

"""Exact local search for gavns+: the exact solver on the corridor around a route."""

from __future__ import annotations

from typing import Callable

import numpy as np

from ...config import ExactConfig
from ...instance import Instance
from ..result import Result
from . import encoding
from .population import Population

__all__ = ["corridor_points", "CorridorSearch"]


def corridor_points(coordinates: np.ndarray, path: np.ndarray, radius: float) -> np.ndarray:
    """Row indices of the points within ``radius`` metres of the polyline through ``path``."""
    starts = coordinates[path[:-1]]
    ends = coordinates[path[1:]]
    direction = ends - starts
    squared = np.maximum(np.einsum("ij,ij->i", direction, direction), 1e-12)
    relative = coordinates[:, None, :] - starts[None, :, :]
    along = np.clip(np.einsum("pij,ij->pi", relative, direction) / squared, 0.0, 1.0)
    closest = starts[None, :, :] + along[..., None] * direction[None, :, :]
    distance = np.linalg.norm(coordinates[:, None, :] - closest, axis=2).min(axis=1)
    return np.flatnonzero(distance <= radius)


class CorridorSearch:
    """Replace the best individual by the exact optimum of its corridor, when that is shorter.

    The corridor is every point within ``radius`` metres of the best route's legs; its
    optimum is found by ``exact`` (the registry's exact solver,
    :func:`~uavplan.solvers.exact.solve_exact`: proof included in the turn-aware model) and can
    only be at least as good as the route it contains.
    """

    def __init__(self, instance: Instance, radius: float, exact: Callable[[Instance, ExactConfig], Result]) -> None:
        self.instance = instance
        self.radius = float(radius)
        self.exact = exact
        self._last: bytes | None = None

    def __call__(self, field, population: Population) -> int:
        genes, fitness = population.genes, population.fitness
        index = int(np.argmin(fitness))
        key = genes[index].tobytes()
        if not population.feasible[index] or key == self._last:
            return 0
        instance = self.instance
        path = encoding.decode(field, genes[index])
        keep = np.union1d(corridor_points(instance.coordinates, path, self.radius), path)
        sub = instance.subset(keep, name=f"{instance.name} corridor", ids=keep)  # ids: the field's rows
        result = self.exact(sub, ExactConfig(objective="length"))
        used = int(result.evaluations)
        if result.feasible and result.length < fitness[index]:
            better = np.asarray(result.route, dtype=np.int64)  # ids of the sub-field are rows of the field
            encoding.route_to_genes(better, genes[index])
            fitness[index] = population.lengths[index] = result.length
            population.feasible[index] = True
        self._last = genes[index].tobytes()
        return used

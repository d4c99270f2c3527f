"""The chromosome and its route, and the evaluation every objective shares.

A chromosome is a 0-1 row over all points of the field (file order, A and B genes fixed to 1);
the population is a ``(population, n)`` uint8 array, no Python object per individual. The
route of a chromosome visits its chosen correction points ordered by their projection on AB.

A route is evaluated by carrying a distribution of error states along it in the objective's
evaluation mode: nominal (every correction succeeds: one state, the length objective),
all-fail, or the distribution of outcomes (the reliability objective). At each point the
states that fail its check are dropped with their mass, so the mass left is the probability P
that every check passes. The fitness is ``length + (1 - P) * penalty``: the length when
feasible, ``length + M`` when not, and probability before length for the reliability
objective.

The kernels are the compiled core's (``src/core/ga.cpp``); ``field`` is the core's view of
the field (:func:`~uavplan.solvers.field.compiled_field`).

Examples
--------
>>> import numpy as np
>>> from uavplan import load_instance
>>> from uavplan.solvers.field import compiled_field
>>> instance = load_instance("gmcm2019-1")
>>> field = compiled_field(instance)
>>> genes = np.zeros(instance.n, np.uint8)
>>> route = decode(field, genes)
>>> route.tolist() == [instance.a_index, instance.b_index]
True
>>> length, probability, fitness = route_value(field, 0, 1e6, route)
>>> probability, fitness > 1e6
(0.0, True)
"""

from __future__ import annotations

import numpy as np

from ... import _core

__all__ = ["decode", "route_to_genes", "route_value", "evaluate_population"]


def decode(field, genes: np.ndarray) -> np.ndarray:
    """The route of ``genes`` (point rows): A, the chosen points by projection on AB, B."""
    return _core.decode(field, genes)


def route_to_genes(route: np.ndarray, genes: np.ndarray) -> None:
    """Write the chromosome visiting exactly the points of ``route`` into ``genes``."""
    genes.fill(0)
    genes[route] = 1


def route_value(field, mode: int, penalty: float, route: np.ndarray) -> tuple[float, float, float]:
    """Flown length, probability P that every check passes, and fitness
    ``length + (1 - P) * penalty`` of ``route`` (``inf`` for an impossible turn)."""
    return _core.route_value(field, mode, penalty, route)


def evaluate_population(field, mode: int, penalty: float,
                        population: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Lengths, success probabilities and fitness of every row (see :func:`route_value`)."""
    return _core.evaluate_population(field, mode, penalty, population)

"""The initial population: the paper's space-vector projection heuristic (Eqs. 21-26).

From A, correction points are chosen in turn: the next type is the one whose error has the
smaller margin (Eq. 21); the candidates are the points of that type in the sphere the errors
still allow (Eq. 24), ahead along AB (Eq. 25, K > 0), passing the turning-radius filter and
reachable within limits; one is drawn with probability proportional to its projection on AB
(Eq. 26); the route ends when B is reachable. What the paper leaves open is settled as
follows.

- *Candidate sphere* (Eq. 24, ``r = min(zeta1 - phi', zeta2 - gamma') / delta`` with zeta the
  limits of the next correction type). The paper's symbols swap vertical and horizontal; we
  pair each limit with its own error, ``r = min(limit_v - v, limit_h - h) / delta``, the exact
  reach of a point of that type. In the turn-aware model a candidate must also pass the
  turning-radius filter (Eq. 19, not inside the turning circle) and be reachable within limits
  by its flown length.
- *Candidates with K <= 0* (behind the current point along AB) get probability 0 in Eq. 26; if
  the preferred type has no candidate ahead, the other type is tried; if neither has one, the
  construction stops and B is appended (an infeasible individual, penalised).
- *A dead end* (``initial_population`` setting): ``drawn`` keeps that infeasible individual
  (docs/paper-reading.md measures how often that happens); ``feasible`` draws the individual again, the reading of
  the section's title and its "generate quickly initial feasible solutions".
- *gavns+'s backtracks* (``construction_backtracks``): a dead end steps back and draws
  another candidate there, preferred type first, until a route reaches B or the budget of
  steps back is spent: a randomised depth-first search, complete for routes that move forward
  along AB. With none (the paper's construction) a choice is never revisited.

The kernel is the compiled core's (``src/core/ga.cpp``); it draws from the run's generator.
"""

from __future__ import annotations

import numpy as np

from ... import _core
from .draws import drawing_from

__all__ = ["initial_population", "FEASIBLE_DRAWS"]

#: Most draws of one individual when the initial population must be feasible.
FEASIBLE_DRAWS = 1000


def initial_population(field, rng: np.random.Generator, size: int, backtracks: int,
                       feasible: bool = False) -> np.ndarray:
    """``size`` individuals (a ``(size, n)`` uint8 array) by the construction; with
    ``feasible``, each drawn again until it reaches B (at most :data:`FEASIBLE_DRAWS` times,
    the last draw kept).

    Examples
    --------
    >>> import numpy as np
    >>> from uavplan import load_instance
    >>> from uavplan.solvers.field import compiled_field
    >>> instance = load_instance("gmcm2019-1")
    >>> population = initial_population(compiled_field(instance), np.random.default_rng(0), 4, 0)
    >>> population.shape == (4, instance.n), bool(population[:, instance.a_index].all())
    (True, True)
    """
    with drawing_from(rng) as bit_generator:
        return _core.initial_population(field, bit_generator, int(size), int(backtracks), FEASIBLE_DRAWS if feasible else 1)

"""Selection, crossover and mutation, on the whole population's 0-1 array.

What the paper (section 3.3) leaves open, and what we chose:

- *Linear-rank selection*: selection probability proportional to rank (worst 1, best N),
  sampled with replacement into the mating pool.
- *Single-point crossover*: pairs (0, 1), (2, 3), ... of the pool exchange their tails after a
  random cut with probability Pc.
- *Reselected mutation* (Table 1): position1 is a uniformly chosen correction point of the
  route; position2 is drawn, with Eq. 26's projection-proportional probability, from the
  candidates of position1's type in the hemisphere position1 was chosen from (ahead of its
  predecessor, within the predecessor's candidate sphere). position1 becomes 0 and position2
  becomes 1, so the count of chosen points of that type is kept. With no such candidate the
  common mutation flips position1.
- *Common mutation* (plain GA): one uniformly chosen correction gene is flipped, applied to an
  individual with probability Pm as the paper applies its mutation.

Random choices take the run's ``numpy.random.Generator`` (numba advances the same generator).
"""

from __future__ import annotations

import numba
import numpy as np

from ..primitives import chord
from .construction import candidates, draw_weighted
from .encoding import decode, step

__all__ = ["linear_rank_selection", "single_point_crossover", "common_mutation", "reselect_mutation"]


def linear_rank_selection(fitness: np.ndarray, pool_size: int, rng: np.random.Generator) -> np.ndarray:
    """Indices of the mating pool: probability proportional to rank (worst 1, best N)."""
    order = np.argsort(-fitness, kind="stable")  # worst first
    ranks = np.empty(fitness.shape[0])
    ranks[order] = np.arange(1, fitness.shape[0] + 1)
    return rng.choice(fitness.shape[0], size=pool_size, replace=True, p=ranks / ranks.sum())


def single_point_crossover(pool: np.ndarray, probability: float, rng: np.random.Generator,
                           gene_order: np.ndarray | None = None) -> np.ndarray:
    """Pairs (0, 1), (2, 3), ... exchange their tails after a random cut with probability Pc.

    ``gene_order`` lists the genes in chromosome order (default: point order of the file).
    A and B genes are 1 in every parent, so every child keeps them.
    """
    children = pool.copy()
    pairs = children.shape[0] // 2
    genes = children.shape[1]
    crossing = rng.random(pairs) < probability
    cuts = rng.integers(1, genes, size=pairs)
    for pair in np.flatnonzero(crossing):
        first, second, cut = 2 * pair, 2 * pair + 1, cuts[pair]
        tail = np.arange(cut, genes) if gene_order is None else gene_order[cut:]
        swapped = children[first, tail].copy()
        children[first, tail] = children[second, tail]
        children[second, tail] = swapped
    return children


def common_mutation(population: np.ndarray, probability: float, correction_genes: np.ndarray,
                    rng: np.random.Generator) -> np.ndarray:
    """Flip one uniformly chosen correction gene of each individual chosen with probability Pm."""
    chosen = np.flatnonzero(rng.random(population.shape[0]) < probability)
    positions = correction_genes[rng.integers(0, correction_genes.shape[0], size=chosen.shape[0])]
    population[chosen, positions] ^= 1
    return chosen


@numba.njit(cache=True, nogil=True)
def reselect_mutation(f, rng, genes):
    """The paper's reselected mutation of one individual, in place; returns 1 if a point was
    reselected, 0 if the common mutation was applied."""
    n = f.coords.shape[0]
    route = np.empty(n + 2, np.int64)
    count = decode(f, genes, route)
    if count <= 2:
        # No correction point to reselect: flip a random correction gene.
        while True:
            position = rng.integers(0, n)
            if position != f.a and position != f.b:
                genes[position] ^= 1
                return 0
    slot = 1 + rng.integers(0, count - 2)
    position1 = route[slot]
    # State after the predecessor's correction.
    vertical = 0.0
    horizontal = 0.0
    hx, hy, hz = f.heading0[0], f.heading0[1], f.heading0[2]  # zeros when free
    for k in range(1, slot):
        _, vertical, horizontal, hx, hy, hz, _ = step(f.coords, f.kinds, f.lim, f.flight, route[k - 1], route[k],
                                                      chord(f.coords, route[k - 1], route[k]),
                                                       vertical, horizontal, hx, hy, hz)
    predecessor = route[slot - 1]
    used = np.zeros(n, np.bool_)
    for k in range(count):
        used[route[k]] = True
    points = np.empty(n, np.int64)
    weights = np.empty(n)
    found = candidates(f, predecessor, f.kinds[position1], vertical, horizontal, hx, hy, hz, used, points, weights)
    if found == 0:
        genes[position1] = 0
        return 0
    position2 = points[draw_weighted(rng, weights, found)]
    genes[position1] = 0
    genes[position2] = 1
    return 1

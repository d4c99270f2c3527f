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
  individual with probability Pm as the paper applies its mutation. Other readings
  (``common_mutation``): one point of the route flipped (removed), or jMetal's
  ``BitFlipMutation`` (every gene with probability Pm).
- *position1* (``reselect_position``): a point of the route, or any correction gene; an
  off-route position1 is swapped in for a route point of its type whose predecessor reaches
  it (Table 1's second row), else flipped.

Random choices take the run's ``numpy.random.Generator`` (numba advances the same generator).
"""

from __future__ import annotations

import numba
import numpy as np

from ..primitives import chord
from .construction import candidates, draw_weighted
from .encoding import decode, step

__all__ = ["linear_rank_selection", "single_point_crossover", "common_mutation", "route_point_mutation",
           "bit_flip_mutation", "reselect_mutation"]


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


def route_point_mutation(f, population: np.ndarray, probability: float, rng: np.random.Generator) -> np.ndarray:
    """The common mutation on a route position (``common_mutation="route"``): each individual
    chosen with probability Pm loses one uniformly chosen correction point of its route."""
    chosen = np.flatnonzero(rng.random(population.shape[0]) < probability)
    _remove_route_points(f, rng, population, chosen)
    return chosen


@numba.njit(cache=True, nogil=True)
def _remove_route_points(f, rng, population, chosen):
    route = np.empty(f.coords.shape[0] + 2, np.int64)
    for individual in chosen:
        count = decode(f, population[individual], route)
        if count > 2:
            population[individual, route[1 + rng.integers(0, count - 2)]] = 0


def bit_flip_mutation(population: np.ndarray, probability: float, correction_genes: np.ndarray,
                      rng: np.random.Generator) -> None:
    """jMetal 5's ``BitFlipMutation(Pm)`` (``common_mutation="bitflip"``): every correction gene
    of every child flips with probability Pm."""
    flips = rng.random((population.shape[0], correction_genes.shape[0])) <= probability
    population[:, correction_genes] ^= flips.astype(np.uint8)


@numba.njit(cache=True, nogil=True, no_cpython_wrapper=True)
def _swap_in(f, rng, genes, route, count, position1):
    """Reselected mutation of an off-route gene (``reselect_position="gene"``): position1 takes
    the place of a route point of its type whose predecessor reaches it (Table 1: position1
    reversed, position2 set to what position1 was); with none, position1 is flipped."""
    kind = f.kinds[position1]
    options = np.empty(count, np.int64)
    found = 0
    vertical = 0.0
    horizontal = 0.0
    hx, hy, hz = f.heading0[0], f.heading0[1], f.heading0[2]
    for slot in range(1, count - 1):
        predecessor = route[slot - 1]
        if f.kinds[route[slot]] == kind and f.projection[position1] > f.projection[predecessor]:
            _, _, _, _, _, _, ok = step(f.coords, f.kinds, f.lim, f.flight, predecessor, position1,
                                        chord(f.coords, predecessor, position1), vertical, horizontal, hx, hy, hz)
            if ok:
                options[found] = slot
                found += 1
        _, vertical, horizontal, hx, hy, hz, _ = step(f.coords, f.kinds, f.lim, f.flight, predecessor, route[slot],
                                                      chord(f.coords, predecessor, route[slot]), vertical, horizontal,
                                                      hx, hy, hz)
    genes[position1] = 1
    if found == 0:
        return 0
    genes[route[options[rng.integers(0, found)]]] = 0
    return 1


@numba.njit(cache=True, nogil=True)
def reselect_mutation(f, rng, genes, any_gene=False):
    """The paper's reselected mutation of one individual, in place; returns 1 if a point was
    reselected, 0 if the common mutation was applied. ``any_gene``: position1 is any
    correction gene (``reselect_position="gene"``), else a point of the route."""
    n = f.coords.shape[0]
    route = np.empty(n + 2, np.int64)
    count = decode(f, genes, route)
    if any_gene:
        while True:
            position1 = rng.integers(0, n)
            if position1 != f.a and position1 != f.b:
                break
        if genes[position1] == 0:
            return _swap_in(f, rng, genes, route, count, position1)
        slot = 1
        while route[slot] != position1:
            slot += 1
        return _reselect_at(f, rng, genes, route, count, slot)
    if count <= 2:
        # No correction point to reselect: flip a random correction gene.
        while True:
            position = rng.integers(0, n)
            if position != f.a and position != f.b:
                genes[position] ^= 1
                return 0
    return _reselect_at(f, rng, genes, route, count, 1 + rng.integers(0, count - 2))


@numba.njit(cache=True, nogil=True, no_cpython_wrapper=True)
def _reselect_at(f, rng, genes, route, count, slot):
    """Reselect the route point at ``slot`` among its predecessor's candidates of its type."""
    n = f.coords.shape[0]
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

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

Random choices take the run's ``numpy.random.Generator``; the reselected and the route-point
mutations are the compiled core's (``src/core/ga.cpp``), drawing from the same generator.
"""

from __future__ import annotations

import numpy as np

from ... import _core
from .draws import drawing_from

__all__ = ["linear_rank_selection", "single_point_crossover", "common_mutation", "route_point_mutation",
           "bit_flip_mutation", "reselect_mutation", "reselect_rows"]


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
    with drawing_from(rng) as bit_generator:
        _core.remove_route_points(f, bit_generator, population, chosen)
    return chosen


def bit_flip_mutation(population: np.ndarray, probability: float, correction_genes: np.ndarray,
                      rng: np.random.Generator) -> None:
    """jMetal 5's ``BitFlipMutation(Pm)`` (``common_mutation="bitflip"``): every correction gene
    of every child flips with probability Pm."""
    flips = rng.random((population.shape[0], correction_genes.shape[0])) <= probability
    population[:, correction_genes] ^= flips.astype(np.uint8)


def reselect_rows(f, rng: np.random.Generator, population: np.ndarray, chosen: np.ndarray,
                  any_gene: bool = False) -> np.ndarray:
    """The paper's reselected mutation of the ``chosen`` rows of ``population``, in place, in
    that order; per row 1 if a point was reselected, 0 if the common mutation was applied.
    ``any_gene``: position1 is any correction gene (``reselect_position="gene"``), else a
    point of the route.

    Examples
    --------
    >>> import numpy as np
    >>> from uavplan import load_instance
    >>> from uavplan.solvers.field import compiled_field
    >>> from uavplan.solvers.heuristics.construction import initial_population
    >>> field = compiled_field(load_instance("gmcm2019-1"))
    >>> rng = np.random.default_rng(0)
    >>> population = initial_population(field, rng, 5, 0)
    >>> reselect_rows(field, rng, population, np.arange(5)).tolist()
    [1, 1, 1, 1, 1]
    """
    with drawing_from(rng) as bit_generator:
        return _core.reselect_rows(f, bit_generator, population, np.asarray(chosen, dtype=np.int64), bool(any_gene))


def reselect_mutation(f, rng: np.random.Generator, genes: np.ndarray, any_gene: bool = False) -> int:
    """:func:`reselect_rows` of one chromosome ``genes`` (a row, changed in place)."""
    return int(reselect_rows(f, rng, genes[None, :], np.zeros(1, np.int64), any_gene)[0])

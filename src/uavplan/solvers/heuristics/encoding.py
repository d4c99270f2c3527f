"""The chromosome and its route, and the evaluation every objective shares.

A chromosome is a 0-1 row over all points of the field (file order, A and B genes fixed to 1);
the population is a ``(population, n)`` uint8 array, no Python object per individual. The
route of a chromosome visits its chosen correction points ordered by their projection on AB.

A route is evaluated by carrying a distribution of error states along it
(:func:`~uavplan.solvers.primitives.propagate`) in the objective's evaluation mode: nominal
(every correction succeeds: one state, the length objective), all-fail, or the distribution of
outcomes (the reliability objective). The fitness is ``length + (1 - P) * penalty`` where P is
the probability that every check passes: the length when feasible, ``length + M`` when not,
and probability before length for the reliability objective.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ...instance import KIND_H, KIND_V
from ...objectives import EVALUATION_DISTRIBUTION
from ..primitives import arrival_ok, chord, leg_from, propagate, total_mass

__all__ = ["decode", "route_to_genes", "step", "new_states", "advance", "route_value", "evaluate_population",
           "tail_chords", "splice"]


@numba.njit(cache=True, nogil=True)
def decode(f, genes, route):
    """Write the route of ``genes`` (A, chosen points by projection, B) into ``route``;
    returns its number of points."""
    route[0] = f.a
    count = 1
    for position in range(f.order.shape[0]):
        point = f.order[position]
        if genes[point] and point != f.a and point != f.b:
            route[count] = point
            count += 1
    route[count] = f.b
    return count + 1


@numba.njit(cache=True, nogil=True)
def route_to_genes(f, route, count, genes):
    genes.fill(0)
    for position in range(count):
        genes[route[position]] = 1


@numba.njit(cache=True, nogil=True, no_cpython_wrapper=True)
def step(coords, kinds, lim, flight, p, q, chord_length, vertical, horizontal, hx, hy, hz):
    """Fly p -> q with every correction succeeding, check q, apply q's correction.

    Returns ``(leg, vertical, horizontal, hx, hy, hz, ok)``; ``ok`` False if the leg is
    impossible or q's check fails. (The construction and the mutation reason on the nominal
    errors, whatever the objective.)
    """
    leg, ax, ay, az = leg_from(coords, flight, p, q, chord_length, hx, hy, hz)
    if not leg < math.inf:
        return leg, vertical, horizontal, hx, hy, hz, False
    delta = lim[5]
    new_v = vertical + (leg + lim[6]) * delta
    new_h = horizontal + (leg + lim[6]) * delta
    kind = kinds[q]
    ok = arrival_ok(kind, new_v, new_h, lim)
    if kind == KIND_V:
        new_v = 0.0
    elif kind == KIND_H:
        new_h = 0.0
    return leg, new_v, new_h, ax, ay, az, ok


# -- distributions of error states in workspaces -------------------------------------------------
#
# A workspace is a (levels, 3, capacity) array: level k holds one distribution, rows vertical,
# horizontal and mass. Functions that may need more room return the (regrown) workspace.

@numba.njit(cache=True, nogil=True)
def new_states(levels, capacity):
    """A workspace of ``levels`` distributions, level 0 the start: one state (0, 0) of mass 1."""
    work = np.empty((levels, 3, max(capacity, 2)))
    work[0, 0, 0] = 0.0
    work[0, 1, 0] = 0.0
    work[0, 2, 0] = 1.0
    return work


@numba.njit(cache=True, nogil=True, no_cpython_wrapper=True)
def advance(mode, work, source, count, target, kind, unreliable, lim, outcomes, leg):
    """Propagate level ``source`` (``count`` states) over a leg of ``leg`` metres into a point of
    ``kind`` (``unreliable`` or not), writing level ``target``; ``outcomes`` is ``(p_success,
    fail_residual)``. Returns ``(work, written)``."""
    needed = 2 * count if mode == EVALUATION_DISTRIBUTION else count
    if needed > work.shape[2]:
        larger = np.empty((work.shape[0], 3, 2 * needed))
        for level in range(work.shape[0]):
            for row in range(3):
                for k in range(work.shape[2]):
                    larger[level, row, k] = work[level, row, k]
        work = larger
    written = propagate(mode, kind, unreliable, lim, outcomes[0], outcomes[1], (leg + lim[6]) * lim[5],
                        work[source, 0], work[source, 1], work[source, 2], count,
                        work[target, 0], work[target, 1], work[target, 2])
    return work, written


@numba.njit(cache=True, nogil=True)
def route_value(f, mode, penalty, route, count, work):
    """Flown length, probability P that every check passes, and fitness
    ``length + (1 - P) * penalty`` of ``route[:count]`` (``inf`` for an impossible turn).
    Uses levels 0 and 1 of ``work``; returns ``(length, probability, fitness, work)``."""
    work[0, 0, 0] = 0.0
    work[0, 1, 0] = 0.0
    work[0, 2, 0] = 1.0
    states = np.int64(1)
    level = np.int64(0)
    length = 0.0
    hx, hy, hz = f.heading0[0], f.heading0[1], f.heading0[2]  # zeros when free
    for position in range(1, count):
        p = route[position - 1]
        q = route[position]
        leg, hx, hy, hz = leg_from(f.coords, f.flight, p, q, chord(f.coords, p, q), hx, hy, hz)
        if not leg < math.inf:
            return math.inf, 0.0, math.inf, work
        length += leg
        if states:
            work, states = advance(mode, work, level, states, 1 - level, f.kinds[q], f.unreliable[q], f.lim,
                                   f.outcomes, leg)
            level = 1 - level
    probability = total_mass(work[level, 2], states)
    return length, probability, length + (1.0 - probability) * penalty, work


@numba.njit(cache=True, nogil=True)
def evaluate_population(f, mode, penalty, population):
    """Lengths, success probabilities and fitness of every row (see :func:`route_value`)."""
    size = population.shape[0]
    lengths = np.empty(size)
    probabilities = np.empty(size)
    fitness = np.empty(size)
    route = np.empty(population.shape[1] + 2, np.int64)
    work = new_states(np.int64(2), np.int64(8))
    for individual in range(size):
        count = decode(f, population[individual], route)
        length, probability, value, work = route_value(f, mode, penalty, route, count, work)
        lengths[individual] = length
        probabilities[individual] = probability
        fitness[individual] = value
    return lengths, probabilities, fitness


@numba.njit(cache=True, nogil=True, no_cpython_wrapper=True)
def tail_chords(f, route, count):
    """``out[i]``: the sum of the chords from route[i] to the end (a lower bound on flying it)."""
    out = np.zeros(count)
    for position in range(count - 2, -1, -1):
        out[position] = out[position + 1] + chord(f.coords, route[position], route[position + 1])
    return out


@numba.njit(cache=True, nogil=True, no_cpython_wrapper=True)
def splice(route, count, slot, removed, block, size, out):
    """Write ``route`` with route[slot:slot+removed] replaced by ``block[:size]`` into ``out``;
    returns the new count."""
    written = np.int64(0)
    for position in range(slot):
        out[written] = route[position]
        written += 1
    for offset in range(size):
        out[written] = block[offset]
        written += 1
    for position in range(slot + removed, count):
        out[written] = route[position]
        written += 1
    return written


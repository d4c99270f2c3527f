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
"""

from __future__ import annotations

import numba
import numpy as np

from ...instance import KIND_H, KIND_V
from ..primitives import chord, grow
from .encoding import step

__all__ = ["candidates", "draw_weighted", "construct_individual", "initial_population"]


@numba.njit(cache=True, nogil=True, no_cpython_wrapper=True)
def candidates(f, current, kind, vertical, horizontal, hx, hy, hz, used, out_points, out_weights):
    """Points of ``kind`` in the candidate sphere of ``current`` (Eq. 24), ahead along AB
    (Eq. 25, K > 0), passing the turning filter and reachable within limits.
    Returns how many were written; weights are the projections K."""
    delta = f.lim[5]
    if kind == KIND_V:
        reach = min(f.lim[0] - vertical, f.lim[1] - horizontal) / delta - f.lim[6]
    else:
        reach = min(f.lim[2] - vertical, f.lim[3] - horizontal) / delta - f.lim[6]
    count = 0
    if reach < 0.0:
        return 0
    base = f.projection[current]
    for edge in range(f.indptr[current], f.indptr[current + 1]):
        q = f.indices[edge]
        if f.kinds[q] != kind or used[q]:
            continue
        leg_chord = f.chords[edge]
        if leg_chord > reach * (1.0 + 1e-12) + 1e-9:
            continue
        weight = f.projection[q] - base
        if weight <= 0.0:
            continue
        # The exact check (flown length in the turn-aware model, where the turning-radius
        # filter also applies) decides; the sphere above only filters.
        _, _, _, _, _, _, ok = step(f.coords, f.kinds, f.lim, f.flight, current, q, leg_chord, vertical, horizontal,
                                    hx, hy, hz)
        if not ok:
            continue
        out_points[count] = q
        out_weights[count] = weight
        count += 1
    return count


@numba.njit(cache=True, nogil=True, no_cpython_wrapper=True)
def draw_weighted(rng, weights, count):
    total = 0.0
    for k in range(count):
        total += weights[k]
    threshold = rng.random() * total
    running = 0.0
    for k in range(count):
        running += weights[k]
        if threshold < running:
            return k
    return count - 1


@numba.njit(cache=True, nogil=True)
def construct_individual(f, rng, genes, backtracks):
    """One individual by the space-vector projection heuristic; returns True if it reached B
    within the limits.

    ``backtracks`` 0 is the paper's construction: at a dead end (no candidate of either type
    ahead) it stops and B is appended. With a positive budget (gavns+) a dead end steps back
    and draws another candidate there, preferred type first, until a route reaches B or the
    budget of steps back is spent: a randomised depth-first search, complete for routes
    that move forward along AB.
    """
    n = f.coords.shape[0]
    genes.fill(0)
    genes[f.a] = 1
    genes[f.b] = 1
    used = np.zeros(n, np.bool_)
    used[f.a] = True
    points = np.empty(n, np.int64)
    weights = np.empty(n)
    # Stack of open choices: per depth the candidates (preferred type first) in a flat buffer.
    stack_points = np.empty(4 * n, np.int64)
    stack_weights = np.empty(4 * n)
    stack_top = np.int64(0)
    depth_start = np.empty(n + 1, np.int64)
    depth_count = np.empty(n + 1, np.int64)
    depth_preferred = np.empty(n + 1, np.int64)
    depth_point = np.empty(n + 1, np.int64)
    depth_v = np.empty(n + 1)
    depth_h = np.empty(n + 1)
    depth_hx = np.empty(n + 1)
    depth_hy = np.empty(n + 1)
    depth_hz = np.empty(n + 1)
    depth = np.int64(0)
    depth_point[0] = f.a
    depth_v[0] = 0.0
    depth_h[0] = 0.0
    depth_hx[0], depth_hy[0], depth_hz[0] = f.heading0[0], f.heading0[1], f.heading0[2]
    depth_count[0] = -1  # candidates not listed yet
    steps_back = 0
    while depth >= 0:
        current = depth_point[depth]
        vertical = depth_v[depth]
        horizontal = depth_h[depth]
        hx = depth_hx[depth]
        hy = depth_hy[depth]
        hz = depth_hz[depth]
        if depth_count[depth] < 0:
            # Step 4 first: can the current point reach B?
            _, _, _, _, _, _, ok = step(f.coords, f.kinds, f.lim, f.flight, current, f.b, chord(f.coords, current, f.b),
                                        vertical, horizontal,
                                         hx, hy, hz)
            if ok:
                return True
            # Step 1 (Eq. 21): correct next the error with the smaller margin.
            margin_v = min(f.lim[0], f.lim[2]) - vertical
            margin_h = min(f.lim[1], f.lim[3]) - horizontal
            kind = KIND_H if margin_v > margin_h else KIND_V
            other = KIND_V if kind == KIND_H else KIND_H
            # Step 2 (Eq. 24 and the turning filter): the preferred type, then the other.
            preferred = candidates(f, current, kind, vertical, horizontal, hx, hy, hz, used, points, weights)
            if stack_top + n > stack_points.shape[0]:
                stack_points = grow(stack_points, stack_top + n)
                stack_weights = grow(stack_weights, stack_top + n)
            depth_start[depth] = stack_top
            for k in range(preferred):
                stack_points[stack_top + k] = points[k]
                stack_weights[stack_top + k] = weights[k]
            count = preferred
            if preferred == 0 or backtracks > 0:
                extra = candidates(f, current, other, vertical, horizontal, hx, hy, hz, used, points, weights)
                if stack_top + count + extra > stack_points.shape[0]:
                    stack_points = grow(stack_points, stack_top + count + extra)
                    stack_weights = grow(stack_weights, stack_top + count + extra)
                for k in range(extra):
                    stack_points[stack_top + count + k] = points[k]
                    stack_weights[stack_top + count + k] = weights[k]
                count += extra
            depth_count[depth] = count
            depth_preferred[depth] = preferred if preferred > 0 else count
            stack_top += count
        start = depth_start[depth]
        preferred = depth_preferred[depth]
        # Step 3 (Eqs. 25-26): draw among the untried candidates of the preferred type (then
        # of the other type), with probability proportional to the projection.
        total = 0.0
        for k in range(preferred):
            total += stack_weights[start + k]
        if total <= 0.0 and preferred < depth_count[depth]:
            depth_preferred[depth] = depth_count[depth]
            preferred = depth_count[depth]
            for k in range(preferred):
                total += stack_weights[start + k]
        if total <= 0.0:
            # Dead end.
            if backtracks <= 0 or steps_back >= backtracks or depth == 0:
                return False
            steps_back += 1
            stack_top = depth_start[depth]
            depth -= 1
            used[current] = False
            genes[current] = 0
            continue
        choice = draw_weighted(rng, stack_weights[start:start + preferred], preferred)
        chosen = stack_points[start + choice]
        stack_weights[start + choice] = 0.0
        if backtracks <= 0:
            # The paper's construction never revisits a choice.
            for k in range(depth_count[depth]):
                stack_weights[start + k] = 0.0
        _, new_v, new_h, ax, ay, az, _ = step(f.coords, f.kinds, f.lim, f.flight, current, chosen,
                                              chord(f.coords, current, chosen), vertical,
                                               horizontal, hx, hy, hz)
        genes[chosen] = 1
        used[chosen] = True
        depth += 1
        depth_point[depth] = chosen
        depth_v[depth] = new_v
        depth_h[depth] = new_h
        depth_hx[depth] = ax
        depth_hy[depth] = ay
        depth_hz[depth] = az
        depth_count[depth] = -1
    return False


#: Most draws of one individual when the initial population must be feasible.
FEASIBLE_DRAWS = 1000


def initial_population(f, rng, size, backtracks, feasible: bool = False):
    """``size`` individuals by :func:`construct_individual`; with ``feasible``, each drawn
    again until it reaches B (at most :data:`FEASIBLE_DRAWS` times, the last draw kept).

    A Python loop on purpose: the generator's state is shared with numba, so the stream is the
    same, and one kernel less to compile on a first run."""
    population = np.zeros((size, f.coords.shape[0]), np.uint8)
    for individual in range(size):
        for _ in range(FEASIBLE_DRAWS if feasible else 1):
            if construct_individual(f, rng, population[individual], np.int64(backtracks)):
                break
    return population

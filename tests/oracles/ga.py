"""The numba GA kernels, as they were in src before the compiled core (encoding, construction,
the reselected and route-point mutations, the VNS): the oracle the compiled kernels must agree
with to the bit, random streams included (tests/core/test_ga_core.py). The methods are
documented in src/uavplan/solvers/heuristics."""

from __future__ import annotations

import math

import numba
import numpy as np

from uavplan.instance import KIND_H, KIND_V
from uavplan.objectives import EVALUATION_DISTRIBUTION
from oracles.primitives import arrival_ok, chord, grow, leg_from, propagate, total_mass

@numba.njit(nogil=True)
def _flight(f):
    """The flight model as the per-leg helpers take it: ``(a, radius, approximate, has_heading0)``."""
    return f.a, f.radius, f.approximate, f.has_heading0


@numba.njit(nogil=True)
def _outcomes(f):
    """An unreliable correction's outcomes: ``(p_success, fail_residual)``."""
    return f.p_success, f.fail_residual


# -- encoding --------------------------------------------------------------------------------

@numba.njit(nogil=True)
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


@numba.njit(nogil=True)
def route_to_genes(f, route, count, genes):
    genes.fill(0)
    for position in range(count):
        genes[route[position]] = 1


@numba.njit(nogil=True, no_cpython_wrapper=True)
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

@numba.njit(nogil=True)
def new_states(levels, capacity):
    """A workspace of ``levels`` distributions, level 0 the start: one state (0, 0) of mass 1."""
    work = np.empty((levels, 3, max(capacity, 2)))
    work[0, 0, 0] = 0.0
    work[0, 1, 0] = 0.0
    work[0, 2, 0] = 1.0
    return work


@numba.njit(nogil=True, no_cpython_wrapper=True)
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


@numba.njit(nogil=True)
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
        leg, hx, hy, hz = leg_from(f.coords, _flight(f), p, q, chord(f.coords, p, q), hx, hy, hz)
        if not leg < math.inf:
            return math.inf, 0.0, math.inf, work
        length += leg
        if states:
            work, states = advance(mode, work, level, states, 1 - level, f.kinds[q], f.unreliable[q], f.lim,
                                   _outcomes(f), leg)
            level = 1 - level
    probability = total_mass(work[level, 2], states)
    return length, probability, length + (1.0 - probability) * penalty, work


@numba.njit(nogil=True)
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


@numba.njit(nogil=True, no_cpython_wrapper=True)
def tail_chords(f, route, count):
    """``out[i]``: the sum of the chords from route[i] to the end (a lower bound on flying it)."""
    out = np.zeros(count)
    for position in range(count - 2, -1, -1):
        out[position] = out[position + 1] + chord(f.coords, route[position], route[position + 1])
    return out


@numba.njit(nogil=True, no_cpython_wrapper=True)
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



# -- construction ----------------------------------------------------------------------------

@numba.njit(nogil=True, no_cpython_wrapper=True)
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
        _, _, _, _, _, _, ok = step(f.coords, f.kinds, f.lim, _flight(f), current, q, leg_chord, vertical, horizontal,
                                    hx, hy, hz)
        if not ok:
            continue
        out_points[count] = q
        out_weights[count] = weight
        count += 1
    return count


@numba.njit(nogil=True, no_cpython_wrapper=True)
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


@numba.njit(nogil=True)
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
            _, _, _, _, _, _, ok = step(f.coords, f.kinds, f.lim, _flight(f), current, f.b, chord(f.coords, current, f.b),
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
        _, new_v, new_h, ax, ay, az, _ = step(f.coords, f.kinds, f.lim, _flight(f), current, chosen,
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


# -- mutation --------------------------------------------------------------------------------

@numba.njit(nogil=True)
def _remove_route_points(f, rng, population, chosen):
    route = np.empty(f.coords.shape[0] + 2, np.int64)
    for individual in chosen:
        count = decode(f, population[individual], route)
        if count > 2:
            population[individual, route[1 + rng.integers(0, count - 2)]] = 0




@numba.njit(nogil=True, no_cpython_wrapper=True)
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
            _, _, _, _, _, _, ok = step(f.coords, f.kinds, f.lim, _flight(f), predecessor, position1,
                                        chord(f.coords, predecessor, position1), vertical, horizontal, hx, hy, hz)
            if ok:
                options[found] = slot
                found += 1
        _, vertical, horizontal, hx, hy, hz, _ = step(f.coords, f.kinds, f.lim, _flight(f), predecessor, route[slot],
                                                      chord(f.coords, predecessor, route[slot]), vertical, horizontal,
                                                      hx, hy, hz)
    genes[position1] = 1
    if found == 0:
        return 0
    genes[route[options[rng.integers(0, found)]]] = 0
    return 1


@numba.njit(nogil=True)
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


@numba.njit(nogil=True, no_cpython_wrapper=True)
def _reselect_at(f, rng, genes, route, count, slot):
    """Reselect the route point at ``slot`` among its predecessor's candidates of its type."""
    n = f.coords.shape[0]
    position1 = route[slot]
    # State after the predecessor's correction.
    vertical = 0.0
    horizontal = 0.0
    hx, hy, hz = f.heading0[0], f.heading0[1], f.heading0[2]  # zeros when free
    for k in range(1, slot):
        _, vertical, horizontal, hx, hy, hz, _ = step(f.coords, f.kinds, f.lim, _flight(f), route[k - 1], route[k],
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


# -- variable neighbourhood search -----------------------------------------------------------

#: Workspace levels: 0 the state before the block, 1-4 after each block point, 5-6 ping-pong.
_LEVELS = np.int64(7)
_SUCCESSOR, _SPARE = np.int64(5), np.int64(6)


@numba.njit(nogil=True, no_cpython_wrapper=True)
def _best_block(f, mode, penalty, route, count, slot, removed, size, used, prefix_length, work, states, heading,
                best, best_block, low, evaluations, tails):
    """Phase 2: the block of ``size`` points (1-4) replacing route[slot:slot+removed] with the
    least fitness below ``best``, by depth-first branch and bound (iterative: numba cannot
    cache recursive functions). Level 0 of ``work`` holds the state before the block.

    Returns ``(best, evaluations, work)``; ``best_block`` holds the best block if one beat the
    incoming ``best``.
    """
    successor = route[slot + removed]
    high = f.projection[successor] if successor != f.b else math.inf
    tail = tails[slot + removed]  # the fixed tail's chords bound its flown length from below
    block = np.empty(4, np.int64)
    edge_at = np.empty(4, np.int64)
    edge_end = np.empty(4, np.int64)
    level_length = np.empty(4)
    level_low = np.empty(4)
    level_point = np.empty(4, np.int64)
    level_states = np.empty(5, np.int64)
    level_lost = np.empty(5)  # probability lost before each level, times the penalty
    level_heading = np.empty((5, 3))
    level_point[0] = route[slot - 1]
    level_length[0] = prefix_length
    level_low[0] = low
    level_states[0] = states
    level_lost[0] = (1.0 - total_mass(work[0, 2], states)) * penalty
    level_heading[0, 0], level_heading[0, 1], level_heading[0, 2] = heading[0], heading[1], heading[2]
    edge_at[0] = f.indptr[level_point[0]]
    edge_end[0] = f.indptr[level_point[0] + 1]
    depth = np.int64(0)
    while depth >= 0:
        if edge_at[depth] >= edge_end[depth]:
            depth -= 1
            if depth >= 0:
                used[block[depth]] = False
            continue
        edge = edge_at[depth]
        edge_at[depth] += 1
        q = f.indices[edge]
        if used[q] or q == f.b:
            continue
        projection = f.projection[q]
        if not (projection > level_low[depth] and projection < high):
            continue
        leg_chord = f.chords[edge]
        length_bound = level_length[depth] + leg_chord + chord(f.coords, q, successor) + tail
        if length_bound + level_lost[depth] >= best:
            continue
        leg, ax, ay, az = leg_from(f.coords, _flight(f), level_point[depth], q, leg_chord, level_heading[depth, 0],
                                   level_heading[depth, 1], level_heading[depth, 2])
        if not leg < math.inf:
            continue
        work, written = advance(mode, work, depth, level_states[depth], depth + 1, f.kinds[q], f.unreliable[q], f.lim,
                                _outcomes(f), leg)
        if written == 0:
            continue
        lost = (1.0 - total_mass(work[depth + 1, 2], written)) * penalty
        if mode == EVALUATION_DISTRIBUTION and length_bound - leg_chord + leg + lost >= best:
            continue
        block[depth] = q
        level_states[depth + 1] = written
        level_lost[depth + 1] = lost
        level_heading[depth + 1, 0] = ax
        level_heading[depth + 1, 1] = ay
        level_heading[depth + 1, 2] = az
        if depth + 1 < size:
            used[q] = True
            depth += 1
            level_point[depth] = q
            level_length[depth] = level_length[depth - 1] + leg
            level_low[depth] = projection
            edge_at[depth] = f.indptr[q]
            edge_end[depth] = f.indptr[q + 1]
            continue
        # Phase 3, a complete block: fly into the successor, then the fixed tail (its length summed
        # on its own, as the fixed tail always is). Outside the distribution mode a failed check
        # ends the candidate (it cannot improve).
        evaluations += 1
        bx, by, bz = ax, ay, az
        leg_out, bx, by, bz = leg_from(f.coords, _flight(f), q, successor, chord(f.coords, q, successor), bx, by, bz)
        if not leg_out < math.inf:
            continue
        level, states = depth + 1, written
        if states:
            work, states = advance(mode, work, level, states, _SUCCESSOR, f.kinds[successor], f.unreliable[successor],
                                   f.lim, _outcomes(f), leg_out)
            level = _SUCCESSOR
            if states == 0 and mode != EVALUATION_DISTRIBUTION:
                continue
        rest = 0.0
        dead = False
        for position in range(slot + removed + 1, count):
            p = route[position - 1]
            point = route[position]
            tail_leg, bx, by, bz = leg_from(f.coords, _flight(f), p, point, chord(f.coords, p, point), bx, by, bz)
            if not tail_leg < math.inf:
                dead = True
                break
            rest += tail_leg
            if states:
                target = _SPARE if level == _SUCCESSOR else _SUCCESSOR
                work, states = advance(mode, work, level, states, target, f.kinds[point], f.unreliable[point], f.lim,
                                       _outcomes(f), tail_leg)
                level = target
                if states == 0 and mode != EVALUATION_DISTRIBUTION:
                    dead = True
                    break
        if dead:
            continue
        probability = total_mass(work[level, 2], states)
        total = level_length[depth] + leg + leg_out + rest
        value = total + (1.0 - probability) * penalty
        if value < best:
            best = value
            for k in range(size):  # element by element: no slice assignment to compile
                best_block[k] = block[k]
    return best, evaluations, work


@numba.njit(nogil=True, no_cpython_wrapper=True)
def _start(f, mode, penalty, route, count, work):
    """What both searches start from: the route's copy to improve, its value and probability,
    the evaluations so far (1), the points-in-use flags and the state store."""
    _, probability, current, work = route_value(f, mode, penalty, route, count, work)
    return route[:count].copy(), current, probability, np.int64(1), np.zeros(f.coords.shape[0], np.bool_), work


@numba.njit(nogil=True)
def vns_improve(f, mode, penalty, route, count, shapes):
    """Algorithm 2 on a route: try each neighbourhood of ``shapes`` (rows ``(removed,
    inserted)``) in order, take its first improving move, restart at the first after every
    improvement.

    Returns ``(route, count, value, evaluations)``; the value (the fitness) is never worse
    than the input's. A route no correction outcome makes feasible (P = 0) is returned as it is.
    """
    work = new_states(_LEVELS, np.int64(8))
    current_route, current, probability, evaluations, used, deletion_work = _start(
        f, mode, penalty, route, count, new_states(np.int64(2), np.int64(8)))
    if probability <= 0.0:
        return current_route, count, current, evaluations
    best_block = np.empty(4, np.int64)
    heading = np.empty(3)
    k = 0
    while k < shapes.shape[0]:
        removed, size = shapes[k, 0], shapes[k, 1]
        found = False
        # Phase 1: the first improving move of this shape, positions from A to B, carrying the
        # error-state distribution after the point before the position.
        used.fill(False)
        for position in range(count):
            used[current_route[position]] = True
        candidate = np.empty(count + 4, np.int64)
        tails = tail_chords(f, current_route, count)
        states = np.int64(1)
        work[0, 0, 0] = 0.0
        work[0, 1, 0] = 0.0
        work[0, 2, 0] = 1.0
        prefix_length = 0.0
        heading[0], heading[1], heading[2] = f.heading0[0], f.heading0[1], f.heading0[2]
        for slot in range(1, count - removed):
            if slot > 1:
                p = current_route[slot - 2]
                q = current_route[slot - 1]
                leg, heading[0], heading[1], heading[2] = leg_from(f.coords, _flight(f), p, q, chord(f.coords, p, q),
                                                                   heading[0], heading[1], heading[2])
                if not leg < math.inf or states == 0:
                    break  # the rest of an infeasible route cannot be repaired by later moves
                prefix_length += leg
                # The state after route[slot - 1], back into level 0 through the spare level.
                work, states = advance(mode, work, np.int64(0), states, _SPARE, f.kinds[q], f.unreliable[q], f.lim,
                                       _outcomes(f), leg)
                if states == 0:
                    break
                for row in range(3):
                    for state in range(states):
                        work[0, row, state] = work[_SPARE, row, state]
            if size > 0:
                # Phase 2 (and 3): the best block for the removed points.
                for offset in range(removed):
                    used[current_route[slot + offset]] = False
                low = f.projection[current_route[slot - 1]] if slot > 1 else -math.inf
                value, evaluations, work = _best_block(f, mode, penalty, current_route, count, slot, removed, size,
                                                       used, prefix_length, work, states, heading, current,
                                                       best_block, low, evaluations, tails)
                for offset in range(removed):
                    used[current_route[slot + offset]] = True
            else:
                splice(current_route, count, slot, removed, best_block, np.int64(0), candidate)
                evaluations += 1
                _, _, value, deletion_work = route_value(f, mode, penalty, candidate, count - removed, deletion_work)
            # Taking the improvement: the same steps as vns_sample's, kept in each loop (a helper would
            # return the route and its count through a tuple on the search's hottest path).
            if value < current:
                new_count = splice(current_route, count, slot, removed, best_block, size, candidate)
                current_route = candidate[:new_count].copy()
                count = new_count
                current = value
                found = True
                break
        k = 0 if found else k + 1
    return current_route, count, current, evaluations


@numba.njit(nogil=True, no_cpython_wrapper=True)
def _draw_block(f, rng, route, slot, removed, inserted, used, block, options):
    """Phase 2 of the sampled VNS: ``inserted`` points to replace route[slot:slot+removed], each
    drawn uniformly among the usable legs of the point before it with a projection between
    its predecessor's and the successor's. Returns False at a dead end."""
    successor = route[slot + removed]
    high = f.projection[successor] if successor != f.b else math.inf
    previous = route[slot - 1]
    low = f.projection[previous] if slot > 1 else -math.inf
    for position in range(inserted):
        found = 0
        for edge in range(f.indptr[previous], f.indptr[previous + 1]):
            q = f.indices[edge]
            if used[q] or q == f.b:
                continue
            projection = f.projection[q]
            if projection > low and projection < high:
                options[found] = q
                found += 1
        if found == 0:
            return False
        q = options[rng.integers(0, found)]
        block[position] = q
        used[q] = True
        previous = q
        low = f.projection[q]
    return True


@numba.njit(nogil=True)
def vns_sample(f, mode, penalty, route, count, shapes, rng, attempts):
    """Algorithm 2 with sampled neighbours: in each neighbourhood of ``shapes`` one random
    feasible neighbour is drawn (up to ``attempts`` draws); a better one is taken and the
    search restarts at the first neighbourhood, else it moves to the next.

    Returns ``(route, count, value, evaluations)``; the value is never worse than the input's.
    """
    current_route, current, probability, evaluations, used, work = _start(
        f, mode, penalty, route, count, new_states(np.int64(2), np.int64(8)))
    if probability <= 0.0:
        return current_route, count, current, evaluations
    block = np.empty(4, np.int64)
    options = np.empty(f.coords.shape[0], np.int64)
    candidate = np.empty(count + 4, np.int64)
    k = 0
    while k < shapes.shape[0]:
        removed, inserted = shapes[k, 0], shapes[k, 1]
        improved = False
        for _ in range(attempts if count - 2 >= removed else 0):
            # Phase 1: a position (A and B stay).
            slot = 1 + rng.integers(0, count - 1 - removed)
            used.fill(False)
            for position in range(count):
                used[current_route[position]] = True
            for offset in range(removed):
                used[current_route[slot + offset]] = False
            # Phase 2: the block put in (none for a deletion).
            if inserted > 0 and not _draw_block(f, rng, current_route, slot, removed, inserted, used, block, options):
                continue
            if candidate.shape[0] < count + 4:
                candidate = np.empty(count + 4, np.int64)
            new_count = splice(current_route, count, slot, removed, block, inserted, candidate)
            # Phase 3: the neighbour's value; an infeasible one is drawn again.
            _, probability, value, work = route_value(f, mode, penalty, candidate, new_count, work)
            evaluations += 1
            if probability <= 0.0:
                continue
            if value < current:  # taking the improvement, as vns_improve does
                current_route = candidate[:new_count].copy()
                count = new_count
                current = value
                improved = True
            break
        k = 0 if improved else k + 1
    return current_route, count, current, evaluations

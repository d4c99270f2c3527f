"""The variable neighbourhood search (the paper's Algorithm 2), one kernel for every objective.

:func:`vns_improve` tries the neighbourhoods in order (``shapes``, from
:mod:`.neighbourhoods`), takes the first improving move and restarts at the first
neighbourhood after every improvement, until no neighbourhood improves. Its phases:

1. *prefix walk* (:func:`_improving_move`): positions from A to B, carrying the error-state
   distribution after the point before the position;
2. *block search* (:func:`_best_block`): the best block for the removed points, by a
   depth-first branch and bound over points that keep the projection order, cut when a
   lower bound (chords to the successor and along the fixed tail, plus the probability
   already lost times the penalty) reaches the current value;
3. *completion* (:func:`_complete`): the block flown into its successor and the fixed tail
   evaluated, giving the candidate's fitness.

Values are the objective's fitness ``length + (1 - P) * penalty`` (:mod:`.encoding`), so the
length objective (every correction succeeding: P is 1 or 0) and the reliability objective
(the distribution of outcomes) run the same code.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ...objectives import EVALUATION_DISTRIBUTION
from ..primitives import chord, leg_from, total_mass
from .encoding import advance, new_states, route_value, splice, tail_chords

__all__ = ["vns_improve"]

#: Workspace levels: 0 the state before the block, 1-4 after each block point, 5-6 ping-pong.
_LEVELS = 7
_SUCCESSOR, _SPARE = 5, 6


@numba.njit(cache=True, nogil=True)
def _complete(coords, kinds, unreliable, lim, flight, outcomes, mode, route, count, successor_slot, q, heading, work,
              level, states):
    """Phase 3: fly from the block's last point q into route[successor_slot] and on to B.

    Returns ``(leg_out, rest, probability, work)``: the leg into the successor, the length of
    the fixed tail after it (summed on its own, as the fixed tail always is) and the
    probability at B. ``leg_out`` is ``inf`` when a leg is impossible or, outside the
    distribution mode, a check fails (such a candidate cannot improve).
    """
    hx = heading[0]
    hy = heading[1]
    hz = heading[2]
    successor = route[successor_slot]
    leg_out, hx, hy, hz = leg_from(coords, flight, q, successor, chord(coords, q, successor), hx, hy, hz)
    if not leg_out < math.inf:
        return math.inf, 0.0, 0.0, work
    current = level
    if states:
        work, states = advance(mode, work, current, states, _SUCCESSOR, kinds[successor], unreliable[successor], lim,
                               outcomes, leg_out)
        current = _SUCCESSOR
        if states == 0 and mode != EVALUATION_DISTRIBUTION:
            return math.inf, 0.0, 0.0, work
    rest = 0.0
    for position in range(successor_slot + 1, count):
        p = route[position - 1]
        point = route[position]
        leg, hx, hy, hz = leg_from(coords, flight, p, point, chord(coords, p, point), hx, hy, hz)
        if not leg < math.inf:
            return math.inf, 0.0, 0.0, work
        rest += leg
        if states:
            target = _SPARE if current == _SUCCESSOR else _SUCCESSOR
            work, states = advance(mode, work, current, states, target, kinds[point], unreliable[point], lim, outcomes,
                                   leg)
            current = target
            if states == 0 and mode != EVALUATION_DISTRIBUTION:
                return math.inf, 0.0, 0.0, work
    return leg_out, rest, total_mass(work[current, 2], states), work


@numba.njit(cache=True, nogil=True)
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
    level_heading[0] = heading
    edge_at[0] = f.indptr[level_point[0]]
    edge_end[0] = f.indptr[level_point[0] + 1]
    depth = 0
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
        leg, ax, ay, az = leg_from(f.coords, f.flight, level_point[depth], q, leg_chord, level_heading[depth, 0],
                                   level_heading[depth, 1], level_heading[depth, 2])
        if not leg < math.inf:
            continue
        work, written = advance(mode, work, depth, level_states[depth], depth + 1, f.kinds[q], f.unreliable[q], f.lim,
                                f.outcomes, leg)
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
        # A complete block: phase 3.
        evaluations += 1
        leg_out, rest, probability, work = _complete(f.coords, f.kinds, f.unreliable, f.lim, f.flight, f.outcomes, mode,
                                                     route, count, slot + removed, q, level_heading[depth + 1], work,
                                                     depth + 1, written)
        if not leg_out < math.inf:
            continue
        total = level_length[depth] + leg + leg_out + rest
        value = total + (1.0 - probability) * penalty
        if value < best:
            best = value
            best_block[:size] = block[:size]
    return best, evaluations, work


@numba.njit(cache=True, nogil=True)
def _improving_move(f, mode, penalty, route, count, removed, size, current):
    """Phase 1: the first improving move of shape ``(removed, size)``, positions from A to B.

    Returns ``(found, new_route, new_count, new_value, evaluations)``.
    """
    n = f.coords.shape[0]
    evaluations = 0
    used = np.zeros(n, np.bool_)
    for position in range(count):
        used[route[position]] = True
    best_block = np.empty(4, np.int64)
    candidate = np.empty(count + 4, np.int64)
    tails = tail_chords(f, route, count)
    work = new_states(_LEVELS, 8)
    deletion_work = new_states(2, 8)
    states = 1
    prefix_length = 0.0
    heading = np.empty(3)
    heading[:] = f.heading0
    for slot in range(1, count - removed):
        if slot > 1:
            p = route[slot - 2]
            q = route[slot - 1]
            leg, heading[0], heading[1], heading[2] = leg_from(f.coords, f.flight, p, q, chord(f.coords, p, q),
                                                               heading[0], heading[1], heading[2])
            if not leg < math.inf or states == 0:
                break  # the rest of an infeasible route cannot be repaired by later moves
            prefix_length += leg
            # The state after route[slot - 1], back into level 0 through the spare level.
            work, states = advance(mode, work, 0, states, _SPARE, f.kinds[q], f.unreliable[q], f.lim, f.outcomes, leg)
            if states == 0:
                break
            work[0, :, :states] = work[_SPARE, :, :states]
        if size > 0:
            for offset in range(removed):
                used[route[slot + offset]] = False
            low = f.projection[route[slot - 1]] if slot > 1 else -math.inf
            value, evaluations, work = _best_block(f, mode, penalty, route, count, slot, removed, size, used,
                                                   prefix_length, work, states, heading, current, best_block, low,
                                                   evaluations, tails)
            for offset in range(removed):
                used[route[slot + offset]] = True
            if value < current:
                new_count = splice(route, count, slot, removed, best_block, size, candidate)
                return True, candidate[:new_count].copy(), new_count, value, evaluations
        else:
            new_count = splice(route, count, slot, removed, best_block, 0, candidate)
            evaluations += 1
            _, _, value, deletion_work = route_value(f, mode, penalty, candidate, new_count, deletion_work)
            if value < current:
                return True, candidate[:new_count].copy(), new_count, value, evaluations
    return False, route, count, current, evaluations


@numba.njit(cache=True, nogil=True)
def vns_improve(f, mode, penalty, route, count, shapes):
    """Algorithm 2 on a route: try each neighbourhood of ``shapes`` (rows ``(removed,
    inserted)``) in order, take its first improving move, restart at the first after every
    improvement.

    Returns ``(route, count, value, evaluations)``; the value (the fitness) is never worse
    than the input's. A route no correction outcome makes feasible (P = 0) is returned as it is.
    """
    work = new_states(2, 8)
    _, probability, current, work = route_value(f, mode, penalty, route, count, work)
    evaluations = 1
    current_route = route[:count].copy()
    if probability <= 0.0:
        return current_route, count, current, evaluations
    k = 0
    while k < shapes.shape[0]:
        found, new_route, new_count, value, used = _improving_move(f, mode, penalty, current_route, count,
                                                                   shapes[k, 0], shapes[k, 1], current)
        evaluations += used
        if found and value < current:
            current_route = new_route
            count = new_count
            current = value
            k = 0
        else:
            k += 1
    return current_route, count, current, evaluations

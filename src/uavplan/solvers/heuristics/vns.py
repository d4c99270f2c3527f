"""The variable neighbourhood search (the paper's Algorithm 2), one kernel for every objective.

:func:`vns_improve` tries the neighbourhoods in order (``shapes``, from
:mod:`.neighbourhoods`), takes the first improving move and restarts at the first
neighbourhood after every improvement, until no neighbourhood improves. Its phases:

1. *prefix walk* (in :func:`vns_improve`): positions from A to B, carrying the error-state
   distribution after the point before the position;
2. *block search* (:func:`_best_block`): the best block for the removed points, by a
   depth-first branch and bound over points that keep the projection order, cut when a
   lower bound (chords to the successor and along the fixed tail, plus the probability
   already lost times the penalty) reaches the current value;
3. *completion* (in :func:`_best_block`): the block flown into its successor and the fixed
   tail evaluated, giving the candidate's fitness.

Values are the objective's fitness ``length + (1 - P) * penalty`` (:mod:`.encoding`), so the
length objective (every correction succeeding: P is 1 or 0) and the reliability objective
(the distribution of outcomes) run the same code.

:func:`vns_sample` reads Algorithm 2 literally (``vns_moves="sampled"``): ``Sd' <- N_k(Sd)``
is one random feasible neighbour of ``N_k``, accepted if better (then back to ``N_1``), else
the next neighbourhood. Its phases: *draw a position*, *draw a block* (each point uniformly
among the usable legs of the one before, keeping the projection order), *evaluate*; draws
that give an infeasible route are repeated, up to ``attempts``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ...objectives import EVALUATION_DISTRIBUTION
from ..primitives import chord, leg_from, total_mass
from .encoding import advance, new_states, route_value, splice, tail_chords

__all__ = ["vns_improve", "vns_sample"]

#: Workspace levels: 0 the state before the block, 1-4 after each block point, 5-6 ping-pong.
_LEVELS = np.int64(7)
_SUCCESSOR, _SPARE = np.int64(5), np.int64(6)


@numba.njit(cache=True, nogil=True, no_cpython_wrapper=True)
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
        # Phase 3, a complete block: fly into the successor, then the fixed tail (its length summed
        # on its own, as the fixed tail always is). Outside the distribution mode a failed check
        # ends the candidate (it cannot improve).
        evaluations += 1
        bx, by, bz = ax, ay, az
        leg_out, bx, by, bz = leg_from(f.coords, f.flight, q, successor, chord(f.coords, q, successor), bx, by, bz)
        if not leg_out < math.inf:
            continue
        level, states = depth + 1, written
        if states:
            work, states = advance(mode, work, level, states, _SUCCESSOR, f.kinds[successor], f.unreliable[successor],
                                   f.lim, f.outcomes, leg_out)
            level = _SUCCESSOR
            if states == 0 and mode != EVALUATION_DISTRIBUTION:
                continue
        rest = 0.0
        dead = False
        for position in range(slot + removed + 1, count):
            p = route[position - 1]
            point = route[position]
            tail_leg, bx, by, bz = leg_from(f.coords, f.flight, p, point, chord(f.coords, p, point), bx, by, bz)
            if not tail_leg < math.inf:
                dead = True
                break
            rest += tail_leg
            if states:
                target = _SPARE if level == _SUCCESSOR else _SUCCESSOR
                work, states = advance(mode, work, level, states, target, f.kinds[point], f.unreliable[point], f.lim,
                                       f.outcomes, tail_leg)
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


@numba.njit(cache=True, nogil=True, no_cpython_wrapper=True)
def _start(f, mode, penalty, route, count, work):
    """What both searches start from: the route's copy to improve, its value and probability,
    the evaluations so far (1), the points-in-use flags and the state store."""
    _, probability, current, work = route_value(f, mode, penalty, route, count, work)
    return route[:count].copy(), current, probability, np.int64(1), np.zeros(f.coords.shape[0], np.bool_), work


@numba.njit(cache=True, nogil=True)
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
                leg, heading[0], heading[1], heading[2] = leg_from(f.coords, f.flight, p, q, chord(f.coords, p, q),
                                                                   heading[0], heading[1], heading[2])
                if not leg < math.inf or states == 0:
                    break  # the rest of an infeasible route cannot be repaired by later moves
                prefix_length += leg
                # The state after route[slot - 1], back into level 0 through the spare level.
                work, states = advance(mode, work, np.int64(0), states, _SPARE, f.kinds[q], f.unreliable[q], f.lim,
                                       f.outcomes, leg)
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


@numba.njit(cache=True, nogil=True, no_cpython_wrapper=True)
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


@numba.njit(cache=True, nogil=True)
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

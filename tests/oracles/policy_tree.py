"""The numba kernel as it was in src before the compiled core: the oracle the compiled one must
agree with to the bit (tests/core)."""

from __future__ import annotations

import numba
import numpy as np

from uavplan.instance import KIND_B, KIND_V
from oracles.primitives import STATUS_DONE, STATUS_LIMIT, arrival_ok, grow
from uavplan.solvers.exact.policy_tree_kernel import POLICY_ACTION, POLICY_STATE

__all__ = ["POLICY_ACTION", "POLICY_STATE", "tree_search"]


#: What :func:`tree_search` returns: A's state solved, or the state limit reached first.


@numba.njit(nogil=True, no_cpython_wrapper=True)
def _branch(states, state, visited):
    """Phase 2 helper: the points of ``state``'s branch as bits in ``visited`` (cleared first)."""
    visited[:] = 0
    while state >= 0:
        point = states[state].point
        visited[point >> 6] |= np.uint64(1) << np.uint64(point & 63)
        state = states[state].parent


@numba.njit(nogil=True, no_cpython_wrapper=True)
def _bound(point, v, h, visited, starts, weighted, box_v, box_h, masks, plain, points, memory_indptr,
           memory_point, memory_bit):
    """Phase 2 helper: (bound, solved, label) of the state after the correction at ``point``
    with errors (v, h) on a branch through ``visited``; an infinite bound where no label fits."""
    forbidden = 0
    for position in range(memory_indptr[point], memory_indptr[point + 1]):
        remembered = memory_point[position]
        if (visited[remembered >> 6] >> np.uint64(remembered & 63)) & np.uint64(1):
            forbidden |= np.int64(1) << memory_bit[position]
    words = visited.shape[0]
    least = np.inf
    for label in range(starts[point], starts[point + 1]):  # in increasing W
        if weighted[label] > least * (1.0 + 1e-12):
            break
        if box_v[label] < v or box_h[label] < h or (masks[label] & forbidden) != 0:
            continue
        if least == np.inf:
            least = weighted[label]
        if plain[label]:
            clear = True
            for word in range(words):
                if points[label, word] & visited[word]:
                    clear = False
                    break
            if clear:
                return weighted[label], True, label
    return least, least == np.inf, -1


@numba.njit(nogil=True, no_cpython_wrapper=True)
def _add_state(states, count, point, v, h, parent, depth, bound, solved, label):
    if count == states.shape[0]:
        states = grow(states, count + 1)
    state = states[count]
    state.point, state.v, state.h, state.bound, state.parent, state.depth = point, v, h, bound, parent, depth
    state.first_action, state.action_count, state.best, state.label = -1, 0, -1, label
    state.solved, state.expanded = 1 if solved else 0, 0
    state.hx, state.hy, state.hz, state.headed = 0.0, 0.0, 0.0, 0  # straight legs: no heading kept
    return states, count + 1


@numba.njit(nogil=True, no_cpython_wrapper=True)
def _back_up(states, actions, state, p_success):
    """Phase 3 for one state: its least action, its bound (never lowered) and whether solved."""
    best, value = -1, np.inf
    record = states[state]
    for action in range(record.first_action, record.first_action + record.action_count):
        success, failure = actions[action].success, actions[action].failure
        total = actions[action].length
        if success >= 0:
            if failure >= 0:
                total += p_success * states[success].bound + (1.0 - p_success) * states[failure].bound
            else:
                total += states[success].bound
        if total < value:
            best, value = action, total
    record.best = best
    record.bound = max(record.bound, value)
    if best < 0:
        record.solved = 1
        return
    success, failure = actions[best].success, actions[best].failure
    record.solved = 1 if ((success < 0 or states[success].solved) and (failure < 0 or states[failure].solved)) else 0


@numba.njit(nogil=True)
def tree_search(f, starts, weighted, box_v, box_h, masks, plain, points, memory_indptr, memory_point, memory_bit,
                max_states, turning=False):
    """The numba kernel ``tree_search`` replaced: see the src module's docstring (straight legs
    only: the turn-aware search is checked against brute force instead)."""
    assert not turning
    indptr, indices, chords, kinds, unreliable, lim = f.indptr, f.indices, f.chords, f.kinds, f.unreliable, f.lim
    p_success, residual, a = f.p_success, f.fail_residual, f.a
    words = points.shape[1]
    visited = np.zeros(words, np.uint64)
    child_visited = np.zeros(words, np.uint64)
    delta = lim[5]
    margin = lim[6]  # the tracking margin, read once: the loops write arrays it might alias
    states = np.empty(1024, POLICY_STATE)
    actions = np.empty(1024, POLICY_ACTION)
    action_count = 0
    visited[a >> 6] |= np.uint64(1) << np.uint64(a & 63)
    bound, solved, label = _bound(a, 0.0, 0.0, visited, starts, weighted, box_v, box_h, masks, plain, points,
                                  memory_indptr, memory_point, memory_bit)
    states, count = _add_state(states, 0, a, 0.0, 0.0, -1, 0, bound, solved, label)
    stack = np.empty(1024, np.int64)
    tips = np.empty(1024, np.int64)
    stamp = np.full(1024, -1, np.int64)
    round_number = 0
    while not states[0].solved:
        # Phase 1: the tips of the best partial policy.
        tip_count, top = 0, 0
        stack[0] = 0
        top = 1
        while top > 0:
            top -= 1
            state = stack[top]
            if states[state].solved:
                continue
            if not states[state].expanded:
                if tip_count == tips.shape[0]:
                    tips = grow(tips, tip_count + 1)
                tips[tip_count] = state
                tip_count += 1
                continue
            best = states[state].best
            for child in (actions[best].success, actions[best].failure):
                if child >= 0:
                    if top == stack.shape[0]:
                        stack = grow(stack, top + 1)
                    stack[top] = child
                    top += 1
        # Phase 2: expansion.
        for position in range(tip_count):
            tip = tips[position]
            point, v0, h0, depth = states[tip].point, states[tip].v, states[tip].h, states[tip].depth
            _branch(states, tip, visited)
            first = action_count
            for edge in range(indptr[point], indptr[point + 1]):
                nxt = indices[edge]
                length = chords[edge]
                v, h = v0 + (length + margin) * delta, h0 + (length + margin) * delta
                kind = kinds[nxt]
                if action_count == actions.shape[0]:
                    actions = grow(actions, action_count + 1)
                if not arrival_ok(kind, v, h, lim):
                    continue
                if kind == KIND_B:
                    actions[action_count].length, actions[action_count].point = length, nxt
                    actions[action_count].success, actions[action_count].failure = -1, -1
                    action_count += 1
                    continue
                if (visited[nxt >> 6] >> np.uint64(nxt & 63)) & np.uint64(1):
                    continue
                if kind == KIND_V:
                    good_v, good_h, bad_v, bad_h = 0.0, h, min(v, residual), h
                else:
                    good_v, good_h, bad_v, bad_h = v, 0.0, v, min(h, residual)
                child_visited[:] = visited
                child_visited[nxt >> 6] |= np.uint64(1) << np.uint64(nxt & 63)
                bound, solved, label = _bound(nxt, good_v, good_h, child_visited, starts, weighted, box_v, box_h,
                                              masks, plain, points, memory_indptr, memory_point, memory_bit)
                states, count = _add_state(states, count, nxt, good_v, good_h, tip, depth + 1, bound, solved, label)
                success, failure = count - 1, -1
                if unreliable[nxt]:
                    bound, solved, label = _bound(nxt, bad_v, bad_h, child_visited, starts, weighted, box_v, box_h,
                                                  masks, plain, points, memory_indptr, memory_point, memory_bit)
                    states, count = _add_state(states, count, nxt, bad_v, bad_h, tip, depth + 1, bound, solved, label)
                    failure = count - 1
                actions[action_count].length, actions[action_count].point = length, nxt
                actions[action_count].success, actions[action_count].failure = success, failure
                action_count += 1
            states[tip].first_action, states[tip].action_count, states[tip].expanded = first, action_count - first, 1
            _back_up(states, actions, tip, p_success)
            if count > max_states:
                return STATUS_LIMIT, states, count, actions
        # Phase 3: backup, the tips' ancestors deepest first (each once per round).
        if stamp.shape[0] < count:
            wider = np.full(max(count, 2 * stamp.shape[0]), -1, np.int64)
            wider[:stamp.shape[0]] = stamp
            stamp = wider
        ancestor_count = 0
        for position in range(tip_count):
            state = states[tips[position]].parent
            while state >= 0 and stamp[state] != round_number:
                stamp[state] = round_number
                if ancestor_count == stack.shape[0]:
                    stack = grow(stack, ancestor_count + 1)
                stack[ancestor_count] = state
                ancestor_count += 1
                state = states[state].parent
        depths = np.empty(ancestor_count, np.int64)
        for position in range(ancestor_count):
            depths[position] = -states[stack[position]].depth
        for position in np.argsort(depths, kind="mergesort"):
            _back_up(states, actions, stack[position], p_success)
        round_number += 1
    return STATUS_DONE, states, count, actions

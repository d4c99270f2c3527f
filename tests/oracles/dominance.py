"""The numba label setting's per-point sets of permanent labels (as they were in src before the
compiled core), kept as the oracle's.

Every point owns a segment of one shared arena of label numbers (``segments[point]`` is its
``start, size, capacity``); a full segment moves to the top of the arena with twice the room.
Two kinds of sets use it: a *staircase* (vertical error strictly increasing, horizontal
strictly decreasing: a dominance query is one binary search) when labels compare on the two
errors only, and a plain list scanned in full when corrections or visited-point masks are
resources too.
"""

from __future__ import annotations

import numba
import numpy as np

from oracles.primitives import grow
from uavplan.solvers.exact.label_kernel import LABEL

__all__ = ["LABEL", "root_label", "append_label", "new_arena", "arena_reserve", "arena_append", "staircase_dominated",
           "staircase_insert", "scan_dominated"]


_START, _SIZE, _CAPACITY = 0, 1, 2


@numba.njit(nogil=True, no_cpython_wrapper=True)
def root_label(a, heading0):
    """A label store whose label 0 is the root: at A, nothing flown, both errors 0, no
    corrections, the initial heading (zeros when free)."""
    labels = np.zeros(1024, LABEL)
    root = labels[0]
    root.node = a
    root.parent = -1
    root.hx, root.hy, root.hz = heading0[0], heading0[1], heading0[2]
    return labels


@numba.njit(nogil=True, no_cpython_wrapper=True)
def append_label(labels, created, parent, point, length, vertical, horizontal, corrections, mask, hx, hy, hz):
    """Store a new label at index ``created``; returns the (possibly grown) store."""
    if created == labels.shape[0]:
        labels = grow(labels, created + 1)
    child = labels[created]
    child.node = point
    child.parent = parent
    child.length = length
    child.vertical = vertical
    child.horizontal = horizontal
    child.corrections = corrections
    child.mask = mask
    child.hx = hx
    child.hy = hy
    child.hz = hz
    return labels


@numba.njit(nogil=True, no_cpython_wrapper=True)
def new_arena(n):
    """An empty arena for ``n`` points: ``(arena, top, segments)``."""
    return np.empty(4 * n + 64, np.int64), np.int64(0), np.zeros((n, 3), np.int64)


@numba.njit(nogil=True, no_cpython_wrapper=True)
def arena_reserve(arena, top, segments, node):
    """Make room for one more entry in ``node``'s segment; returns ``(arena, top)``."""
    if segments[node, _SIZE] < segments[node, _CAPACITY]:
        return arena, top
    new_capacity = max(4, 2 * segments[node, _CAPACITY])
    if top + new_capacity > arena.shape[0]:
        arena = grow(arena, top + new_capacity)
    for offset in range(segments[node, _SIZE]):
        arena[top + offset] = arena[segments[node, _START] + offset]
    segments[node, _START] = top
    segments[node, _CAPACITY] = new_capacity
    return arena, top + new_capacity


@numba.njit(nogil=True, no_cpython_wrapper=True)
def arena_append(arena, top, segments, node, label):
    """Append ``label`` to ``node``'s segment; returns ``(arena, top)``."""
    arena, top = arena_reserve(arena, top, segments, node)
    arena[segments[node, _START] + segments[node, _SIZE]] = label
    segments[node, _SIZE] += 1
    return arena, top


@numba.njit(nogil=True, no_cpython_wrapper=True)
def staircase_dominated(arena, segments, node, vertical, horizontal, labels):
    """True if a permanent label at ``node`` has both errors at most these (O(log k))."""
    lo = segments[node, _START]
    first = lo
    hi = lo + segments[node, _SIZE]
    # bisect_right on vertical: the predecessor has the least horizontal error among the
    # labels whose vertical error is at most ``vertical``.
    while lo < hi:
        middle = (lo + hi) >> 1
        if labels[arena[middle]].vertical <= vertical:
            lo = middle + 1
        else:
            hi = middle
    return lo > first and labels[arena[lo - 1]].horizontal <= horizontal


@numba.njit(nogil=True, no_cpython_wrapper=True)
def staircase_insert(arena, top, segments, node, label, labels):
    """Insert a non-dominated label, dropping the entries it dominates; returns ``(arena, top)``."""
    vertical = labels[label].vertical
    horizontal = labels[label].horizontal
    first = segments[node, _START]
    count = segments[node, _SIZE]
    lo = 0
    hi = count
    while lo < hi:  # bisect_left on vertical
        middle = (lo + hi) >> 1
        if labels[arena[first + middle]].vertical < vertical:
            lo = middle + 1
        else:
            hi = middle
    # Entries from lo on have vertical >= the new one; those with horizontal >= it are dominated
    # and, the staircase being monotone, form one run.
    end = lo
    while end < count and labels[arena[first + end]].horizontal >= horizontal:
        end += 1
    removed = end - lo
    if removed >= 1:
        arena[first + lo] = label
        shift = removed - 1
        if shift > 0:
            for k in range(end, count):
                arena[first + k - shift] = arena[first + k]
            segments[node, _SIZE] = count - shift
        return arena, top
    arena, top = arena_reserve(arena, top, segments, node)
    first = segments[node, _START]  # the segment may have moved
    for k in range(count, lo, -1):
        arena[first + k] = arena[first + k - 1]
    arena[first + lo] = label
    segments[node, _SIZE] = count + 1
    return arena, top


@numba.njit(nogil=True, no_cpython_wrapper=True)
def scan_dominated(arena, segments, node, length, vertical, horizontal, corrections, mask, labels):
    """True if a permanent label at ``node`` is no worse in length, both errors, corrections
    and visited critical points (used with the corrections resource or elementarity masks)."""
    start = segments[node, _START]
    for position in range(start, start + segments[node, _SIZE]):
        other = arena[position]
        if (
            labels[other].length <= length
            and labels[other].vertical <= vertical
            and labels[other].horizontal <= horizontal
            and labels[other].corrections <= corrections
            and (labels[other].mask & ~mask) == 0
        ):
            return True
    return False

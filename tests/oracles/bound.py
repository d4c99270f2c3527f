"""The numba kernel as it was in src before the compiled core: the oracle the compiled one must
agree with to the bit (tests/core)."""

from __future__ import annotations

import math

import numba
import numpy as np

from uavplan.instance import KIND_A, KIND_H, KIND_V
from oracles.primitives import STATUS_DONE, STATUS_LIMIT, append, distances_to, grow, heap_pop, heap_push, push_label
from oracles.dominance import arena_append, new_arena
from uavplan.solvers.exact.bound_kernel import BOUND_LABEL

__all__ = ["BOUND_LABEL", "backward_search", "bound_lookup"]


@numba.njit(nogil=True, no_cpython_wrapper=True)
def _settle(labels, label, arena, top, segments, best_slack, track_count):
    """Drop ``label`` if dominated at its point, else make it permanent: ``(dominated, arena, top)``."""
    m = labels[label].node
    slack = labels[label].slack
    if track_count:
        start = segments[m, 0]
        for position in range(start, start + segments[m, 1]):
            other = labels[arena[position]]
            if other.slack >= slack and other.corrections <= labels[label].corrections:
                return True, arena, top
        arena, top = arena_append(arena, top, segments, m, label)
        return False, arena, top
    if best_slack[m] >= slack:
        return True, arena, top
    best_slack[m] = slack
    return False, arena, top


@numba.njit(nogil=True, no_cpython_wrapper=True)
def _arrival_caps(lim, kind, slack, slack_tolerance):
    """The errors a point of ``kind`` with suffix slack ``slack`` accepts on arrival, made
    lenient by ``slack_tolerance`` so that rounding can only lower the bound."""
    if kind == KIND_V:
        cap_v = lim[0]
        cap_h = min(lim[1], slack)
    elif kind == KIND_H:
        cap_v = min(lim[2], slack)
        cap_h = lim[3]
    else:
        cap_v = lim[4]
        cap_h = lim[4]
    return cap_v + slack_tolerance, cap_h + slack_tolerance


@numba.njit(nogil=True, no_cpython_wrapper=True)
def _predecessor_slack(kind_p, step, cap_v, cap_h):
    """The slack a leg of ``step`` error units from a point of ``kind_p`` leaves, or -1 if the
    leg cannot meet the caps."""
    if kind_p == KIND_V:
        return cap_h - step if step <= cap_v else -1.0
    if kind_p == KIND_H:
        return cap_v - step if step <= cap_h else -1.0
    if kind_p == KIND_A:
        return 0.0 if (step <= cap_v and step <= cap_h) else -1.0
    return -1.0


@numba.njit(nogil=True)
def backward_search(f, track_count, upper_bound, max_labels, slack_tolerance):
    """The numba kernel ``backward_search`` replaced: see the src module's docstring."""
    n = f.coords.shape[0]
    delta = f.lim[5]
    margin = f.lim[6]  # the tracking margin, read once: the loops write arrays it might alias
    from_a = distances_to(f.coords, f.a)
    labels = np.empty(1024, BOUND_LABEL)
    permanent = np.empty(1024, np.int64)
    permanent_size = np.int64(0)
    best_slack = np.full(n, -math.inf)
    arena, top, segments = new_arena(n)
    heap_keys = np.empty(1024)
    heap_values = np.empty(1024, np.int64)
    labels[0].node = f.b
    labels[0].length = 0.0
    labels[0].slack = f.lim[4]
    labels[0].corrections = 0
    created = np.int64(1)
    heap_keys, heap_values, heap_size = heap_push(heap_keys, heap_values, np.int64(0), 0.0, np.int64(0))
    status = STATUS_DONE
    while heap_size > 0:
        key, label, heap_size = heap_pop(heap_keys, heap_values, heap_size)
        # Settling.
        dominated, arena, top = _settle(labels, label, arena, top, segments, best_slack, track_count)
        if dominated:
            continue
        permanent, permanent_size = append(permanent, permanent_size, label)
        m = labels[label].node
        if m == f.a:
            continue
        # Arrival caps at m.
        kind_m = f.kinds[m]
        cap_v, cap_h = _arrival_caps(f.lim, kind_m, labels[label].slack, slack_tolerance)
        length = labels[label].length
        count = labels[label].corrections + (1 if (kind_m == KIND_V or kind_m == KIND_H) else 0)
        # Extension to every predecessor.
        for edge in range(f.reverse_indptr[m], f.reverse_indptr[m + 1]):
            p = f.reverse_indices[edge]
            d = f.reverse_chords[edge]
            new_s = _predecessor_slack(f.kinds[p], (d + margin) * delta, cap_v, cap_h)
            if new_s < 0.0:
                continue
            new_l = length + d
            if new_l + from_a[p] >= upper_bound or count > n:
                continue
            if not track_count and best_slack[p] >= new_s:
                continue
            # Storing the label: the steps of turn_bound_kernel's, on another record (slack and
            # corrections here, the residual there); a helper would be one per record type.
            if created == labels.shape[0]:
                labels = grow(labels, created + 1)
            labels[created].node = p
            labels[created].length = new_l
            labels[created].slack = new_s
            labels[created].corrections = count
            heap_keys, heap_values, heap_size, created, status = push_label(heap_keys, heap_values, heap_size, new_l,
                                                                            created, max_labels)
            if status == STATUS_LIMIT:
                break
        if status == STATUS_LIMIT:
            break
    return labels[permanent[:permanent_size]], created, status


@numba.njit(nogil=True)
def bound_lookup(bound_ptr, bound_l, bound_s, bound_k, point, residual, corrections_left, use_count,
                 slack_tolerance):
    """The numba kernel ``bound_lookup`` replaced: see the src module's docstring."""
    lo = bound_ptr[point]
    hi = bound_ptr[point + 1]
    need = residual - slack_tolerance
    if not use_count:
        while lo < hi:
            middle = (lo + hi) >> 1
            if bound_s[middle] < need:
                lo = middle + 1
            else:
                hi = middle
        if lo < bound_ptr[point + 1]:
            return bound_l[lo]
        return math.inf
    for position in range(lo, hi):
        if bound_s[position] >= need and bound_k[position] <= corrections_left:
            return bound_l[position]
    return math.inf

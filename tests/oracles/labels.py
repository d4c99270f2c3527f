"""The numba forward label setting, as it was in src before the compiled core: the oracle the
compiled ``forward_search`` must agree with to the bit (tests/core). Its phases are those of
:mod:`uavplan.solvers.exact.label_kernel`.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from uavplan.instance import KIND_B, KIND_H, KIND_V
from oracles.dominance import (append_label, arena_append, new_arena, root_label, scan_dominated,
                               staircase_dominated, staircase_insert)
from oracles.primitives import (STATUS_DONE, STATUS_LIMIT, append, arrival_ok, distances_to, fly, heap_pop,
                                        heap_push, push_label)
from uavplan.solvers.exact.label_kernel import LabelOptions

__all__ = ["LabelOptions", "forward_search"]


@numba.njit(nogil=True, no_cpython_wrapper=True)
def _settle(labels, label, arena, top, segments, scan):
    """Phase 2: drop ``label`` if a permanent label at its point dominates it, else make it
    permanent. Returns ``(dominated, arena, top)``."""
    current = labels[label]
    node = current.node
    if scan:
        if scan_dominated(arena, segments, node, current.length, current.vertical, current.horizontal,
                          current.corrections, current.mask, labels):
            return True, arena, top
        arena, top = arena_append(arena, top, segments, node, label)
        return False, arena, top
    if staircase_dominated(arena, segments, node, current.vertical, current.horizontal, labels):
        return True, arena, top
    arena, top = staircase_insert(arena, top, segments, node, label, labels)
    return False, arena, top


@numba.njit(nogil=True)
def forward_search(f, options):
    """The numba kernel ``forward_search`` replaced: see the src module's docstring."""
    n = f.coords.shape[0]
    track_count = options.track_count
    robust = options.robust
    use_masks = options.use_masks
    critical_bit = options.critical_bit
    scan = track_count or use_masks
    coords, kinds, lim, delta = f.coords, f.kinds, f.lim, f.lim[5]
    margin = lim[6]  # the tracking margin, read once: the loops write arrays it might alias
    to_b = distances_to(coords, f.b)
    labels = root_label(f.a, f.heading0)
    arena, top, segments = new_arena(n)
    heap_keys = np.empty(1024)
    heap_values = np.empty(1024, np.int64)
    best_at_b = np.full(n + 2, math.inf)  # best length at B with at most k corrections
    front = np.empty(16, np.int64)
    front_size = np.int64(0)
    fewest = n + 2
    best_b_label = -1
    ub = options.upper_bound
    created = np.int64(1)
    expanded = np.int64(0)
    status = STATUS_DONE
    heap_keys, heap_values, heap_size = heap_push(heap_keys, heap_values, np.int64(0), to_b[f.a], np.int64(0))
    while heap_size > 0:
        key, label, heap_size = heap_pop(heap_keys, heap_values, heap_size)
        node = labels[label].node
        # Phase 1: arrival at B.
        if node == f.b:
            if not track_count:
                front[0] = label
                front_size = np.int64(1)
                break
            if labels[label].corrections < fewest:
                fewest = labels[label].corrections
                front, front_size = append(front, front_size, label)
            continue
        if not track_count and key >= ub:
            break
        if track_count and labels[label].corrections >= fewest:
            continue
        # Phase 2: settling.
        if node != f.a:
            dominated, arena, top = _settle(labels, label, arena, top, segments, scan)
            if dominated:
                continue
        expanded += 1
        # Phase 3: extension, one child per candidate leg.
        length = labels[label].length
        vertical = labels[label].vertical
        horizontal = labels[label].horizontal
        count = labels[label].corrections
        mask = labels[label].mask
        hx = labels[label].hx
        hy = labels[label].hy
        hz = labels[label].hz
        turning = f.radius > 0.0 and (node != f.a or f.has_heading0)
        for edge in range(f.indptr[node], f.indptr[node + 1]):
            j = np.int64(f.indices[edge])  # int64 like every label's point: one compiled dominance check
            bit = critical_bit[j]
            if use_masks and bit >= 0 and (mask >> bit) & 1:
                continue
            # The leg and the arrival check.
            leg, ax, ay, az = fly(coords, node, j, f.chords[edge], hx, hy, hz, turning, f.radius, f.approximate)
            if not leg < math.inf:
                continue
            new_v = vertical + (leg + margin) * delta
            new_h = horizontal + (leg + margin) * delta
            kind = kinds[j]
            if not arrival_ok(kind, new_v, new_h, lim):
                continue
            # The correction (all unreliable ones failing when robust).
            new_l = length + leg
            new_k = count
            if kind == KIND_V:
                new_v = min(new_v, f.fail_residual) if (robust and f.unreliable[j]) else 0.0
                new_k += 1
            elif kind == KIND_H:
                new_h = min(new_h, f.fail_residual) if (robust and f.unreliable[j]) else 0.0
                new_k += 1
            # Pruning by the bound, then by dominance at j.
            estimate = new_l + to_b[j]
            if track_count:
                if new_k > n or best_at_b[new_k] <= estimate:
                    continue
            elif estimate >= ub:
                continue
            new_mask = mask | (np.int64(1) << bit) if (use_masks and bit >= 0) else mask
            if kind != KIND_B:
                if scan:
                    if scan_dominated(arena, segments, j, new_l, new_v, new_h, new_k, new_mask, labels):
                        continue
                elif staircase_dominated(arena, segments, j, new_v, new_h, labels):
                    continue
            elif track_count:
                for k in range(new_k, n + 2):
                    if best_at_b[k] > new_l:
                        best_at_b[k] = new_l
            elif new_l < ub:
                ub = new_l
                best_b_label = created
            labels = append_label(labels, created, label, j, new_l, new_v, new_h, new_k, new_mask, ax, ay, az)
            heap_keys, heap_values, heap_size, created, status = push_label(heap_keys, heap_values, heap_size,
                                                                            estimate, created, options.max_labels)
            if status == STATUS_LIMIT:
                break
        if status == STATUS_LIMIT:
            break
    if not track_count and front_size == 0 and best_b_label >= 0 and status == STATUS_DONE:
        # Stopped on a key reaching the best length at B: that label is optimal.
        front[0] = best_b_label
        front_size = np.int64(1)
    return labels[:created].copy(), front[:front_size].copy(), created, expanded, status

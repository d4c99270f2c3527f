"""Kernel of the exact (success probability, length) front with a turning radius.

The straight front (:mod:`.front_kernel`) prunes a label when a permanent one at its point
dominates it; with headings that is unsound (a label's suffix is flown differently from
another heading), so this kernel is a best-first branch and bound over elementary partial
routes instead, as the turn-aware length proof is:

- a label is a partial route with its arrival heading and the distribution of its error
  states (the mass lost to failed checks is gone, so the total is the probability that every
  check so far passed);
- its key is the flown length plus the straight cost-to-go of its most permissive state,
  a lower bound in both models, so labels reach B in nondecreasing length and a label at B
  more probable than every earlier one is the shortest route for its probability level;
- *probability cut*: a label no more probable than the best at B cannot reach the front
  (probability only falls as a route grows);
- the search ends when the heap is empty or a route at B has probability 1.

Phases of :func:`turn_aware_front` for every label it pops: *arrival at B*, *probability cut*,
*extension* (each leg flown turn-aware, the distribution propagated, revisits skipped).

The extension repeats :mod:`.front_kernel`'s per-leg steps in the body on purpose: moved into
helpers shared by both kernels (even inlined), they made both fronts 10-25 % slower.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ...instance import KIND_V
from ...objectives import EVALUATION_DISTRIBUTION
from ..primitives import STATUS_DONE, STATUS_LIMIT, append, fly, grow, heap_pop, heap_push, propagate, push_label
from .bound_kernel import bound_lookup
from .front_kernel import on_path

__all__ = ["TURN_FRONT_LABEL", "turn_aware_front"]

_TOLERANCE = 1e-12
_DISTRIBUTION = np.int64(EVALUATION_DISTRIBUTION)

#: A partial route: point, parent label, flown length, probability so far, its states in the
#: pool (``start``, ``count``), its arrival heading.
TURN_FRONT_LABEL = np.dtype([
    ("node", np.int64), ("parent", np.int64), ("length", np.float64), ("probability", np.float64),
    ("start", np.int64), ("count", np.int64), ("hx", np.float64), ("hy", np.float64), ("hz", np.float64),
])


@numba.njit(cache=True, nogil=True)
def turn_aware_front(f, bound, max_labels):
    """Every (success probability, length) pair of the front, legs flown turn-aware.

    Returns
    -------
    labels : TURN_FRONT_LABEL records of the created labels
    front : int64 labels at B, in increasing length and probability
    created, expanded, status
    """
    n = f.coords.shape[0]
    delta = f.lim[5]
    labels = np.zeros(1024, TURN_FRONT_LABEL)
    pool_v = np.empty(4096)
    pool_h = np.empty(4096)
    pool_m = np.empty(4096)
    heap_keys = np.empty(1024)
    heap_values = np.empty(1024, np.int64)
    front = np.empty(16, np.int64)
    front_size = np.int64(0)
    best_at_b = 0.0
    scratch_v = np.empty(64)
    scratch_h = np.empty(64)
    scratch_m = np.empty(64)
    labels[0].node = f.a
    labels[0].parent = -1
    labels[0].probability = 1.0
    labels[0].count = 1
    labels[0].hx, labels[0].hy, labels[0].hz = f.heading0[0], f.heading0[1], f.heading0[2]
    pool_v[0] = 0.0
    pool_h[0] = 0.0
    pool_m[0] = 1.0
    pool_top = np.int64(1)
    created = np.int64(1)
    expanded = np.int64(0)
    status = STATUS_DONE
    heap_keys, heap_values, heap_size = heap_push(heap_keys, heap_values, np.int64(0), 0.0, np.int64(0))
    while heap_size > 0:
        key, label, heap_size = heap_pop(heap_keys, heap_values, heap_size)
        node = labels[label].node
        # Arrival at B.
        if node == f.b:
            if labels[label].probability > best_at_b + _TOLERANCE:
                best_at_b = labels[label].probability
                front, front_size = append(front, front_size, label)
                if best_at_b >= 1.0 - _TOLERANCE:
                    break  # no route is more probable
            continue
        # Probability cut.
        if labels[label].probability <= best_at_b + _TOLERANCE:
            continue
        expanded += 1
        # Extension.
        start = labels[label].start
        states = labels[label].count
        length = labels[label].length
        hx, hy, hz = labels[label].hx, labels[label].hy, labels[label].hz
        turning = f.radius > 0.0 and (node != f.a or f.has_heading0)
        for edge in range(f.indptr[node], f.indptr[node + 1]):
            q = np.int64(f.indices[edge])
            if q != f.b and on_path(labels, label, q):
                continue
            leg, ax, ay, az = fly(f.coords, node, q, f.chords[edge], hx, hy, hz, turning, f.radius, f.approximate)
            if not leg < math.inf:
                continue
            if scratch_v.shape[0] < 2 * states:
                scratch_v = np.empty(4 * states)
                scratch_h = np.empty(4 * states)
                scratch_m = np.empty(4 * states)
            written = propagate(_DISTRIBUTION, f.kinds[q], f.unreliable[q], f.lim, f.p_success,
                                f.fail_residual, leg * delta, pool_v[start:], pool_h[start:], pool_m[start:], states,
                                scratch_v, scratch_h, scratch_m)
            if written == 0:
                continue
            probability = 0.0
            least = math.inf
            for k in range(written):
                probability += scratch_m[k]
                residual = scratch_h[k] if f.kinds[q] == KIND_V else scratch_v[k]
                if residual < least:
                    least = residual
            if probability <= best_at_b + _TOLERANCE:
                continue
            new_l = length + leg
            if q == f.b:
                estimate = new_l
            else:
                rest = bound_lookup(bound.pointer, bound.length, bound.slack, bound.count, q, least, n, bound.use_count,
                                    bound.slack_tolerance)
                if not rest < math.inf:
                    continue
                estimate = new_l + rest * (1.0 - 1e-12) - 1e-9
            if created == labels.shape[0]:
                labels = grow(labels, created + 1)
            if pool_top + written > pool_v.shape[0]:
                pool_v = grow(pool_v, pool_top + written)
                pool_h = grow(pool_h, pool_top + written)
                pool_m = grow(pool_m, pool_top + written)
            for k in range(written):
                pool_v[pool_top + k] = scratch_v[k]
                pool_h[pool_top + k] = scratch_h[k]
                pool_m[pool_top + k] = scratch_m[k]
            child = labels[created]
            child.node = q
            child.parent = label
            child.length = new_l
            child.probability = min(probability, 1.0)
            child.start = pool_top
            child.count = written
            child.hx, child.hy, child.hz = ax, ay, az
            pool_top += written
            heap_keys, heap_values, heap_size, created, status = push_label(heap_keys, heap_values, heap_size,
                                                                            estimate, created, max_labels)
            if status == STATUS_LIMIT:
                break
        if status == STATUS_LIMIT:
            break
    return labels[:created].copy(), front[:front_size].copy(), created, expanded, status

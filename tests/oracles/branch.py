"""The numba kernel as it was in src before the compiled core: the oracle the compiled one must
agree with to the bit (tests/core)."""

from __future__ import annotations

import math

import numba
import numpy as np

from uavplan.instance import KIND_B, KIND_V
from oracles.primitives import STATUS_DONE, STATUS_LIMIT, arrival_ok, fly, heap_pop, heap_push
from oracles.bound import bound_lookup
from oracles.dominance import append_label, root_label
from oracles.turn_bound import turn_lookup
from uavplan.solvers.exact.branch_kernel import Bound, no_turn_table, TurnTable

__all__ = ["Bound", "TurnTable", "no_turn_table", "branch_and_bound"]


@numba.njit(nogil=True, no_cpython_wrapper=True)
def _mark(nodes, node, stamp, mark):
    """Stamp every point of the partial route ending at ``node`` with ``mark``."""
    walker = node
    while walker >= 0:
        stamp[nodes[walker].node] = mark
        walker = nodes[walker].parent


@numba.njit(nogil=True, no_cpython_wrapper=True)
def _route(nodes, parent, last):
    """Point indices of the route ``parent``'s partial route followed by ``last``."""
    depth = 0
    walker = parent
    while walker >= 0:
        depth += 1
        walker = nodes[walker].parent
    route = np.empty(depth + 1, np.int64)
    route[depth] = last
    walker = parent
    position = depth - 1
    while walker >= 0:
        route[position] = nodes[walker].node
        position -= 1
        walker = nodes[walker].parent
    return route


@numba.njit(nogil=True, no_cpython_wrapper=True)
def _rest(f, bound, turns, q, hx, hy, hz, residual, corrections_left, enough):
    """The key's bound of a partial route at q: the larger of the straight and turn cost-to-go
    (the straight one alone when it reaches ``enough``, where the route is cut anyway)."""
    rest = bound_lookup(bound.pointer, bound.length, bound.slack, bound.count, q, residual, corrections_left,
                        bound.use_count, bound.slack_tolerance)
    if turns.use and rest < enough:
        turning = f.radius > 0.0 and (q != f.a or f.has_heading0)
        rest = max(rest, turn_lookup(turns, f.coords, f.lim[5], f.radius, f.approximate, q, hx, hy, hz, turning,
                                     residual, bound.slack_tolerance))
    return rest


@numba.njit(nogil=True)
def branch_and_bound(f, bound, turns, robust, max_corrections, upper_bound, max_nodes):
    """The numba kernel ``branch_and_bound`` replaced: see the src module's docstring."""
    n = f.coords.shape[0]
    delta = f.lim[5]
    margin = f.lim[6]  # the tracking margin, read once: the loops write arrays it might alias
    nodes = root_label(f.a, f.heading0)
    stamp = np.full(n, -1, np.int64)
    heap_keys = np.empty(1024)
    heap_values = np.empty(1024, np.int64)
    created = np.int64(1)
    root_bound = _rest(f, bound, turns, f.a, f.heading0[0], f.heading0[1], f.heading0[2], 0.0, max_corrections,
                       math.inf)
    heap_keys, heap_values, heap_size = heap_push(heap_keys, heap_values, np.int64(0), root_bound, np.int64(0))
    ub = upper_bound
    best_parent = np.int64(-1)
    best_point = np.int64(-1)
    expanded = np.int64(0)
    status = STATUS_DONE
    lower = math.inf
    while heap_size > 0:
        key, nd, heap_size = heap_pop(heap_keys, heap_values, heap_size)
        # Stop test.
        if key >= ub:
            break
        if expanded >= max_nodes:
            status = STATUS_LIMIT
            lower = key
            break
        expanded += 1
        # Marking.
        _mark(nodes, nd, stamp, expanded)
        # Extension.
        p = nodes[nd].node
        turning = f.radius > 0.0 and (p != f.a or f.has_heading0)
        for edge in range(f.indptr[p], f.indptr[p + 1]):
            q = f.indices[edge]
            if stamp[q] == expanded:
                continue
            current = nodes[nd]
            leg, ax, ay, az = fly(f.coords, p, q, f.chords[edge], current.hx, current.hy, current.hz, turning,
                                  f.radius, f.approximate)
            if not leg < math.inf:
                continue
            new_v = current.vertical + (leg + margin) * delta
            new_h = current.horizontal + (leg + margin) * delta
            kind = f.kinds[q]
            if not arrival_ok(kind, new_v, new_h, f.lim):
                continue
            new_l = current.length + leg
            if kind == KIND_B:
                if new_l < ub:
                    ub = new_l
                    best_parent = nd
                    best_point = q
                continue
            new_k = current.corrections + 1
            if new_k > max_corrections:
                continue
            if kind == KIND_V:
                new_v = min(new_v, f.fail_residual) if (robust and f.unreliable[q]) else 0.0
                residual = new_h
            else:
                new_h = min(new_h, f.fail_residual) if (robust and f.unreliable[q]) else 0.0
                residual = new_v
            rest = _rest(f, bound, turns, q, ax, ay, az, residual, max_corrections - new_k, ub - new_l)
            if not rest < math.inf:
                continue
            estimate = new_l + rest * (1.0 - 1e-12) - 1e-9
            if estimate >= ub:
                continue
            nodes = append_label(nodes, created, nd, q, new_l, new_v, new_h, new_k, np.int64(0), ax, ay, az)
            heap_keys, heap_values, heap_size = heap_push(heap_keys, heap_values, heap_size, estimate, created)
            created += 1
    if status == STATUS_DONE:
        lower = ub  # every partial route left has a key at least the incumbent's length
    route = _route(nodes, best_parent, best_point) if best_point >= 0 else np.empty(0, np.int64)
    return route, ub, lower, expanded, created, status

"""Numba kernels of the exact solvers: a binary heap, growable arrays, forward label setting,
backward label setting (the cost-to-go bound) and best-first branch and bound over partial
routes. Python-level orchestration, checks and documentation live in :mod:`.exact`.

Conventions shared by every kernel (and by :mod:`uavplan.route`):

- ``lim`` is ``[alpha1, alpha2, beta1, beta2, theta, delta]``; errors are in error units and a
  leg of ``d`` metres adds ``d * delta`` to both errors.
- Kind codes: 0 A, 1 V, 2 H, 3 B.
- The first leg from A is straight unless an initial heading is given (``has_heading0``).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..flight import turn_leg

KIND_A, KIND_V, KIND_H, KIND_B = 0, 1, 2, 3

# Status codes returned by the kernels.
STATUS_DONE = 0
STATUS_LIMIT = 1


# -- small containers --------------------------------------------------------------------------

@numba.njit(cache=True, nogil=True)
def grow_float(array, size):
    out = np.empty(max(size, 2 * array.shape[0], 16), dtype=array.dtype)
    out[: array.shape[0]] = array
    return out


@numba.njit(cache=True, nogil=True)
def grow_int(array, size):
    out = np.empty(max(size, 2 * array.shape[0], 16), dtype=array.dtype)
    out[: array.shape[0]] = array
    return out


@numba.njit(cache=True, nogil=True)
def heap_push(keys, values, size, key, value):
    """Push ``(key, value)``; returns the (possibly reallocated) arrays and the new size."""
    if size == keys.shape[0]:
        keys = grow_float(keys, size + 1)
        values = grow_int(values, size + 1)
    position = size
    while position > 0:
        parent = (position - 1) >> 1
        if keys[parent] <= key:
            break
        keys[position] = keys[parent]
        values[position] = values[parent]
        position = parent
    keys[position] = key
    values[position] = value
    return keys, values, size + 1


@numba.njit(cache=True, nogil=True)
def heap_pop(keys, values, size):
    """Pop the smallest key; returns ``(key, value, new_size)``."""
    top_key = keys[0]
    top_value = values[0]
    size -= 1
    if size > 0:
        key = keys[size]
        value = values[size]
        position = 0
        while True:
            child = 2 * position + 1
            if child >= size:
                break
            if child + 1 < size and keys[child + 1] < keys[child]:
                child += 1
            if keys[child] >= key:
                break
            keys[position] = keys[child]
            values[position] = values[child]
            position = child
        keys[position] = key
        values[position] = value
    return top_key, top_value, size


@numba.njit(cache=True, nogil=True)
def arrival_ok(kind, vertical, horizontal, lim):
    """The check on arrival at a point of ``kind`` (``<=`` at corrections, ``<`` at B)."""
    if kind == KIND_V:
        return vertical <= lim[0] and horizontal <= lim[1]
    if kind == KIND_H:
        return vertical <= lim[2] and horizontal <= lim[3]
    if kind == KIND_B:
        return vertical < lim[4] and horizontal < lim[4]
    return True


@numba.njit(cache=True, nogil=True)
def fly(coords, p, q, chord, hx, hy, hz, turning, radius, approximate):
    """Length and arrival heading of the leg p -> q; ``turning`` False flies the chord."""
    if not turning:
        if chord > 0.0:
            return (
                chord,
                (coords[q, 0] - coords[p, 0]) / chord,
                (coords[q, 1] - coords[p, 1]) / chord,
                (coords[q, 2] - coords[p, 2]) / chord,
            )
        return chord, hx, hy, hz
    length, _, ax, ay, az, _, _, _ = turn_leg(
        hx, hy, hz, coords[p, 0], coords[p, 1], coords[p, 2], coords[q, 0], coords[q, 1], coords[q, 2],
        radius, approximate,
    )
    return length, ax, ay, az


# -- per-node sets of permanent labels (an arena of segments) ----------------------------------

@numba.njit(cache=True, nogil=True)
def arena_reserve(arena, top, start, size, capacity, node):
    """Make room for one more entry in ``node``'s segment; returns ``(arena, top)``."""
    if size[node] < capacity[node]:
        return arena, top
    new_capacity = max(4, 2 * capacity[node])
    if top + new_capacity > arena.shape[0]:
        arena = grow_int(arena, top + new_capacity)
    for offset in range(size[node]):
        arena[top + offset] = arena[start[node] + offset]
    start[node] = top
    capacity[node] = new_capacity
    return arena, top + new_capacity


@numba.njit(cache=True, nogil=True)
def staircase_dominated(arena, start, size, node, vertical, horizontal, label_v, label_h):
    """True if a permanent label at ``node`` has both errors at most these (O(log k)).

    The segment is a staircase: vertical strictly increasing, horizontal strictly decreasing.
    """
    lo = start[node]
    hi = lo + size[node]
    # bisect_right on vertical: the predecessor has the least horizontal error among the
    # labels whose vertical error is at most ``vertical``.
    while lo < hi:
        middle = (lo + hi) >> 1
        if label_v[arena[middle]] <= vertical:
            lo = middle + 1
        else:
            hi = middle
    if lo > start[node] and label_h[arena[lo - 1]] <= horizontal:
        return True
    return False


@numba.njit(cache=True, nogil=True)
def staircase_insert(arena, top, start, size, capacity, node, label, label_v, label_h):
    """Insert a non-dominated label, dropping the entries it dominates; returns ``(arena, top)``."""
    vertical = label_v[label]
    horizontal = label_h[label]
    first = start[node]
    count = size[node]
    lo = 0
    hi = count
    while lo < hi:  # bisect_left on vertical
        middle = (lo + hi) >> 1
        if label_v[arena[first + middle]] < vertical:
            lo = middle + 1
        else:
            hi = middle
    # Entries from lo on have vertical >= the new one; those with horizontal >= it are dominated
    # and, the staircase being monotone, form one run.
    end = lo
    while end < count and label_h[arena[first + end]] >= horizontal:
        end += 1
    removed = end - lo
    if removed >= 1:
        arena[first + lo] = label
        shift = removed - 1
        if shift > 0:
            for k in range(end, count):
                arena[first + k - shift] = arena[first + k]
            size[node] = count - shift
        return arena, top
    arena, top = arena_reserve(arena, top, start, size, capacity, node)
    first = start[node]  # the segment may have moved
    for k in range(count, lo, -1):
        arena[first + k] = arena[first + k - 1]
    arena[first + lo] = label
    size[node] = count + 1
    return arena, top


@numba.njit(cache=True, nogil=True)
def scan_dominated(arena, start, size, node, length, vertical, horizontal, count, mask,
                   label_l, label_v, label_h, label_k, label_mask):
    """True if a permanent label at ``node`` is no worse in length, both errors, corrections
    and visited critical points (used with the corrections resource or elementarity masks)."""
    for position in range(start[node], start[node] + size[node]):
        other = arena[position]
        if (
            label_l[other] <= length
            and label_v[other] <= vertical
            and label_h[other] <= horizontal
            and label_k[other] <= count
            and (label_mask[other] & ~mask) == 0
        ):
            return True
    return False


# -- forward label setting -----------------------------------------------------------------------

@numba.njit(cache=True, nogil=True)
def forward_search(
    coords, kinds, unreliable, lim, indptr, indices, chords, a, b,
    radius, approximate, heading0, has_heading0,
    track_count, robust, fail_residual, critical_bit, use_masks,
    upper_bound, max_labels,
):
    """A*-ordered label setting from A to B over (length, vertical, horizontal[, corrections]).

    Labels are popped in nondecreasing ``length + |p - B|`` (a consistent bound), so every
    permanent label at a point is no longer than any later one there and dominance reduces to
    the errors (and corrections): a staircase query in O(log k), or a scan when corrections or
    elementarity masks are resources. Without ``track_count`` the first label popped at B is
    the shortest route; with it, labels popped at B with fewer corrections than every earlier
    one form the (corrections, length) Pareto front, in increasing length.

    With ``radius > 0`` labels carry their heading and legs are flown turn-aware; dominance then
    ignores the heading, so the result is a good route, not a proof (see branch_and_bound).

    Returns
    -------
    label_node, label_parent, label_l, label_k : arrays of the created labels
    front : int64 array of labels at B (one for the length objective)
    created, expanded, status
    """
    n = coords.shape[0]
    capacity = 1024
    label_node = np.empty(capacity, np.int32)
    label_parent = np.empty(capacity, np.int64)
    label_l = np.empty(capacity)
    label_v = np.empty(capacity)
    label_h = np.empty(capacity)
    label_k = np.empty(capacity, np.int32)
    label_mask = np.empty(capacity, np.int64)
    label_hx = np.empty(capacity)
    label_hy = np.empty(capacity)
    label_hz = np.empty(capacity)
    to_b = np.empty(n)
    for i in range(n):
        dx = coords[b, 0] - coords[i, 0]
        dy = coords[b, 1] - coords[i, 1]
        dz = coords[b, 2] - coords[i, 2]
        to_b[i] = math.sqrt(dx * dx + dy * dy + dz * dz)
    use_scan = track_count or use_masks
    arena = np.empty(4 * n + 64, np.int64)
    top = 0
    segment_start = np.zeros(n, np.int64)
    segment_size = np.zeros(n, np.int64)
    segment_capacity = np.zeros(n, np.int64)
    heap_keys = np.empty(1024)
    heap_values = np.empty(1024, np.int64)
    heap_size = 0
    # Best length found at B with at most k corrections (prefix minimum), for pruning.
    best_at_b = np.full(n + 2, math.inf)
    front = np.empty(16, np.int64)
    front_size = 0
    fewest = n + 2
    best_b_label = -1
    delta = lim[5]
    ub = upper_bound
    turning = radius > 0.0

    label_node[0] = a
    label_parent[0] = -1
    label_l[0] = 0.0
    label_v[0] = 0.0
    label_h[0] = 0.0
    label_k[0] = 0
    label_mask[0] = 0
    if has_heading0:
        label_hx[0] = heading0[0]
        label_hy[0] = heading0[1]
        label_hz[0] = heading0[2]
    else:
        label_hx[0] = 0.0
        label_hy[0] = 0.0
        label_hz[0] = 0.0
    created = 1
    expanded = 0
    status = 0
    heap_keys, heap_values, heap_size = heap_push(heap_keys, heap_values, heap_size, to_b[a], 0)
    while heap_size > 0:
        key, label, heap_size = heap_pop(heap_keys, heap_values, heap_size)
        node = label_node[label]
        if node == b:
            if track_count:
                if label_k[label] < fewest:
                    fewest = label_k[label]
                    if front_size == front.shape[0]:
                        front = grow_int(front, front_size + 1)
                    front[front_size] = label
                    front_size += 1
                continue
            front[0] = label
            front_size = 1
            break
        if not track_count and key >= ub:
            break
        length = label_l[label]
        vertical = label_v[label]
        horizontal = label_h[label]
        count = label_k[label]
        mask = label_mask[label]
        if track_count and count >= fewest:
            continue
        if node != a:
            if use_scan:
                if scan_dominated(arena, segment_start, segment_size, node, length, vertical, horizontal, count,
                                  mask, label_l, label_v, label_h, label_k, label_mask):
                    continue
                arena, top = arena_reserve(arena, top, segment_start, segment_size, segment_capacity, node)
                arena[segment_start[node] + segment_size[node]] = label
                segment_size[node] += 1
            else:
                if staircase_dominated(arena, segment_start, segment_size, node, vertical, horizontal,
                                       label_v, label_h):
                    continue
                arena, top = staircase_insert(arena, top, segment_start, segment_size, segment_capacity,
                                              node, label, label_v, label_h)
        expanded += 1
        leg_turns = turning and (node != a or has_heading0)
        hx = label_hx[label]
        hy = label_hy[label]
        hz = label_hz[label]
        for edge in range(indptr[node], indptr[node + 1]):
            j = indices[edge]
            bit = critical_bit[j]
            if use_masks and bit >= 0 and (mask >> bit) & 1:
                continue
            leg, ax, ay, az = fly(coords, node, j, chords[edge], hx, hy, hz, leg_turns, radius, approximate)
            if not leg < math.inf:
                continue
            new_v = vertical + leg * delta
            new_h = horizontal + leg * delta
            kind = kinds[j]
            if not arrival_ok(kind, new_v, new_h, lim):
                continue
            new_l = length + leg
            new_k = count
            if kind == KIND_V:
                new_v = min(new_v, fail_residual) if (robust and unreliable[j]) else 0.0
                new_k += 1
            elif kind == KIND_H:
                new_h = min(new_h, fail_residual) if (robust and unreliable[j]) else 0.0
                new_k += 1
            estimate = new_l + to_b[j]
            if track_count:
                if new_k > n:
                    continue
                if best_at_b[new_k] <= estimate:
                    continue
            elif estimate >= ub:
                continue
            new_mask = mask
            if use_masks and bit >= 0:
                new_mask = mask | (np.int64(1) << bit)
            if kind != KIND_B:
                if use_scan:
                    if scan_dominated(arena, segment_start, segment_size, j, new_l, new_v, new_h, new_k,
                                      new_mask, label_l, label_v, label_h, label_k, label_mask):
                        continue
                elif staircase_dominated(arena, segment_start, segment_size, j, new_v, new_h, label_v, label_h):
                    continue
            else:
                if track_count:
                    for k in range(new_k, n + 2):
                        if best_at_b[k] > new_l:
                            best_at_b[k] = new_l
                elif new_l < ub:
                    ub = new_l
                    best_b_label = created
            if created == label_node.shape[0]:
                label_node = grow_int(label_node, created + 1)
                label_parent = grow_int(label_parent, created + 1)
                label_l = grow_float(label_l, created + 1)
                label_v = grow_float(label_v, created + 1)
                label_h = grow_float(label_h, created + 1)
                label_k = grow_int(label_k, created + 1)
                label_mask = grow_int(label_mask, created + 1)
                label_hx = grow_float(label_hx, created + 1)
                label_hy = grow_float(label_hy, created + 1)
                label_hz = grow_float(label_hz, created + 1)
            label_node[created] = j
            label_parent[created] = label
            label_l[created] = new_l
            label_v[created] = new_v
            label_h[created] = new_h
            label_k[created] = new_k
            label_mask[created] = new_mask
            label_hx[created] = ax
            label_hy[created] = ay
            label_hz[created] = az
            heap_keys, heap_values, heap_size = heap_push(heap_keys, heap_values, heap_size, estimate, created)
            created += 1
            if created >= max_labels:
                status = STATUS_LIMIT
                break
        if status == STATUS_LIMIT:
            break
    if not track_count and front_size == 0 and best_b_label >= 0 and status == 0:
        # Stopped on a key reaching the best length at B: that label is optimal.
        front[0] = best_b_label
        front_size = 1
    return (
        label_node[:created].copy(),
        label_parent[:created].copy(),
        label_l[:created].copy(),
        label_k[:created].copy(),
        front[:front_size].copy(),
        created,
        expanded,
        status,
    )


# -- backward label setting: the straight cost-to-go bound ---------------------------------------

@numba.njit(cache=True, nogil=True)
def backward_search(coords, kinds, lim, reverse_indptr, reverse_indices, reverse_chords, a, b,
                    track_count, upper_bound, max_labels, slack_tolerance):
    """Label setting from B backwards over straight legs, relaxed (points may repeat).

    A label at point p is ``(L, S, k)``: after the correction at p, if the error p did not
    correct is at most S, a suffix of L metres with k corrections reaches B feasibly. The
    arrival set of every suffix is a rectangle, so one slack per label is exact: a V point m
    with suffix slack S accepts arrival errors ``v <= alpha1, h <= min(alpha2, S)``; a
    predecessor V point at distance d then needs ``d delta <= alpha1`` and leaves slack
    ``min(alpha2, S) - d delta``. Labels are popped by L, so dominance is "a permanent label
    with slack at least S" (with corrections: also at most k).

    Checks are made lenient by ``slack_tolerance`` (error units) so that floating rounding
    can only lower the bound, never raise it above a true cost.

    Returns
    -------
    node, length, slack, count : arrays of the permanent labels, in pop order
    """
    n = coords.shape[0]
    delta = lim[5]
    capacity = 1024
    label_node = np.empty(capacity, np.int32)
    label_l = np.empty(capacity)
    label_s = np.empty(capacity)
    label_k = np.empty(capacity, np.int32)
    permanent = np.empty(capacity, np.int64)
    permanent_size = 0
    from_a = np.empty(n)
    for i in range(n):
        dx = coords[a, 0] - coords[i, 0]
        dy = coords[a, 1] - coords[i, 1]
        dz = coords[a, 2] - coords[i, 2]
        from_a[i] = math.sqrt(dx * dx + dy * dy + dz * dz)
    best_slack = np.full(n, -math.inf)
    arena = np.empty(4 * n + 64, np.int64)
    top = 0
    segment_start = np.zeros(n, np.int64)
    segment_size = np.zeros(n, np.int64)
    segment_capacity = np.zeros(n, np.int64)
    heap_keys = np.empty(1024)
    heap_values = np.empty(1024, np.int64)
    heap_size = 0
    label_node[0] = b
    label_l[0] = 0.0
    label_s[0] = lim[4]
    label_k[0] = 0
    created = 1
    heap_keys, heap_values, heap_size = heap_push(heap_keys, heap_values, heap_size, 0.0, 0)
    status = 0
    while heap_size > 0:
        key, label, heap_size = heap_pop(heap_keys, heap_values, heap_size)
        m = label_node[label]
        slack = label_s[label]
        count = label_k[label]
        if track_count:
            dominated = False
            for position in range(segment_start[m], segment_start[m] + segment_size[m]):
                other = arena[position]
                if label_s[other] >= slack and label_k[other] <= count:
                    dominated = True
                    break
            if dominated:
                continue
            arena, top = arena_reserve(arena, top, segment_start, segment_size, segment_capacity, m)
            arena[segment_start[m] + segment_size[m]] = label
            segment_size[m] += 1
        else:
            if best_slack[m] >= slack:
                continue
            best_slack[m] = slack
        if permanent_size == permanent.shape[0]:
            permanent = grow_int(permanent, permanent_size + 1)
        permanent[permanent_size] = label
        permanent_size += 1
        if m == a:
            continue
        # Arrival caps at m.
        kind_m = kinds[m]
        if kind_m == KIND_V:
            cap_v = lim[0]
            cap_h = min(lim[1], slack)
        elif kind_m == KIND_H:
            cap_v = min(lim[2], slack)
            cap_h = lim[3]
        else:
            cap_v = lim[4]
            cap_h = lim[4]
        cap_v += slack_tolerance
        cap_h += slack_tolerance
        length = label_l[label]
        correction = 1 if (kind_m == KIND_V or kind_m == KIND_H) else 0
        for edge in range(reverse_indptr[m], reverse_indptr[m + 1]):
            p = reverse_indices[edge]
            d = reverse_chords[edge]
            step = d * delta
            kind_p = kinds[p]
            if kind_p == KIND_V:
                if step > cap_v:
                    continue
                new_s = cap_h - step
            elif kind_p == KIND_H:
                if step > cap_h:
                    continue
                new_s = cap_v - step
            elif kind_p == KIND_A:
                if step > cap_v or step > cap_h:
                    continue
                new_s = 0.0
            else:
                continue
            if new_s < 0.0:
                continue
            new_l = length + d
            if new_l + from_a[p] >= upper_bound:
                continue
            new_k = count + correction
            if new_k > n:
                continue  # more corrections than points: a relaxation cycle; keeps the search finite
            if not track_count and best_slack[p] >= new_s:
                continue
            if created == label_node.shape[0]:
                label_node = grow_int(label_node, created + 1)
                label_l = grow_float(label_l, created + 1)
                label_s = grow_float(label_s, created + 1)
                label_k = grow_int(label_k, created + 1)
            label_node[created] = p
            label_l[created] = new_l
            label_s[created] = new_s
            label_k[created] = new_k
            heap_keys, heap_values, heap_size = heap_push(heap_keys, heap_values, heap_size, new_l, created)
            created += 1
            if created >= max_labels:
                status = STATUS_LIMIT
                break
        if status == STATUS_LIMIT:
            break
    chosen = permanent[:permanent_size]
    return label_node[chosen], label_l[chosen], label_s[chosen], label_k[chosen], created, status


@numba.njit(cache=True, nogil=True)
def bound_lookup(bound_ptr, bound_l, bound_s, bound_k, point, residual, corrections_left, use_count,
                 slack_tolerance):
    """Shortest straight suffix from ``point`` whose slack admits ``residual`` (and uses at most
    ``corrections_left`` corrections); ``inf`` if none. Labels of a point are sorted by length;
    without corrections their slacks increase too, so a binary search finds the answer."""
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


# -- best-first branch and bound over partial routes (turn-aware proof) ------------------------

@numba.njit(cache=True, nogil=True)
def branch_and_bound(
    coords, kinds, unreliable, lim, indptr, indices, chords, a, b,
    radius, approximate, heading0, has_heading0, robust, fail_residual,
    bound_ptr, bound_l, bound_s, bound_k, use_count, max_corrections,
    upper_bound, max_nodes, slack_tolerance,
):
    """Best-first branch and bound over elementary partial routes in the flight model given by
    ``radius`` (0: straight).

    A partial route ending at p with length L and errors (v, h) gets the key
    ``L + bound(p, residual)``, the straight-model shortest suffix from p that admits its
    uncorrected error (backward_search). Straight suffixes are no longer than turn-aware ones
    and lower errors never hurt, so the key never exceeds the length of any completion: when
    the smallest key reaches the incumbent's length, the incumbent is optimal. Points may not
    repeat (checked against the partial route); no dominance between partial routes is used,
    so nothing here depends on headings being comparable.

    Returns
    -------
    route : int64 array of point indices of the best route found (empty if none)
    best_length : float
    lower_bound : float
        Smallest key left when the search stopped (``>= best_length`` when proven).
    expanded, created, status
    """
    n = coords.shape[0]
    delta = lim[5]
    capacity = 1024
    node_point = np.empty(capacity, np.int32)
    node_parent = np.empty(capacity, np.int64)
    node_l = np.empty(capacity)
    node_v = np.empty(capacity)
    node_h = np.empty(capacity)
    node_k = np.empty(capacity, np.int32)
    node_hx = np.empty(capacity)
    node_hy = np.empty(capacity)
    node_hz = np.empty(capacity)
    stamp = np.full(n, -1, np.int64)
    heap_keys = np.empty(1024)
    heap_values = np.empty(1024, np.int64)
    heap_size = 0
    turning = radius > 0.0
    node_point[0] = a
    node_parent[0] = -1
    node_l[0] = 0.0
    node_v[0] = 0.0
    node_h[0] = 0.0
    node_k[0] = 0
    node_hx[0] = heading0[0] if has_heading0 else 0.0
    node_hy[0] = heading0[1] if has_heading0 else 0.0
    node_hz[0] = heading0[2] if has_heading0 else 0.0
    created = 1
    root_bound = bound_lookup(bound_ptr, bound_l, bound_s, bound_k, a, 0.0, max_corrections, use_count,
                              slack_tolerance)
    heap_keys, heap_values, heap_size = heap_push(heap_keys, heap_values, heap_size, root_bound, 0)
    ub = upper_bound
    best_parent = -1
    best_point = -1
    expanded = 0
    status = 0
    lower = math.inf
    while heap_size > 0:
        key, nd, heap_size = heap_pop(heap_keys, heap_values, heap_size)
        if key >= ub:
            break
        if expanded >= max_nodes:
            status = STATUS_LIMIT
            lower = key
            break
        expanded += 1
        p = node_point[nd]
        # Mark the points of this partial route, so each child checks elementarity in O(1).
        walker = nd
        while walker >= 0:
            stamp[node_point[walker]] = expanded
            walker = node_parent[walker]
        length = node_l[nd]
        vertical = node_v[nd]
        horizontal = node_h[nd]
        count = node_k[nd]
        leg_turns = turning and (p != a or has_heading0)
        hx = node_hx[nd]
        hy = node_hy[nd]
        hz = node_hz[nd]
        for edge in range(indptr[p], indptr[p + 1]):
            q = indices[edge]
            if stamp[q] == expanded:
                continue
            leg, ax, ay, az = fly(coords, p, q, chords[edge], hx, hy, hz, leg_turns, radius, approximate)
            if not leg < math.inf:
                continue
            new_v = vertical + leg * delta
            new_h = horizontal + leg * delta
            kind = kinds[q]
            if not arrival_ok(kind, new_v, new_h, lim):
                continue
            new_l = length + leg
            if kind == KIND_B:
                if new_l < ub:
                    ub = new_l
                    best_parent = nd
                    best_point = q
                continue
            new_k = count + 1
            if new_k > max_corrections:
                continue
            if kind == KIND_V:
                new_v = min(new_v, fail_residual) if (robust and unreliable[q]) else 0.0
                residual = new_h
            else:
                new_h = min(new_h, fail_residual) if (robust and unreliable[q]) else 0.0
                residual = new_v
            rest = bound_lookup(bound_ptr, bound_l, bound_s, bound_k, q, residual, max_corrections - new_k,
                                use_count, slack_tolerance)
            if not rest < math.inf:
                continue
            estimate = new_l + rest * (1.0 - 1e-12) - 1e-9
            if estimate >= ub:
                continue
            if created == node_point.shape[0]:
                node_point = grow_int(node_point, created + 1)
                node_parent = grow_int(node_parent, created + 1)
                node_l = grow_float(node_l, created + 1)
                node_v = grow_float(node_v, created + 1)
                node_h = grow_float(node_h, created + 1)
                node_k = grow_int(node_k, created + 1)
                node_hx = grow_float(node_hx, created + 1)
                node_hy = grow_float(node_hy, created + 1)
                node_hz = grow_float(node_hz, created + 1)
            node_point[created] = q
            node_parent[created] = nd
            node_l[created] = new_l
            node_v[created] = new_v
            node_h[created] = new_h
            node_k[created] = new_k
            node_hx[created] = ax
            node_hy[created] = ay
            node_hz[created] = az
            heap_keys, heap_values, heap_size = heap_push(heap_keys, heap_values, heap_size, estimate, created)
            created += 1
    if status == 0:
        lower = ub  # every partial route left has a key at least the incumbent's length
    depth = 0
    if best_point >= 0:
        walker = best_parent
        while walker >= 0:
            depth += 1
            walker = node_parent[walker]
        route = np.empty(depth + 1, np.int64)
        route[depth] = best_point
        walker = best_parent
        position = depth - 1
        while walker >= 0:
            route[position] = node_point[walker]
            position -= 1
            walker = node_parent[walker]
    else:
        route = np.empty(0, np.int64)
    return route, ub, lower, expanded, created, status

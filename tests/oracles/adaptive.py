"""The numba kernel as it was in src before the compiled core: the oracle the compiled one must
agree with to the bit (tests/core)."""

from __future__ import annotations

import numba
import numpy as np

from uavplan.instance import KIND_B, KIND_H, KIND_V
from oracles.primitives import STATUS_DONE, STATUS_LIMIT, STATUS_UNSETTLED, grow, heap_pop, heap_push
from uavplan.solvers.exact.adaptive_kernel import ADAPTIVE_LABEL, ARRIVAL_END, ARRIVAL_ONE, ARRIVAL_PAIR

__all__ = ["ADAPTIVE_LABEL", "ARRIVAL_END", "ARRIVAL_ONE", "ARRIVAL_PAIR", "arrival_floors",
           "policy_search", "subtree_points"]


@numba.njit(nogil=True)
def arrival_floors(f):
    """The numba kernel ``arrival_floors`` replaced: see the src module's docstring."""
    indptr, indices, chords, kinds, lim, a = f.indptr, f.indices, f.chords, f.kinds, f.lim, f.a
    n = kinds.shape[0]
    delta = lim[5]
    margin = lim[6]  # the tracking margin, read once: the loops write arrays it might alias
    floors = np.full((2, n), np.inf)
    for error in range(2):  # 0: vertical, reset at V points; 1: horizontal, reset at H points
        reset = KIND_V if error == 0 else KIND_H
        best = floors[error]
        passed = np.zeros(n, np.uint8)
        keys = np.empty(64)
        ids = np.empty(64, np.int64)
        best[a] = 0.0
        keys, ids, size = heap_push(keys, ids, 0, 0.0, a)
        while size > 0:
            key, u, size = heap_pop(keys, ids, size)
            passes_zero = u == a or kinds[u] == reset
            if key > best[u] or kinds[u] == KIND_B or (passes_zero and passed[u]):
                continue  # stale, the end, or its 0 already passed on
            passed[u] = 1
            after = 0.0 if passes_zero else best[u]
            for edge in range(indptr[u], indptr[u + 1]):
                w = indices[edge]
                arrival = after + (chords[edge] + margin) * delta
                if kinds[w] == KIND_B:
                    limit = lim[4]
                elif kinds[w] == KIND_V:
                    limit = lim[0] if error == 0 else lim[1]
                else:
                    limit = lim[2] if error == 0 else lim[3]
                if arrival <= limit and arrival < best[w]:
                    best[w] = arrival
                    keys, ids, size = heap_push(keys, ids, size, arrival, w)
    return floors[0], floors[1]


@numba.njit(nogil=True, no_cpython_wrapper=True)
def _caps(kind, lim, sv_success, sh_success, residual, has_failure, sv_failure, sh_failure):
    """Arrival caps at a correction point; ok False if none."""
    if kind == KIND_V:
        if sv_success < 0.0:
            return False, 0.0, 0.0
        cap_v, cap_h = lim[0], min(lim[1], sh_success)
        if has_failure:
            if sv_failure < residual:
                cap_v = min(cap_v, sv_failure)
            cap_h = min(cap_h, sh_failure)
    else:
        if sh_success < 0.0:
            return False, 0.0, 0.0
        cap_v, cap_h = min(lim[2], sv_success), lim[3]
        if has_failure:
            if sh_failure < residual:
                cap_h = min(cap_h, sh_failure)
            cap_v = min(cap_v, sv_failure)
    if cap_v < 0.0 or cap_h < 0.0:
        return False, 0.0, 0.0
    return True, cap_v, cap_h


@numba.njit(nogil=True, no_cpython_wrapper=True)
def _wider(kept, kept_w, kept_p, kept_sv, kept_sh, kept_mask):
    """The per-point rows of kept labels with twice the room."""
    n, width = kept.shape
    wider = np.empty((n, 2 * width), np.int64)
    wider_w, wider_p, wider_sv, wider_sh = (np.empty((n, 2 * width)), np.empty((n, 2 * width)),
                                            np.empty((n, 2 * width)), np.empty((n, 2 * width)))
    wider_mask = np.empty((n, 2 * width), np.int64)
    wider[:, :width], wider_w[:, :width], wider_p[:, :width] = kept, kept_w, kept_p
    wider_sv[:, :width], wider_sh[:, :width], wider_mask[:, :width] = kept_sv, kept_sh, kept_mask
    return wider, wider_w, wider_p, wider_sv, wider_sh, wider_mask


@numba.njit(nogil=True, no_cpython_wrapper=True)
def _orphan(kind, first, second, dead):
    if kind == ARRIVAL_ONE:
        return dead[first] != 0
    if kind == ARRIVAL_PAIR:
        return dead[first] != 0 or (second >= 0 and dead[second] != 0)
    return False


@numba.njit(nogil=True)
def policy_search(f, theta, memory, bit_of, cap_v, cap_h, floor_v, floor_h, give_up, max_labels, max_stages):
    """The numba kernel ``policy_search`` replaced: see the src module's docstring."""
    reverse_indptr, reverse_indices, reverse_chords = f.reverse_indptr, f.reverse_indices, f.reverse_chords
    kinds, unreliable, lim, p_success, residual, a, b = f.kinds, f.unreliable, f.lim, f.p_success, f.fail_residual, f.a, f.b
    n = kinds.shape[0]
    delta = lim[5]
    margin = lim[6]  # the tracking margin, read once: the loops write arrays it might alias
    labels = np.empty(1024, ADAPTIVE_LABEL)
    count = 0
    dead = np.zeros(1024, np.uint8)
    kept_stage = np.zeros(1024, np.int64)  # the stage in which a label was kept
    kept = np.empty((n, 8), np.int64)
    kept_w, kept_p, kept_sv, kept_sh = np.empty((n, 8)), np.empty((n, 8)), np.empty((n, 8)), np.empty((n, 8))
    kept_mask = np.empty((n, 8), np.int64)
    kept_size = np.zeros(n, np.int64)
    keys = np.empty(1024)
    ids = np.empty(1024, np.int64)
    # Stage sources: pairs (and the end at B in stage 0), as label records with node -1.
    sources = np.empty(1, ADAPTIVE_LABEL)
    sources[0].probability, sources[0].weighted, sources[0].sv, sources[0].sh = 1.0, 0.0, theta, theta
    sources[0].mask, sources[0].node, sources[0].kind, sources[0].point = 0, -1, ARRIVAL_END, b
    sources[0].first, sources[0].second = -1, -1
    source_count = 1
    fresh_stage = np.full(n, -1, np.int64)  # the last stage in which a point kept a new label
    fresh_order = np.empty(n, np.int64)
    empty = np.zeros(0, np.int64)
    for stage in range(max_stages):
        size = 0
        for position in range(source_count):
            keys, ids, size = heap_push(keys, ids, size, sources[position].weighted, -1 - position)
        fresh_count = 0
        while size > 0:
            _, label_id, size = heap_pop(keys, ids, size)
            # Phase 1: the label or source popped, and what its subtree does next.
            if label_id < 0:
                source = sources[-1 - label_id]
                if _orphan(source.kind, source.first, source.second, dead):
                    continue
                node = source.point
                probability, weighted, box_v, box_h, mask = (source.probability, source.weighted, source.sv,
                                                              source.sh, source.mask)
                kind, first, second = source.kind, source.first, source.second
            else:
                label = labels[label_id]
                if _orphan(label.kind, label.first, label.second, dead):
                    continue
                # Phase 2: settling.
                node = label.node
                probability, weighted, sv, sh, mask = label.probability, label.weighted, label.sv, label.sh, label.mask
                tolerance = weighted + 1e-12 * weighted
                probability_floor = probability - 1e-12 * probability  # equal to 1e-12, as lengths
                dominated = False
                beaten = 0
                # The kept labels' fields sit in per-point rows beside their numbers: the scan
                # reads them in order instead of jumping through the label store.
                for position in range(kept_size[node]):
                    if kept_w[node, position] <= tolerance:
                        if (kept_p[node, position] >= probability_floor and kept_sv[node, position] >= sv
                                and kept_sh[node, position] >= sh and (kept_mask[node, position] & ~mask) == 0):
                            dominated = True
                            break
                    if (weighted <= kept_w[node, position]
                            and probability >= kept_p[node, position] - 1e-12 * kept_p[node, position]
                            and sv >= kept_sv[node, position] and sh >= kept_sh[node, position]
                            and (mask & ~kept_mask[node, position]) == 0):
                        beaten += 1
                if dominated:
                    continue
                if beaten:
                    write = 0
                    for position in range(kept_size[node]):
                        if (weighted <= kept_w[node, position]
                                and probability >= kept_p[node, position] - 1e-12 * kept_p[node, position]
                                and sv >= kept_sv[node, position] and sh >= kept_sh[node, position]
                                and (mask & ~kept_mask[node, position]) == 0):
                            dead[kept[node, position]] = 1
                        else:
                            kept[node, write] = kept[node, position]
                            kept_w[node, write], kept_p[node, write] = kept_w[node, position], kept_p[node, position]
                            kept_sv[node, write], kept_sh[node, write] = kept_sv[node, position], kept_sh[node, position]
                            kept_mask[node, write] = kept_mask[node, position]
                            write += 1
                    kept_size[node] = write
                if kept_size[node] == kept.shape[1]:
                    kept, kept_w, kept_p, kept_sv, kept_sh, kept_mask = _wider(kept, kept_w, kept_p, kept_sv, kept_sh,
                                                                               kept_mask)
                position = kept_size[node]
                kept[node, position] = label_id
                kept_w[node, position], kept_p[node, position] = weighted, probability
                kept_sv[node, position], kept_sh[node, position], kept_mask[node, position] = sv, sh, mask
                kept_size[node] += 1
                kept_stage[label_id] = stage
                if count > max_labels:
                    return STATUS_LIMIT, labels, count, empty, np.zeros(0, np.uint8)
                if node == a:
                    continue
                if unreliable[node]:
                    if fresh_stage[node] != stage:
                        fresh_stage[node] = stage
                        fresh_order[fresh_count] = node
                        fresh_count += 1
                    continue  # paired at the stage's end
                own = bit_of[node]
                if own >= 0 and (mask >> own) & 1:
                    continue
                ok, box_v, box_h = _caps(kinds[node], lim, sv, sh, 0.0, False, 0.0, 0.0)
                if not ok:
                    continue
                if own >= 0:
                    mask |= np.int64(1) << own
                kind, first, second = ARRIVAL_ONE, label_id, -1
            # Phase 3: extension to every predecessor q of node.
            for edge in range(reverse_indptr[node], reverse_indptr[node + 1]):
                q = reverse_indices[edge]
                if q == b:
                    continue
                bit = bit_of[q]
                if bit >= 0 and (mask >> bit) & 1:
                    continue
                d = reverse_chords[edge]
                step = (d + margin) * delta
                slack_v, slack_h = box_v - step, box_h - step
                if slack_v < 0.0 or slack_h < 0.0:
                    continue
                box_q_v, box_q_h = min(slack_v, cap_v[q]), min(slack_h, cap_h[q])
                if box_q_v < floor_v[q] or box_q_h < floor_h[q]:
                    continue  # no flight leaves q inside the box
                if count == labels.shape[0]:
                    labels = grow(labels, count + 1)
                    dead = grow(dead, count + 1)
                    kept_stage = grow(kept_stage, count + 1)
                new = labels[count]
                new.probability = probability
                new.weighted = weighted + d * probability
                new.sv, new.sh = box_q_v, box_q_h
                new.mask = mask & memory[q]
                new.node = q
                new.kind, new.point, new.first, new.second = kind, node, first, second
                dead[count] = 0
                keys, ids, size = heap_push(keys, ids, size, new.weighted, count)
                count += 1
        # Phase 4: pairing at the unreliable points that kept a new label.
        source_count = 0
        for order in range(fresh_count):
            p = fresh_order[order]
            fresh = 0
            for position in range(kept_size[p]):
                if kept_stage[kept[p, position]] == stage:
                    fresh += 1
            if fresh == 0:
                continue
            room = max_labels - count - source_count
            status, sources, source_count = _pairs(labels, kept[p, :kept_size[p]], kept_stage, stage, p, kinds[p],
                                                   bit_of[p], lim, p_success, residual, give_up, sources,
                                                   source_count, room)
            if status != STATUS_DONE:
                return status, labels, count, empty, np.zeros(0, np.uint8)
        if source_count == 0:
            return STATUS_DONE, labels, count, kept[a, :kept_size[a]].copy(), _kept_flags(kept, kept_size, count)
    return STATUS_UNSETTLED, labels, count, kept[a, :kept_size[a]].copy(), _kept_flags(kept, kept_size, count)


@numba.njit(nogil=True, no_cpython_wrapper=True)
def _kept_flags(kept, kept_size, count):
    """1 for every label kept at the end (at any point), 0 for the labels dropped or skipped."""
    flags = np.zeros(count, np.uint8)
    for node in range(kept.shape[0]):
        for position in range(kept_size[node]):
            flags[kept[node, position]] = 1
    return flags


@numba.njit(nogil=True, no_cpython_wrapper=True)
def _pairs(labels, kept_p, kept_stage, stage, p, kind, own, lim, p_success, residual, give_up, sources, source_count,
           room):
    """Phase 4 at unreliable p: the pairs with a new label in either role, appended to
    ``sources``; more than ``room`` of them is the label limit (the pairs are labels waiting to be extended)."""
    start = source_count
    carried_h = kind == KIND_V  # the error p does not correct: h at a V point, v at an H point
    count_p = kept_p.shape[0]
    weights = np.empty(count_p)
    for position in range(count_p):
        weights[position] = labels[kept_p[position]].weighted
    order = np.argsort(weights, kind="mergesort")
    # Success children that add no carried slack, probability or smaller mask over a cheaper one.
    successes = np.empty(count_p, np.int64)
    stair_p = np.empty(count_p)
    stair_slack = np.empty(count_p)
    stair_mask = np.empty(count_p, np.int64)
    stairs = 0
    for rank in range(count_p):
        success_id = kept_p[order[rank]]
        success = labels[success_id]
        slack = success.sh if carried_h else success.sv
        covered = False
        for k in range(stairs):
            if stair_p[k] >= success.probability and stair_slack[k] >= slack and (stair_mask[k] & ~success.mask) == 0:
                covered = True
                break
        if not covered:
            stair_p[stairs], stair_slack[stairs], stair_mask[stairs] = success.probability, slack, success.mask
            successes[stairs] = success_id
            stairs += 1
    accepted_p = np.empty(stairs)
    accepted_slack = np.empty(stairs)
    accepted_mask = np.empty(stairs, np.int64)
    for failure_position in range(count_p + (1 if give_up else 0)):
        # The failure child, or (last, where allowed) giving up: probability 0, no length.
        has_failure = failure_position < count_p
        failure_id = kept_p[failure_position] if has_failure else -1
        if has_failure:
            failure = labels[failure_id]
            limit = failure.sh if carried_h else failure.sv
            failure_p, failure_w, failure_sv, failure_sh, failure_mask = (failure.probability, failure.weighted,
                                                                          failure.sv, failure.sh, failure.mask)
            failure_new = kept_stage[failure_id] == stage
        else:
            limit = np.inf
            failure_p, failure_w, failure_sv, failure_sh, failure_mask = 0.0, 0.0, 0.0, 0.0, np.int64(0)
            failure_new = False
        accepted = 0
        for k in range(stairs):
            success_id = successes[k]
            success = labels[success_id]
            slack = min(success.sh if carried_h else success.sv, limit)
            mask = success.mask | failure_mask
            skip = False
            for j in range(accepted):
                if accepted_p[j] >= success.probability and accepted_slack[j] >= slack and (accepted_mask[j] & ~mask) == 0:
                    skip = True
                    break
            if skip:
                continue
            # The pair itself.
            if own >= 0 and (mask >> own) & 1:
                continue
            ok, cap_v, cap_h = _caps(kind, lim, success.sv, success.sh, residual, has_failure, failure_sv, failure_sh)
            if not ok:
                continue
            accepted_p[accepted], accepted_slack[accepted], accepted_mask[accepted] = success.probability, slack, mask
            accepted += 1
            if failure_new or kept_stage[success_id] == stage:
                if source_count == sources.shape[0]:
                    sources = grow(sources, source_count + 1)
                source = sources[source_count]
                if has_failure:
                    source.probability = p_success * success.probability + (1.0 - p_success) * failure_p
                    source.weighted = p_success * success.weighted + (1.0 - p_success) * failure_w
                else:
                    source.probability = p_success * success.probability
                    source.weighted = p_success * success.weighted
                source.sv, source.sh = cap_v, cap_h
                source.mask = mask | (np.int64(1) << own) if own >= 0 else mask
                source.node, source.kind, source.point = -1, ARRIVAL_PAIR, p
                source.first, source.second = success_id, failure_id
                source_count += 1
                if source_count - start > room:
                    return STATUS_LIMIT, sources, source_count
    return STATUS_DONE, sources, source_count


@numba.njit(nogil=True)
def subtree_points(kind, point, first, second, n):
    """The numba kernel ``subtree_points`` replaced: see the src module's docstring."""
    count = kind.shape[0]
    words = (n + 63) // 64
    points = np.zeros((count, words), np.uint64)
    plain = np.zeros(count, np.bool_)
    for label in range(count):
        elementary = True
        children = 0 if kind[label] == ARRIVAL_END else (1 if kind[label] == ARRIVAL_ONE or second[label] < 0 else 2)
        for index in range(children):
            child = first[label] if index == 0 else second[label]
            if child >= label:
                elementary = False
                continue
            elementary = elementary and plain[child]
            for word in range(words):
                points[label, word] |= points[child, word]
        word, bit = point[label] // 64, np.uint64(point[label] % 64)
        if (points[label, word] >> bit) & np.uint64(1):
            elementary = False
        points[label, word] |= np.uint64(1) << bit
        plain[label] = elementary
    return points, plain

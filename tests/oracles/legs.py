"""The numba candidate-leg builder, as it was in src before the compiled core: the oracle the
compiled ``build_legs`` must agree with to the bit (tests/core)."""

import math

import numba
import numpy as np

__all__ = ["build_legs"]


@numba.njit(nogil=True)
def _counting_order(keys, order, n):
    """Stable counting sort: the permutation of ``order`` sorting ``keys[order]`` (keys < n)."""
    start = np.zeros(n + 1, np.int64)
    for k in range(order.shape[0]):
        start[keys[order[k]] + 1] += 1
    for i in range(n):
        start[i + 1] += start[i]
    out = np.empty_like(order)
    for k in range(order.shape[0]):
        key = keys[order[k]]
        out[start[key]] = order[k]
        start[key] += 1
    return out, start


@numba.njit(nogil=True)
def build_legs(coordinates, kinds, radii, rows, columns, kind_a, kind_b):
    """Filter candidate pairs (no self-legs, none into A or out of B, exact chord within the
    target's radius) and return both compressed-row structures, sorted by (row, column) with
    a two-pass radix sort (columns, then rows, both stable)."""
    n = coordinates.shape[0]
    keep = np.empty(rows.shape[0], np.int64)
    chords = np.empty(rows.shape[0])
    count = 0
    for k in range(rows.shape[0]):
        i = rows[k]
        j = columns[k]
        if i == j or kinds[j] == kind_a or kinds[i] == kind_b:
            continue
        cx = coordinates[j, 0] - coordinates[i, 0]
        cy = coordinates[j, 1] - coordinates[i, 1]
        cz = coordinates[j, 2] - coordinates[i, 2]
        chord = math.sqrt(cx * cx + cy * cy + cz * cz)  # the expression turn_leg uses
        if chord <= radii[j]:
            keep[count] = k
            chords[k] = chord
            count += 1
    keep = keep[:count]
    by_column, _ = _counting_order(columns, keep, n)
    forward, indptr = _counting_order(rows, by_column, n)
    by_row, _ = _counting_order(rows, keep, n)
    backward, reverse_indptr = _counting_order(columns, by_row, n)
    indptr = np.concatenate((np.zeros(1, np.int64), indptr[:-1]))
    reverse_indptr = np.concatenate((np.zeros(1, np.int64), reverse_indptr[:-1]))
    indices = np.empty(count, np.int64)
    lengths = np.empty(count)
    reverse_indices = np.empty(count, np.int64)
    reverse_lengths = np.empty(count)
    for position in range(count):
        k = forward[position]
        indices[position] = columns[k]
        lengths[position] = chords[k]
        k = backward[position]
        reverse_indices[position] = rows[k]
        reverse_lengths[position] = chords[k]
    return indptr, indices, lengths, reverse_indptr, reverse_indices, reverse_lengths

// Candidate legs: the exact chord filter and stable counting sorts by start and by end point.
#include "legs.hpp"

#include <algorithm>
#include <cmath>

#include "core.hpp"

namespace uavplan {
namespace {

// The start of each key's run among keys[order[...]] (n + 1 entries, the last the total).
Buffer<int64_t> run_starts(const int64_t* keys, const Buffer<int64_t>& order, int64_t n) {
    Buffer<int64_t> start(n + 1);
    for (int64_t i = 0; i <= n; ++i) start[i] = 0;
    for (std::size_t k = 0; k < order.size; ++k) ++start[keys[order[k]] + 1];
    for (int64_t i = 0; i < n; ++i) start[i + 1] += start[i];
    return start;
}

// Stable counting sort: the permutation of `order` sorting keys[order] (keys < n).
Buffer<int64_t> counting_order(const int64_t* keys, const Buffer<int64_t>& order, int64_t n) {
    Buffer<int64_t> next = run_starts(keys, order, n);
    Buffer<int64_t> out(order.size);
    for (std::size_t k = 0; k < order.size; ++k) out[next[keys[order[k]]]++] = order[k];
    return out;
}

// The rows of one direction: for every entry k in `order`, its other end and its chord.
void gather(const int64_t* __restrict order, const int64_t* __restrict ends, const double* __restrict chords,
            int64_t* __restrict indices, double* __restrict lengths, std::size_t count) {
    for (std::size_t position = 0; position < count; ++position) {
        const int64_t k = order[position];
        indices[position] = ends[k];
        lengths[position] = chords[k];
    }
}

// One stable counting pass: `source` reordered by keys[source[...]] into `target`.
void stable_pass(const int64_t* __restrict keys, const int64_t* __restrict source, int64_t* __restrict target,
                 std::size_t size, int64_t* __restrict counts, int64_t n) {
    std::fill(counts, counts + n + 1, int64_t{0});
    for (std::size_t k = 0; k < size; ++k) ++counts[keys[source[k]] + 1];
    for (int64_t i = 0; i < n; ++i) counts[i + 1] += counts[i];
    for (std::size_t k = 0; k < size; ++k) {
        const int64_t entry = source[k];
        target[counts[keys[entry]]++] = entry;
    }
}

// The entries of `order` sorted by (major[k], minor[k]): two stable counting passes (by the
// minor key, then by the major one), the order the numba kernel gave.
Buffer<int64_t> sorted_pairs(const int64_t* __restrict major, const int64_t* __restrict minor,
                             const Buffer<int64_t>& order, int64_t n) {
    const std::size_t size = order.size;
    Buffer<int64_t> by_minor(size), out(size);
    Buffer<int64_t> next(n + 1);
    stable_pass(minor, &order[0], &by_minor[0], size, &next[0], n);
    stable_pass(major, &by_minor[0], &out[0], size, &next[0], n);
    return out;
}

// Whether keys[order[...]] never decreases (a stable sort by it would change nothing).
bool sorted_by(const int64_t* keys, const Buffer<int64_t>& order) {
    for (std::size_t k = 1; k < order.size; ++k)
        if (keys[order[k]] < keys[order[k - 1]]) return false;
    return true;
}

}  // namespace

LegRows build_legs(int64_t n, const double* coordinates, const int64_t* kinds, const double* radii,
                   const int64_t* rows, const int64_t* columns, int64_t pairs, const PathLimits& limits) {
    // Phase 1: the exact filter, on the leg flown straight (the chord, or longer within limits).
    Buffer<int64_t> kept(pairs);
    Buffer<double> chords(pairs);
    std::size_t count = 0;
    for (int64_t k = 0; k < pairs; ++k) {
        const int64_t i = rows[k], j = columns[k];
        if (i == j || kinds[j] == KIND_A || kinds[i] == KIND_B) continue;
        const double cx = coordinates[3 * j] - coordinates[3 * i];
        const double cy = coordinates[3 * j + 1] - coordinates[3 * i + 1];
        const double cz = coordinates[3 * j + 2] - coordinates[3 * i + 2];
        const double chord = straight_length(cx, cy, cz, limits);  // the expression every kernel uses
        if (chord <= radii[j]) {
            kept[count++] = k;
            chords[k] = chord;
        }
    }
    kept.size = count;
    // Phase 2: stable counting sorts, columns then rows for the forward rows and rows then
    // columns for the backward ones; a pass whose keys are already in order is skipped (it
    // would leave the order as it is: the matrix method's pairs come sorted by row and column).
    const bool by_row = sorted_by(rows, kept);
    bool by_row_and_column = by_row;
    for (std::size_t k = 1; by_row_and_column && k < count; ++k)
        if (rows[kept[k]] == rows[kept[k - 1]] && columns[kept[k]] < columns[kept[k - 1]]) by_row_and_column = false;
    LegRows out;
    Buffer<int64_t> forward_sorted;
    const Buffer<int64_t>* forward = &kept;
    if (!by_row_and_column) {
        forward_sorted = sorted_pairs(rows, columns, kept, n);
        forward = &forward_sorted;
    }
    out.indptr = run_starts(rows, kept, n);
    const Buffer<int64_t> backward = by_row ? counting_order(columns, kept, n) : sorted_pairs(columns, rows, kept, n);
    out.reverse_indptr = run_starts(columns, kept, n);
    // Phase 3: the rows.
    out.indices = Buffer<int64_t>(count);
    out.lengths = Buffer<double>(count);
    out.reverse_indices = Buffer<int64_t>(count);
    out.reverse_lengths = Buffer<double>(count);
    gather(&(*forward)[0], columns, &chords[0], &out.indices[0], &out.lengths[0], count);
    gather(&backward[0], rows, &chords[0], &out.reverse_indices[0], &out.reverse_lengths[0], count);
    return out;
}

}  // namespace uavplan

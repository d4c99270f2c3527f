// Candidate legs: the exact chord filter and two stable counting sorts per direction.
#include "legs.hpp"

#include <cmath>

#include "core.hpp"

namespace uavplan {
namespace {

// Stable counting sort: the permutation of `order` sorting keys[order] (keys < n), and the
// start of each key's run (n + 1 entries, the last the total).
std::vector<int64_t> counting_order(const int64_t* keys, const std::vector<int64_t>& order, int64_t n,
                                    std::vector<int64_t>* starts) {
    std::vector<int64_t> start(n + 1, 0);
    for (int64_t k : order) ++start[keys[k] + 1];
    for (int64_t i = 0; i < n; ++i) start[i + 1] += start[i];
    if (starts != nullptr) *starts = start;
    std::vector<int64_t> out(order.size());
    for (int64_t k : order) out[start[keys[k]]++] = k;
    return out;
}

}  // namespace

LegRows build_legs(int64_t n, const double* coordinates, const int64_t* kinds, const double* radii,
                   const int64_t* rows, const int64_t* columns, int64_t pairs) {
    // Phase 1: the exact filter.
    std::vector<int64_t> keep;
    std::vector<double> chords(pairs);
    for (int64_t k = 0; k < pairs; ++k) {
        const int64_t i = rows[k], j = columns[k];
        if (i == j || kinds[j] == KIND_A || kinds[i] == KIND_B) continue;
        const double cx = coordinates[3 * j] - coordinates[3 * i];
        const double cy = coordinates[3 * j + 1] - coordinates[3 * i + 1];
        const double cz = coordinates[3 * j + 2] - coordinates[3 * i + 2];
        const double chord = std::sqrt(cx * cx + cy * cy + cz * cz);  // the expression turn_leg uses
        if (chord <= radii[j]) {
            keep.push_back(k);
            chords[k] = chord;
        }
    }
    // Phase 2: two-pass radix sorts (columns then rows for the forward rows; the reverse for
    // the backward ones), both stable.
    LegRows out;
    const std::vector<int64_t> forward = counting_order(rows, counting_order(columns, keep, n, nullptr), n, &out.indptr);
    const std::vector<int64_t> backward =
        counting_order(columns, counting_order(rows, keep, n, nullptr), n, &out.reverse_indptr);
    // Phase 3: the rows.
    const std::size_t count = keep.size();
    out.indices.resize(count);
    out.lengths.resize(count);
    out.reverse_indices.resize(count);
    out.reverse_lengths.resize(count);
    for (std::size_t position = 0; position < count; ++position) {
        int64_t k = forward[position];
        out.indices[position] = columns[k];
        out.lengths[position] = chords[k];
        k = backward[position];
        out.reverse_indices[position] = rows[k];
        out.reverse_lengths[position] = chords[k];
    }
    return out;
}

}  // namespace uavplan

// Candidate legs in compressed sparse rows (flight.candidate_legs builds the pairs).
#pragma once

#include <cstdint>
#include <vector>

namespace uavplan {

struct LegRows {
    std::vector<int64_t> indptr, indices, reverse_indptr, reverse_indices;
    std::vector<double> lengths, reverse_lengths;
};

// Filter candidate pairs (no self-legs, none into A or out of B, exact chord within the
// target's radius) and sort them by (row, column) and by (column, row).
LegRows build_legs(int64_t n, const double* coordinates, const int64_t* kinds, const double* radii,
                   const int64_t* rows, const int64_t* columns, int64_t pairs);

}  // namespace uavplan

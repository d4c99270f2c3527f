// Candidate legs in compressed sparse rows (flight.candidate_legs builds the pairs).
#pragma once

#include <cstdint>
#include <memory>

#include "core.hpp"

namespace uavplan {

// An array the core fills and Python then owns (uninitialised until written: the legs of a
// dense field run to tens of millions, and zeroing them first would cost a pass each).
template <typename T>
struct Buffer {
    std::unique_ptr<T[]> data;
    std::size_t size = 0;
    Buffer() = default;
    explicit Buffer(std::size_t count) : data(new T[count > 0 ? count : 1]), size(count) {}
    T& operator[](std::size_t k) { return data[k]; }
    const T& operator[](std::size_t k) const { return data[k]; }
};

struct LegRows {
    Buffer<int64_t> indptr, indices, reverse_indptr, reverse_indices;
    Buffer<double> lengths, reverse_lengths;
};

// Filter candidate pairs (no self-legs, none into A or out of B, the leg flown straight
// within `limits` no longer than the target's radius) and sort them by (row, column) and by
// (column, row).
LegRows build_legs(int64_t n, const double* coordinates, const int64_t* kinds, const double* radii,
                   const int64_t* rows, const int64_t* columns, int64_t pairs, const PathLimits& limits);

}  // namespace uavplan

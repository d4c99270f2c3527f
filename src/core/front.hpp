// The exact (success probability, length) front (front_kernel), straight and turn-aware.
#pragma once

#include <cstdint>
#include <vector>

#include "bound.hpp"
#include "core.hpp"

namespace uavplan {

// A front label (FRONT_LABEL): point, parent, length, probability so far, its states in the
// pool (start, count), visited critical points, depth, the next permanent label at its point
// (straight legs), its arrival heading (turn-aware).
struct FrontLabel {
    int64_t node, parent;
    double length, probability;
    int64_t start, count, mask, depth, next_permanent;
    double hx, hy, hz;
};
static_assert(sizeof(FrontLabel) == 96, "FrontLabel must match the FRONT_LABEL record layout");

struct FrontSearch {
    std::vector<FrontLabel> labels;
    std::vector<int64_t> front;
    int64_t created = 0, expanded = 0, status = STATUS_DONE;
    std::vector<uint8_t> cycle_points;
};

FrontSearch front_search(const Field& f, const BoundTable& bound, const int64_t* critical_bit, bool use_masks,
                         int64_t max_labels, int64_t cycle_abort, bool turn_aware);

}  // namespace uavplan

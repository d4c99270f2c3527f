// The best-first branch and bound over elementary partial routes (branch_kernel).
#pragma once

#include <cstdint>
#include <vector>

#include "bound.hpp"
#include "turn_bound.hpp"

namespace uavplan {

struct BranchSearch {
    std::vector<int64_t> route;  // point indices of the best route found (empty if none)
    double best_length = INF;
    double lower_bound = INF;  // the smallest key left when the search stopped
    int64_t expanded = 0, created = 0, status = STATUS_DONE;
};

BranchSearch branch_and_bound(const Field& f, const BoundTable& bound, const TurnTable& turns, bool robust,
                              int64_t max_corrections, double upper_bound, int64_t max_nodes);

}  // namespace uavplan

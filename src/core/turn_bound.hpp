// The turn-aware cost-to-go (turn_bound_kernel): floors on every turn, a forward straight
// prefix bound, and a backward label setting over legs.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "bound.hpp"
#include "core.hpp"

namespace uavplan {

// A label of the backward search over legs (TURN_LABEL): the suffix starts at node, flies to
// next, then to after; slack/room are what the uncorrected/corrected error at node may be;
// pending caps what the four-point floor may still add to the turn at next.
struct TurnLabel {
    int64_t node, next, after, leg;
    double length, slack, room, pending;
};
static_assert(sizeof(TurnLabel) == 64, "TurnLabel must match the TURN_LABEL record layout");

// A label of the forward straight prefix search (PREFIX_LABEL).
struct PrefixLabel {
    int64_t node;
    double length, residual;
};
static_assert(sizeof(PrefixLabel) == 24, "PrefixLabel must match the PREFIX_LABEL record layout");

// The turn-aware cost-to-go table (branch_kernel.TurnTable).
struct TurnTable {
    bool use = false;
    const int64_t* point_start = nullptr;  // (n + 1,)
    const int64_t* group_next = nullptr;
    const int64_t* group_start = nullptr;
    const int64_t* group_end = nullptr;
    const double* group_shortest = nullptr;
    const double* length = nullptr;
    const double* slack = nullptr;
    const double* room = nullptr;
};

double excess_of_turn(double chord, double angle, double radius);
double excess_floor(double chord, double angle, double radius);
std::pair<double, double> cone_floor(const Field& f, int64_t p, int64_t m, int64_t s, double radius);
double four_point_floor(const Field& f, int64_t o, int64_t p, int64_t m, int64_t s, double radius);

struct PrefixSearch {
    std::vector<PrefixLabel> labels;  // permanent, in pop order
    int64_t created = 0;
};
PrefixSearch prefix_search(const Field& f, const BoundTable& bound, double upper_bound, double tolerance);

// Shortest straight prefix to `point` leaving at most `slack` (a point's labels sorted by
// length, so their residuals decrease); inf if none.
inline double prefix_lookup(const int64_t* pointer, const double* lengths, const double* residuals, int64_t point,
                            double slack) {
    int64_t low = pointer[point], high = pointer[point + 1];
    const int64_t end = high;
    while (low < high) {
        const int64_t middle = (low + high) >> 1;
        if (residuals[middle] > slack) low = middle + 1;
        else high = middle;
    }
    return low < end ? lengths[low] : INF;
}

struct TurnSearch {
    std::vector<TurnLabel> labels;  // permanent, in pop order
    int64_t created = 0, status = STATUS_DONE;
};
TurnSearch turn_search(const Field& f, const int64_t* prefix_pointer, const double* prefix_lengths,
                       const double* prefix_residuals, double upper_bound, int64_t max_labels, double tolerance);

double turn_lookup(const TurnTable& table, const Field& f, int64_t q, double hx, double hy, double hz,
                   bool use_heading, double residual, double tolerance);

}  // namespace uavplan

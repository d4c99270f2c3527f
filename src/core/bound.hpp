// The straight-model cost-to-go (bound_kernel), shared by the turn-aware proof and the fronts.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "core.hpp"

namespace uavplan {

// A label of the backward search: point, suffix length, slack, corrections (BOUND_LABEL).
struct BoundLabel {
    int64_t node;
    double length, slack;
    int64_t corrections;
};
static_assert(sizeof(BoundLabel) == 32, "BoundLabel must match the BOUND_LABEL record layout");

struct BoundSearch {
    std::vector<BoundLabel> labels;  // the permanent labels, in pop order
    int64_t created = 0, status = STATUS_DONE;
};

BoundSearch backward_search(const Field& f, bool track_count, double upper_bound, int64_t max_labels,
                            double slack_tolerance);

// The cost-to-go table (branch_kernel.Bound): per point the permanent labels sorted by length.
struct BoundTable {
    const int64_t* pointer = nullptr;  // (n + 1,)
    const double* length = nullptr;
    const double* slack = nullptr;
    const int64_t* count = nullptr;
    bool use_count = false;
    double slack_tolerance = 0.0;
};

inline double smaller(double a, double b) { return b < a ? b : a; }  // Python's min(a, b)
inline double larger(double a, double b) { return b > a ? b : a; }  // Python's max(a, b)

// Shortest straight suffix from `point` whose slack admits `residual` (and uses at most
// `corrections_left` corrections); inf if none. Without corrections the slacks of a point's
// labels increase with their length, so a binary search finds it.
inline double bound_lookup(const BoundTable& bound, int64_t point, double residual, int64_t corrections_left) {
    int64_t lo = bound.pointer[point];
    int64_t hi = bound.pointer[point + 1];
    const double need = residual - bound.slack_tolerance;
    if (!bound.use_count) {
        while (lo < hi) {
            const int64_t middle = (lo + hi) >> 1;
            if (bound.slack[middle] < need) lo = middle + 1;
            else hi = middle;
        }
        return lo < bound.pointer[point + 1] ? bound.length[lo] : INF;
    }
    for (int64_t position = lo; position < hi; ++position)
        if (bound.slack[position] >= need && bound.count[position] <= corrections_left) return bound.length[position];
    return INF;
}

// The errors a point of `kind` with suffix slack `slack` accepts on arrival, made lenient by
// the tolerance so that rounding can only lower the bound.
inline std::pair<double, double> arrival_caps(const double* lim, int64_t kind, double slack, double slack_tolerance) {
    double cap_v, cap_h;
    if (kind == KIND_V) {
        cap_v = lim[0];
        cap_h = smaller(lim[1], slack);
    } else if (kind == KIND_H) {
        cap_v = smaller(lim[2], slack);
        cap_h = lim[3];
    } else {
        cap_v = lim[4];
        cap_h = lim[4];
    }
    return {cap_v + slack_tolerance, cap_h + slack_tolerance};
}

// The slack a leg of `step` error units from a point of `kind_p` leaves, or -1 if the leg
// cannot meet the caps.
inline double predecessor_slack(int64_t kind_p, double step, double cap_v, double cap_h) {
    if (kind_p == KIND_V) return step <= cap_v ? cap_h - step : -1.0;
    if (kind_p == KIND_H) return step <= cap_h ? cap_v - step : -1.0;
    if (kind_p == KIND_A) return (step <= cap_v && step <= cap_h) ? 0.0 : -1.0;
    return -1.0;
}

}  // namespace uavplan

// The forward label setting (uavplan/solvers/exact/search.py drives it).
#pragma once

#include <cstdint>
#include <vector>

#include "core.hpp"

namespace uavplan {

// A label: the layout of uavplan.solvers.exact.label_kernel.LABEL, field for field (80 bytes), so
// that Python views the label store as that record array without copying it.
struct Label {
    int64_t node, parent;
    double length, vertical, horizontal;
    int64_t corrections, mask;
    double hx, hy, hz;
};
static_assert(sizeof(Label) == 80, "Label must match the LABEL record layout");

struct LabelOptions {
    bool track_count = false;  // corrections are a resource: the (corrections, length) front
    bool robust = false;  // every unreliable correction fails
    bool use_masks = false;  // labels record the critical points and may not revisit them
    const int64_t* critical_bit = nullptr;  // point -> bit, -1 for none (n entries)
    double upper_bound = INF;
    int64_t max_labels = 0;
};

struct LabelSearch {
    std::vector<Label> labels;
    std::vector<int64_t> front;
    int64_t created = 0, expanded = 0, status = STATUS_DONE;
};

LabelSearch forward_search(const Field& f, const LabelOptions& options);

}  // namespace uavplan

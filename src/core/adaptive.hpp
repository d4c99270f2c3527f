// The adaptive policy's searches: the backward search of one relaxation (adaptive_kernel) and
// the best-first search over the elementary policy's decision tree (policy_tree_kernel).
#pragma once

#include <cstdint>
#include <vector>

#include "core.hpp"

namespace uavplan {

// What a label's subtree does at its next point: ends at B, flies on with one child, or
// (unreliable) pairs a success child with a failure child.
constexpr int64_t ARRIVAL_END = 0, ARRIVAL_ONE = 1, ARRIVAL_PAIR = 2;

// A label (ADAPTIVE_LABEL): probability, E[length; arrive], the box of entering errors, the
// remembered points its subtree visits (compact bits), and its arrival.
struct AdaptiveLabel {
    double probability, weighted, sv, sh;
    int64_t mask, node, kind, point, first, second;
};
static_assert(sizeof(AdaptiveLabel) == 80, "AdaptiveLabel must match the ADAPTIVE_LABEL record layout");

struct PolicySearchInput {
    double theta;
    const int64_t* memory;  // (n,) compact bits a label at q may remember
    const int64_t* bit_of;  // (n,) q's compact bit, -1 for none
    const double *cap_v, *cap_h, *floor_v, *floor_h;  // (n,)
    bool give_up;
    int64_t max_labels, max_stages;
};

struct PolicySearch {
    int64_t status = STATUS_DONE;
    std::vector<AdaptiveLabel> labels;
    std::vector<int64_t> kept_at_a;
    std::vector<uint8_t> kept;  // per label: kept at the end (empty at the label limit)
};

PolicySearch policy_search(const Field& f, const PolicySearchInput& input);

// The least vertical and horizontal error with which any flight from A arrives at each point.
void arrival_floors(const Field& f, double* floor_v, double* floor_h);

// Per label: the points its subtree flies to (bits, `words` per label) and whether no branch
// of it repeats a point.
void subtree_points(int64_t count, const int64_t* kind, const int64_t* point, const int64_t* first,
                    const int64_t* second, int64_t words, uint64_t* points, bool* plain);

#pragma pack(push, 1)
// A state of the decision tree (POLICY_STATE, packed as numpy packs it): with a turning
// radius, the heading on arrival at the point is part of it (`headed` 0: none yet, A without
// an initial heading).
struct PolicyState {
    double v, h, bound, hx, hy, hz;
    int32_t point, parent, depth, first_action, action_count, best, label;
    uint8_t solved, expanded, headed;
};
// An action of a state (POLICY_ACTION).
struct PolicyAction {
    double length;
    int32_t point, success, failure;
};
#pragma pack(pop)
static_assert(sizeof(PolicyState) == 79, "PolicyState must match the POLICY_STATE record layout");
static_assert(sizeof(PolicyAction) == 20, "PolicyAction must match the POLICY_ACTION record layout");

struct TreeInput {
    const int64_t* starts;  // (n + 1,) the relaxation's labels by point, each in increasing W
    const double *weighted, *box_v, *box_h;
    const int64_t* masks;
    const bool* plain;
    const uint64_t* points;  // (labels, words)
    int64_t words;
    const int64_t *memory_indptr, *memory_point, *memory_bit;
    int64_t max_states;
    // Legs flown from the state's heading in the field's flight model (a turning radius): the
    // labels, of the straight relaxation, only bound the states and never solve one.
    bool turning = false;
};

struct TreeSearch {
    int64_t status = STATUS_DONE;
    std::vector<PolicyState> states;
    std::vector<PolicyAction> actions;
};

TreeSearch tree_search(const Field& f, const TreeInput& input);

}  // namespace uavplan

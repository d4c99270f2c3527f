// Kernel of the backward label setting: the straight-model cost-to-go of every point.
//
// A label at point p is (L, S, k): after the correction at p, if the error p did not correct
// is at most S, a suffix of L metres with k corrections reaches B feasibly. The arrival set of
// every suffix is a rectangle, so one slack per label is exact.
//
// Phases for every label popped: settling (a permanent label at the point with at least this
// slack, and with corrections at most these, dominates it), arrival caps (what the point
// accepts on arrival, given the label's slack) and extension (every leg into the point from a
// predecessor that can meet the caps).
#include "bound.hpp"

namespace uavplan {

BoundSearch backward_search(const Field& f, bool track_count, double upper_bound, int64_t max_labels,
                            double slack_tolerance) {
    const int64_t n = f.n;
    const double delta = f.lim[5];
    const double margin = f.lim[6];
    const std::vector<double> from_a = distances_to(f, f.a);
    std::vector<BoundLabel> labels;
    labels.reserve(1024);
    labels.push_back({f.b, 0.0, f.lim[4], 0});
    std::vector<int64_t> permanent;
    std::vector<double> best_slack(n, -INF);
    std::vector<std::vector<int64_t>> settled(track_count ? n : 0);  // permanent labels per point
    Heap heap;
    heap.push(0.0, 0);
    int64_t created = 1, status = STATUS_DONE;
    while (!heap.empty()) {
        const int64_t label = heap.pop().second;
        const BoundLabel current = labels[label];
        const int64_t m = current.node;
        // Settling.
        if (track_count) {
            bool dominated = false;
            for (int64_t other : settled[m]) {
                if (labels[other].slack >= current.slack && labels[other].corrections <= current.corrections) {
                    dominated = true;
                    break;
                }
            }
            if (dominated) continue;
            settled[m].push_back(label);
        } else {
            if (best_slack[m] >= current.slack) continue;
            best_slack[m] = current.slack;
        }
        permanent.push_back(label);
        if (m == f.a) continue;
        // Arrival caps at m.
        const int64_t kind_m = f.kinds[m];
        const auto [cap_v, cap_h] = arrival_caps(f.lim, kind_m, current.slack, slack_tolerance);
        const int64_t count = current.corrections + ((kind_m == KIND_V || kind_m == KIND_H) ? 1 : 0);
        // Extension to every predecessor.
        for (int64_t edge = f.reverse_indptr[m]; edge < f.reverse_indptr[m + 1]; ++edge) {
            const int64_t p = f.reverse_indices[edge];
            const double d = f.reverse_chords[edge];
            const double new_s = predecessor_slack(f.kinds[p], (d + margin) * delta, cap_v, cap_h);
            if (new_s < 0.0) continue;
            const double new_l = current.length + d;
            if (new_l + from_a[p] >= upper_bound || count > n) continue;
            if (!track_count && best_slack[p] >= new_s) continue;
            labels.push_back({p, new_l, new_s, count});
            heap.push(new_l, created);
            ++created;
            if (created >= max_labels) {
                status = STATUS_LIMIT;
                break;
            }
        }
        if (status == STATUS_LIMIT) break;
    }
    BoundSearch out;
    out.labels.reserve(permanent.size());
    for (int64_t label : permanent) out.labels.push_back(labels[label]);
    out.created = created;
    out.status = status;
    return out;
}

}  // namespace uavplan

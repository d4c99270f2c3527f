// Kernel of the forward label setting: A*-ordered labels over (length, vertical error,
// horizontal error[, corrections][, visited critical points]).
//
// Phases, in the order forward_search runs them for every label it pops:
// 1. arrival at B: a label at B ends the search (length objective) or extends the
//    (corrections, length) front;
// 2. settling: a label dominated by a permanent label at its point is dropped, otherwise it
//    becomes permanent (a staircase insert, or an append to the scanned list);
// 3. extension: every candidate leg out of the point gives a child label, kept when its
//    arrival check passes, its bound can still beat the best route at B, and no permanent
//    label at its point dominates it.
#include "labels.hpp"

#include <algorithm>

namespace uavplan {
namespace {

// Per-point sets of permanent labels. Every point owns a segment of one shared arena of label
// numbers; a full segment moves to the top of the arena with twice the room. A staircase
// (vertical strictly increasing, horizontal strictly decreasing: one binary search per
// query) when labels compare on the two errors only; a list scanned in full when corrections
// or visited-point masks are resources too.
class Arena {
  public:
    explicit Arena(int64_t n) : arena_(4 * n + 64), start_(n, 0), size_(n, 0), capacity_(n, 0) {}

    void append(int64_t node, int64_t label) {
        reserve(node);
        arena_[start_[node] + size_[node]] = label;
        ++size_[node];
    }

    // True if a permanent label at `node` has both errors at most these.
    bool staircase_dominated(int64_t node, double vertical, double horizontal, const std::vector<Label>& labels) const {
        int64_t lo = start_[node];
        const int64_t first = lo;
        int64_t hi = lo + size_[node];
        while (lo < hi) {  // bisect_right on vertical
            const int64_t middle = (lo + hi) >> 1;
            if (labels[arena_[middle]].vertical <= vertical) lo = middle + 1;
            else hi = middle;
        }
        return lo > first && labels[arena_[lo - 1]].horizontal <= horizontal;
    }

    // Insert a non-dominated label, dropping the entries it dominates.
    void staircase_insert(int64_t node, int64_t label, const std::vector<Label>& labels) {
        const double vertical = labels[label].vertical;
        const double horizontal = labels[label].horizontal;
        int64_t first = start_[node];
        const int64_t count = size_[node];
        int64_t lo = 0, hi = count;
        while (lo < hi) {  // bisect_left on vertical
            const int64_t middle = (lo + hi) >> 1;
            if (labels[arena_[first + middle]].vertical < vertical) lo = middle + 1;
            else hi = middle;
        }
        // Entries from lo on have vertical >= the new one; those with horizontal >= it are
        // dominated and, the staircase being monotone, form one run.
        int64_t end = lo;
        while (end < count && labels[arena_[first + end]].horizontal >= horizontal) ++end;
        const int64_t removed = end - lo;
        if (removed >= 1) {
            arena_[first + lo] = label;
            const int64_t shift = removed - 1;
            if (shift > 0) {
                for (int64_t k = end; k < count; ++k) arena_[first + k - shift] = arena_[first + k];
                size_[node] = count - shift;
            }
            return;
        }
        reserve(node);
        first = start_[node];  // the segment may have moved
        for (int64_t k = count; k > lo; --k) arena_[first + k] = arena_[first + k - 1];
        arena_[first + lo] = label;
        size_[node] = count + 1;
    }

    // True if a permanent label at `node` is no worse in length, both errors, corrections and
    // visited critical points.
    bool scan_dominated(int64_t node, double length, double vertical, double horizontal, int64_t corrections,
                        int64_t mask, const std::vector<Label>& labels) const {
        const int64_t start = start_[node];
        for (int64_t position = start; position < start + size_[node]; ++position) {
            const Label& other = labels[arena_[position]];
            if (other.length <= length && other.vertical <= vertical && other.horizontal <= horizontal &&
                other.corrections <= corrections && (other.mask & ~mask) == 0)
                return true;
        }
        return false;
    }

  private:
    void reserve(int64_t node) {
        if (size_[node] < capacity_[node]) return;
        const int64_t new_capacity = std::max<int64_t>(4, 2 * capacity_[node]);
        if (top_ + new_capacity > static_cast<int64_t>(arena_.size()))
            arena_.resize(std::max<std::size_t>(top_ + new_capacity, 2 * arena_.size()));
        for (int64_t offset = 0; offset < size_[node]; ++offset) arena_[top_ + offset] = arena_[start_[node] + offset];
        start_[node] = top_;
        capacity_[node] = new_capacity;
        top_ += new_capacity;
    }

    std::vector<int64_t> arena_;
    std::vector<int64_t> start_, size_, capacity_;
    int64_t top_ = 0;
};

inline double smaller(double a, double b) { return b < a ? b : a; }  // Python's min(a, b)

}  // namespace

LabelSearch forward_search(const Field& f, const LabelOptions& options) {
    const int64_t n = f.n;
    const bool track_count = options.track_count, robust = options.robust, use_masks = options.use_masks;
    const bool scan = track_count || use_masks;
    const double* lim = f.lim;
    const double delta = lim[5];
    const double margin = lim[6];
    const std::vector<double> to_b = distances_to(f, f.b);

    LabelSearch out;
    std::vector<Label>& labels = out.labels;
    labels.reserve(1024);
    labels.push_back({f.a, -1, 0.0, 0.0, 0.0, 0, 0, f.heading0[0], f.heading0[1], f.heading0[2]});
    Arena arena(n);
    Heap heap;
    std::vector<double> best_at_b(n + 2, INF);  // best length at B with at most k corrections
    int64_t fewest = n + 2;
    int64_t best_b_label = -1;
    double ub = options.upper_bound;
    int64_t created = 1, expanded = 0, status = STATUS_DONE;
    heap.push(to_b[f.a], 0);
    while (!heap.empty()) {
        const auto [key, label] = heap.pop();
        const int64_t node = labels[label].node;
        // Phase 1: arrival at B.
        if (node == f.b) {
            if (!track_count) {
                out.front.assign(1, label);
                break;
            }
            if (labels[label].corrections < fewest) {
                fewest = labels[label].corrections;
                out.front.push_back(label);
            }
            continue;
        }
        if (!track_count && key >= ub) break;
        if (track_count && labels[label].corrections >= fewest) continue;
        // Phase 2: settling.
        if (node != f.a) {
            const Label& current = labels[label];
            if (scan) {
                if (arena.scan_dominated(node, current.length, current.vertical, current.horizontal, current.corrections,
                                         current.mask, labels))
                    continue;
                arena.append(node, label);
            } else {
                if (arena.staircase_dominated(node, current.vertical, current.horizontal, labels)) continue;
                arena.staircase_insert(node, label, labels);
            }
        }
        ++expanded;
        // Phase 3: extension, one child per candidate leg.
        const Label parent = labels[label];  // a copy: appending children may move the store
        const bool turning = f.radius > 0.0 && (node != f.a || f.has_heading0);
        for (int64_t edge = f.indptr[node]; edge < f.indptr[node + 1]; ++edge) {
            const int64_t j = f.indices[edge];
            const int64_t bit = options.critical_bit[j];
            if (use_masks && bit >= 0 && ((parent.mask >> bit) & 1)) continue;
            // The leg and the arrival check.
            const Flown leg = fly(f, node, j, f.chords[edge], parent.hx, parent.hy, parent.hz, turning);
            if (!(leg.length < INF)) continue;
            double new_v = parent.vertical + (leg.length + margin) * delta;
            double new_h = parent.horizontal + (leg.length + margin) * delta;
            const int64_t kind = f.kinds[j];
            if (!arrival_ok(kind, new_v, new_h, lim)) continue;
            // The correction (all unreliable ones failing when robust).
            const double new_l = parent.length + leg.length;
            int64_t new_k = parent.corrections;
            if (kind == KIND_V) {
                new_v = (robust && f.unreliable[j]) ? smaller(new_v, f.fail_residual) : 0.0;
                ++new_k;
            } else if (kind == KIND_H) {
                new_h = (robust && f.unreliable[j]) ? smaller(new_h, f.fail_residual) : 0.0;
                ++new_k;
            }
            // Pruning by the bound, then by dominance at j.
            const double estimate = new_l + to_b[j];
            if (track_count) {
                if (new_k > n || best_at_b[new_k] <= estimate) continue;
            } else if (estimate >= ub) {
                continue;
            }
            const int64_t new_mask = (use_masks && bit >= 0) ? static_cast<int64_t>(static_cast<uint64_t>(parent.mask) | (uint64_t{1} << bit)) : parent.mask;
            if (kind != KIND_B) {
                if (scan) {
                    if (arena.scan_dominated(j, new_l, new_v, new_h, new_k, new_mask, labels)) continue;
                } else if (arena.staircase_dominated(j, new_v, new_h, labels)) {
                    continue;
                }
            } else if (track_count) {
                for (int64_t k = new_k; k < n + 2; ++k)
                    if (best_at_b[k] > new_l) best_at_b[k] = new_l;
            } else if (new_l < ub) {
                ub = new_l;
                best_b_label = created;
            }
            labels.push_back({j, label, new_l, new_v, new_h, new_k, new_mask, leg.hx, leg.hy, leg.hz});
            heap.push(estimate, created);
            ++created;
            if (created >= options.max_labels) {
                status = STATUS_LIMIT;
                break;
            }
        }
        if (status == STATUS_LIMIT) break;
    }
    if (!track_count && out.front.empty() && best_b_label >= 0 && status == STATUS_DONE)
        out.front.assign(1, best_b_label);  // stopped on a key reaching the best length at B: optimal
    out.created = created;
    out.expanded = expanded;
    out.status = status;
    return out;
}

}  // namespace uavplan

// Kernel of the best-first branch and bound over elementary partial routes, which proves
// turn-aware optima (and works in the straight model too).
//
// A partial route ending at p with length L, errors (v, h) and heading u gets the key L +
// bound: the straight shortest suffix from p that admits its uncorrected error and, with a
// turn table, the larger turn-aware cost-to-go (its first leg flown exactly from u, every
// later turn at its floor). Both never exceed any completion, so when the smallest key
// reaches the incumbent's length the incumbent is optimal. No dominance between partial
// routes is used, so nothing depends on headings being comparable.
//
// Phases for every partial route popped: stop test (the key reached the incumbent: proven;
// the expansion limit: not proven), marking (the points on the route, so children stay
// elementary) and extension (every leg to an unvisited point, an arrival at B updating the
// incumbent).
#include "branch.hpp"

#include <algorithm>

#include "labels.hpp"

namespace uavplan {
namespace {

// The key's bound of a partial route at q: the larger of the straight and turn cost-to-go
// (the straight one alone when it reaches `enough`, where the route is cut anyway).
double rest_of(const Field& f, const BoundTable& bound, const TurnTable& turns, int64_t q, double hx, double hy,
               double hz, double residual, int64_t corrections_left, double enough) {
    double rest = bound_lookup(bound, q, residual, corrections_left);
    if (turns.use && rest < enough) {
        const bool turning = f.radius > 0.0 && (q != f.a || f.has_heading0);
        rest = larger(rest, turn_lookup(turns, f, q, hx, hy, hz, turning, residual, bound.slack_tolerance));
    }
    return rest;
}

}  // namespace

BranchSearch branch_and_bound(const Field& f, const BoundTable& bound, const TurnTable& turns, bool robust,
                              int64_t max_corrections, double upper_bound, int64_t max_nodes) {
    const double delta = f.lim[5];
    const double margin = f.lim[6];
    std::vector<Label> nodes;
    nodes.reserve(1024);
    nodes.push_back({f.a, -1, 0.0, 0.0, 0.0, 0, 0, f.heading0[0], f.heading0[1], f.heading0[2]});
    std::vector<int64_t> stamp(f.n, -1);
    Heap heap;
    const double root_bound =
        rest_of(f, bound, turns, f.a, f.heading0[0], f.heading0[1], f.heading0[2], 0.0, max_corrections, INF);
    heap.push(root_bound, 0);
    double ub = upper_bound;
    int64_t best_parent = -1, best_point = -1;
    BranchSearch out;
    int64_t created = 1, expanded = 0, status = STATUS_DONE;
    double lower = INF;
    while (!heap.empty()) {
        const auto [key, node] = heap.pop();
        // Stop test.
        if (key >= ub) break;
        if (expanded >= max_nodes) {
            status = STATUS_LIMIT;
            lower = key;
            break;
        }
        ++expanded;
        // Marking.
        for (int64_t walker = node; walker >= 0; walker = nodes[walker].parent) stamp[nodes[walker].node] = expanded;
        // Extension.
        const Label current = nodes[node];  // a copy: appending children may move the store
        const int64_t p = current.node;
        const bool turning = f.radius > 0.0 && (p != f.a || f.has_heading0);
        for (int64_t edge = f.indptr[p]; edge < f.indptr[p + 1]; ++edge) {
            const int64_t q = f.indices[edge];
            if (stamp[q] == expanded) continue;
            const Flown leg = fly(f, p, q, f.chords[edge], current.hx, current.hy, current.hz, turning);
            if (!(leg.length < INF)) continue;
            double new_v = current.vertical + (leg.length + margin) * delta;
            double new_h = current.horizontal + (leg.length + margin) * delta;
            const int64_t kind = f.kinds[q];
            if (!arrival_ok(kind, new_v, new_h, f.lim)) continue;
            const double new_l = current.length + leg.length;
            if (kind == KIND_B) {
                if (new_l < ub) {
                    ub = new_l;
                    best_parent = node;
                    best_point = q;
                }
                continue;
            }
            const int64_t new_k = current.corrections + 1;
            if (new_k > max_corrections) continue;
            double residual;
            if (kind == KIND_V) {
                new_v = (robust && f.unreliable[q]) ? smaller(new_v, f.fail_residual) : 0.0;
                residual = new_h;
            } else {
                new_h = (robust && f.unreliable[q]) ? smaller(new_h, f.fail_residual) : 0.0;
                residual = new_v;
            }
            const double rest = rest_of(f, bound, turns, q, leg.hx, leg.hy, leg.hz, residual, max_corrections - new_k,
                                        ub - new_l);
            if (!(rest < INF)) continue;
            const double estimate = new_l + rest * (1.0 - 1e-12) - 1e-9;
            if (estimate >= ub) continue;
            nodes.push_back({q, node, new_l, new_v, new_h, new_k, 0, leg.hx, leg.hy, leg.hz});
            heap.push(estimate, created);
            ++created;
        }
    }
    if (status == STATUS_DONE) lower = ub;  // every partial route left has a key at least the incumbent's
    if (best_point >= 0) {
        for (int64_t walker = best_parent; walker >= 0; walker = nodes[walker].parent)
            out.route.push_back(nodes[walker].node);
        std::reverse(out.route.begin(), out.route.end());
        out.route.push_back(best_point);
    }
    out.best_length = ub;
    out.lower_bound = lower;
    out.expanded = expanded;
    out.created = created;
    out.status = status;
    return out;
}

}  // namespace uavplan

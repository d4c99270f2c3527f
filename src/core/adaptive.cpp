// The adaptive policy's kernels. The phases of each search are in the module docstrings of
// uavplan/solvers/exact/adaptive_kernel.py and policy_tree_kernel.py; this file follows them
// step for step (pop, settling, extension, pairing; tips, expansion, backup).
#include "adaptive.hpp"

#include <algorithm>
#include <numeric>

#include "bound.hpp"

namespace uavplan {
namespace {

uint64_t bit(int64_t position) { return uint64_t{1} << position; }

// Arrival caps at a correction point; false if none.
bool caps_at(int64_t kind, const double* lim, double sv_success, double sh_success, double residual, bool has_failure,
             double sv_failure, double sh_failure, double* cap_v, double* cap_h) {
    if (kind == KIND_V) {
        if (sv_success < 0.0) return false;
        *cap_v = lim[0];
        *cap_h = smaller(lim[1], sh_success);
        if (has_failure) {
            if (sv_failure < residual) *cap_v = smaller(*cap_v, sv_failure);
            *cap_h = smaller(*cap_h, sh_failure);
        }
    } else {
        if (sh_success < 0.0) return false;
        *cap_v = smaller(lim[2], sv_success);
        *cap_h = lim[3];
        if (has_failure) {
            if (sh_failure < residual) *cap_h = smaller(*cap_h, sh_failure);
            *cap_v = smaller(*cap_v, sv_failure);
        }
    }
    return !(*cap_v < 0.0 || *cap_h < 0.0);
}

bool orphan(int64_t kind, int64_t first, int64_t second, const std::vector<uint8_t>& dead) {
    if (kind == ARRIVAL_ONE) return dead[first] != 0;
    if (kind == ARRIVAL_PAIR) return dead[first] != 0 || (second >= 0 && dead[second] != 0);
    return false;
}

// A kept label with its fields beside its number (the settling scan reads them in order).
struct Kept {
    int64_t id;
    double weighted, probability, sv, sh;
    int64_t mask;
};

// Phase 4 at unreliable p: the pairs with a new label in either role, appended to `sources`;
// more than `room` of them is the label limit.
int64_t pairs(const std::vector<AdaptiveLabel>& labels, const std::vector<Kept>& kept_p,
              const std::vector<int64_t>& kept_stage, int64_t stage, int64_t p, int64_t kind, int64_t own,
              const double* lim, double p_success, double residual, bool give_up, std::vector<AdaptiveLabel>& sources,
              int64_t room) {
    const std::size_t start = sources.size();
    const bool carried_h = kind == KIND_V;  // the error p does not correct
    const int64_t count_p = static_cast<int64_t>(kept_p.size());
    std::vector<int64_t> order(count_p);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int64_t x, int64_t y) {
        return labels[kept_p[x].id].weighted < labels[kept_p[y].id].weighted;
    });
    // Success children that add no carried slack, probability or smaller mask over a cheaper one.
    std::vector<int64_t> successes;
    std::vector<double> stair_p, stair_slack;
    std::vector<int64_t> stair_mask;
    for (int64_t rank = 0; rank < count_p; ++rank) {
        const int64_t success_id = kept_p[order[rank]].id;
        const AdaptiveLabel& success = labels[success_id];
        const double slack = carried_h ? success.sh : success.sv;
        bool covered = false;
        for (std::size_t k = 0; k < successes.size(); ++k) {
            if (stair_p[k] >= success.probability && stair_slack[k] >= slack && (stair_mask[k] & ~success.mask) == 0) {
                covered = true;
                break;
            }
        }
        if (!covered) {
            stair_p.push_back(success.probability);
            stair_slack.push_back(slack);
            stair_mask.push_back(success.mask);
            successes.push_back(success_id);
        }
    }
    const std::size_t stairs = successes.size();
    std::vector<double> accepted_p(stairs), accepted_slack(stairs);
    std::vector<int64_t> accepted_mask(stairs);
    for (int64_t failure_position = 0; failure_position < count_p + (give_up ? 1 : 0); ++failure_position) {
        // The failure child, or (last, where allowed) giving up: probability 0, no length.
        const bool has_failure = failure_position < count_p;
        const int64_t failure_id = has_failure ? kept_p[failure_position].id : -1;
        double limit = INF, failure_p = 0.0, failure_w = 0.0, failure_sv = 0.0, failure_sh = 0.0;
        int64_t failure_mask = 0;
        bool failure_new = false;
        if (has_failure) {
            const AdaptiveLabel& failure = labels[failure_id];
            limit = carried_h ? failure.sh : failure.sv;
            failure_p = failure.probability;
            failure_w = failure.weighted;
            failure_sv = failure.sv;
            failure_sh = failure.sh;
            failure_mask = failure.mask;
            failure_new = kept_stage[failure_id] == stage;
        }
        std::size_t accepted = 0;
        for (std::size_t k = 0; k < stairs; ++k) {
            const int64_t success_id = successes[k];
            const AdaptiveLabel& success = labels[success_id];
            const double slack = smaller(carried_h ? success.sh : success.sv, limit);
            const int64_t mask = success.mask | failure_mask;
            bool skip = false;
            for (std::size_t j = 0; j < accepted; ++j) {
                if (accepted_p[j] >= success.probability && accepted_slack[j] >= slack &&
                    (accepted_mask[j] & ~mask) == 0) {
                    skip = true;
                    break;
                }
            }
            if (skip) continue;
            // The pair itself.
            if (own >= 0 && ((mask >> own) & 1)) continue;
            double cap_v, cap_h;
            if (!caps_at(kind, lim, success.sv, success.sh, residual, has_failure, failure_sv, failure_sh, &cap_v,
                         &cap_h))
                continue;
            accepted_p[accepted] = success.probability;
            accepted_slack[accepted] = slack;
            accepted_mask[accepted] = mask;
            ++accepted;
            if (failure_new || kept_stage[success_id] == stage) {
                AdaptiveLabel source{};
                if (has_failure) {
                    source.probability = p_success * success.probability + (1.0 - p_success) * failure_p;
                    source.weighted = p_success * success.weighted + (1.0 - p_success) * failure_w;
                } else {
                    source.probability = p_success * success.probability;
                    source.weighted = p_success * success.weighted;
                }
                source.sv = cap_v;
                source.sh = cap_h;
                source.mask = own >= 0 ? static_cast<int64_t>(static_cast<uint64_t>(mask) | bit(own)) : mask;
                source.node = -1;
                source.kind = ARRIVAL_PAIR;
                source.point = p;
                source.first = success_id;
                source.second = failure_id;
                sources.push_back(source);
                if (static_cast<int64_t>(sources.size() - start) > room) return STATUS_LIMIT;
            }
        }
    }
    return STATUS_DONE;
}

}  // namespace

void arrival_floors(const Field& f, double* floor_v, double* floor_h) {
    const int64_t n = f.n;
    const double delta = f.lim[5];
    const double margin = f.lim[6];
    for (int error = 0; error < 2; ++error) {  // 0: vertical, reset at V points; 1: horizontal, at H points
        const int64_t reset = error == 0 ? KIND_V : KIND_H;
        double* best = error == 0 ? floor_v : floor_h;
        std::fill(best, best + n, INF);
        std::vector<uint8_t> passed(n, 0);
        Heap heap;
        best[f.a] = 0.0;
        heap.push(0.0, f.a);
        while (!heap.empty()) {
            const auto [key, u] = heap.pop();
            const bool passes_zero = u == f.a || f.kinds[u] == reset;
            if (key > best[u] || f.kinds[u] == KIND_B || (passes_zero && passed[u])) continue;
            passed[u] = 1;
            const double after = passes_zero ? 0.0 : best[u];
            for (int64_t edge = f.indptr[u]; edge < f.indptr[u + 1]; ++edge) {
                const int64_t w = f.indices[edge];
                const double arrival = after + (f.chords[edge] + margin) * delta;
                double limit;
                if (f.kinds[w] == KIND_B) limit = f.lim[4];
                else if (f.kinds[w] == KIND_V) limit = error == 0 ? f.lim[0] : f.lim[1];
                else limit = error == 0 ? f.lim[2] : f.lim[3];
                if (arrival <= limit && arrival < best[w]) {
                    best[w] = arrival;
                    heap.push(arrival, w);
                }
            }
        }
    }
}

PolicySearch policy_search(const Field& f, const PolicySearchInput& input) {
    const int64_t n = f.n;
    const double* lim = f.lim;
    const double delta = lim[5];
    const double margin = lim[6];
    const double p_success = f.p_success, residual = f.fail_residual;
    PolicySearch out;
    std::vector<AdaptiveLabel>& labels = out.labels;
    std::vector<uint8_t> dead;
    std::vector<int64_t> kept_stage;  // the stage in which a label was kept
    std::vector<std::vector<Kept>> kept(n);
    // Stage sources: pairs (and the end at B in stage 0), as label records with node -1.
    std::vector<AdaptiveLabel> sources{{1.0, 0.0, input.theta, input.theta, 0, -1, ARRIVAL_END, f.b, -1, -1}};
    std::vector<int64_t> fresh_stage(n, -1);  // the last stage in which a point kept a new label
    std::vector<int64_t> fresh_order;
    auto kept_flags = [&]() {
        std::vector<uint8_t> flags(labels.size(), 0);
        for (int64_t node = 0; node < n; ++node)
            for (const Kept& entry : kept[node]) flags[entry.id] = 1;
        return flags;
    };
    auto finish = [&](int64_t status) {
        out.status = status;
        for (const Kept& entry : kept[f.a]) out.kept_at_a.push_back(entry.id);
        out.kept = kept_flags();
        return out;
    };
    for (int64_t stage = 0; stage < input.max_stages; ++stage) {
        Heap heap;
        for (std::size_t position = 0; position < sources.size(); ++position)
            heap.push(sources[position].weighted, -1 - static_cast<int64_t>(position));
        fresh_order.clear();
        while (!heap.empty()) {
            const int64_t label_id = heap.pop().second;
            // Phase 1: the label or source popped, and what its subtree does next.
            int64_t node, mask, kind, first, second;
            double probability, weighted, box_v, box_h;
            if (label_id < 0) {
                const AdaptiveLabel& source = sources[-1 - label_id];
                if (orphan(source.kind, source.first, source.second, dead)) continue;
                node = source.point;
                probability = source.probability;
                weighted = source.weighted;
                box_v = source.sv;
                box_h = source.sh;
                mask = source.mask;
                kind = source.kind;
                first = source.first;
                second = source.second;
            } else {
                const AdaptiveLabel label = labels[label_id];
                if (orphan(label.kind, label.first, label.second, dead)) continue;
                // Phase 2: settling.
                node = label.node;
                probability = label.probability;
                weighted = label.weighted;
                mask = label.mask;
                const double sv = label.sv, sh = label.sh;
                // Lengths and probabilities within 1e-12 relative are equal: the same policy
                // probability summed in another order differs in its last bits, and an exact
                // comparison would keep the dearer subtree for a gain of 1e-16 in probability.
                const double tolerance = weighted + 1e-12 * weighted;
                const double probability_floor = probability - 1e-12 * probability;
                bool dominated = false;
                int64_t beaten = 0;
                std::vector<Kept>& row = kept[node];
                auto beats = [&](const Kept& entry) {
                    return weighted <= entry.weighted && probability >= entry.probability - 1e-12 * entry.probability &&
                           sv >= entry.sv && sh >= entry.sh && (mask & ~entry.mask) == 0;
                };
                for (const Kept& entry : row) {
                    if (entry.weighted <= tolerance && entry.probability >= probability_floor && entry.sv >= sv &&
                        entry.sh >= sh && (entry.mask & ~mask) == 0) {
                        dominated = true;
                        break;
                    }
                    if (beats(entry)) ++beaten;
                }
                if (dominated) continue;
                if (beaten) {
                    std::size_t write = 0;
                    for (std::size_t position = 0; position < row.size(); ++position) {
                        if (beats(row[position])) dead[row[position].id] = 1;
                        else row[write++] = row[position];
                    }
                    row.resize(write);
                }
                row.push_back({label_id, weighted, probability, sv, sh, mask});
                kept_stage[label_id] = stage;
                if (static_cast<int64_t>(labels.size()) > input.max_labels) {
                    out.status = STATUS_LIMIT;
                    return out;
                }
                if (node == f.a) continue;
                if (f.unreliable[node]) {
                    if (fresh_stage[node] != stage) {
                        fresh_stage[node] = stage;
                        fresh_order.push_back(node);
                    }
                    continue;  // paired at the stage's end
                }
                const int64_t own = input.bit_of[node];
                if (own >= 0 && ((mask >> own) & 1)) continue;
                if (!caps_at(f.kinds[node], lim, sv, sh, 0.0, false, 0.0, 0.0, &box_v, &box_h)) continue;
                if (own >= 0) mask = static_cast<int64_t>(static_cast<uint64_t>(mask) | bit(own));
                kind = ARRIVAL_ONE;
                first = label_id;
                second = -1;
            }
            // Phase 3: extension to every predecessor q of node.
            for (int64_t edge = f.reverse_indptr[node]; edge < f.reverse_indptr[node + 1]; ++edge) {
                const int64_t q = f.reverse_indices[edge];
                if (q == f.b) continue;
                const int64_t q_bit = input.bit_of[q];
                if (q_bit >= 0 && ((mask >> q_bit) & 1)) continue;
                const double d = f.reverse_chords[edge];
                const double step = (d + margin) * delta;
                const double slack_v = box_v - step, slack_h = box_h - step;
                if (slack_v < 0.0 || slack_h < 0.0) continue;
                const double box_q_v = smaller(slack_v, input.cap_v[q]), box_q_h = smaller(slack_h, input.cap_h[q]);
                if (box_q_v < input.floor_v[q] || box_q_h < input.floor_h[q]) continue;  // no flight leaves q inside
                const double new_weighted = weighted + d * probability;
                labels.push_back({probability, new_weighted, box_q_v, box_q_h, mask & input.memory[q], q, kind, node,
                                  first, second});
                dead.push_back(0);
                kept_stage.push_back(0);
                heap.push(new_weighted, static_cast<int64_t>(labels.size()) - 1);
            }
        }
        // Phase 4: pairing at the unreliable points that kept a new label.
        sources.clear();
        for (int64_t p : fresh_order) {
            int64_t fresh = 0;
            for (const Kept& entry : kept[p])
                if (kept_stage[entry.id] == stage) ++fresh;
            if (fresh == 0) continue;
            const int64_t room = input.max_labels - static_cast<int64_t>(labels.size()) -
                                 static_cast<int64_t>(sources.size());
            const int64_t status = pairs(labels, kept[p], kept_stage, stage, p, f.kinds[p], input.bit_of[p], lim,
                                         p_success, residual, input.give_up, sources, room);
            if (status != STATUS_DONE) {
                out.status = status;
                return out;
            }
        }
        if (sources.empty()) return finish(STATUS_DONE);
    }
    return finish(STATUS_UNSETTLED);
}

void subtree_points(int64_t count, const int64_t* kind, const int64_t* point, const int64_t* first,
                    const int64_t* second, int64_t words, uint64_t* points, bool* plain) {
    std::fill(points, points + count * words, uint64_t{0});
    for (int64_t label = 0; label < count; ++label) {
        bool elementary = true;
        const int children = kind[label] == ARRIVAL_END ? 0 : ((kind[label] == ARRIVAL_ONE || second[label] < 0) ? 1 : 2);
        uint64_t* mine = points + label * words;
        for (int index = 0; index < children; ++index) {
            const int64_t child = index == 0 ? first[label] : second[label];
            if (child >= label) {
                elementary = false;
                continue;
            }
            elementary = elementary && plain[child];
            const uint64_t* theirs = points + child * words;
            for (int64_t word = 0; word < words; ++word) mine[word] |= theirs[word];
        }
        const int64_t word = point[label] / 64, offset = point[label] % 64;
        if ((mine[word] >> offset) & 1) elementary = false;
        mine[word] |= bit(offset);
        plain[label] = elementary;
    }
}

namespace {

struct Bounded {
    double bound;
    bool solved;
    int64_t label;
};

// (bound, solved, label) of the state after the correction at `point` with errors (v, h) on a
// branch through `visited`; an infinite bound where no label fits. With turns a label's
// subtree is a straight one: it bounds the state, it does not solve it.
Bounded bound_of(const TreeInput& in, int64_t point, double v, double h, const std::vector<uint64_t>& visited) {
    int64_t forbidden = 0;
    for (int64_t position = in.memory_indptr[point]; position < in.memory_indptr[point + 1]; ++position) {
        const int64_t remembered = in.memory_point[position];
        if ((visited[remembered >> 6] >> (remembered & 63)) & 1)
            forbidden = static_cast<int64_t>(static_cast<uint64_t>(forbidden) | bit(in.memory_bit[position]));
    }
    double least = INF;
    for (int64_t label = in.starts[point]; label < in.starts[point + 1]; ++label) {  // in increasing W
        if (in.weighted[label] > least * (1.0 + 1e-12)) break;
        if (in.box_v[label] < v || in.box_h[label] < h || (in.masks[label] & forbidden) != 0) continue;
        if (least == INF) least = in.weighted[label];
        if (in.turning) break;
        if (in.plain[label]) {
            bool clear = true;
            const uint64_t* mine = in.points + label * in.words;
            for (int64_t word = 0; word < in.words; ++word) {
                if (mine[word] & visited[word]) {
                    clear = false;
                    break;
                }
            }
            if (clear) return {in.weighted[label], true, label};
        }
    }
    return {least, least == INF, -1};
}

// The heading a state arrives with: none (A without an initial heading), or a unit vector.
struct Heading {
    double x = 0.0, y = 0.0, z = 0.0;
    bool known = false;
};

void add_state(std::vector<PolicyState>& states, int64_t point, double v, double h, int64_t parent, int64_t depth,
               const Bounded& bounded, const Heading& heading = Heading{}) {
    PolicyState state{};
    state.v = v;
    state.h = h;
    state.hx = heading.x;
    state.hy = heading.y;
    state.hz = heading.z;
    state.headed = heading.known ? 1 : 0;
    state.bound = bounded.bound;
    state.point = static_cast<int32_t>(point);
    state.parent = static_cast<int32_t>(parent);
    state.depth = static_cast<int32_t>(depth);
    state.first_action = -1;
    state.action_count = 0;
    state.best = -1;
    state.label = static_cast<int32_t>(bounded.label);
    state.solved = bounded.solved ? 1 : 0;
    state.expanded = 0;
    states.push_back(state);
}

// Phase 3 for one state: its least action, its bound (never lowered) and whether solved.
void back_up(std::vector<PolicyState>& states, const std::vector<PolicyAction>& actions, int64_t state,
             double p_success) {
    int64_t best = -1;
    double value = INF;
    PolicyState& record = states[state];
    for (int64_t action = record.first_action; action < record.first_action + record.action_count; ++action) {
        const int64_t success = actions[action].success, failure = actions[action].failure;
        double total = actions[action].length;
        if (success >= 0) {
            if (failure >= 0) total += p_success * states[success].bound + (1.0 - p_success) * states[failure].bound;
            else total += states[success].bound;
        }
        if (total < value) {
            best = action;
            value = total;
        }
    }
    record.best = static_cast<int32_t>(best);
    record.bound = larger(record.bound, value);
    if (best < 0) {
        record.solved = 1;
        return;
    }
    const int64_t success = actions[best].success, failure = actions[best].failure;
    record.solved = ((success < 0 || states[success].solved) && (failure < 0 || states[failure].solved)) ? 1 : 0;
}

}  // namespace

TreeSearch tree_search(const Field& f, const TreeInput& in) {
    const double* lim = f.lim;
    const double delta = lim[5];
    const double margin = lim[6];
    const double p_success = f.p_success, residual = f.fail_residual;
    std::vector<uint64_t> visited(in.words, 0), child_visited(in.words, 0);
    TreeSearch out;
    std::vector<PolicyState>& states = out.states;
    std::vector<PolicyAction>& actions = out.actions;
    visited[f.a >> 6] |= bit(f.a & 63);
    Heading start;
    if (in.turning && f.has_heading0) start = {f.heading0[0], f.heading0[1], f.heading0[2], true};
    add_state(states, f.a, 0.0, 0.0, -1, 0, bound_of(in, f.a, 0.0, 0.0, visited), start);
    std::vector<int64_t> stack, tips, stamp;
    int64_t round_number = 0;
    while (!states[0].solved) {
        // Phase 1: the tips of the best partial policy.
        tips.clear();
        stack.assign(1, 0);
        while (!stack.empty()) {
            const int64_t state = stack.back();
            stack.pop_back();
            if (states[state].solved) continue;
            if (!states[state].expanded) {
                tips.push_back(state);
                continue;
            }
            const int64_t best = states[state].best;
            for (int64_t child : {static_cast<int64_t>(actions[best].success), static_cast<int64_t>(actions[best].failure)})
                if (child >= 0) stack.push_back(child);
        }
        // Phase 2: expansion.
        for (int64_t tip : tips) {
            const int64_t point = states[tip].point, depth = states[tip].depth;
            const double v0 = states[tip].v, h0 = states[tip].h;
            const double tip_hx = states[tip].hx, tip_hy = states[tip].hy, tip_hz = states[tip].hz;
            const bool tip_headed = states[tip].headed != 0;
            std::fill(visited.begin(), visited.end(), uint64_t{0});
            for (int64_t walker = tip; walker >= 0; walker = states[walker].parent)
                visited[states[walker].point >> 6] |= bit(states[walker].point & 63);
            const int64_t first = static_cast<int64_t>(actions.size());
            for (int64_t edge = f.indptr[point]; edge < f.indptr[point + 1]; ++edge) {
                const int64_t next = f.indices[edge];
                double length = f.chords[edge];
                Heading arrival;
                if (in.turning) {  // the leg from the state's heading, in the field's flight model
                    const Flown leg = fly(f, point, next, length, tip_hx, tip_hy, tip_hz, tip_headed);
                    if (!std::isfinite(leg.length)) continue;  // inside the turning circle
                    length = leg.length;
                    arrival = {leg.hx, leg.hy, leg.hz, true};
                }
                const double v = v0 + (length + margin) * delta, h = h0 + (length + margin) * delta;
                const int64_t kind = f.kinds[next];
                if (!arrival_ok(kind, v, h, lim)) continue;
                if (kind == KIND_B) {
                    actions.push_back({length, static_cast<int32_t>(next), -1, -1});
                    continue;
                }
                if ((visited[next >> 6] >> (next & 63)) & 1) continue;
                double good_v, good_h, bad_v, bad_h;
                if (kind == KIND_V) {
                    good_v = 0.0;
                    good_h = h;
                    bad_v = smaller(v, residual);
                    bad_h = h;
                } else {
                    good_v = v;
                    good_h = 0.0;
                    bad_v = v;
                    bad_h = smaller(h, residual);
                }
                child_visited = visited;
                child_visited[next >> 6] |= bit(next & 63);
                add_state(states, next, good_v, good_h, tip, depth + 1, bound_of(in, next, good_v, good_h, child_visited),
                          arrival);
                const int64_t success = static_cast<int64_t>(states.size()) - 1;
                int64_t failure = -1;
                if (f.unreliable[next]) {
                    add_state(states, next, bad_v, bad_h, tip, depth + 1, bound_of(in, next, bad_v, bad_h, child_visited),
                              arrival);
                    failure = static_cast<int64_t>(states.size()) - 1;
                }
                actions.push_back({length, static_cast<int32_t>(next), static_cast<int32_t>(success),
                                   static_cast<int32_t>(failure)});
            }
            states[tip].first_action = static_cast<int32_t>(first);
            states[tip].action_count = static_cast<int32_t>(static_cast<int64_t>(actions.size()) - first);
            states[tip].expanded = 1;
            back_up(states, actions, tip, p_success);
            if (static_cast<int64_t>(states.size()) > in.max_states) {
                out.status = STATUS_LIMIT;
                return out;
            }
        }
        // Phase 3: backup, the tips' ancestors deepest first (each once per round).
        if (stamp.size() < states.size()) stamp.resize(std::max(states.size(), 2 * stamp.size()), -1);
        stack.clear();
        for (int64_t tip : tips) {
            for (int64_t state = states[tip].parent; state >= 0 && stamp[state] != round_number;
                 state = states[state].parent) {
                stamp[state] = round_number;
                stack.push_back(state);
            }
        }
        std::vector<int64_t> order(stack.size());
        std::iota(order.begin(), order.end(), 0);
        std::stable_sort(order.begin(), order.end(),
                         [&](int64_t x, int64_t y) { return states[stack[x]].depth > states[stack[y]].depth; });
        for (int64_t position : order) back_up(states, actions, stack[position], p_success);
        ++round_number;
    }
    return out;
}

}  // namespace uavplan

// The variable neighbourhood search (the paper's Algorithm 2), one kernel for every objective
// (uavplan.solvers.heuristics.vns documents the method and its phases).
//
// vns_improve: phase 1, the prefix walk (positions from A to B, carrying the error-state
// distribution after the point before the position); phase 2, the block search (best_block:
// a depth-first branch and bound over blocks keeping the projection order, cut by chords to
// the successor and along the fixed tail plus the probability already lost times the
// penalty); phase 3, the completion (the block flown into its successor and the fixed tail).
// vns_sample: draw a position, draw a block, evaluate.
#include <cmath>

#include "ga.hpp"
#include "ga_detail.hpp"

namespace uavplan {
namespace {

using namespace ga;

// Workspace levels: 0 the state before the block, 1-4 after each block point, 5-6 ping-pong.
constexpr int64_t LEVELS = 7, SUCCESSOR = 5, SPARE = 6;
constexpr int64_t MOST_INSERTED = 4;

// route[:slot] + block[:size] + route[slot + removed:count] into out; returns the new count.
int64_t splice(const int64_t* route, int64_t count, int64_t slot, int64_t removed, const int64_t* block, int64_t size,
               int64_t* out) {
    int64_t written = 0;
    for (int64_t position = 0; position < slot; ++position) out[written++] = route[position];
    for (int64_t offset = 0; offset < size; ++offset) out[written++] = block[offset];
    for (int64_t position = slot + removed; position < count; ++position) out[written++] = route[position];
    return written;
}

// out[i]: the sum of the chords from route[i] to the end (a lower bound on flying it).
std::vector<double> tail_chords(const Field& f, const int64_t* route, int64_t count) {
    std::vector<double> out(count, 0.0);
    for (int64_t position = count - 2; position >= 0; --position)
        out[position] = out[position + 1] + chord(f, route[position], route[position + 1]);
    return out;
}

// What the block search starts from at one position.
struct Position {
    int64_t slot, removed, size, states;
    double prefix_length, low;
    double heading[3];
};

// Phase 2 (and 3): the block of `size` points (1-4) replacing route[slot:slot+removed] with the
// least fitness below `best`, by depth-first branch and bound. Level 0 of `work` holds the
// state before the block. Returns the best value; `best_block` holds the block if it beat `best`.
double best_block(const Field& f, int64_t mode, double penalty, const std::vector<int64_t>& route, int64_t count,
                  const Position& at, std::vector<uint8_t>& used, States& work, double best, int64_t* best_block,
                  int64_t& evaluations, const std::vector<double>& tails) {
    const int64_t slot = at.slot, removed = at.removed, size = at.size;
    const int64_t successor = route[slot + removed];
    const double high = successor != f.b ? f.projection[successor] : INF;
    const double tail = tails[slot + removed];  // the fixed tail's chords bound its flown length from below
    int64_t block[MOST_INSERTED], edge_at[MOST_INSERTED], edge_end[MOST_INSERTED], level_point[MOST_INSERTED];
    double level_length[MOST_INSERTED], level_low[MOST_INSERTED];
    int64_t level_states[MOST_INSERTED + 1];
    double level_lost[MOST_INSERTED + 1];  // probability lost before each level, times the penalty
    double level_heading[MOST_INSERTED + 1][3];
    level_point[0] = route[slot - 1];
    level_length[0] = at.prefix_length;
    level_low[0] = at.low;
    level_states[0] = at.states;
    level_lost[0] = (1.0 - total_mass(work.m(0), at.states)) * penalty;
    for (int axis = 0; axis < 3; ++axis) level_heading[0][axis] = at.heading[axis];
    edge_at[0] = f.indptr[level_point[0]];
    edge_end[0] = f.indptr[level_point[0] + 1];
    int64_t depth = 0;
    while (depth >= 0) {
        if (edge_at[depth] >= edge_end[depth]) {
            --depth;
            if (depth >= 0) used[block[depth]] = 0;
            continue;
        }
        const int64_t edge = edge_at[depth]++;
        const int64_t q = f.indices[edge];
        if (used[q] || q == f.b) continue;
        const double projection = f.projection[q];
        if (!(projection > level_low[depth] && projection < high)) continue;
        const double leg_chord = f.chords[edge];
        const double length_bound = level_length[depth] + leg_chord + chord(f, q, successor) + tail;
        if (length_bound + level_lost[depth] >= best) continue;
        const Flown leg = leg_from(f, level_point[depth], q, leg_chord, level_heading[depth][0],
                                   level_heading[depth][1], level_heading[depth][2]);
        if (!(leg.length < INF)) continue;
        const int64_t written = advance(f, mode, work, depth, level_states[depth], depth + 1, q, leg.length);
        if (written == 0) continue;
        const double lost = (1.0 - total_mass(work.m(depth + 1), written)) * penalty;
        if (mode == EVALUATION_DISTRIBUTION && length_bound - leg_chord + leg.length + lost >= best) continue;
        block[depth] = q;
        level_states[depth + 1] = written;
        level_lost[depth + 1] = lost;
        level_heading[depth + 1][0] = leg.hx;
        level_heading[depth + 1][1] = leg.hy;
        level_heading[depth + 1][2] = leg.hz;
        if (depth + 1 < size) {
            used[q] = 1;
            ++depth;
            level_point[depth] = q;
            level_length[depth] = level_length[depth - 1] + leg.length;
            level_low[depth] = projection;
            edge_at[depth] = f.indptr[q];
            edge_end[depth] = f.indptr[q + 1];
            continue;
        }
        // Phase 3, a complete block: fly into the successor, then the fixed tail (its length summed
        // on its own, as the fixed tail always is). Outside the distribution mode a failed check
        // ends the candidate (it cannot improve).
        ++evaluations;
        Flown out = leg_from(f, q, successor, chord(f, q, successor), leg.hx, leg.hy, leg.hz);
        if (!(out.length < INF)) continue;
        const double leg_out = out.length;
        int64_t level = depth + 1, states = written;
        if (states) {
            states = advance(f, mode, work, level, states, SUCCESSOR, successor, leg_out);
            level = SUCCESSOR;
            if (states == 0 && mode != EVALUATION_DISTRIBUTION) continue;
        }
        double rest = 0.0;
        bool dead = false;
        for (int64_t position = slot + removed + 1; position < count; ++position) {
            const int64_t p = route[position - 1], point = route[position];
            out = leg_from(f, p, point, chord(f, p, point), out.hx, out.hy, out.hz);
            if (!(out.length < INF)) {
                dead = true;
                break;
            }
            rest += out.length;
            if (states) {
                const int64_t target = level == SUCCESSOR ? SPARE : SUCCESSOR;
                states = advance(f, mode, work, level, states, target, point, out.length);
                level = target;
                if (states == 0 && mode != EVALUATION_DISTRIBUTION) {
                    dead = true;
                    break;
                }
            }
        }
        if (dead) continue;
        const double probability = total_mass(work.m(level), states);
        const double total = level_length[depth] + leg.length + leg_out + rest;
        const double value = total + (1.0 - probability) * penalty;
        if (value < best) {
            best = value;
            for (int64_t k = 0; k < size; ++k) best_block[k] = block[k];
        }
    }
    return best;
}

// Phase 2 of the sampled VNS: `inserted` points replacing route[slot:slot+removed], each drawn
// uniformly among the usable legs of the point before it with a projection between its
// predecessor's and the successor's. False at a dead end.
bool draw_block(const Field& f, Random& rng, const std::vector<int64_t>& route, int64_t slot, int64_t removed,
                int64_t inserted, std::vector<uint8_t>& used, int64_t* block, std::vector<int64_t>& options) {
    const int64_t successor = route[slot + removed];
    const double high = successor != f.b ? f.projection[successor] : INF;
    int64_t previous = route[slot - 1];
    double low = slot > 1 ? f.projection[previous] : -INF;
    for (int64_t position = 0; position < inserted; ++position) {
        int64_t found = 0;
        for (int64_t edge = f.indptr[previous]; edge < f.indptr[previous + 1]; ++edge) {
            const int64_t q = f.indices[edge];
            if (used[q] || q == f.b) continue;
            const double projection = f.projection[q];
            if (projection > low && projection < high) options[found++] = q;
        }
        if (found == 0) return false;
        const int64_t q = options[rng.below(found)];
        block[position] = q;
        used[q] = 1;
        previous = q;
        low = f.projection[q];
    }
    return true;
}

// What both searches start from: the route's copy to improve and its value (one evaluation).
struct Start {
    std::vector<int64_t> route;
    RouteValue value;
};

Start start(const Field& f, int64_t mode, double penalty, const int64_t* route, int64_t count, States& work) {
    return {std::vector<int64_t>(route, route + count), route_value(f, mode, penalty, route, count, work)};
}

void mark(std::vector<uint8_t>& used, const std::vector<int64_t>& route, int64_t count) {
    std::fill(used.begin(), used.end(), uint8_t{0});
    for (int64_t position = 0; position < count; ++position) used[route[position]] = 1;
}

}  // namespace

Improved vns_improve(const Field& f, int64_t mode, double penalty, const int64_t* route, int64_t count,
                     const int64_t* shapes, int64_t shape_count) {
    States work(LEVELS, 8), deletion_work(2, 8);
    Start from = start(f, mode, penalty, route, count, deletion_work);
    std::vector<int64_t>& current_route = from.route;
    double current = from.value.fitness;
    int64_t evaluations = 1;
    if (from.value.probability <= 0.0) return {current_route, current, evaluations};
    std::vector<uint8_t> used(f.n);
    int64_t chosen_block[MOST_INSERTED] = {0, 0, 0, 0};
    int64_t k = 0;
    while (k < shape_count) {
        const int64_t removed = shapes[2 * k], size = shapes[2 * k + 1];
        bool found = false;
        // Phase 1: the first improving move of this shape, positions from A to B, carrying the
        // error-state distribution after the point before the position.
        mark(used, current_route, count);
        std::vector<int64_t> candidate(count + MOST_INSERTED);
        const std::vector<double> tails = tail_chords(f, current_route.data(), count);
        Position at{0, removed, size, 1, 0.0, 0.0, {f.heading0[0], f.heading0[1], f.heading0[2]}};
        work.reset();
        for (int64_t slot = 1; slot < count - removed; ++slot) {
            if (slot > 1) {
                const int64_t p = current_route[slot - 2], q = current_route[slot - 1];
                const Flown leg = leg_from(f, p, q, chord(f, p, q), at.heading[0], at.heading[1], at.heading[2]);
                at.heading[0] = leg.hx;
                at.heading[1] = leg.hy;
                at.heading[2] = leg.hz;
                if (!(leg.length < INF) || at.states == 0) break;  // the rest cannot be repaired by later moves
                at.prefix_length += leg.length;
                // The state after route[slot - 1], back into level 0 through the spare level.
                at.states = advance(f, mode, work, 0, at.states, SPARE, q, leg.length);
                if (at.states == 0) break;
                for (int64_t state = 0; state < at.states; ++state) {
                    work.v(0)[state] = work.v(SPARE)[state];
                    work.h(0)[state] = work.h(SPARE)[state];
                    work.m(0)[state] = work.m(SPARE)[state];
                }
            }
            double value;
            if (size > 0) {
                // Phase 2 (and 3): the best block for the removed points.
                for (int64_t offset = 0; offset < removed; ++offset) used[current_route[slot + offset]] = 0;
                at.slot = slot;
                at.low = slot > 1 ? f.projection[current_route[slot - 1]] : -INF;
                value = best_block(f, mode, penalty, current_route, count, at, used, work, current, chosen_block,
                                   evaluations, tails);
                for (int64_t offset = 0; offset < removed; ++offset) used[current_route[slot + offset]] = 1;
            } else {
                const int64_t shorter = splice(current_route.data(), count, slot, removed, chosen_block, 0,
                                               candidate.data());
                ++evaluations;
                value = route_value(f, mode, penalty, candidate.data(), shorter, deletion_work).fitness;
            }
            if (value < current) {  // taking the improvement, as vns_sample does
                const int64_t new_count = splice(current_route.data(), count, slot, removed, chosen_block, size,
                                                 candidate.data());
                current_route.assign(candidate.begin(), candidate.begin() + new_count);
                count = new_count;
                current = value;
                found = true;
                break;
            }
        }
        k = found ? 0 : k + 1;
    }
    return {current_route, current, evaluations};
}

Improved vns_sample(const Field& f, int64_t mode, double penalty, const int64_t* route, int64_t count,
                    const int64_t* shapes, int64_t shape_count, Random& rng, int64_t attempts) {
    States work(2, 8);
    Start from = start(f, mode, penalty, route, count, work);
    std::vector<int64_t>& current_route = from.route;
    double current = from.value.fitness;
    int64_t evaluations = 1;
    if (from.value.probability <= 0.0) return {current_route, current, evaluations};
    std::vector<uint8_t> used(f.n);
    std::vector<int64_t> options(std::max(f.n, f.widest)), candidate(count + MOST_INSERTED);
    int64_t block[MOST_INSERTED] = {0, 0, 0, 0};
    int64_t k = 0;
    while (k < shape_count) {
        const int64_t removed = shapes[2 * k], inserted = shapes[2 * k + 1];
        bool improved = false;
        const int64_t tries = count - 2 >= removed ? attempts : 0;
        for (int64_t attempt = 0; attempt < tries; ++attempt) {
            // Phase 1: a position (A and B stay).
            const int64_t slot = 1 + rng.below(count - 1 - removed);
            mark(used, current_route, count);
            for (int64_t offset = 0; offset < removed; ++offset) used[current_route[slot + offset]] = 0;
            // Phase 2: the block put in (none for a deletion).
            if (inserted > 0 && !draw_block(f, rng, current_route, slot, removed, inserted, used, block, options))
                continue;
            if (static_cast<int64_t>(candidate.size()) < count + MOST_INSERTED) candidate.resize(count + MOST_INSERTED);
            const int64_t new_count = splice(current_route.data(), count, slot, removed, block, inserted,
                                             candidate.data());
            // Phase 3: the neighbour's value; an infeasible one is drawn again.
            const RouteValue neighbour = route_value(f, mode, penalty, candidate.data(), new_count, work);
            ++evaluations;
            if (neighbour.probability <= 0.0) continue;
            if (neighbour.fitness < current) {
                current_route.assign(candidate.begin(), candidate.begin() + new_count);
                count = new_count;
                current = neighbour.fitness;
                improved = true;
            }
            break;
        }
        k = improved ? 0 : k + 1;
    }
    return {current_route, current, evaluations};
}

}  // namespace uavplan

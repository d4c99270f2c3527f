// The GA's chromosome, evaluation, construction and mutation (uavplan.solvers.heuristics:
// encoding, construction, operators).
#include "ga.hpp"

#include "ga_detail.hpp"

namespace uavplan {

States::States(int64_t levels, int64_t capacity)
    : levels_(levels), capacity_(capacity < 2 ? 2 : capacity), data_(static_cast<std::size_t>(levels_ * 3 * capacity_)) {
    reset();
}

void States::reset() {
    v(0)[0] = 0.0;
    h(0)[0] = 0.0;
    m(0)[0] = 1.0;
}

void States::reserve(int64_t needed) {
    if (needed <= capacity_) return;
    const int64_t larger = 2 * needed;
    std::vector<double> grown(static_cast<std::size_t>(levels_ * 3 * larger));
    for (int64_t row = 0; row < 3 * levels_; ++row)
        for (int64_t k = 0; k < capacity_; ++k) grown[row * larger + k] = data_[row * capacity_ + k];
    data_.swap(grown);
    capacity_ = larger;
}

namespace ga {

int64_t advance(const Field& f, int64_t mode, States& work, int64_t source, int64_t count, int64_t target, int64_t point,
                double leg) {
    work.reserve(mode == EVALUATION_DISTRIBUTION ? 2 * count : count);
    return propagate(mode, f.kinds[point], f.unreliable[point], f.lim, f.p_success, f.fail_residual,
                     (leg + f.lim[6]) * f.lim[5], work.v(source), work.h(source), work.m(source), count, work.v(target),
                     work.h(target), work.m(target));
}

Step step(const Field& f, int64_t p, int64_t q, double chord_length, double vertical, double horizontal, double hx,
          double hy, double hz) {
    const Flown leg = leg_from(f, p, q, chord_length, hx, hy, hz);
    if (!(leg.length < INF)) return {leg.length, vertical, horizontal, hx, hy, hz, false};
    const double delta = f.lim[5];
    double new_v = vertical + (leg.length + f.lim[6]) * delta;
    double new_h = horizontal + (leg.length + f.lim[6]) * delta;
    const int64_t kind = f.kinds[q];
    const bool ok = arrival_ok(kind, new_v, new_h, f.lim);
    if (kind == KIND_V) new_v = 0.0;
    else if (kind == KIND_H) new_h = 0.0;
    return {leg.length, new_v, new_h, leg.hx, leg.hy, leg.hz, ok};
}

int64_t candidates(const Field& f, int64_t current, int64_t kind, double vertical, double horizontal, double hx,
                   double hy, double hz, const uint8_t* used, int64_t* out_points, double* out_weights) {
    const double delta = f.lim[5];
    const double reach = kind == KIND_V ? smaller(f.lim[0] - vertical, f.lim[1] - horizontal) / delta - f.lim[6]
                                        : smaller(f.lim[2] - vertical, f.lim[3] - horizontal) / delta - f.lim[6];
    if (reach < 0.0) return 0;
    int64_t count = 0;
    const double base = f.projection[current];
    for (int64_t edge = f.indptr[current]; edge < f.indptr[current + 1]; ++edge) {
        const int64_t q = f.indices[edge];
        if (f.kinds[q] != kind || used[q]) continue;
        const double leg_chord = f.chords[edge];
        if (leg_chord > reach * (1.0 + 1e-12) + 1e-9) continue;
        const double weight = f.projection[q] - base;
        if (weight <= 0.0) continue;
        // The exact check (the flown length, turn-aware) decides; the sphere above only filters.
        if (!step(f, current, q, leg_chord, vertical, horizontal, hx, hy, hz).ok) continue;
        out_points[count] = q;
        out_weights[count] = weight;
        ++count;
    }
    return count;
}

int64_t draw_weighted(Random& rng, const double* weights, int64_t count) {
    double total = 0.0;
    for (int64_t k = 0; k < count; ++k) total += weights[k];
    const double threshold = rng.random() * total;
    double running = 0.0;
    for (int64_t k = 0; k < count; ++k) {
        running += weights[k];
        if (threshold < running) return k;
    }
    return count - 1;
}

}  // namespace ga

using namespace ga;

int64_t decode(const Field& f, const uint8_t* genes, int64_t* route) {
    route[0] = f.a;
    int64_t count = 1;
    for (int64_t position = 0; position < f.n; ++position) {
        const int64_t point = f.order[position];
        if (genes[point] && point != f.a && point != f.b) route[count++] = point;
    }
    route[count] = f.b;
    return count + 1;
}

RouteValue route_value(const Field& f, int64_t mode, double penalty, const int64_t* route, int64_t count,
                       States& work) {
    work.reset();
    int64_t states = 1, level = 0;
    double length = 0.0;
    double hx = f.heading0[0], hy = f.heading0[1], hz = f.heading0[2];  // zeros when free
    for (int64_t position = 1; position < count; ++position) {
        const int64_t p = route[position - 1], q = route[position];
        const Flown leg = leg_from(f, p, q, chord(f, p, q), hx, hy, hz);
        hx = leg.hx;
        hy = leg.hy;
        hz = leg.hz;
        if (!(leg.length < INF)) return {INF, 0.0, INF};
        length += leg.length;
        if (states) {
            states = advance(f, mode, work, level, states, 1 - level, q, leg.length);
            level = 1 - level;
        }
    }
    const double probability = total_mass(work.m(level), states);
    return {length, probability, length + (1.0 - probability) * penalty};
}

void evaluate_population(const Field& f, int64_t mode, double penalty, const uint8_t* population, int64_t rows,
                         double* lengths, double* probabilities, double* fitness) {
    std::vector<int64_t> route(f.n + 2);
    States work(2, 8);
    for (int64_t individual = 0; individual < rows; ++individual) {
        const int64_t count = decode(f, population + individual * f.n, route.data());
        const RouteValue value = route_value(f, mode, penalty, route.data(), count, work);
        lengths[individual] = value.length;
        probabilities[individual] = value.probability;
        fitness[individual] = value.fitness;
    }
}

namespace {

// One individual by the space-vector projection heuristic (construction.py's Notes); true if
// it reached B within the limits. With backtracks > 0 (gavns+) a dead end steps back and draws
// another candidate there: a randomised depth-first search.
class Construction {
  public:
    explicit Construction(const Field& f)
        : f_(f), used_(f.n), points_(std::max(f.n, f.widest)), weights_(std::max(f.n, f.widest)), stack_points_(4 * f.n), stack_weights_(4 * f.n),
          depth_start_(f.n + 1), depth_count_(f.n + 1), depth_preferred_(f.n + 1), depth_point_(f.n + 1),
          depth_v_(f.n + 1), depth_h_(f.n + 1), depth_hx_(f.n + 1), depth_hy_(f.n + 1), depth_hz_(f.n + 1) {}

    bool build(Random& rng, uint8_t* genes, int64_t backtracks) {
        const Field& f = f_;
        std::fill(genes, genes + f.n, uint8_t{0});
        genes[f.a] = 1;
        genes[f.b] = 1;
        std::fill(used_.begin(), used_.end(), uint8_t{0});
        used_[f.a] = 1;
        used_[f.b] = 1;  // never a correction to step back from (a field's kinds are not trusted here)
        int64_t stack_top = 0, depth = 0, steps_back = 0;
        depth_point_[0] = f.a;
        depth_v_[0] = depth_h_[0] = 0.0;
        depth_hx_[0] = f.heading0[0];
        depth_hy_[0] = f.heading0[1];
        depth_hz_[0] = f.heading0[2];
        depth_count_[0] = -1;  // candidates not listed yet
        while (depth >= 0) {
            const int64_t current = depth_point_[depth];
            const double vertical = depth_v_[depth], horizontal = depth_h_[depth];
            const double hx = depth_hx_[depth], hy = depth_hy_[depth], hz = depth_hz_[depth];
            if (depth_count_[depth] < 0) {
                // Step 4 first: can the current point reach B?
                if (step(f, current, f.b, chord(f, current, f.b), vertical, horizontal, hx, hy, hz).ok) return true;
                // Step 1 (Eq. 21): correct next the error with the smaller margin.
                const double margin_v = smaller(f.lim[0], f.lim[2]) - vertical;
                const double margin_h = smaller(f.lim[1], f.lim[3]) - horizontal;
                const int64_t kind = margin_v > margin_h ? KIND_H : KIND_V;
                const int64_t other = kind == KIND_H ? KIND_V : KIND_H;
                // Step 2 (Eq. 24 and the turning filter): the preferred type, then the other.
                const int64_t preferred = list(current, kind, vertical, horizontal, hx, hy, hz, stack_top, 0);
                depth_start_[depth] = stack_top;
                int64_t count = preferred;
                if (preferred == 0 || backtracks > 0)
                    count += list(current, other, vertical, horizontal, hx, hy, hz, stack_top, count);
                depth_count_[depth] = count;
                depth_preferred_[depth] = preferred > 0 ? preferred : count;
                stack_top += count;
            }
            const int64_t start = depth_start_[depth];
            int64_t preferred = depth_preferred_[depth];
            // Step 3 (Eqs. 25-26): draw among the untried candidates of the preferred type (then of
            // the other type), with probability proportional to the projection.
            double total = 0.0;
            for (int64_t k = 0; k < preferred; ++k) total += stack_weights_[start + k];
            if (total <= 0.0 && preferred < depth_count_[depth]) {
                depth_preferred_[depth] = depth_count_[depth];
                preferred = depth_count_[depth];
                for (int64_t k = 0; k < preferred; ++k) total += stack_weights_[start + k];
            }
            if (total <= 0.0) {  // a dead end
                if (backtracks <= 0 || steps_back >= backtracks || depth == 0) return false;
                ++steps_back;
                stack_top = depth_start_[depth];
                --depth;
                used_[current] = 0;
                genes[current] = 0;
                continue;
            }
            const int64_t choice = draw_weighted(rng, &stack_weights_[start], preferred);
            const int64_t chosen = stack_points_[start + choice];
            stack_weights_[start + choice] = 0.0;
            if (backtracks <= 0)  // the paper's construction never revisits a choice
                for (int64_t k = 0; k < depth_count_[depth]; ++k) stack_weights_[start + k] = 0.0;
            const Step next = step(f, current, chosen, chord(f, current, chosen), vertical, horizontal, hx, hy, hz);
            genes[chosen] = 1;
            used_[chosen] = 1;
            ++depth;
            depth_point_[depth] = chosen;
            depth_v_[depth] = next.vertical;
            depth_h_[depth] = next.horizontal;
            depth_hx_[depth] = next.hx;
            depth_hy_[depth] = next.hy;
            depth_hz_[depth] = next.hz;
            depth_count_[depth] = -1;
        }
        return false;
    }

  private:
    // The candidates of `kind` put on the stack after `offset` entries from `top`; their count.
    int64_t list(int64_t current, int64_t kind, double vertical, double horizontal, double hx, double hy, double hz,
                 int64_t top, int64_t offset) {
        const int64_t found = candidates(f_, current, kind, vertical, horizontal, hx, hy, hz, used_.data(),
                                         points_.data(), weights_.data());
        const std::size_t needed = static_cast<std::size_t>(top + offset + found);
        if (needed > stack_points_.size()) {
            stack_points_.resize(needed);
            stack_weights_.resize(needed);
        }
        for (int64_t k = 0; k < found; ++k) {
            stack_points_[top + offset + k] = points_[k];
            stack_weights_[top + offset + k] = weights_[k];
        }
        return found;
    }

    const Field& f_;
    std::vector<uint8_t> used_;
    std::vector<int64_t> points_;
    std::vector<double> weights_;
    // Open choices: per depth its candidates (preferred type first) in one flat stack.
    std::vector<int64_t> stack_points_;
    std::vector<double> stack_weights_;
    std::vector<int64_t> depth_start_, depth_count_, depth_preferred_, depth_point_;
    std::vector<double> depth_v_, depth_h_, depth_hx_, depth_hy_, depth_hz_;
};

// Nominal state (vertical, horizontal, heading) after route[slot - 1]'s correction.
Step state_before(const Field& f, const int64_t* route, int64_t slot) {
    Step state{0.0, 0.0, 0.0, f.heading0[0], f.heading0[1], f.heading0[2], true};
    for (int64_t k = 1; k < slot; ++k)
        state = step(f, route[k - 1], route[k], chord(f, route[k - 1], route[k]), state.vertical, state.horizontal,
                     state.hx, state.hy, state.hz);
    return state;
}

// Reselect the route point at `slot` among its predecessor's candidates of its type.
int64_t reselect_at(const Field& f, Random& rng, uint8_t* genes, const int64_t* route, int64_t count, int64_t slot,
                    std::vector<uint8_t>& used, std::vector<int64_t>& points, std::vector<double>& weights) {
    const int64_t position1 = route[slot];
    const Step state = state_before(f, route, slot);
    std::fill(used.begin(), used.end(), uint8_t{0});
    for (int64_t k = 0; k < count; ++k) used[route[k]] = 1;
    const int64_t found = candidates(f, route[slot - 1], f.kinds[position1], state.vertical, state.horizontal,
                                     state.hx, state.hy, state.hz, used.data(), points.data(), weights.data());
    genes[position1] = 0;
    if (found == 0) return 0;
    genes[points[draw_weighted(rng, weights.data(), found)]] = 1;
    return 1;
}

// An off-route position1 (reselect_position "gene") takes the place of a route point of its
// type whose predecessor reaches it (Table 1's second row); with none, it is flipped.
int64_t swap_in(const Field& f, Random& rng, uint8_t* genes, const int64_t* route, int64_t count, int64_t position1,
                std::vector<int64_t>& options) {
    const int64_t kind = f.kinds[position1];
    int64_t found = 0;
    Step state{0.0, 0.0, 0.0, f.heading0[0], f.heading0[1], f.heading0[2], true};
    for (int64_t slot = 1; slot < count - 1; ++slot) {
        const int64_t predecessor = route[slot - 1];
        if (f.kinds[route[slot]] == kind && f.projection[position1] > f.projection[predecessor] &&
            step(f, predecessor, position1, chord(f, predecessor, position1), state.vertical, state.horizontal,
                 state.hx, state.hy, state.hz)
                .ok)
            options[found++] = slot;
        state = step(f, predecessor, route[slot], chord(f, predecessor, route[slot]), state.vertical,
                     state.horizontal, state.hx, state.hy, state.hz);
    }
    genes[position1] = 1;
    if (found == 0) return 0;
    genes[route[options[rng.below(found)]]] = 0;
    return 1;
}

// A correction gene drawn uniformly (A and B redrawn).
int64_t correction_gene(const Field& f, Random& rng) {
    while (true) {
        const int64_t position = rng.below(f.n);
        if (position != f.a && position != f.b) return position;
    }
}

}  // namespace

void initial_population(const Field& f, Random& rng, int64_t rows, int64_t backtracks, int64_t draws,
                        uint8_t* population) {
    Construction construction(f);
    for (int64_t individual = 0; individual < rows; ++individual)
        for (int64_t draw = 0; draw < draws; ++draw)
            if (construction.build(rng, population + individual * f.n, backtracks)) break;
}

void reselect_rows(const Field& f, Random& rng, uint8_t* population, const int64_t* chosen, int64_t count,
                   bool any_gene, int64_t* outcomes) {
    // Candidates are listed from one point's legs (options of a swap from the route's points).
    std::vector<int64_t> route(f.n + 2), points(std::max(f.n, f.widest));
    std::vector<double> weights(points.size());
    std::vector<uint8_t> used(f.n);
    for (int64_t k = 0; k < count; ++k) {
        uint8_t* genes = population + chosen[k] * f.n;
        const int64_t length = decode(f, genes, route.data());
        if (any_gene) {
            const int64_t position1 = correction_gene(f, rng);
            if (genes[position1] == 0) {
                outcomes[k] = swap_in(f, rng, genes, route.data(), length, position1, points);
                continue;
            }
            int64_t slot = 1;
            while (route[slot] != position1) ++slot;
            outcomes[k] = reselect_at(f, rng, genes, route.data(), length, slot, used, points, weights);
        } else if (length <= 2) {
            // No correction point to reselect: flip a random correction gene.
            genes[correction_gene(f, rng)] ^= 1;
            outcomes[k] = 0;
        } else {
            outcomes[k] = reselect_at(f, rng, genes, route.data(), length, 1 + rng.below(length - 2), used, points,
                                      weights);
        }
    }
}

void remove_route_points(const Field& f, Random& rng, uint8_t* population, const int64_t* chosen, int64_t count) {
    std::vector<int64_t> route(f.n + 2);
    for (int64_t k = 0; k < count; ++k) {
        uint8_t* genes = population + chosen[k] * f.n;
        const int64_t length = decode(f, genes, route.data());
        if (length > 2) genes[route[1 + rng.below(length - 2)]] = 0;
    }
}

}  // namespace uavplan

// Kernels of the turn-aware cost-to-go (the derivation of every floor is in
// uavplan/solvers/exact/turn_bound_kernel.py's module docstring).
//
// Phases of turn_search for every label it pops (a label is a suffix that starts at point p
// with its first leg to m, whose leg after that goes to s): dominance (an earlier label of the
// same leg p -> m with at least this slack and room, no longer, or shorter by at least the
// most its pending floor can add), settling, and extension to every predecessor o: the chord
// o -> p, the cone floor of the turn at p, the four-point floor of the turn at m, the cone
// floor's error growth checked against the caps, and the cut by the straight prefix bound.
#include "turn_bound.hpp"

#include <cmath>

namespace uavplan {
namespace {

constexpr double ANGLE_SAFETY = 1e-9;  // angles are taken this much in the floor's favour

struct Direction {
    double x, y, z, norm;
};

Direction direction(const Field& f, int64_t a, int64_t b) {
    const double x = f.x(b) - f.x(a), y = f.y(b) - f.y(a), z = f.z(b) - f.z(a);
    const double norm = std::sqrt(x * x + y * y + z * z);
    if (norm == 0.0) return {0.0, 0.0, 0.0, 0.0};  // coincident points: every floor through them is 0
    return {x / norm, y / norm, z / norm, norm};
}

double angle_between(double ax, double ay, double az, double bx, double by, double bz) {
    return std::acos(smaller(1.0, larger(-1.0, ax * bx + ay * by + az * bz)));
}

// Angle between the arrival heading and the chord after an arc of `turn` radians.
double deviation(double chord, double turn, double radius) {
    return std::asin(smaller(1.0, radius * (1.0 - std::cos(turn)) / chord));
}

// The most the arrival heading can lie off a chord (any arc): asin(2R / chord).
double widest_deviation(double chord, double radius) {
    if (chord <= 2.0 * radius * (1.0 + 1e-9)) return M_PI;
    return std::asin(2.0 * radius / chord) + ANGLE_SAFETY;
}

// (slack, room) a point of `kind` keeps when a leg of `step` error units leads into these
// caps; slack -1: impossible.
std::pair<double, double> leg_into(int64_t kind, double step, double cap_v, double cap_h) {
    const double slack = predecessor_slack(kind, step, cap_v, cap_h);
    if (slack < 0.0) return {-1.0, -1.0};
    const double corrected = kind == KIND_V ? cap_v : (kind == KIND_H ? cap_h : smaller(cap_v, cap_h));
    return {slack, corrected - step};
}

}  // namespace

double excess_of_turn(double chord, double angle, double radius) {
    if (angle <= 0.0) return 0.0;
    const double sin_w = std::sin(angle);
    const double tangent_squared = larger(0.0, chord * chord - 2.0 * radius * chord * sin_w);
    const double tangent = std::sqrt(tangent_squared);
    const double a = chord * std::cos(angle);
    const double b = radius - chord * sin_w;
    double turn = std::asin(smaller(1.0, radius / std::sqrt(radius * radius + tangent_squared))) - std::atan2(b, a);
    if (turn < 0.0) turn = turn > -1e-12 ? 0.0 : turn + 2.0 * M_PI;
    return radius * turn + tangent - chord;
}

double excess_floor(double chord, double angle, double radius) {
    angle = smaller(angle, M_PI) - ANGLE_SAFETY;
    if (angle <= 0.0) return 0.0;
    if (chord < 2.0 * radius) {
        const double gap = std::asin(chord / (2.0 * radius));
        if (angle > gap - ANGLE_SAFETY) angle = smaller(M_PI, larger(angle, M_PI - gap + ANGLE_SAFETY));
    }
    const double floor = excess_of_turn(chord, angle, radius) * (1.0 - 1e-9) - 1e-6;
    return floor > 0.0 ? floor : 0.0;
}

std::pair<double, double> cone_floor(const Field& f, int64_t p, int64_t m, int64_t s, double radius) {
    const Direction u = direction(f, p, m);
    const Direction v = direction(f, m, s);
    const double theta = angle_between(u.x, u.y, u.z, v.x, v.y, v.z);
    const double widest = widest_deviation(u.norm, radius);
    const double low = excess_floor(v.norm, theta - widest, radius);
    const double high =
        excess_floor(v.norm, smaller(M_PI, theta + widest) + 2 * ANGLE_SAFETY, radius) / (1.0 - 1e-9) + 2e-6;
    return {low, larger(0.0, high - low) + 1e-6};
}

double four_point_floor(const Field& f, int64_t o, int64_t p, int64_t m, int64_t s, double radius) {
    const Direction a = direction(f, o, p);
    const Direction c = direction(f, p, m);
    const Direction d = direction(f, m, s);
    const double to_p = a.norm, to_m = c.norm, to_s = d.norm;
    if (to_p <= 2.0 * radius * (1.0 + 1e-9) || to_m <= 2.0 * radius * (1.0 + 1e-9) || to_s == 0.0) return 0.0;
    const double theta = angle_between(c.x, c.y, c.z, d.x, d.y, d.z);
    // 1. The arc angle at p, and the deviation beta it gives at m.
    const double eps = widest_deviation(to_p, radius);
    const double theta_p = angle_between(a.x, a.y, a.z, c.x, c.y, c.z);
    const double turn_low = larger(0.0, theta_p - eps);
    const double turn_high = smaller(M_PI, theta_p + eps) + widest_deviation(to_m, radius);
    double beta_low = deviation(to_m, turn_low, radius);
    double beta_high;
    if (turn_high >= M_PI) {
        beta_high = widest_deviation(to_m, radius);
        beta_low = smaller(beta_low, std::asin(smaller(1.0, radius * (1.0 - std::cos(turn_high)) / to_m)));
    } else {
        beta_high = deviation(to_m, turn_high, radius);
    }
    beta_low = larger(0.0, beta_low * (1.0 - 1e-9) - ANGLE_SAFETY);
    beta_high = beta_high * (1.0 + 1e-9) + ANGLE_SAFETY;
    // 2. The side beta turns to.
    const double along = a.x * c.x + a.y * c.y + a.z * c.z;
    const double nx = along * c.x - a.x, ny = along * c.y - a.y, nz = along * c.z - a.z;
    const double n_norm = std::sqrt(nx * nx + ny * ny + nz * nz);
    const double sin_theta = std::sin(theta);
    double kappa = 1.0;
    const double shift = 2.0 * std::sin(eps / 2.0);
    if (n_norm > shift * (1.0 + 1e-6) + 1e-12 && sin_theta > 1e-9) {
        const double gamma = std::asin(smaller(1.0, shift / n_norm)) + ANGLE_SAFETY;
        const double along_next = d.x * c.x + d.y * c.y + d.z * c.z;
        const double ex = d.x - along_next * c.x, ey = d.y - along_next * c.y, ez = d.z - along_next * c.z;
        const double e_norm = std::sqrt(ex * ex + ey * ey + ez * ez);
        if (e_norm > 0.0) {
            const double phi = angle_between(nx / n_norm, ny / n_norm, nz / n_norm, ex / e_norm, ey / e_norm, ez / e_norm);
            kappa = std::cos(larger(0.0, phi - gamma));
        }
    }
    // 3. The smallest angle w at m: the largest cos w over beta in its range.
    const double cos_theta = std::cos(theta);
    double largest = larger(std::cos(beta_low) * cos_theta + std::sin(beta_low) * sin_theta * kappa,
                            std::cos(beta_high) * cos_theta + std::sin(beta_high) * sin_theta * kappa);
    const double stationary = std::atan2(kappa * sin_theta, cos_theta);
    if (beta_low < stationary && stationary < beta_high)
        largest = larger(largest, std::cos(stationary) * cos_theta + std::sin(stationary) * sin_theta * kappa);
    return excess_floor(to_s, std::acos(smaller(1.0, largest)), radius);
}

PrefixSearch prefix_search(const Field& f, const BoundTable& bound, double upper_bound, double tolerance) {
    const double delta = f.lim[5];
    const double margin = f.lim[6];
    std::vector<double> best_residual(f.n, INF);
    std::vector<PrefixLabel> labels;
    labels.reserve(1024);
    labels.push_back({f.a, 0.0, 0.0});
    std::vector<int64_t> permanent;
    Heap heap;
    heap.push(0.0, 0);
    int64_t created = 1;
    while (!heap.empty()) {
        const int64_t label = heap.pop().second;
        const PrefixLabel current = labels[label];
        const int64_t p = current.node;
        if (best_residual[p] <= current.residual) continue;
        best_residual[p] = current.residual;
        permanent.push_back(label);
        const int64_t kind_p = f.kinds[p];
        for (int64_t edge = f.indptr[p]; edge < f.indptr[p + 1]; ++edge) {
            const int64_t q = f.indices[edge];
            const double step = (f.chords[edge] + margin) * delta;
            const double vertical = kind_p != KIND_H ? step : current.residual + step;
            const double horizontal = kind_p != KIND_V ? step : current.residual + step;
            const int64_t kind = f.kinds[q];
            if (kind == KIND_B || !arrival_ok(kind, vertical - tolerance, horizontal - tolerance, f.lim)) continue;
            const double new_residual = kind == KIND_V ? horizontal : vertical;
            const double new_length = current.length + f.chords[edge];
            if (best_residual[q] <= new_residual) continue;
            BoundTable lenient = bound;
            lenient.slack_tolerance = tolerance;
            const double rest = bound_lookup(lenient, q, new_residual, int64_t{1} << 30);
            if (new_length + rest >= upper_bound) continue;
            labels.push_back({q, new_length, new_residual});
            heap.push(new_length, created);
            ++created;
        }
    }
    PrefixSearch out;
    out.labels.reserve(permanent.size());
    for (int64_t label : permanent) out.labels.push_back(labels[label]);
    out.created = created;
    return out;
}

namespace {

bool dominated(const std::vector<TurnLabel>& labels, const std::vector<int64_t>& head, const std::vector<int64_t>& chain,
               int64_t leg, int64_t after, double length, double slack, double room) {
    for (int64_t walker = head[leg]; walker >= 0; walker = chain[walker]) {
        const TurnLabel& other = labels[walker];
        if (other.slack >= slack && other.room >= room &&
            other.length + (other.after == after ? 0.0 : other.pending) <= length)
            return true;
    }
    return false;
}

}  // namespace

TurnSearch turn_search(const Field& f, const int64_t* prefix_pointer, const double* prefix_lengths,
                       const double* prefix_residuals, double upper_bound, int64_t max_labels, double tolerance) {
    const double delta = f.lim[5];
    const double margin = f.lim[6];
    const double radius = f.radius;
    const int64_t legs = f.legs;
    std::vector<int64_t> head(legs + 1, -1);  // per leg p -> m (its index among the reverse legs): newest label
    std::vector<int64_t> chain;  // per label: the next older label of its leg
    std::vector<TurnLabel> labels;
    labels.reserve(1024);
    labels.push_back({f.b, -1, -1, legs, 0.0, f.lim[4], f.lim[4], 0.0});
    std::vector<int64_t> permanent;
    Heap heap;
    heap.push(0.0, 0);
    int64_t created = 1, status = STATUS_DONE;
    while (!heap.empty()) {
        const int64_t label = heap.pop().second;
        const TurnLabel current = labels[label];
        // Dominance.
        if (dominated(labels, head, chain, current.leg, current.after, current.length, current.slack, current.room))
            continue;
        // Settling.
        if (label >= static_cast<int64_t>(chain.size())) chain.resize(std::max<std::size_t>(label + 1, 2 * chain.size()), -1);
        chain[label] = head[current.leg];
        head[current.leg] = label;
        permanent.push_back(label);
        const int64_t p = current.node, m = current.next, s = current.after;
        if (p == f.a) continue;
        // Extension to every predecessor o.
        const auto [cap_v, cap_h] = arrival_caps(f.lim, f.kinds[p], current.slack, tolerance);
        // The cone floor of the turn at m does not depend on o: what the four-point floor adds does.
        const double cone_m = (m >= 0 && s >= 0) ? cone_floor(f, p, m, s, radius).first : 0.0;
        for (int64_t edge = f.reverse_indptr[p]; edge < f.reverse_indptr[p + 1]; ++edge) {
            const int64_t o = f.reverse_indices[edge];
            const double chord = f.reverse_chords[edge];
            // Cheap cuts first: the floors only lengthen the suffix and shrink its slack.
            auto [slack, room] = leg_into(f.kinds[o], (chord + margin) * delta, cap_v, cap_h);
            if (slack < 0.0 ||
                current.length + chord + prefix_lookup(prefix_pointer, prefix_lengths, prefix_residuals, o,
                                                       slack + tolerance) >= upper_bound)
                continue;
            double turn_p = 0.0, pending = 0.0, turn_m = 0.0;
            if (m >= 0) {
                const auto cone = cone_floor(f, o, p, m, radius);
                turn_p = cone.first;
                pending = cone.second;
                if (s >= 0) turn_m = larger(0.0, four_point_floor(f, o, p, m, s, radius) - cone_m);
            }
            const double growth = turn_p * delta;  // the leg p -> m is at least this much longer
            if (growth > current.room + tolerance) continue;
            if (growth > 0.0) {
                const auto [grown_v, grown_h] = arrival_caps(f.lim, f.kinds[p], current.slack - growth, tolerance);
                const auto grown = leg_into(f.kinds[o], (chord + margin) * delta, grown_v, grown_h);
                slack = grown.first;
                room = grown.second;
                if (slack < 0.0) continue;
            }
            const double length = current.length + chord + turn_p + turn_m;
            if (length + prefix_lookup(prefix_pointer, prefix_lengths, prefix_residuals, o, slack + tolerance) >=
                upper_bound)
                continue;
            if (dominated(labels, head, chain, edge, m, length, slack, room)) continue;
            labels.push_back({o, p, m, edge, length, slack, room, pending});
            heap.push(length, created);
            ++created;
            if (created >= max_labels) {
                status = STATUS_LIMIT;
                break;
            }
        }
        if (status == STATUS_LIMIT) break;
    }
    TurnSearch out;
    out.labels.reserve(permanent.size());
    for (int64_t label : permanent) out.labels.push_back(labels[label]);
    out.created = created;
    out.status = status;
    return out;
}

double turn_lookup(const TurnTable& table, const Field& f, int64_t q, double hx, double hy, double hz,
                   bool use_heading, double residual, double tolerance) {
    const double delta = f.lim[5];
    double best = INF;
    for (int64_t group = table.point_start[q]; group < table.point_start[q + 1]; ++group) {
        if (table.group_shortest[group] >= best) break;
        double excess = 0.0;
        const int64_t s = table.group_next[group];
        if (use_heading && s >= 0) {
            const double leg =
                turn_leg(hx, hy, hz, f.x(q), f.y(q), f.z(q), f.x(s), f.y(s), f.z(s), f.radius, f.approximate).length;
            const double dx = f.x(s) - f.x(q), dy = f.y(s) - f.y(q), dz = f.z(s) - f.z(q);
            const double chord = std::sqrt(dx * dx + dy * dy + dz * dz);
            excess = larger(0.0, (leg - chord) * (1.0 - 1e-9) - 1e-6);
        }
        const double slack_needed = residual + excess * delta - tolerance;
        const double room_needed = excess * delta - tolerance;
        for (int64_t position = table.group_start[group]; position < table.group_end[group]; ++position) {
            const double value = table.length[position] + excess;
            if (value >= best) break;
            if (table.slack[position] >= slack_needed && table.room[position] >= room_needed) {
                best = value;
                break;
            }
        }
    }
    return best;
}

}  // namespace uavplan

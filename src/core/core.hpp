// The compiled core of uavplan: what every kernel shares.
//
// Conventions (the same as the Python model's, uavplan.instance and uavplan.flight):
// - lim is [alpha1, alpha2, beta1, beta2, theta, delta, margin]; a leg of d metres adds
//   (d + margin) * delta to both errors;
// - kind codes are uavplan.instance's (0 A, 1 V, 2 H, 3 B);
// - the first leg from A is straight unless an initial heading is given;
// - with flight-path limits, every leg is flown as level_leg says (docs/model.md, "Climb and
//   descent limits"), and the candidate legs' lengths are those legs flown straight.
// Kernels see the field through a Field of read-only views, checked once at the boundary
// (module.cpp); inside, indices are trusted.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace uavplan {

constexpr int64_t KIND_A = 0, KIND_V = 1, KIND_H = 2, KIND_B = 3;

// One status vocabulary for every kernel (uavplan.solvers.status.STATUS_*).
constexpr int64_t STATUS_DONE = 0, STATUS_LIMIT = 1, STATUS_CYCLES = 2, STATUS_UNSETTLED = 3;

constexpr double INF = std::numeric_limits<double>::infinity();

// The flight-path limits of a field (uavplan.model.FlightModel's max_climb, max_descent): the
// tangents of the steepest climb and descent angles, INF where there is no limit.
struct PathLimits {
    bool active = false;
    double climb_tangent = INF, descent_tangent = INF;
};

// tan of a limit angle given in degrees (90 or more: no limit). degrees * (pi / 180), as
// Python's math.radians computes it, so both sides get the same bits.
inline double limit_tangent(double degrees) {
    if (degrees >= 90.0) return INF;
    return std::tan(degrees * (M_PI / 180.0));
}

// The field as kernels read it: borrowed pointers into the caller's arrays.
struct Field {
    int64_t n = 0;
    const double* coords = nullptr;  // (n, 3)
    const int64_t* kinds = nullptr;  // (n,)
    const bool* unreliable = nullptr;  // (n,)
    const double* lim = nullptr;  // (7,)
    int64_t a = 0, b = 0;
    double radius = 0.0;
    bool approximate = false;
    const double* heading0 = nullptr;  // (3,)
    bool has_heading0 = false;
    double fail_residual = 0.0;
    double p_success = 1.0;
    const int64_t* indptr = nullptr;  // (n + 1,)
    const int64_t* indices = nullptr;  // (m,)
    const double* chords = nullptr;  // (m,)
    const int64_t* reverse_indptr = nullptr;
    const int64_t* reverse_indices = nullptr;
    const double* reverse_chords = nullptr;
    int64_t legs = 0;  // m
    int64_t widest = 0;  // the most legs out of one point (rows may repeat a leg)
    // The projection on AB and the points sorted by it (the GA's decoding; null for the
    // exact kernels, which never read them).
    const double* projection = nullptr;  // (n,)
    const int64_t* order = nullptr;  // (n,)
    PathLimits limits;  // flight-path limits (inactive: the competition's model)

    double x(int64_t p) const { return coords[3 * p]; }
    double y(int64_t p) const { return coords[3 * p + 1]; }
    double z(int64_t p) const { return coords[3 * p + 2]; }
};

// instance.arrival_passes: <= at V and H points, < at B, A checks nothing.
inline bool arrival_ok(int64_t kind, double vertical, double horizontal, const double* lim) {
    if (kind == KIND_V) return vertical <= lim[0] && horizontal <= lim[1];
    if (kind == KIND_H) return vertical <= lim[2] && horizontal <= lim[3];
    if (kind == KIND_B) return vertical < lim[4] && horizontal < lim[4];
    return true;
}

// Straight distance from every point to `point` (the expression every kernel uses).
inline std::vector<double> distances_to(const Field& f, int64_t point) {
    std::vector<double> out(f.n);
    for (int64_t i = 0; i < f.n; ++i) {
        double dx = f.x(point) - f.x(i);
        double dy = f.y(point) - f.y(i);
        double dz = f.z(point) - f.z(i);
        out[i] = std::sqrt(dx * dx + dy * dy + dz * dz);
    }
    return out;
}

// A turn-aware leg (flight.turn_leg): arc of radius R toward q, then the tangent.
struct TurnLeg {
    double length, turn_angle, hx, hy, hz, nx, ny, nz;
};

inline TurnLeg turn_leg(double ux, double uy, double uz, double px, double py, double pz, double qx, double qy,
                        double qz, double radius, bool approximate) {
    const double cx = qx - px, cy = qy - py, cz = qz - pz;
    const double chord = std::sqrt(cx * cx + cy * cy + cz * cz);
    if (chord == 0.0) return {0.0, 0.0, ux, uy, uz, 0.0, 0.0, 0.0};  // already there
    if (radius <= 0.0) return {chord, 0.0, cx / chord, cy / chord, cz / chord, 0.0, 0.0, 0.0};
    const double along = ux * cx + uy * cy + uz * cz;
    double cos_w = along / chord;
    if (cos_w > 1.0) cos_w = 1.0;
    else if (cos_w < -1.0) cos_w = -1.0;
    // The component of c perpendicular to u; its length is L sin w, computed directly.
    double nx = cx - along * ux, ny = cy - along * uy, nz = cz - along * uz;
    double perpendicular = std::sqrt(nx * nx + ny * ny + nz * nz);
    double sin_w = perpendicular / chord;
    if (sin_w > 1.0) sin_w = 1.0;
    const double w = std::atan2(sin_w, cos_w);
    if (perpendicular <= 1e-12 * chord) {
        if (cos_w > 0.0) return {chord, 0.0, ux, uy, uz, 0.0, 0.0, 0.0};
        // q straight behind: any turning plane will do; take one deterministically.
        double ax, ay, az;
        if (std::fabs(ux) <= std::fabs(uy) && std::fabs(ux) <= std::fabs(uz)) { ax = 1.0; ay = 0.0; az = 0.0; }
        else if (std::fabs(uy) <= std::fabs(uz)) { ax = 0.0; ay = 1.0; az = 0.0; }
        else { ax = 0.0; ay = 0.0; az = 1.0; }
        nx = uy * az - uz * ay;
        ny = uz * ax - ux * az;
        nz = ux * ay - uy * ax;
        perpendicular = std::sqrt(nx * nx + ny * ny + nz * nz);
        sin_w = 0.0;
    }
    nx /= perpendicular;
    ny /= perpendicular;
    nz /= perpendicular;
    const double tangent_squared = chord * chord - 2.0 * radius * chord * sin_w;
    if (tangent_squared < 0.0) return {INF, 0.0, ux, uy, uz, nx, ny, nz};
    const double tangent = std::sqrt(tangent_squared);
    const double a = chord * cos_w;
    const double b = radius - chord * sin_w;
    const double centre_distance = std::sqrt(radius * radius + tangent_squared);
    double t = std::asin(std::fmin(1.0, radius / centre_distance)) - std::atan2(b, a);
    if (t < 0.0) t = t > -1e-12 ? 0.0 : t + 2.0 * M_PI;
    double hx = std::cos(t) * ux + std::sin(t) * nx;
    double hy = std::cos(t) * uy + std::sin(t) * ny;
    double hz = std::cos(t) * uz + std::sin(t) * nz;
    const double norm = std::sqrt(hx * hx + hy * hy + hz * hz);
    hx /= norm;
    hy /= norm;
    hz /= norm;
    const double arc_angle = approximate ? w : t;
    return {radius * arc_angle + tangent, t, hx, hy, hz, nx, ny, nz};
}


// The extra horizontal distance a leg of `horizontal` metres needs to change its height by
// `dz` within the limits: none when its own length suffices; else whole turns of a helix
// at the start point, of radius at least R (so at least 2 pi R of horizontal flight; with
// R = 0, exactly what is missing).
inline double helix_horizontal(double horizontal, double dz, const PathLimits& limits, double radius) {
    const double tangent = dz > 0.0 ? limits.climb_tangent : limits.descent_tangent;
    if (dz == 0.0 || !(tangent < INF)) return 0.0;
    const double needed = std::fabs(dz) / tangent;  // horizontal distance flown at the limit angle
    const double missing = needed - horizontal;
    if (!(missing > 0.0)) return 0.0;
    const double turn = 2.0 * M_PI * radius;
    return missing > turn ? missing : turn;
}

// A leg with flight-path limits (docs/model.md): the turn is level, an arc of radius R in
// the horizontal plane from the horizontal heading u toward q, then the tangent; the height
// changes at one constant flight-path angle along the whole leg, helix included, so the
// flown length is sqrt((horizontal + helix)^2 + dz^2). `free`: no heading (the first leg
// from A without an initial heading), flown straight toward q. A leg with neither a turn
// nor a helix is the chord, with the very expression every kernel uses.
struct LevelLeg {
    double length, horizontal, helix, turn_angle, hx, hy, side;  // side: +1 turns left, -1 right
};

inline LevelLeg level_leg(double ux, double uy, bool free, double px, double py, double pz, double qx, double qy,
                          double qz, double radius, const PathLimits& limits) {
    const double cx = qx - px, cy = qy - py, cz = qz - pz;
    const double across = std::sqrt(cx * cx + cy * cy);  // the horizontal chord
    double norm = std::sqrt(ux * ux + uy * uy);
    if (free || radius <= 0.0 || norm == 0.0 || across == 0.0) {
        // Straight toward q (or straight up or down: q above p, the heading kept).
        double hx = ux, hy = uy;
        if (across > 0.0) {
            hx = cx / across;
            hy = cy / across;
        } else if (norm > 0.0) {
            hx /= norm;
            hy /= norm;
        }
        const double helix = helix_horizontal(across, cz, limits, radius);
        const double length = helix > 0.0 ? std::sqrt((across + helix) * (across + helix) + cz * cz)
                                          : std::sqrt(cx * cx + cy * cy + cz * cz);
        return {length, across, helix, 0.0, hx, hy, 1.0};
    }
    ux /= norm;
    uy /= norm;
    const double along = ux * cx + uy * cy;
    const double cross = ux * cy - uy * cx;  // > 0: q lies to the left
    double cos_w = along / across;
    if (cos_w > 1.0) cos_w = 1.0;
    else if (cos_w < -1.0) cos_w = -1.0;
    double sin_w = std::fabs(cross) / across;
    if (sin_w > 1.0) sin_w = 1.0;
    const double side = cross >= 0.0 ? 1.0 : -1.0;  // q straight behind: turn left
    if (std::fabs(cross) <= 1e-12 * across) {
        if (cos_w > 0.0) {  // straight ahead
            const double helix = helix_horizontal(across, cz, limits, radius);
            const double length = helix > 0.0 ? std::sqrt((across + helix) * (across + helix) + cz * cz)
                                              : std::sqrt(cx * cx + cy * cy + cz * cz);
            return {length, across, helix, 0.0, ux, uy, 1.0};
        }
        sin_w = 0.0;
    }
    const double tangent_squared = across * across - 2.0 * radius * across * sin_w;
    if (tangent_squared < 0.0) return {INF, INF, 0.0, 0.0, ux, uy, side};  // q inside the turning circle
    const double tangent = std::sqrt(tangent_squared);
    const double a = across * cos_w;
    const double b = radius - across * sin_w;
    const double centre_distance = std::sqrt(radius * radius + tangent_squared);
    double t = std::asin(std::fmin(1.0, radius / centre_distance)) - std::atan2(b, a);
    if (t < 0.0) t = t > -1e-12 ? 0.0 : t + 2.0 * M_PI;
    const double c = std::cos(t), s = side * std::sin(t);
    double hx = c * ux - s * uy, hy = s * ux + c * uy;
    norm = std::sqrt(hx * hx + hy * hy);
    hx /= norm;
    hy /= norm;
    const double horizontal = radius * t + tangent;
    const double helix = helix_horizontal(horizontal, cz, limits, radius);
    const double flat = horizontal + helix;
    return {std::sqrt(flat * flat + cz * cz), horizontal, helix, t, hx, hy, side};
}

// The length of the leg c = q - p flown straight within the limits (no turning radius): the
// chord, or |dz| / sin(limit) when it is steeper. Every flown leg of the field is at least
// this long (candidate legs, bounds), and with straight legs it is the leg.
inline double straight_length(double cx, double cy, double cz, const PathLimits& limits) {
    const double chord = std::sqrt(cx * cx + cy * cy + cz * cz);
    if (!limits.active) return chord;
    const double across = std::sqrt(cx * cx + cy * cy);
    const double helix = helix_horizontal(across, cz, limits, 0.0);
    return helix > 0.0 ? std::sqrt((across + helix) * (across + helix) + cz * cz) : chord;
}

// Length and arrival heading of the leg p -> q, in the field's one flight model:
// `chord_length` is the candidate leg's length (the chord, or straight_length with limits),
// which straight legs fly as it is; `turning` false flies out of A without a heading.
struct Flown {
    double length, hx, hy, hz;
};

inline Flown fly(const Field& f, int64_t p, int64_t q, double chord_length, double hx, double hy, double hz,
                 bool turning) {
    if (f.limits.active && f.radius > 0.0) {
        const LevelLeg leg = level_leg(hx, hy, !turning, f.x(p), f.y(p), f.z(p), f.x(q), f.y(q), f.z(q), f.radius,
                                       f.limits);
        return {leg.length, leg.hx, leg.hy, 0.0};
    }
    if (!turning) {
        if (chord_length > 0.0)
            return {chord_length, (f.x(q) - f.x(p)) / chord_length, (f.y(q) - f.y(p)) / chord_length,
                    (f.z(q) - f.z(p)) / chord_length};
        return {chord_length, hx, hy, hz};
    }
    const TurnLeg leg = turn_leg(hx, hy, hz, f.x(p), f.y(p), f.z(p), f.x(q), f.y(q), f.z(q), f.radius, f.approximate);
    return {leg.length, leg.hx, leg.hy, leg.hz};
}

// Evaluation modes of an unreliable correction (uavplan.objectives.EVALUATION_*).
constexpr int64_t EVALUATION_NOMINAL = 0, EVALUATION_ALL_FAIL = 1, EVALUATION_DISTRIBUTION = 2;

// Fly a leg adding `step` (error units) to every state of a distribution, check the arrival,
// correct; returns the number of states written to out_*. Nominal: a correction succeeds;
// all-fail: it fails (the error becomes min(e, fail_residual)); distribution: each state
// splits into success (weight p) and failure (1 - p), equal states merging. States failing
// the check are dropped with their mass. out_* need room for 2 * count states in the
// distribution mode, count otherwise.
inline int64_t propagate(int64_t mode, int64_t kind, bool unreliable, const double* lim, double p_success,
                         double fail_residual, double step, const double* in_v, const double* in_h, const double* in_m,
                         int64_t count, double* out_v, double* out_h, double* out_m) {
    const bool correcting = kind == KIND_V || kind == KIND_H;
    const bool splits = mode == EVALUATION_DISTRIBUTION && unreliable && correcting;
    const bool fails = mode == EVALUATION_ALL_FAIL && unreliable && correcting;
    int64_t written = 0;
    for (int64_t s = 0; s < count; ++s) {
        const double vertical = in_v[s] + step;
        const double horizontal = in_h[s] + step;
        if (!arrival_ok(kind, vertical, horizontal, lim)) continue;
        const double mass = in_m[s];
        for (int branch = 0; branch < 2; ++branch) {
            double weight;
            bool failed;
            if (branch == 0) {
                weight = splits ? p_success : 1.0;
                failed = fails;
            } else {
                if (!splits) break;
                weight = 1.0 - p_success;
                failed = true;
            }
            if (weight <= 0.0) continue;
            double new_v = vertical, new_h = horizontal;
            if (kind == KIND_V) new_v = failed ? (fail_residual < vertical ? fail_residual : vertical) : 0.0;
            else if (kind == KIND_H) new_h = failed ? (fail_residual < horizontal ? fail_residual : horizontal) : 0.0;
            bool merged = false;
            for (int64_t k = 0; k < written; ++k) {
                if (out_v[k] == new_v && out_h[k] == new_h) {
                    out_m[k] += mass * weight;
                    merged = true;
                    break;
                }
            }
            if (!merged) {
                out_v[written] = new_v;
                out_h[written] = new_h;
                out_m[written] = mass * weight;
                ++written;
            }
        }
    }
    return written;
}

// The one binary heap of every kernel: by key, ties by value (as Python's heapq orders
// (key, value) tuples).
class Heap {
  public:
    bool empty() const { return keys_.empty(); }
    std::size_t size() const { return keys_.size(); }

    void push(double key, int64_t value) {
        std::size_t position = keys_.size();
        keys_.push_back(key);
        values_.push_back(value);
        while (position > 0) {
            const std::size_t parent = (position - 1) >> 1;
            if (!before(key, value, keys_[parent], values_[parent])) break;
            keys_[position] = keys_[parent];
            values_[position] = values_[parent];
            position = parent;
        }
        keys_[position] = key;
        values_[position] = value;
    }

    // Pops the smallest (key, value).
    std::pair<double, int64_t> pop() {
        const double top_key = keys_[0];
        const int64_t top_value = values_[0];
        const double key = keys_.back();
        const int64_t value = values_.back();
        keys_.pop_back();
        values_.pop_back();
        const std::size_t size = keys_.size();
        if (size > 0) {
            std::size_t position = 0;
            while (true) {
                std::size_t child = 2 * position + 1;
                if (child >= size) break;
                if (child + 1 < size && before(keys_[child + 1], values_[child + 1], keys_[child], values_[child]))
                    ++child;
                if (!before(keys_[child], values_[child], key, value)) break;
                keys_[position] = keys_[child];
                values_[position] = values_[child];
                position = child;
            }
            keys_[position] = key;
            values_[position] = value;
        }
        return {top_key, top_value};
    }

  private:
    static bool before(double key_a, int64_t value_a, double key_b, int64_t value_b) {
        return key_a < key_b || (key_a == key_b && value_a < value_b);
    }
    std::vector<double> keys_;
    std::vector<int64_t> values_;
};

}  // namespace uavplan

// What the GA's kernels (ga.cpp, vns.cpp) share and nothing else reads.
#pragma once

#include <algorithm>
#include <cmath>

#include "ga.hpp"

namespace uavplan {
namespace ga {

// Python's min(a, b): b only if it is smaller (so a NaN in a is kept, as the reference does).
inline double smaller(double a, double b) { return b < a ? b : a; }

// The leg p -> q flown straight: the chord, or with flight-path limits straight_length (a
// route's legs need not be candidate legs, so the GA computes them where it needs them).
inline double chord(const Field& f, int64_t p, int64_t q) {
    return straight_length(f.x(q) - f.x(p), f.y(q) - f.y(p), f.z(q) - f.z(p), f.limits);
}

// The leg p -> q in the field's flight model (straight out of A without an initial heading).
inline Flown leg_from(const Field& f, int64_t p, int64_t q, double chord_length, double hx, double hy, double hz) {
    const bool turning = f.radius > 0.0 && (p != f.a || f.has_heading0);
    return fly(f, p, q, chord_length, hx, hy, hz, turning);
}

// Probability held by a distribution (its total mass, at most 1).
inline double total_mass(const double* masses, int64_t count) {
    double total = 0.0;
    for (int64_t k = 0; k < count; ++k) total += masses[k];
    return smaller(total, 1.0);
}

// Propagate level `source` (`count` states) over a leg of `leg` metres into `point`, writing
// level `target`; returns the states written.
int64_t advance(const Field& f, int64_t mode, States& work, int64_t source, int64_t count, int64_t target, int64_t point,
                double leg);

// Fly p -> q with every correction succeeding, check q, apply q's correction (the construction
// and the mutation reason on the nominal errors, whatever the objective).
struct Step {
    double leg, vertical, horizontal, hx, hy, hz;
    bool ok;  // false if the leg is impossible or q's check fails
};

Step step(const Field& f, int64_t p, int64_t q, double chord_length, double vertical, double horizontal, double hx,
          double hy, double hz);

// Points of `kind` in the candidate sphere of `current` (Eq. 24), ahead along AB (Eq. 25),
// passing the turning filter and reachable within limits; weights are the projections K.
int64_t candidates(const Field& f, int64_t current, int64_t kind, double vertical, double horizontal, double hx,
                   double hy, double hz, const uint8_t* used, int64_t* out_points, double* out_weights);

// An index drawn with probability proportional to its weight (Eq. 26).
int64_t draw_weighted(Random& rng, const double* weights, int64_t count);

}  // namespace ga
}  // namespace uavplan

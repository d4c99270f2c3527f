// The GA's kernels (uavplan.solvers.heuristics): the chromosome's route and its evaluation,
// the space-vector projection construction, the reselected mutation and the variable
// neighbourhood search. The Python modules of the same names document the methods.
#pragma once

#include <cstdint>
#include <vector>

#include "core.hpp"
#include "random.hpp"

namespace uavplan {

// Distributions of error states: `levels` of them, each `capacity` states (vertical,
// horizontal, mass). Level 0 starts as the one state (0, 0) of mass 1.
class States {
  public:
    States(int64_t levels, int64_t capacity);
    double* v(int64_t level) { return &data_[(3 * level) * capacity_]; }
    double* h(int64_t level) { return &data_[(3 * level + 1) * capacity_]; }
    double* m(int64_t level) { return &data_[(3 * level + 2) * capacity_]; }
    void reset();  // level 0 back to the start state
    void reserve(int64_t needed);  // room for `needed` states in every level, contents kept

  private:
    int64_t levels_, capacity_;
    std::vector<double> data_;
};

// The route of a chromosome: A, its chosen points by projection on AB, B. Returns the count.
int64_t decode(const Field& f, const uint8_t* genes, int64_t* route);

struct RouteValue {
    double length, probability, fitness;
};

// Flown length, probability that every check passes and fitness length + (1 - P) * penalty
// of route[:count] (inf for an impossible turn).
RouteValue route_value(const Field& f, int64_t mode, double penalty, const int64_t* route, int64_t count,
                       States& work);

void evaluate_population(const Field& f, int64_t mode, double penalty, const uint8_t* population, int64_t rows,
                         double* lengths, double* probabilities, double* fitness);

// `rows` individuals by the construction, each drawn up to `draws` times until it reaches B.
void initial_population(const Field& f, Random& rng, int64_t rows, int64_t backtracks, int64_t draws,
                        uint8_t* population);

// The reselected mutation of each chosen row, in place; outcome 1 where a point was reselected.
void reselect_rows(const Field& f, Random& rng, uint8_t* population, const int64_t* chosen, int64_t count,
                   bool any_gene, int64_t* outcomes);

// The common mutation on a route position: each chosen row loses one correction point.
void remove_route_points(const Field& f, Random& rng, uint8_t* population, const int64_t* chosen, int64_t count);

struct Improved {
    std::vector<int64_t> route;
    double value;
    int64_t evaluations;
};

// Algorithm 2 on a route, every neighbour of each shape (removed, inserted) enumerated.
Improved vns_improve(const Field& f, int64_t mode, double penalty, const int64_t* route, int64_t count,
                     const int64_t* shapes, int64_t shape_count);

// Algorithm 2 with one sampled neighbour per neighbourhood (up to `attempts` draws).
Improved vns_sample(const Field& f, int64_t mode, double penalty, const int64_t* route, int64_t count,
                    const int64_t* shapes, int64_t shape_count, Random& rng, int64_t attempts);

}  // namespace uavplan

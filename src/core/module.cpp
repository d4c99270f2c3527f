// uavplan._core: the Python boundary of the compiled core.
//
// Every array crossing it is typed by nanobind (dtype, dimensions, C order, read-only views
// of the caller's memory) and taken without conversion (noconvert: never a silent copy); a
// wrong dtype or layout is a TypeError raised by nanobind itself. What nanobind cannot see (shapes that must agree with each other, index
// values inside the field) is checked here before any kernel runs, with a TypeError or
// ValueError naming the argument. Kernels run with the GIL released.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>

#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "adaptive.hpp"
#include "bound.hpp"
#include "branch.hpp"
#include "core.hpp"
#include "front.hpp"
#include "ga.hpp"
#include "labels.hpp"
#include "legs.hpp"
#include "turn_bound.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

using uavplan::Field;
using uavplan::INF;

template <typename T>
using Vector = nb::ndarray<const T, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using Points = nb::ndarray<const double, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;

[[noreturn]] void type_error(const std::string& message) { throw nb::type_error(message.c_str()); }
[[noreturn]] void value_error(const std::string& message) { throw nb::value_error(message.c_str()); }

template <typename T>
void expect_length(const Vector<T>& array, std::size_t length, const char* name) {
    if (array.shape(0) != length)
        type_error(std::string(name) + ": expected " + std::to_string(length) + " entries, got " +
                   std::to_string(array.shape(0)));
}

// Every entry of `array` in [0, upper).
void expect_indices(const Vector<int64_t>& array, int64_t upper, const char* name) {
    const int64_t* data = array.data();
    for (std::size_t k = 0; k < array.shape(0); ++k)
        if (data[k] < 0 || data[k] >= upper)
            value_error(std::string(name) + ": entry " + std::to_string(k) + " is " + std::to_string(data[k]) +
                        ", outside 0.." + std::to_string(upper - 1));
}

// Compressed rows: indptr starts at 0, never decreases, ends at the number of columns.
void expect_rows(const Vector<int64_t>& indptr, const Vector<int64_t>& indices, int64_t n, const char* name) {
    expect_length(indptr, static_cast<std::size_t>(n + 1), name);
    const int64_t* row = indptr.data();
    if (row[0] != 0) value_error(std::string(name) + ": must start at 0");
    for (int64_t i = 0; i < n; ++i)
        if (row[i + 1] < row[i]) value_error(std::string(name) + ": decreases at row " + std::to_string(i));
    if (row[n] != static_cast<int64_t>(indices.shape(0)))
        value_error(std::string(name) + ": ends at " + std::to_string(row[n]) + " for " +
                    std::to_string(indices.shape(0)) + " legs");
    expect_indices(indices, n, name);
}

template <typename T>
nb::ndarray<nb::numpy, T, nb::ndim<1>> to_numpy(uavplan::Buffer<T>&& values) {
    T* data = values.data.release();
    const std::size_t size = values.size;
    nb::capsule owner(data, [](void* pointer) noexcept { delete[] static_cast<T*>(pointer); });
    return nb::ndarray<nb::numpy, T, nb::ndim<1>>(data, {size}, owner);
}

// A vector handed to numpy without a copy, its elements viewed as `View` (a record store as
// bytes, uint8 flags as bool), one-dimensional, or in rows of `columns` where given.
template <typename View, typename Stored>
nb::ndarray<nb::numpy, View> handed_over(std::vector<Stored>&& values, std::size_t columns = 0) {
    static_assert(sizeof(Stored) % sizeof(View) == 0, "a stored element must hold whole view elements");
    auto* owned = new std::vector<Stored>(std::move(values));
    nb::capsule owner(owned, [](void* pointer) noexcept { delete static_cast<std::vector<Stored>*>(pointer); });
    const std::size_t count = owned->size() * (sizeof(Stored) / sizeof(View));
    View* data = reinterpret_cast<View*>(owned->data());
    if (columns == 0) return nb::ndarray<nb::numpy, View>(data, {count}, owner);
    return nb::ndarray<nb::numpy, View>(data, {count / columns, columns}, owner);
}

template <typename T>
nb::ndarray<nb::numpy, T> to_numpy(std::vector<T>&& values) {
    return handed_over<T>(std::move(values));
}

// A record store as bytes (Python views them as the record dtype of the same layout).
template <typename Record>
nb::ndarray<nb::numpy, uint8_t> records(std::vector<Record>&& store) {
    return handed_over<uint8_t>(std::move(store));
}

// Sorted groups: `pointer` has n + 1 entries from 0, never decreasing, ending at most at `size`.
void expect_pointer(const Vector<int64_t>& pointer, int64_t n, std::size_t size, const char* name) {
    expect_length(pointer, static_cast<std::size_t>(n + 1), name);
    const int64_t* row = pointer.data();
    if (row[0] != 0) value_error(std::string(name) + ": must start at 0");
    for (int64_t i = 0; i < n; ++i)
        if (row[i + 1] < row[i]) value_error(std::string(name) + ": decreases at point " + std::to_string(i));
    if (row[n] > static_cast<int64_t>(size))
        value_error(std::string(name) + ": ends at " + std::to_string(row[n]) + " past its " + std::to_string(size) +
                    " entries");
}

// Flight-path limits in degrees: each above 0 and at most 90 (90: no limit in that sense).
uavplan::PathLimits path_limits(double climb_deg, double descent_deg) {
    for (const auto& [value, name] : {std::pair<double, const char*>{climb_deg, "climb_limit_deg"},
                                      std::pair<double, const char*>{descent_deg, "descent_limit_deg"}})
        if (!(value > 0.0 && value <= 90.0))
            value_error(std::string(name) + ": a flight-path angle above 0 and at most 90 degrees (90: none)");
    uavplan::PathLimits limits;
    limits.active = climb_deg < 90.0 || descent_deg < 90.0;
    limits.climb_tangent = uavplan::limit_tangent(climb_deg);
    limits.descent_tangent = uavplan::limit_tangent(descent_deg);
    return limits;
}

// The field bundle (uavplan.solvers.field.FieldArrays), checked once and held by reference.
class CoreField {
  public:
    CoreField(Points coords, Vector<int64_t> kinds, Vector<bool> unreliable, Vector<double> lim, int64_t a, int64_t b,
              double radius, bool approximate, Vector<double> heading0, bool has_heading0, double fail_residual,
              double p_success, Vector<int64_t> indptr, Vector<int64_t> indices, Vector<double> chords,
              Vector<int64_t> reverse_indptr, Vector<int64_t> reverse_indices, Vector<double> reverse_chords,
              std::optional<Vector<double>> projection, std::optional<Vector<int64_t>> order, double climb_limit_deg,
              double descent_limit_deg)
        : coords_(coords), kinds_(kinds), unreliable_(unreliable), lim_(lim), heading0_(heading0), indptr_(indptr),
          indices_(indices), chords_(chords), reverse_indptr_(reverse_indptr), reverse_indices_(reverse_indices),
          reverse_chords_(reverse_chords) {
        const int64_t n = static_cast<int64_t>(coords.shape(0));
        if (n < 2) value_error("coords: a field needs at least A and B");
        expect_length(kinds, n, "kinds");
        expect_length(unreliable, n, "unreliable");
        expect_length(lim, 7, "lim");
        expect_length(heading0, 3, "heading0");
        for (std::size_t k = 0; k < kinds.shape(0); ++k)
            if (kinds.data()[k] < uavplan::KIND_A || kinds.data()[k] > uavplan::KIND_B)
                value_error("kinds: entry " + std::to_string(k) + " is not a kind code (0 A, 1 V, 2 H, 3 B)");
        if (a < 0 || a >= n || b < 0 || b >= n || a == b) value_error("a, b: two distinct points of the field");
        expect_rows(indptr, indices, n, "indptr/indices");
        expect_length(chords, indices.shape(0), "chords");
        expect_rows(reverse_indptr, reverse_indices, n, "reverse_indptr/reverse_indices");
        expect_length(reverse_chords, reverse_indices.shape(0), "reverse_chords");
        if (reverse_indices.shape(0) != indices.shape(0)) value_error("reverse legs: not as many as the legs");
        field_ = Field{n, coords.data(), kinds.data(), unreliable.data(), lim.data(), a, b, radius, approximate,
                       heading0.data(), has_heading0, fail_residual, p_success, indptr.data(), indices.data(),
                       chords.data(), reverse_indptr.data(), reverse_indices.data(), reverse_chords.data(),
                       static_cast<int64_t>(indices.shape(0)), 0, nullptr, nullptr, uavplan::PathLimits{}};
        for (int64_t i = 0; i < n; ++i)
            field_.widest = std::max(field_.widest, indptr.data()[i + 1] - indptr.data()[i]);
        field_.limits = path_limits(climb_limit_deg, descent_limit_deg);
        if (field_.limits.active && approximate)
            value_error("approximate: the Eq. 6 approximation does not combine with flight-path limits");
        if (projection.has_value() != order.has_value()) value_error("projection, order: give both or neither");
        if (projection) {
            expect_length(*projection, n, "projection");
            expect_length(*order, n, "order");
            expect_indices(*order, n, "order");
            std::vector<uint8_t> seen(n, 0);
            for (int64_t k = 0; k < n; ++k) {
                if (seen[order->data()[k]]) value_error("order: point " + std::to_string(order->data()[k]) + " twice");
                seen[order->data()[k]] = 1;
            }
            projection_ = *projection;
            order_ = *order;
            field_.projection = projection_.data();
            field_.order = order_.data();
        }
    }

    const Field& field() const { return field_; }
    int64_t n() const { return field_.n; }
    int64_t legs() const { return field_.legs; }
    bool limited() const { return field_.limits.active; }

  private:
    // The arrays are held so that the views in field_ outlive every kernel call.
    Points coords_;
    Vector<int64_t> kinds_;
    Vector<bool> unreliable_;
    Vector<double> lim_, heading0_;
    Vector<int64_t> indptr_, indices_;
    Vector<double> chords_;
    Vector<int64_t> reverse_indptr_, reverse_indices_;
    Vector<double> reverse_chords_;
    Vector<double> projection_;
    Vector<int64_t> order_;
    Field field_;
};

nb::tuple forward_search(const CoreField& field, bool track_count, bool robust, bool use_masks,
                         Vector<int64_t> critical_bit, double upper_bound, int64_t max_labels) {
    expect_length(critical_bit, field.n(), "critical_bit");
    for (std::size_t k = 0; k < critical_bit.shape(0); ++k)
        if (critical_bit.data()[k] < -1 || critical_bit.data()[k] > 62)
            value_error("critical_bit: entry " + std::to_string(k) + " is not -1 or a bit 0..62");
    if (max_labels < 1) value_error("max_labels: must be at least 1");
    uavplan::LabelOptions options{track_count, robust, use_masks, critical_bit.data(), upper_bound, max_labels};
    uavplan::LabelSearch search;
    {
        nb::gil_scoped_release released;
        search = uavplan::forward_search(field.field(), options);
    }
    return nb::make_tuple(records(std::move(search.labels)), to_numpy(std::move(search.front)), search.created, search.expanded,
                          search.status);
}

// The cost-to-go table (branch_kernel.Bound), checked against the field.
uavplan::BoundTable bound_table(int64_t n, const Vector<int64_t>& pointer, const Vector<double>& length,
                                const Vector<double>& slack, const Vector<int64_t>& count, bool use_count,
                                double slack_tolerance) {
    expect_length(slack, length.shape(0), "bound slack");
    expect_length(count, length.shape(0), "bound count");
    expect_pointer(pointer, n, length.shape(0), "bound pointer");
    return {pointer.data(), length.data(), slack.data(), count.data(), use_count, slack_tolerance};
}

// The turn-aware table (branch_kernel.TurnTable), checked against the field.
uavplan::TurnTable turn_table(int64_t n, bool use, const Vector<int64_t>& point_start,
                              const Vector<int64_t>& group_next, const Vector<int64_t>& group_start,
                              const Vector<int64_t>& group_end, const Vector<double>& group_shortest,
                              const Vector<double>& length, const Vector<double>& slack, const Vector<double>& room) {
    const std::size_t groups = group_next.shape(0), labels = length.shape(0);
    expect_pointer(point_start, n, groups, "turn point_start");
    expect_length(group_start, groups, "turn group_start");
    expect_length(group_end, groups, "turn group_end");
    expect_length(group_shortest, groups, "turn group_shortest");
    expect_length(slack, labels, "turn slack");
    expect_length(room, labels, "turn room");
    for (std::size_t g = 0; g < groups; ++g) {
        if (group_next.data()[g] < -1 || group_next.data()[g] >= n) value_error("turn group_next: outside the field");
        if (group_start.data()[g] < 0 || group_start.data()[g] > group_end.data()[g] ||
            group_end.data()[g] > static_cast<int64_t>(labels))
            value_error("turn group_start/group_end: outside the labels");
    }
    return {use, point_start.data(), group_next.data(), group_start.data(), group_end.data(), group_shortest.data(),
            length.data(), slack.data(), room.data()};
}

nb::tuple backward_search(const CoreField& field, bool track_count, double upper_bound, int64_t max_labels,
                          double slack_tolerance) {
    if (max_labels < 1) value_error("max_labels: must be at least 1");
    uavplan::BoundSearch search;
    {
        nb::gil_scoped_release released;
        search = uavplan::backward_search(field.field(), track_count, upper_bound, max_labels, slack_tolerance);
    }
    return nb::make_tuple(records(std::move(search.labels)), search.created, search.status);
}

double bound_lookup(Vector<int64_t> pointer, Vector<double> length, Vector<double> slack, Vector<int64_t> count,
                    int64_t point, double residual, int64_t corrections_left, bool use_count, double slack_tolerance) {
    const int64_t n = static_cast<int64_t>(pointer.shape(0)) - 1;
    if (point < 0 || point >= n) value_error("point: outside the bound's points");
    if (pointer.data()[point] < 0 || pointer.data()[point] > pointer.data()[point + 1] ||
        pointer.data()[point + 1] > static_cast<int64_t>(length.shape(0)) || slack.shape(0) != length.shape(0) ||
        count.shape(0) != length.shape(0))
        value_error("bound: its pointer and labels disagree");
    const uavplan::BoundTable table{pointer.data(), length.data(), slack.data(), count.data(), use_count,
                                    slack_tolerance};
    return uavplan::bound_lookup(table, point, residual, corrections_left);
}

nb::tuple prefix_search(const CoreField& field, Vector<int64_t> pointer, Vector<double> length, Vector<double> slack,
                        Vector<int64_t> count, bool use_count, double slack_tolerance, double upper_bound,
                        double tolerance) {
    const uavplan::BoundTable bound = bound_table(field.n(), pointer, length, slack, count, use_count, slack_tolerance);
    uavplan::PrefixSearch search;
    {
        nb::gil_scoped_release released;
        search = uavplan::prefix_search(field.field(), bound, upper_bound, tolerance);
    }
    return nb::make_tuple(records(std::move(search.labels)), search.created);
}

nb::tuple turn_search(const CoreField& field, Vector<int64_t> prefix_pointer, Vector<double> prefix_lengths,
                      Vector<double> prefix_residuals, double upper_bound, int64_t max_labels, double tolerance) {
    expect_length(prefix_residuals, prefix_lengths.shape(0), "prefix_residuals");
    expect_pointer(prefix_pointer, field.n(), prefix_lengths.shape(0), "prefix_pointer");
    if (max_labels < 1) value_error("max_labels: must be at least 1");
    uavplan::TurnSearch search;
    {
        nb::gil_scoped_release released;
        search = uavplan::turn_search(field.field(), prefix_pointer.data(), prefix_lengths.data(),
                                      prefix_residuals.data(), upper_bound, max_labels, tolerance);
    }
    return nb::make_tuple(records(std::move(search.labels)), search.created, search.status);
}

nb::tuple branch_and_bound(const CoreField& field, Vector<int64_t> pointer, Vector<double> length,
                           Vector<double> slack, Vector<int64_t> count, bool use_count, double slack_tolerance,
                           bool use_turns, Vector<int64_t> point_start, Vector<int64_t> group_next,
                           Vector<int64_t> group_start, Vector<int64_t> group_end, Vector<double> group_shortest,
                           Vector<double> turn_length, Vector<double> turn_slack, Vector<double> turn_room,
                           bool robust, int64_t max_corrections, double upper_bound, int64_t max_nodes) {
    const uavplan::BoundTable bound = bound_table(field.n(), pointer, length, slack, count, use_count, slack_tolerance);
    const uavplan::TurnTable turns = turn_table(field.n(), use_turns, point_start, group_next, group_start, group_end,
                                                group_shortest, turn_length, turn_slack, turn_room);
    uavplan::BranchSearch search;
    {
        nb::gil_scoped_release released;
        search = uavplan::branch_and_bound(field.field(), bound, turns, robust, max_corrections, upper_bound, max_nodes);
    }
    return nb::make_tuple(to_numpy(std::move(search.route)), search.best_length, search.lower_bound, search.expanded,
                          search.created, search.status);
}

nb::tuple front_search(const CoreField& field, Vector<int64_t> pointer, Vector<double> length, Vector<double> slack,
                       Vector<int64_t> count, bool use_count, double slack_tolerance, Vector<int64_t> critical_bit,
                       bool use_masks, int64_t max_labels, int64_t cycle_abort, bool turn_aware) {
    const uavplan::BoundTable bound = bound_table(field.n(), pointer, length, slack, count, use_count, slack_tolerance);
    expect_length(critical_bit, field.n(), "critical_bit");
    for (std::size_t k = 0; k < critical_bit.shape(0); ++k)
        if (critical_bit.data()[k] < -1 || critical_bit.data()[k] > 62)
            value_error("critical_bit: entry " + std::to_string(k) + " is not -1 or a bit 0..62");
    if (max_labels < 1) value_error("max_labels: must be at least 1");
    uavplan::FrontSearch search;
    {
        nb::gil_scoped_release released;
        search = uavplan::front_search(field.field(), bound, critical_bit.data(), use_masks, max_labels, cycle_abort,
                                       turn_aware);
    }
    return nb::make_tuple(records(std::move(search.labels)), to_numpy(std::move(search.front)), search.created,
                          search.expanded, search.status, handed_over<bool>(std::move(search.cycle_points)));
}

template <typename T>
using Matrix = nb::ndarray<const T, nb::ndim<2>, nb::c_contig, nb::device::cpu>;

void expect_bits(const Vector<int64_t>& bits, int64_t lowest, const char* name) {
    for (std::size_t k = 0; k < bits.shape(0); ++k)
        if (bits.data()[k] < lowest || bits.data()[k] > 62)
            value_error(std::string(name) + ": entry " + std::to_string(k) + " is not " +
                        (lowest < 0 ? "-1 or " : "") + "a bit 0..62");
}

nb::tuple policy_search(const CoreField& field, double theta, Vector<int64_t> memory, Vector<int64_t> bit_of,
                        Vector<double> cap_v, Vector<double> cap_h, Vector<double> floor_v, Vector<double> floor_h,
                        bool give_up, int64_t max_labels, int64_t max_stages) {
    const std::size_t n = static_cast<std::size_t>(field.n());
    expect_length(memory, n, "memory");
    expect_length(bit_of, n, "bit_of");
    expect_bits(bit_of, -1, "bit_of");
    expect_length(cap_v, n, "cap_v");
    expect_length(cap_h, n, "cap_h");
    expect_length(floor_v, n, "floor_v");
    expect_length(floor_h, n, "floor_h");
    const uavplan::PolicySearchInput input{theta,        memory.data(),  bit_of.data(), cap_v.data(), cap_h.data(),
                                           floor_v.data(), floor_h.data(), give_up,       max_labels,   max_stages};
    uavplan::PolicySearch search;
    {
        nb::gil_scoped_release released;
        search = uavplan::policy_search(field.field(), input);
    }
    const int64_t count = static_cast<int64_t>(search.labels.size());
    return nb::make_tuple(search.status, records(std::move(search.labels)), count,
                          to_numpy(std::move(search.kept_at_a)), to_numpy(std::move(search.kept)));
}

nb::tuple arrival_floors(const CoreField& field) {
    std::vector<double> floor_v(field.n()), floor_h(field.n());
    {
        nb::gil_scoped_release released;
        uavplan::arrival_floors(field.field(), floor_v.data(), floor_h.data());
    }
    return nb::make_tuple(to_numpy(std::move(floor_v)), to_numpy(std::move(floor_h)));
}

nb::tuple subtree_points(Vector<int64_t> kind, Vector<int64_t> point, Vector<int64_t> first, Vector<int64_t> second,
                         int64_t n) {
    const std::size_t count = kind.shape(0);
    expect_length(point, count, "point");
    expect_length(first, count, "first");
    expect_length(second, count, "second");
    if (n < 1) value_error("n: at least one point");
    expect_indices(point, n, "point");
    for (std::size_t label = 0; label < count; ++label) {
        const int64_t k = kind.data()[label];
        if (k < uavplan::ARRIVAL_END || k > uavplan::ARRIVAL_PAIR) value_error("kind: not an arrival code (0, 1, 2)");
        if (k != uavplan::ARRIVAL_END && (first.data()[label] < 0 || first.data()[label] >= static_cast<int64_t>(count)))
            value_error("first: a child outside the labels");
        if (second.data()[label] < -1 || second.data()[label] >= static_cast<int64_t>(count))
            value_error("second: a child outside the labels");
    }
    const int64_t words = (n + 63) / 64;
    std::vector<uint64_t> points(count * words);
    std::vector<uint8_t> plain(count);
    {
        nb::gil_scoped_release released;
        uavplan::subtree_points(static_cast<int64_t>(count), kind.data(), point.data(), first.data(), second.data(),
                                words, points.data(), reinterpret_cast<bool*>(plain.data()));
    }
    return nb::make_tuple(handed_over<uint64_t>(std::move(points), static_cast<std::size_t>(words)),
                          handed_over<bool>(std::move(plain)));
}

nb::tuple tree_search(const CoreField& field, Vector<int64_t> starts, Vector<double> weighted, Vector<double> box_v,
                      Vector<double> box_h, Vector<int64_t> masks, Vector<bool> plain, Matrix<uint64_t> points,
                      Vector<int64_t> memory_indptr, Vector<int64_t> memory_point, Vector<int64_t> memory_bit,
                      int64_t max_states, bool turning) {
    const int64_t n = field.n();
    const std::size_t labels = weighted.shape(0);
    expect_pointer(starts, n, labels, "starts");
    expect_length(box_v, labels, "box_v");
    expect_length(box_h, labels, "box_h");
    expect_length(masks, labels, "masks");
    expect_length(plain, labels, "plain");
    if (points.shape(0) != labels || static_cast<int64_t>(points.shape(1)) < (n + 63) / 64)
        type_error("points: expected one row of at least ceil(n / 64) words per label");
    expect_rows(memory_indptr, memory_point, n, "memory_indptr/memory_point");
    expect_length(memory_bit, memory_point.shape(0), "memory_bit");
    expect_bits(memory_bit, 0, "memory_bit");
    const uavplan::TreeInput input{starts.data(), weighted.data(), box_v.data(), box_h.data(),
                                   masks.data(), plain.data(), points.data(), static_cast<int64_t>(points.shape(1)),
                                   memory_indptr.data(), memory_point.data(), memory_bit.data(), max_states,
                                   turning};
    uavplan::TreeSearch search;
    {
        nb::gil_scoped_release released;
        search = uavplan::tree_search(field.field(), input);
    }
    return nb::make_tuple(search.status, records(std::move(search.states)), static_cast<int64_t>(search.states.size()),
                          records(std::move(search.actions)));
}

// A field of points only (the floors and the turn lookup read nothing else).
Field points_only(const Points& coords, double* lim) {
    Field f;
    f.n = static_cast<int64_t>(coords.shape(0));
    f.coords = coords.data();
    f.lim = lim;
    return f;
}

void expect_points(const Points& coords, std::initializer_list<int64_t> points, const char* name) {
    for (int64_t point : points)
        if (point < 0 || point >= static_cast<int64_t>(coords.shape(0)))
            value_error(std::string(name) + ": a point outside coords");
}

nb::tuple cone_floor(Points coords, int64_t p, int64_t m, int64_t s, double radius) {
    expect_points(coords, {p, m, s}, "cone_floor");
    double lim[7] = {0, 0, 0, 0, 0, 0, 0};
    const auto floor = uavplan::cone_floor(points_only(coords, lim), p, m, s, radius);
    return nb::make_tuple(floor.first, floor.second);
}

double four_point_floor(Points coords, int64_t o, int64_t p, int64_t m, int64_t s, double radius) {
    expect_points(coords, {o, p, m, s}, "four_point_floor");
    double lim[7] = {0, 0, 0, 0, 0, 0, 0};
    return uavplan::four_point_floor(points_only(coords, lim), o, p, m, s, radius);
}

double turn_lookup(Points coords, double delta, double radius, bool approximate, int64_t q, double hx, double hy,
                   double hz, bool use_heading, double residual, double tolerance, bool use,
                   Vector<int64_t> point_start, Vector<int64_t> group_next, Vector<int64_t> group_start,
                   Vector<int64_t> group_end, Vector<double> group_shortest, Vector<double> length,
                   Vector<double> slack, Vector<double> room) {
    const int64_t n = static_cast<int64_t>(coords.shape(0));
    expect_points(coords, {q}, "turn_lookup");
    const uavplan::TurnTable table = turn_table(n, use, point_start, group_next, group_start, group_end, group_shortest,
                                                length, slack, room);
    double lim[7] = {0, 0, 0, 0, 0, delta, 0};
    Field f = points_only(coords, lim);
    f.radius = radius;
    f.approximate = approximate;
    return uavplan::turn_lookup(table, f, q, hx, hy, hz, use_heading, residual, tolerance);
}

nb::tuple build_legs(Points coordinates, Vector<int64_t> kinds, Vector<double> radii, Vector<int64_t> rows,
                     Vector<int64_t> columns, double climb_limit_deg, double descent_limit_deg) {
    const uavplan::PathLimits limits = path_limits(climb_limit_deg, descent_limit_deg);
    const int64_t n = static_cast<int64_t>(coordinates.shape(0));
    expect_length(kinds, n, "kinds");
    expect_length(radii, n, "radii");
    expect_length(columns, rows.shape(0), "columns");
    expect_indices(rows, n, "rows");
    expect_indices(columns, n, "columns");
    uavplan::LegRows legs;
    {
        nb::gil_scoped_release released;
        legs = uavplan::build_legs(n, coordinates.data(), kinds.data(), radii.data(), rows.data(), columns.data(),
                                   static_cast<int64_t>(rows.shape(0)), limits);
    }
    return nb::make_tuple(to_numpy(std::move(legs.indptr)), to_numpy(std::move(legs.indices)),
                          to_numpy(std::move(legs.lengths)), to_numpy(std::move(legs.reverse_indptr)),
                          to_numpy(std::move(legs.reverse_indices)), to_numpy(std::move(legs.reverse_lengths)));
}

nb::tuple turn_leg(double ux, double uy, double uz, double px, double py, double pz, double qx, double qy, double qz,
                   double radius, bool approximate) {
    const uavplan::TurnLeg leg = uavplan::turn_leg(ux, uy, uz, px, py, pz, qx, qy, qz, radius, approximate);
    return nb::make_tuple(leg.length, leg.turn_angle, leg.hx, leg.hy, leg.hz, leg.nx, leg.ny, leg.nz);
}

nb::tuple level_leg(double ux, double uy, bool free, double px, double py, double pz, double qx, double qy, double qz,
                    double radius, double climb_limit_deg, double descent_limit_deg) {
    if (!(radius >= 0.0)) value_error("radius: a non-negative number of metres");
    const uavplan::PathLimits limits = path_limits(climb_limit_deg, descent_limit_deg);
    const uavplan::LevelLeg leg = uavplan::level_leg(ux, uy, free, px, py, pz, qx, qy, qz, radius, limits);
    return nb::make_tuple(leg.length, leg.horizontal, leg.helix, leg.turn_angle, leg.hx, leg.hy, leg.side);
}

double straight_length(double cx, double cy, double cz, double climb_limit_deg, double descent_limit_deg) {
    return uavplan::straight_length(cx, cy, cz, path_limits(climb_limit_deg, descent_limit_deg));
}

// -- the GA's kernels --------------------------------------------------------------------------

template <typename T>
using Rows = nb::ndarray<T, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
using Shapes = nb::ndarray<const int64_t, nb::shape<-1, 2>, nb::c_contig, nb::device::cpu>;

// The field with the projection order the GA decodes routes by.
const Field& ga_field(const CoreField& field) {
    if (field.field().order == nullptr)
        value_error("field: built without projection and order, which the GA's kernels read");
    return field.field();
}

// The bitgen_t of a numpy Generator or BitGenerator (its capsule). The argument keeps the
// generator, and so the state the capsule points into, alive for the call; the caller holds
// the generator's lock (uavplan.solvers.heuristics.draws).
uavplan::BitGenerator* bit_generator(nb::handle rng) {
    nb::handle generator = nb::hasattr(rng, "bit_generator") ? nb::handle(rng.attr("bit_generator")) : rng;
    if (!nb::hasattr(generator, "capsule")) type_error("rng: expected a numpy.random.Generator or BitGenerator");
    nb::object capsule = generator.attr("capsule");
    if (!PyCapsule_IsValid(capsule.ptr(), "BitGenerator"))
        type_error("rng: its bit generator has no BitGenerator capsule");
    return static_cast<uavplan::BitGenerator*>(PyCapsule_GetPointer(capsule.ptr(), "BitGenerator"));
}

void expect_mode(int64_t mode) {
    if (mode < uavplan::EVALUATION_NOMINAL || mode > uavplan::EVALUATION_DISTRIBUTION)
        value_error("mode: not an evaluation mode (0 nominal, 1 all-fail, 2 distribution)");
}

template <typename T>
void expect_genes(const Rows<T>& population, int64_t n) {
    if (static_cast<int64_t>(population.shape(1)) != n)
        type_error("population: expected " + std::to_string(n) + " genes a row, got " +
                   std::to_string(population.shape(1)));
}

void expect_route(const Vector<int64_t>& route, int64_t n) {
    if (route.shape(0) < 2) value_error("route: at least A and B");
    expect_indices(route, n, "route");
}

void expect_shapes(const Shapes& shapes) {
    for (std::size_t k = 0; k < shapes.shape(0); ++k)
        if (shapes(k, 0) < 0 || shapes(k, 1) < 0 || shapes(k, 1) > 4)
            value_error("shapes: row " + std::to_string(k) + " is not (removed >= 0, inserted 0..4)");
}

nb::ndarray<nb::numpy, int64_t> decode(const CoreField& field, Vector<uint8_t> genes) {
    const Field& f = ga_field(field);
    expect_length(genes, f.n, "genes");
    std::vector<int64_t> route(f.n + 2);
    route.resize(uavplan::decode(f, genes.data(), route.data()));
    return to_numpy(std::move(route));
}

nb::tuple route_value(const CoreField& field, int64_t mode, double penalty, Vector<int64_t> route) {
    const Field& f = ga_field(field);
    expect_mode(mode);
    expect_route(route, f.n);
    uavplan::RouteValue value;
    {
        nb::gil_scoped_release released;
        uavplan::States work(2, 8);
        value = uavplan::route_value(f, mode, penalty, route.data(), static_cast<int64_t>(route.shape(0)), work);
    }
    return nb::make_tuple(value.length, value.probability, value.fitness);
}

nb::tuple evaluate_population(const CoreField& field, int64_t mode, double penalty, Rows<const uint8_t> population) {
    const Field& f = ga_field(field);
    expect_mode(mode);
    expect_genes(population, f.n);
    const std::size_t rows = population.shape(0);
    std::vector<double> lengths(rows), probabilities(rows), fitness(rows);
    {
        nb::gil_scoped_release released;
        uavplan::evaluate_population(f, mode, penalty, population.data(), static_cast<int64_t>(rows), lengths.data(),
                                     probabilities.data(), fitness.data());
    }
    return nb::make_tuple(to_numpy(std::move(lengths)), to_numpy(std::move(probabilities)),
                          to_numpy(std::move(fitness)));
}

nb::ndarray<nb::numpy, uint8_t> initial_population(const CoreField& field, nb::handle rng, int64_t rows,
                                                   int64_t backtracks, int64_t draws) {
    const Field& f = ga_field(field);
    uavplan::Random random(bit_generator(rng));
    if (rows < 0) value_error("rows: at least 0");
    if (draws < 1) value_error("draws: at least 1");
    std::vector<uint8_t> population(static_cast<std::size_t>(rows * f.n), 0);
    {
        nb::gil_scoped_release released;
        uavplan::initial_population(f, random, rows, backtracks, draws, population.data());
    }
    return handed_over<uint8_t>(std::move(population), static_cast<std::size_t>(f.n));
}

nb::ndarray<nb::numpy, int64_t> reselect_rows(const CoreField& field, nb::handle rng, Rows<uint8_t> population,
                                              Vector<int64_t> chosen, bool any_gene) {
    const Field& f = ga_field(field);
    uavplan::Random random(bit_generator(rng));
    expect_genes(population, f.n);
    expect_indices(chosen, static_cast<int64_t>(population.shape(0)), "chosen");
    if (f.n < 3) value_error("field: the mutation draws a correction gene, and A and B are all there is");
    std::vector<int64_t> outcomes(chosen.shape(0));
    {
        nb::gil_scoped_release released;
        uavplan::reselect_rows(f, random, population.data(), chosen.data(), static_cast<int64_t>(chosen.shape(0)),
                               any_gene, outcomes.data());
    }
    return to_numpy(std::move(outcomes));
}

void remove_route_points(const CoreField& field, nb::handle rng, Rows<uint8_t> population, Vector<int64_t> chosen) {
    const Field& f = ga_field(field);
    uavplan::Random random(bit_generator(rng));
    expect_genes(population, f.n);
    expect_indices(chosen, static_cast<int64_t>(population.shape(0)), "chosen");
    nb::gil_scoped_release released;
    uavplan::remove_route_points(f, random, population.data(), chosen.data(), static_cast<int64_t>(chosen.shape(0)));
}

nb::tuple improved(uavplan::Improved&& result) {
    return nb::make_tuple(to_numpy(std::move(result.route)), result.value, result.evaluations);
}

// What both VNS kernels take: an evaluation mode, a route of the field, rows (removed, inserted).
void expect_search(int64_t mode, const Vector<int64_t>& route, const Shapes& shapes, int64_t n) {
    expect_mode(mode);
    expect_route(route, n);
    expect_shapes(shapes);
}

nb::tuple vns_improve(const CoreField& field, int64_t mode, double penalty, Vector<int64_t> route, Shapes shapes) {
    const Field& f = ga_field(field);
    expect_search(mode, route, shapes, f.n);
    uavplan::Improved result;
    {
        nb::gil_scoped_release released;
        result = uavplan::vns_improve(f, mode, penalty, route.data(), static_cast<int64_t>(route.shape(0)),
                                      shapes.data(), static_cast<int64_t>(shapes.shape(0)));
    }
    return improved(std::move(result));
}

nb::tuple vns_sample(const CoreField& field, int64_t mode, double penalty, Vector<int64_t> route, Shapes shapes,
                     nb::handle rng, int64_t attempts) {
    const Field& f = ga_field(field);
    uavplan::Random random(bit_generator(rng));
    expect_search(mode, route, shapes, f.n);
    uavplan::Improved result;
    {
        nb::gil_scoped_release released;
        result = uavplan::vns_sample(f, mode, penalty, route.data(), static_cast<int64_t>(route.shape(0)),
                                     shapes.data(), static_cast<int64_t>(shapes.shape(0)), random, attempts);
    }
    return improved(std::move(result));
}

}  // namespace

NB_MODULE(_core, m) {
    m.doc() = "uavplan's compiled kernels (C++17, built ahead of time). The Python side: uavplan.solvers.field and the *_kernel modules of uavplan.solvers.";
    m.attr("ENGINE") = "cpp-1";
    m.attr("LABEL_BYTES") = sizeof(uavplan::Label);

    nb::class_<CoreField>(m, "Field", "One field's arrays as the kernels read them, checked once, held without copies.")
        .def(nb::init<Points, Vector<int64_t>, Vector<bool>, Vector<double>, int64_t, int64_t, double, bool,
                      Vector<double>, bool, double, double, Vector<int64_t>, Vector<int64_t>, Vector<double>,
                      Vector<int64_t>, Vector<int64_t>, Vector<double>, std::optional<Vector<double>>,
                      std::optional<Vector<int64_t>>, double, double>(),
             nb::arg("coords").noconvert(), nb::arg("kinds").noconvert(), nb::arg("unreliable").noconvert(), nb::arg("lim").noconvert(), "a"_a, "b"_a, "radius"_a, "approximate"_a, nb::arg("heading0").noconvert(),
             "has_heading0"_a, "fail_residual"_a, "p_success"_a, nb::arg("indptr").noconvert(), nb::arg("indices").noconvert(), nb::arg("chords").noconvert(),
             nb::arg("reverse_indptr").noconvert(), nb::arg("reverse_indices").noconvert(), nb::arg("reverse_chords").noconvert(),
             nb::arg("projection").noconvert().none() = nb::none(), nb::arg("order").noconvert().none() = nb::none(),
             nb::kw_only(), "climb_limit_deg"_a = 90.0, "descent_limit_deg"_a = 90.0)
        .def_prop_ro("n", &CoreField::n)
        .def_prop_ro("legs", &CoreField::legs)
        .def_prop_ro("limited", &CoreField::limited);

    m.def("forward_search", &forward_search, "field"_a, "track_count"_a, "robust"_a, "use_masks"_a, nb::arg("critical_bit").noconvert(),
          "upper_bound"_a, "max_labels"_a,
          "The forward label setting; returns (label bytes, front, created, expanded, status).");
    m.def("backward_search", &backward_search, "field"_a, "track_count"_a, "upper_bound"_a, "max_labels"_a,
          "slack_tolerance"_a, "The straight cost-to-go: (BOUND_LABEL bytes of the permanent labels, created, status).");
    m.def("bound_lookup", &bound_lookup, nb::arg("pointer").noconvert(), nb::arg("length").noconvert(),
          nb::arg("slack").noconvert(), nb::arg("count").noconvert(), "point"_a, "residual"_a, "corrections_left"_a,
          "use_count"_a, "slack_tolerance"_a, "Shortest straight suffix from a point admitting a residual error.");
    m.def("prefix_search", &prefix_search, "field"_a, nb::arg("pointer").noconvert(), nb::arg("length").noconvert(),
          nb::arg("slack").noconvert(), nb::arg("count").noconvert(), "use_count"_a, "slack_tolerance"_a,
          "upper_bound"_a, "tolerance"_a, "The forward straight prefix search: (PREFIX_LABEL bytes, created).");
    m.def("turn_search", &turn_search, "field"_a, nb::arg("prefix_pointer").noconvert(),
          nb::arg("prefix_lengths").noconvert(), nb::arg("prefix_residuals").noconvert(), "upper_bound"_a,
          "max_labels"_a, "tolerance"_a,
          "The backward search over legs with turn floors: (TURN_LABEL bytes, created, status).");
    m.def("branch_and_bound", &branch_and_bound, "field"_a, nb::arg("pointer").noconvert(),
          nb::arg("length").noconvert(), nb::arg("slack").noconvert(), nb::arg("count").noconvert(), "use_count"_a,
          "slack_tolerance"_a, "use_turns"_a, nb::arg("point_start").noconvert(), nb::arg("group_next").noconvert(),
          nb::arg("group_start").noconvert(), nb::arg("group_end").noconvert(),
          nb::arg("group_shortest").noconvert(), nb::arg("turn_length").noconvert(),
          nb::arg("turn_slack").noconvert(), nb::arg("turn_room").noconvert(), "robust"_a, "max_corrections"_a,
          "upper_bound"_a, "max_nodes"_a,
          "Best-first branch and bound: (route, best_length, lower_bound, expanded, created, status).");
    m.def("front_search", &front_search, "field"_a, nb::arg("pointer").noconvert(), nb::arg("length").noconvert(),
          nb::arg("slack").noconvert(), nb::arg("count").noconvert(), "use_count"_a, "slack_tolerance"_a,
          nb::arg("critical_bit").noconvert(), "use_masks"_a, "max_labels"_a, "cycle_abort"_a, "turn_aware"_a,
          "The (probability, length) front: (FRONT_LABEL bytes, front, created, expanded, status, cycle_points).");
    m.def("policy_search", &policy_search, "field"_a, "theta"_a, nb::arg("memory").noconvert(),
          nb::arg("bit_of").noconvert(), nb::arg("cap_v").noconvert(), nb::arg("cap_h").noconvert(),
          nb::arg("floor_v").noconvert(), nb::arg("floor_h").noconvert(), "give_up"_a, "max_labels"_a,
          "max_stages"_a,
          "One relaxation's backward search: (status, ADAPTIVE_LABEL bytes, count, kept_at_a, kept).");
    m.def("arrival_floors", &arrival_floors, "field"_a, "The least arrival errors at every point: (vertical, horizontal).");
    m.def("subtree_points", &subtree_points, nb::arg("kind").noconvert(), nb::arg("point").noconvert(),
          nb::arg("first").noconvert(), nb::arg("second").noconvert(), "n"_a,
          "Per label: the points its subtree flies to (bits) and whether it repeats none.");
    m.def("tree_search", &tree_search, "field"_a, nb::arg("starts").noconvert(), nb::arg("weighted").noconvert(),
          nb::arg("box_v").noconvert(), nb::arg("box_h").noconvert(), nb::arg("masks").noconvert(),
          nb::arg("plain").noconvert(), nb::arg("points").noconvert(), nb::arg("memory_indptr").noconvert(),
          nb::arg("memory_point").noconvert(), nb::arg("memory_bit").noconvert(), "max_states"_a,
          "turning"_a = false,
          "The best-first search over the elementary policy's tree: (status, POLICY_STATE bytes, count, "
          "POLICY_ACTION bytes); turning: legs from each state's heading, labels bounding only.");
    m.def("excess_of_turn", &uavplan::excess_of_turn, "chord"_a, "angle"_a, "radius"_a);
    m.def("excess_floor", &uavplan::excess_floor, "chord"_a, "angle"_a, "radius"_a);
    m.def("cone_floor", &cone_floor, nb::arg("coords").noconvert(), "p"_a, "m"_a, "s"_a, "radius"_a,
          "(floor, pending) of the turn at m toward s arriving from p.");
    m.def("four_point_floor", &four_point_floor, nb::arg("coords").noconvert(), "o"_a, "p"_a, "m"_a, "s"_a,
          "radius"_a, "Floor of the turn at m toward s after o -> p -> m.");
    m.def("turn_lookup", &turn_lookup, nb::arg("coords").noconvert(), "delta"_a, "radius"_a, "approximate"_a, "q"_a,
          "hx"_a, "hy"_a, "hz"_a, "use_heading"_a, "residual"_a, "tolerance"_a, "use"_a,
          nb::arg("point_start").noconvert(), nb::arg("group_next").noconvert(), nb::arg("group_start").noconvert(),
          nb::arg("group_end").noconvert(), nb::arg("group_shortest").noconvert(), nb::arg("length").noconvert(),
          nb::arg("slack").noconvert(), nb::arg("room").noconvert(), "The turn-aware cost-to-go from q.");
    m.def("build_legs", &build_legs, nb::arg("coordinates").noconvert(), nb::arg("kinds").noconvert(), nb::arg("radii").noconvert(), nb::arg("rows").noconvert(), nb::arg("columns").noconvert(),
          nb::kw_only(), "climb_limit_deg"_a = 90.0, "descent_limit_deg"_a = 90.0,
          "Candidate legs from candidate pairs: (indptr, indices, lengths, reverse_indptr, reverse_indices, "
          "reverse_lengths).");
    m.def("decode", &decode, "field"_a, nb::arg("genes").noconvert(),
          "The route of a chromosome: A, its chosen points by projection on AB, B.");
    m.def("route_value", &route_value, "field"_a, "mode"_a, "penalty"_a, nb::arg("route").noconvert(),
          "(length, probability, fitness) of a route.");
    m.def("evaluate_population", &evaluate_population, "field"_a, "mode"_a, "penalty"_a,
          nb::arg("population").noconvert(), "(lengths, probabilities, fitness) of every row.");
    m.def("initial_population", &initial_population, "field"_a, "rng"_a, "rows"_a, "backtracks"_a, "draws"_a,
          "Rows by the space-vector projection construction, drawing from rng (a numpy Generator or BitGenerator).");
    m.def("reselect_rows", &reselect_rows, "field"_a, "rng"_a, nb::arg("population").noconvert(),
          nb::arg("chosen").noconvert(), "any_gene"_a,
          "The reselected mutation of the chosen rows, in place; 1 where a point was reselected.");
    m.def("remove_route_points", &remove_route_points, "field"_a, "rng"_a, nb::arg("population").noconvert(),
          nb::arg("chosen").noconvert(), "Each chosen row loses one correction point of its route, in place.");
    m.def("vns_improve", &vns_improve, "field"_a, "mode"_a, "penalty"_a, nb::arg("route").noconvert(),
          nb::arg("shapes").noconvert(), "Algorithm 2, every neighbour enumerated: (route, value, evaluations).");
    m.def("vns_sample", &vns_sample, "field"_a, "mode"_a, "penalty"_a, nb::arg("route").noconvert(),
          nb::arg("shapes").noconvert(), "rng"_a, "attempts"_a,
          "Algorithm 2, one sampled neighbour per neighbourhood: (route, value, evaluations).");
    m.def("turn_leg", &turn_leg, "ux"_a, "uy"_a, "uz"_a, "px"_a, "py"_a, "pz"_a, "qx"_a, "qy"_a, "qz"_a, "radius"_a,
          "approximate"_a, "One turn-aware leg: (length, turn_angle, hx, hy, hz, nx, ny, nz).");
    m.def("level_leg", &level_leg, "ux"_a, "uy"_a, "free"_a, "px"_a, "py"_a, "pz"_a, "qx"_a, "qy"_a, "qz"_a, "radius"_a,
          "climb_limit_deg"_a, "descent_limit_deg"_a,
          "One leg with flight-path limits: (length, horizontal, helix, turn_angle, hx, hy, side).");
    m.def("straight_length", &straight_length, "cx"_a, "cy"_a, "cz"_a, "climb_limit_deg"_a, "descent_limit_deg"_a,
          "The leg c flown straight within the limits: the chord, or |dz| / sin(limit) when steeper.");
}

"""The compiled core's boundary: what crosses it is checked, and nothing a caller passes can
corrupt memory. A wrong dtype, dimension or layout is a TypeError; shapes that disagree with
each other, or indices outside the field, are a TypeError or ValueError naming the argument;
odd values (NaN, infinities, empty and huge arrays) give answers, not crashes.

Run under the sanitizer build (docs/development.md) these tests also check every access.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from oracle import small_instance

from uavplan import _core
from uavplan.solvers.field import field_arrays


def _arguments(instance=None):
    f = field_arrays(instance or small_instance(1, corrections=10))
    return dict(coords=f.coords, kinds=f.kinds, unreliable=f.unreliable, lim=f.lim, a=int(f.a), b=int(f.b),
                radius=f.radius, approximate=f.approximate, heading0=f.heading0, has_heading0=f.has_heading0,
                fail_residual=f.fail_residual, p_success=f.p_success, indptr=f.indptr, indices=f.indices,
                chords=f.chords, reverse_indptr=f.reverse_indptr, reverse_indices=f.reverse_indices,
                reverse_chords=f.reverse_chords)


def _search(field, n, max_labels=1_000_000, bits=None):
    bits = np.full(n, -1, np.int64) if bits is None else bits
    return _core.forward_search(field, False, False, False, bits, math.inf, max_labels)


def test_a_good_field_searches():
    arguments = _arguments()
    field = _core.Field(**arguments)
    assert field.n == arguments["coords"].shape[0] and field.legs == arguments["indices"].shape[0]
    raw, front, created, expanded, status = _search(field, field.n)
    assert raw.dtype == np.uint8 and raw.shape[0] == created * _core.LABEL_BYTES and status == 0


@pytest.mark.parametrize("name, value", [
    ("coords", lambda a: a["coords"].astype(np.float32)),  # dtype
    ("coords", lambda a: a["coords"][:, :2].copy()),  # shape
    ("coords", lambda a: np.asfortranarray(a["coords"])),  # layout
    ("coords", lambda a: a["coords"].ravel()),  # dimensions
    ("kinds", lambda a: a["kinds"].astype(np.int32)),
    ("unreliable", lambda a: a["unreliable"].astype(np.int64)),
    ("lim", lambda a: a["lim"][:6].copy()),
    ("heading0", lambda a: np.zeros(2)),
    ("indptr", lambda a: a["indptr"][:-1].copy()),
    ("indices", lambda a: a["indices"].astype(np.float64)),
    ("chords", lambda a: a["chords"][:-1].copy()),
    ("reverse_chords", lambda a: a["reverse_chords"][::2]),  # not contiguous
    ("coords", lambda a: [[0.0, 0.0, 0.0]] * 3),  # not an array
])
def test_a_wrong_type_or_shape_is_a_type_error(name, value):
    arguments = _arguments()
    arguments[name] = value(arguments)
    with pytest.raises(TypeError):
        _core.Field(**arguments)


@pytest.mark.parametrize("name, value, words", [
    ("indices", lambda a: np.where(np.arange(a["indices"].size) == 0, 10**9, a["indices"]), "outside"),
    ("indices", lambda a: np.where(np.arange(a["indices"].size) == 0, -1, a["indices"]), "outside"),
    ("reverse_indices", lambda a: np.full_like(a["reverse_indices"], a["coords"].shape[0]), "outside"),
    ("indptr", lambda a: a["indptr"][::-1].copy(), "start at 0"),
    ("indptr", lambda a: np.concatenate([[0], np.full(a["indptr"].size - 1, a["indices"].size + 5)]), "ends at"),
    ("kinds", lambda a: np.full_like(a["kinds"], 7), "kind code"),
    ("a", lambda a: -1, "distinct points"),
    ("b", lambda a: a["a"], "distinct points"),
])
def test_indices_outside_the_field_are_refused(name, value, words):
    arguments = _arguments()
    arguments[name] = value(arguments)
    with pytest.raises((ValueError, TypeError), match=words):
        _core.Field(**arguments)


def test_search_arguments_are_checked():
    field = _core.Field(**_arguments())
    with pytest.raises(TypeError, match="critical_bit"):
        _search(field, field.n, bits=np.full(field.n + 1, -1, np.int64))
    with pytest.raises(ValueError, match="critical_bit"):
        _search(field, field.n, bits=np.full(field.n, 63, np.int64))
    with pytest.raises(TypeError):
        _search(field, field.n, bits=np.full(field.n, -1, np.int32))
    with pytest.raises(ValueError, match="max_labels"):
        _search(field, field.n, max_labels=0)
    with pytest.raises(TypeError):
        _core.forward_search(object(), False, False, False, np.full(3, -1, np.int64), math.inf, 10)


def test_the_field_keeps_its_arrays_alive():
    arguments = _arguments()
    n = arguments["coords"].shape[0]
    field = _core.Field(**{name: (value.copy() if isinstance(value, np.ndarray) else value)
                           for name, value in arguments.items()})
    del arguments
    import gc

    gc.collect()
    assert _search(field, n)[4] == 0


def test_legs_boundary():
    coordinates = np.array([[0.0, 0, 0], [10.0, 0, 0], [20.0, 0, 0]])
    kinds = np.array([0, 1, 3], np.int64)
    radii = np.full(3, 100.0)
    rows = np.array([0, 1, 0], np.int64)
    columns = np.array([1, 2, 2], np.int64)
    indptr, indices, lengths, *_ = _core.build_legs(coordinates, kinds, radii, rows, columns)
    assert indptr.tolist() == [0, 2, 3, 3] and indices.tolist() == [1, 2, 2] and lengths.tolist() == [10, 20, 10]
    with pytest.raises(ValueError, match="rows"):
        _core.build_legs(coordinates, kinds, radii, np.array([0, 5, 0], np.int64), columns)
    with pytest.raises(TypeError, match="columns"):
        _core.build_legs(coordinates, kinds, radii, rows, columns[:2].copy())
    with pytest.raises(TypeError):
        _core.build_legs(coordinates, kinds.astype(np.int32), radii, rows, columns)
    empty = _core.build_legs(coordinates, kinds, radii, np.zeros(0, np.int64), np.zeros(0, np.int64))
    assert [part.size for part in empty] == [4, 0, 0, 4, 0, 0]


odd_floats = st.floats(allow_nan=True, allow_infinity=True, width=64)


def _fuzzed(n, data, most_legs):
    """A field of ``n`` points with arbitrary numbers (NaN and infinities included), kinds and
    radius, and well-formed leg rows of up to ``most_legs`` legs a point (repeats allowed)."""
    coords = data.draw(hnp.arrays(np.float64, (n, 3), elements=odd_floats))
    kinds = data.draw(hnp.arrays(np.int64, n, elements=st.integers(0, 3)))
    lim = data.draw(hnp.arrays(np.float64, 7, elements=odd_floats))
    degree = data.draw(hnp.arrays(np.int64, n, elements=st.integers(0, most_legs)))
    indptr = np.concatenate([[0], np.cumsum(degree)]).astype(np.int64)
    m = int(indptr[-1])
    indices = data.draw(hnp.arrays(np.int64, m, elements=st.integers(0, n - 1)))
    chords = data.draw(hnp.arrays(np.float64, m, elements=odd_floats))
    a = data.draw(st.integers(0, n - 1))
    b = data.draw(st.integers(0, n - 1).filter(lambda value: value != a))
    radius = data.draw(st.sampled_from([0.0, 200.0, math.nan, math.inf, -1.0]))
    return coords, kinds, lim, indptr, indices, chords, a, b, radius


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(n=st.integers(2, 30), data=st.data())
def test_fuzzed_fields_never_crash(n, data):
    # Arbitrary coordinates (NaN and infinities included), kinds, limits and leg rows that
    # are well formed: the search ends with a status, whatever the numbers.
    coords, kinds, lim, indptr, indices, chords, a, b, radius = _fuzzed(n, data, 4)
    field = _core.Field(coords, kinds, np.zeros(n, bool), lim, a, b, radius, data.draw(st.booleans()),
                        np.array([1.0, 0.0, 0.0]), data.draw(st.booleans()), data.draw(odd_floats), 0.5, indptr,
                        indices, chords, indptr, indices, chords)
    for track_count in (False, True):
        raw, front, created, expanded, status = _core.forward_search(
            field, track_count, data.draw(st.booleans()), False, np.full(n, -1, np.int64), math.inf, 5_000)
        assert status in (0, 1) and 1 <= created <= 5_000 and raw.shape[0] == created * _core.LABEL_BYTES
        assert all(0 <= label < created for label in front.tolist())


def test_an_empty_field_and_a_huge_label_limit():
    arguments = _arguments()
    n = arguments["coords"].shape[0]
    arguments.update(indptr=np.zeros(n + 1, np.int64), indices=np.zeros(0, np.int64), chords=np.zeros(0),
                     reverse_indptr=np.zeros(n + 1, np.int64), reverse_indices=np.zeros(0, np.int64),
                     reverse_chords=np.zeros(0))
    field = _core.Field(**arguments)
    raw, front, created, expanded, status = _search(field, n, max_labels=2**62)
    assert (created, front.size, status) == (1, 0, 0)
    with pytest.raises(ValueError, match="at least A and B"):
        _core.Field(**{**arguments, "coords": np.zeros((1, 3)), "kinds": np.zeros(1, np.int64),
                       "unreliable": np.zeros(1, bool), "indptr": np.zeros(2, np.int64),
                       "reverse_indptr": np.zeros(2, np.int64)})


# -- the GA's kernels ---------------------------------------------------------------------------

def _ga_field(instance=None):
    instance = instance or small_instance(2, corrections=12)
    f = field_arrays(instance)
    return _core.Field(**_arguments(instance), projection=f.projection, order=f.order), instance.n


def test_the_ga_kernels_check_what_crosses():
    field, n = _ga_field()
    rng = np.random.default_rng(0)
    population = _core.initial_population(field, rng.bit_generator, 4, 0, 1)
    assert population.shape == (4, n) and population.dtype == np.uint8 and population.flags.writeable
    route = _core.decode(field, population[0])
    shapes = np.array([[1, 1], [1, 0]], np.int64)
    with pytest.raises(ValueError, match="projection and order"):
        _core.decode(_core.Field(**_arguments()), population[0])
    with pytest.raises(ValueError, match="both or neither"):
        _core.Field(**_arguments(), projection=np.zeros(12))
    arguments = _arguments()
    points = arguments["coords"].shape[0]
    with pytest.raises(ValueError, match="order: point 0 twice"):
        _core.Field(**arguments, projection=np.zeros(points), order=np.zeros(points, np.int64))
    assert _core.initial_population(field, rng, 4, 0, 1).shape == (4, n)  # a Generator or its BitGenerator
    with pytest.raises(TypeError, match="rng"):
        _core.initial_population(field, rng.bit_generator.capsule, 4, 0, 1)  # a capsule keeps no generator alive
    with pytest.raises(TypeError, match="rng"):
        _core.vns_sample(field, 0, 1e7, route, shapes, object(), 5)
    with pytest.raises(TypeError, match="genes a row"):
        _core.evaluate_population(field, 0, 1e7, population[:, :-1].copy())
    with pytest.raises(TypeError):
        _core.evaluate_population(field, 0, 1e7, population.astype(np.int64))  # dtype
    with pytest.raises(TypeError):
        _core.reselect_rows(field, rng, np.asfortranarray(population), np.arange(2), False)  # layout
    with pytest.raises(ValueError, match="mode"):
        _core.evaluate_population(field, 3, 1e7, population)
    with pytest.raises(ValueError, match="chosen"):
        _core.reselect_rows(field, rng, population, np.array([4], np.int64), False)
    with pytest.raises(ValueError, match="chosen"):
        _core.remove_route_points(field, rng, population, np.array([-1], np.int64))
    with pytest.raises(ValueError, match="route"):
        _core.vns_improve(field, 0, 1e7, np.array([0, n], np.int64), shapes)
    with pytest.raises(ValueError, match="at least A and B"):
        _core.route_value(field, 0, 1e7, np.array([0], np.int64))
    with pytest.raises(ValueError, match="shapes"):
        _core.vns_improve(field, 0, 1e7, route, np.array([[1, 5]], np.int64))
    with pytest.raises(TypeError):
        _core.vns_improve(field, 0, 1e7, route, np.array([1, 1], np.int64))  # not rows of two
    with pytest.raises(ValueError, match="draws"):
        _core.initial_population(field, rng, 4, 0, 0)
    read_only = population.copy()
    read_only.flags.writeable = False
    with pytest.raises(TypeError):
        _core.reselect_rows(field, rng, read_only, np.arange(2), False)  # written in place: never a copy


def test_a_field_of_a_and_b_only_is_refused_for_the_mutation():
    coords = np.array([[0.0, 0.0, 0.0], [1_000.0, 0.0, 0.0]])
    kinds = np.array([0, 3], np.int64)
    indptr = np.array([0, 1, 1], np.int64)
    field = _core.Field(coords, kinds, np.zeros(2, bool), np.ones(7), 0, 1, 0.0, False, np.zeros(3), False, 0.0, 1.0,
                        indptr, np.array([1], np.int64), np.array([1_000.0]), np.array([0, 0, 1], np.int64),
                        np.array([0], np.int64), np.array([1_000.0]), np.array([0.0, 1_000.0]),
                        np.array([0, 1], np.int64))
    rng = np.random.default_rng(0).bit_generator
    population = _core.initial_population(field, rng, 2, 5, 3)
    assert population.tolist() == [[1, 1], [1, 1]]
    with pytest.raises(ValueError, match="A and B are all there is"):
        _core.reselect_rows(field, rng, population, np.arange(2), True)


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(n=st.integers(3, 25), data=st.data())
def test_fuzzed_fields_never_crash_the_ga_kernels(n, data):
    # Odd coordinates, limits, chords, projections and kinds, well-formed rows: every GA kernel
    # answers (or refuses in a line), whatever the numbers.
    coords, kinds, lim, indptr, indices, chords, a, b, radius = _fuzzed(n, data, 5)
    projection = data.draw(hnp.arrays(np.float64, n, elements=odd_floats))
    order = np.array(data.draw(st.permutations(range(n))), np.int64)
    unreliable = data.draw(hnp.arrays(np.bool_, n))
    field = _core.Field(coords, kinds, unreliable, lim, a, b, radius, data.draw(st.booleans()),
                        np.array([0.0, 1.0, 0.0]), data.draw(st.booleans()), data.draw(odd_floats),
                        data.draw(st.floats(0.0, 1.0)), indptr, indices, chords, indptr, indices, chords, projection,
                        order)
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32)))
    population = _core.initial_population(field, rng, 3, data.draw(st.integers(0, 50)), 2)
    assert population.shape == (3, n) and np.all(population[:, [a, b]] == 1)
    for mode in (0, 1, 2):
        lengths, probabilities, fitness = _core.evaluate_population(field, mode, 1e7, population)
        assert lengths.shape == probabilities.shape == fitness.shape == (3,)
    outcomes = _core.reselect_rows(field, rng, population, np.arange(3), data.draw(st.booleans()))
    assert set(outcomes.tolist()) <= {0, 1}
    _core.remove_route_points(field, rng, population, np.arange(3))
    shapes = np.array(data.draw(st.lists(st.tuples(st.integers(0, 3), st.integers(0, 4)), min_size=1, max_size=5)),
                      np.int64)
    for genes in population:
        route = _core.decode(field, genes)
        assert route[0] == a and route[-1] == b and len(route) == 2 + int(np.count_nonzero(np.delete(genes, [a, b])))
        for mode in (0, 2):
            improved, value, evaluations = _core.vns_improve(field, mode, 1e7, route, shapes)
            assert evaluations >= 1 and np.all((0 <= improved) & (improved < n))
            improved, value, evaluations = _core.vns_sample(field, mode, 1e7, route, shapes, rng, 5)
            assert evaluations >= 1 and np.all((0 <= improved) & (improved < n))

"""The compiled core against the numba kernels it replaced (kept in tests/oracles), to the bit.

Every search the exact methods run goes through these kernels, so equal label stores (every
label's point, parent, length, errors, corrections, mask and heading) mean equal answers.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from oracle import small_instance
from oracles.labels import LabelOptions as OracleOptions
from oracles.labels import forward_search as oracle_forward_search
from oracles import primitives
from oracles.legs import build_legs as oracle_build_legs

from uavplan import _core
from uavplan.experiments.generate import generate_field
from uavplan.flight import candidate_legs, turn_leg
from uavplan.instance import KIND_A, KIND_B
from uavplan.solvers import status
from uavplan.solvers.exact.label_kernel import LABEL, LabelOptions, forward_search
from uavplan.solvers.field import compiled_field, field_arrays


def _same_labels(instance, track_count=False, robust=False, critical=(), upper_bound=math.inf,
                 max_labels=50_000_000, method="auto"):
    bits = np.full(instance.n, -1, np.int64)
    for bit, point in enumerate(critical):
        bits[point] = bit
    arguments = (bool(track_count), bool(robust), bool(critical), bits, float(upper_bound), int(max_labels))
    mine = forward_search(compiled_field(instance, method), LabelOptions(*arguments))
    theirs = oracle_forward_search(field_arrays(instance, method), OracleOptions(*arguments))
    assert mine[0].dtype == LABEL
    assert mine[0].tobytes() == theirs[0].tobytes()  # every label, every field, to the bit
    assert mine[1].tolist() == theirs[1].tolist()
    assert mine[2:] == tuple(int(value) for value in theirs[2:])
    return mine


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("radius", [0.0, 200.0])
def test_label_setting_is_the_oracles_on_small_fields(seed, radius):
    instance = small_instance(seed, corrections=12, radius=radius)
    for track_count in (False, True):
        for robust in (False, True):
            _same_labels(instance, track_count, robust)
    _same_labels(instance, critical=(1, 3, 5))  # elementarity masks
    _same_labels(instance, track_count=True, critical=(2, 4))
    _same_labels(instance, upper_bound=50_000.0)
    searched = _same_labels(instance, max_labels=7)
    if searched[2] >= 7:
        assert searched[4] == status.STATUS_LIMIT


def test_label_setting_is_the_oracles_with_an_initial_heading():
    instance = small_instance(3, corrections=15, radius=300.0).with_options(initial_heading=(0.0, 1.0, 0.0))
    _same_labels(instance)
    _same_labels(instance, track_count=True)


@pytest.mark.parametrize("name", ["gmcm2019-1", "gmcm2019-2"])
def test_label_setting_is_the_oracles_on_the_datasets(name):
    from uavplan.formats import load_instance

    instance = load_instance(name)
    found = _same_labels(instance)
    assert found[4] == status.STATUS_DONE
    _same_labels(instance, track_count=True)
    _same_labels(instance.with_options(turn_radius=200.0))


def test_label_setting_is_the_oracles_on_a_generated_field_with_kdtree_legs():
    instance = generate_field(3_000, 1).instance
    _same_labels(instance, method="kdtree")
    _same_labels(instance, robust=True, method="kdtree")


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("method", ["matrix", "kdtree"])
def test_candidate_legs_are_the_oracles(seed, method):
    instance = generate_field(400, seed, ensure_feasible=False).instance
    legs = candidate_legs(instance, method)
    by_kind = np.array([instance.limits.leg_radius(kind) for kind in range(4)])
    radii = by_kind[instance.kinds]
    rows, columns = np.nonzero(np.ones((instance.n, instance.n), bool))
    expected = oracle_build_legs(instance.coordinates, instance.kinds.astype(np.int64), radii, rows.astype(np.int64),
                                 columns.astype(np.int64), KIND_A, KIND_B)
    got = (legs.indptr, legs.indices, legs.lengths, legs.reverse_indptr, legs.reverse_indices, legs.reverse_lengths)
    for mine, theirs in zip(got, expected):
        assert mine.dtype == theirs.dtype
        assert mine.tobytes() == theirs.tobytes()


finite = st.floats(-1e5, 1e5, allow_nan=False, allow_infinity=False)
anything = st.floats(allow_nan=True, allow_infinity=True)


@settings(max_examples=400, deadline=None)
@given(st.tuples(*([finite] * 9)), st.floats(0.0, 5_000.0), st.booleans())
def test_turn_leg_is_the_numba_copys_to_the_bit(values, radius, approximate):
    ux, uy, uz = values[:3]
    norm = math.sqrt(ux * ux + uy * uy + uz * uz)
    if norm > 0:
        ux, uy, uz = ux / norm, uy / norm, uz / norm
    arguments = (ux, uy, uz, *values[3:], radius, approximate)
    mine = turn_leg(*arguments)
    theirs = primitives.turn_leg(*arguments)
    assert np.array(mine).tobytes() == np.array(theirs, dtype=np.float64).tobytes()


@settings(max_examples=200, deadline=None)
@given(st.tuples(*([anything] * 9)), anything, st.booleans())
def test_turn_leg_takes_any_float(values, radius, approximate):
    # NaN, infinities, zero chords and zero headings give eight numbers (NaN included), never a
    # crash. Where the numba copy answers too (it raises on a division by zero), the numbers
    # agree, NaN for NaN (a NaN's sign bit is the compiler's choice).
    mine = turn_leg(*values, radius, approximate)
    assert len(mine) == 8 and all(isinstance(value, float) for value in mine)
    try:
        theirs = primitives.turn_leg(*values, radius, approximate)
    except ZeroDivisionError:
        return
    assert np.array_equal(np.array(mine), np.array(theirs, dtype=np.float64), equal_nan=True)


def test_one_status_vocabulary():
    assert (status.STATUS_DONE, status.STATUS_LIMIT, status.STATUS_CYCLES, status.STATUS_UNSETTLED) == (0, 1, 2, 3)
    assert primitives.STATUS_LIMIT == status.STATUS_LIMIT
    assert _core.LABEL_BYTES == LABEL.itemsize


# -- the turn-aware proof: straight bound, turn floors, prefix and turn searches, branch and bound --

def _bound_pair(instance, with_count=False, upper_bound=math.inf):
    from oracles.bound import backward_search as oracle_backward

    from uavplan.solvers.exact.bound import SLACK_TOLERANCE
    from uavplan.solvers.exact.bound_kernel import backward_search

    mine = backward_search(compiled_field(instance), with_count, upper_bound, 50_000_000, SLACK_TOLERANCE)
    theirs = oracle_backward(field_arrays(instance), with_count, upper_bound, 50_000_000, SLACK_TOLERANCE)
    assert mine[0].tobytes() == theirs[0].tobytes()
    assert mine[1:] == tuple(int(value) for value in theirs[1:])


def _turn_pair(instance, upper_bound):
    from oracles.turn_bound import prefix_search as oracle_prefix
    from oracles.turn_bound import turn_search as oracle_turn

    from uavplan.solvers.exact.bound import SLACK_TOLERANCE, straight_bound
    from uavplan.solvers.exact.turn_bound import _pointer
    from uavplan.solvers.exact.turn_bound_kernel import prefix_search, turn_search

    table = straight_bound(instance, upper_bound=upper_bound).table()
    mine = prefix_search(compiled_field(instance), table, upper_bound, SLACK_TOLERANCE)
    theirs = oracle_prefix(field_arrays(instance), table, upper_bound, SLACK_TOLERANCE)
    assert mine[0].tobytes() == theirs[0].tobytes() and mine[1] == theirs[1]
    node, length, residual = mine[0]["node"], mine[0]["length"], mine[0]["residual"]
    order = np.lexsort((length, node))
    arguments = (_pointer(node[order], instance.n), np.ascontiguousarray(length[order]),
                 np.ascontiguousarray(residual[order]), upper_bound, 50_000_000, SLACK_TOLERANCE)
    mine = turn_search(compiled_field(instance), *arguments)
    theirs = oracle_turn(field_arrays(instance), *arguments)
    assert mine[0].tobytes() == theirs[0].tobytes()
    assert mine[1:] == tuple(int(value) for value in theirs[1:])
    return len(mine[0])


def _branch_pair(instance, upper_bound, robust=False, max_corrections=None, use_turns=True):
    from oracles.branch import branch_and_bound as oracle_branch

    from uavplan.solvers.exact.bound import straight_bound
    from uavplan.solvers.exact.branch_kernel import branch_and_bound, no_turn_table
    from uavplan.solvers.exact.turn_bound import turn_bound

    with_count = max_corrections is not None
    bound = straight_bound(instance, with_count=with_count, upper_bound=upper_bound)
    turns = turn_bound(instance, bound, upper_bound).table if use_turns else no_turn_table(instance.n)
    limit = instance.n + 1 if max_corrections is None else max_corrections
    arguments = (bound.table(), turns, robust, limit, upper_bound, 5_000_000)
    mine = branch_and_bound(compiled_field(instance), *arguments)
    theirs = oracle_branch(field_arrays(instance), *arguments)
    assert mine[0].tolist() == theirs[0].tolist()
    assert np.array(mine[1:3]).tobytes() == np.array(theirs[1:3], dtype=np.float64).tobytes()
    assert mine[3:] == tuple(int(value) for value in theirs[3:])
    return mine


@pytest.mark.parametrize("seed", range(5))
def test_the_turn_aware_kernels_are_the_oracles_on_small_fields(seed):
    instance = small_instance(seed, corrections=12, radius=1_500.0)
    _bound_pair(instance)
    _bound_pair(instance, with_count=True)
    _bound_pair(instance, upper_bound=60_000.0)
    _turn_pair(instance, 80_000.0)
    found = _branch_pair(instance, math.inf, use_turns=False)
    for upper in (80_000.0, found[1] * 1.05 if math.isfinite(found[1]) else 90_000.0):
        _branch_pair(instance, upper)
        _branch_pair(instance, upper, robust=True)
        _branch_pair(instance, upper, max_corrections=4)
    straight = instance.with_options(turn_radius=0.0)
    _branch_pair(straight, math.inf, use_turns=False)


@pytest.mark.parametrize("name", ["gmcm2019-1", "gmcm2019-2"])
def test_the_turn_aware_kernels_are_the_oracles_on_the_datasets(name):
    from uavplan.formats import load_instance

    instance = load_instance(name).with_options(turn_radius=200.0)
    ceiling = {"gmcm2019-1": 104_000.0, "gmcm2019-2": 110_000.0}[name]
    _bound_pair(instance)
    _bound_pair(instance, with_count=True, upper_bound=ceiling)
    assert _turn_pair(instance, ceiling) > 0
    found = _branch_pair(instance, ceiling)
    assert found[5] == status.STATUS_DONE and found[0].size > 2


@settings(max_examples=300, deadline=None)
@given(st.tuples(*([st.floats(-3e4, 3e4)] * 12)), st.sampled_from([200.0, 1000.0]))
def test_the_turn_floors_are_the_oracles(values, radius):
    from oracles import turn_bound as oracle

    from uavplan.solvers.exact import turn_bound_kernel as mine

    coords = np.array(values, dtype=np.float64).reshape(4, 3)
    assert mine.cone_floor(coords, 0, 1, 2, radius) == oracle.cone_floor(coords, 0, 1, 2, radius)
    assert mine.four_point_floor(coords, 0, 1, 2, 3, radius) == oracle.four_point_floor(coords, 0, 1, 2, 3, radius)
    chord, angle = abs(values[0]), abs(values[1]) / 1e4
    assert mine.excess_floor(chord, angle, radius) == oracle.excess_floor(chord, angle, radius)


# -- the reliability fronts ------------------------------------------------------------------------

def _front_pair(instance, critical=(), max_labels=50_000_000, cycle_abort=2**62, turn_aware=False):
    from oracles.front import front_search as oracle_front

    from uavplan.solvers.exact.bound import straight_bound
    from uavplan.solvers.exact.front_kernel import FRONT_LABEL, front_search

    straight = instance.with_options(turn_radius=0.0, initial_heading=None)
    table = straight_bound(straight).table()
    bits = np.full(instance.n, -1, np.int64)
    for bit, point in enumerate(critical):
        bits[point] = bit
    arguments = (table, bits, bool(critical), max_labels, cycle_abort, turn_aware)
    mine = front_search(compiled_field(instance), *arguments)
    theirs = oracle_front(field_arrays(instance), *arguments)
    # next_permanent is meaningful for settled labels only (numba leaves the others unset)
    assert mine[0].dtype == FRONT_LABEL and len(mine[0]) == len(theirs[0])
    for name in FRONT_LABEL.names:
        if name != "next_permanent":
            assert mine[0][name].tobytes() == theirs[0][name].tobytes(), name
    assert mine[1].tolist() == theirs[1].tolist()
    assert mine[2:5] == tuple(int(value) for value in theirs[2:5])
    assert mine[5].tolist() == theirs[5].tolist()
    return mine


@pytest.mark.parametrize("seed", range(6))
def test_the_front_kernel_is_the_oracles_on_small_fields(seed):
    instance = small_instance(seed, corrections=12, unreliable_share=0.6)
    found = _front_pair(instance)
    assert found[1].size >= 1 or found[2] == 1
    _front_pair(instance, critical=(1, 2, 3))
    _front_pair(instance, cycle_abort=5)
    _front_pair(instance, max_labels=9)
    _front_pair(instance.with_options(turn_radius=1_500.0), turn_aware=True)


@pytest.mark.parametrize("name", ["gmcm2019-1", "gmcm2019-2"])
def test_the_front_kernel_is_the_oracles_on_the_datasets(name):
    from uavplan.formats import load_instance

    instance = load_instance(name)
    assert _front_pair(instance)[1].size >= 2
    assert _front_pair(instance.with_options(turn_radius=200.0), turn_aware=True)[1].size >= 1


# -- the adaptive policy: the relaxation's backward search and the tree search ------------------------

def _field_of(core_field, instances):
    """The numba bundle of the instance whose compiled field this is."""
    for instance in instances:
        if compiled_field(instance) is core_field:
            return field_arrays(instance)
    raise AssertionError("a compiled field of no known instance")


@pytest.fixture
def adaptive_against_the_oracles(monkeypatch):
    """Every call the adaptive solver makes to the compiled kernels is made to the numba
    oracles too, with the same arguments, and must give the same answer to the bit."""
    from oracles import adaptive as oracle_adaptive
    from oracles import policy_tree as oracle_tree

    from uavplan.solvers.exact import adaptive

    instances, calls = [], {"policy_search": 0, "tree_search": 0, "arrival_floors": 0, "subtree_points": 0}
    mine_policy, mine_tree = adaptive.policy_search, adaptive.tree_search
    mine_floors, mine_points = adaptive.arrival_floors, adaptive.subtree_points

    def policy_search(core, *arguments):
        mine = mine_policy(core, *arguments)
        theirs = oracle_adaptive.policy_search(_field_of(core, instances), *arguments)
        calls["policy_search"] += 1
        assert mine[0] == theirs[0] and mine[2] == theirs[2]
        assert mine[1].tobytes() == theirs[1][:theirs[2]].tobytes()
        assert mine[3].tolist() == theirs[3].tolist() and mine[4].tolist() == theirs[4].tolist()
        return mine

    def tree_search(core, *arguments):
        mine = mine_tree(core, *arguments)
        theirs = oracle_tree.tree_search(_field_of(core, instances), *arguments)
        calls["tree_search"] += 1
        assert mine[0] == theirs[0] and mine[2] == theirs[2]
        assert mine[1].tobytes() == theirs[1][:theirs[2]].tobytes()
        assert mine[3].tobytes() == theirs[3][:len(mine[3])].tobytes()
        return mine

    def arrival_floors(core):
        mine = mine_floors(core)
        theirs = oracle_adaptive.arrival_floors(_field_of(core, instances))
        calls["arrival_floors"] += 1
        assert mine[0].tobytes() == theirs[0].tobytes() and mine[1].tobytes() == theirs[1].tobytes()
        return mine

    def subtree_points(*arguments):
        mine = mine_points(*arguments)
        theirs = oracle_adaptive.subtree_points(*arguments)
        calls["subtree_points"] += 1
        assert mine[0].tobytes() == theirs[0].tobytes() and mine[1].tolist() == theirs[1].tolist()
        return mine

    for name, function in [("policy_search", policy_search), ("tree_search", tree_search),
                           ("arrival_floors", arrival_floors), ("subtree_points", subtree_points)]:
        monkeypatch.setattr(adaptive, name, function)
    return instances, calls


@pytest.mark.parametrize("seed", range(8))
def test_the_adaptive_kernels_are_the_oracles_on_small_fields(adaptive_against_the_oracles, seed):
    from uavplan.solvers.exact import solve_adaptive

    instances, calls = adaptive_against_the_oracles
    instance = small_instance(seed, corrections=9, unreliable_share=0.6)
    instances.append(instance)
    solve_adaptive(instance)
    if seed in (1, 3, 5, 6):  # the others' revisit searches run to their limits (seconds, unsettled)
        solve_adaptive(instance, allow_revisits=True)
    assert calls["policy_search"] >= 1 and calls["arrival_floors"] >= 1


@pytest.mark.parametrize("name, revisits", [("gmcm2019-1", False), ("gmcm2019-1", True), ("gmcm2019-2", False)])
def test_the_adaptive_kernels_are_the_oracles_on_the_datasets(adaptive_against_the_oracles, name, revisits):
    from uavplan.formats import load_instance
    from uavplan.solvers.exact import solve_adaptive

    instances, calls = adaptive_against_the_oracles
    instance = load_instance(name)
    instances.append(instance)
    found = solve_adaptive(instance, allow_revisits=revisits)
    assert found.optimal and calls["policy_search"] >= 1
    if name == "gmcm2019-2":  # its relaxations repeat points: the tree search closes them
        assert calls["tree_search"] >= 1 and calls["subtree_points"] >= 1


def test_the_turn_aware_tree_search_runs_in_the_core():
    # The tree search with headings (the kernel's turning mode), here so that the sanitizer
    # run of tests/core flies it too; its optimality is tests/solvers/exact/test_adaptive_turning.py's.
    from uavplan.formats import load_instance
    from uavplan.policy import evaluate_policy
    from uavplan.solvers.exact.adaptive import optimal_turning_policy

    field = load_instance("gmcm2019-1").with_options(turn_radius=200.0, max_climb=10.0, max_descent=10.0)
    found = optimal_turning_policy(field)
    assert found.complete and found.tree_states > 0
    assert evaluate_policy(field, found.root).expected_length == pytest.approx(found.expected_weighted, rel=1e-12)
    stopped = optimal_turning_policy(field, max_states=10)
    assert not stopped.complete and stopped.root is None

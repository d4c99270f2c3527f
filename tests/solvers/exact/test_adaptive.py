"""The optimal adaptive policy: brute force over every policy, exact outcome enumeration, the
official datasets."""

from __future__ import annotations

import math

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from adaptive_oracle import PythonRelaxation
from oracle import best_policy_by_brute_force, small_instance
from uavplan.config import ExactConfig
from uavplan.errors import ConfigError, RouteError
from uavplan.policy import (PolicyNode, evaluate_policy, points_inside_cycles, policy_of_route, repeat_mass,
                            repeating_branches)
from uavplan.probability import success_probability
from uavplan.solvers.exact import solve_exact
from uavplan.solvers.exact.adaptive import optimal_policy, solve_adaptive


def _small(seed, p=0.8, residual=5.0, share=0.6, corrections=6, length=40_000.0):
    return small_instance(seed, corrections=corrections, length=length, width=length * 0.3, height=3_000.0,
                          unreliable_share=share).with_options(p_success=p, fail_residual=residual)


def _enumerate(instance, node, vertical=0.0, horizontal=0.0, mass=1.0, length=0.0, failed=False):
    """Every outcome of the tree below ``node`` one by one, no merging: (mass, length) of the
    arrivals (the independent count the acceptance asks for)."""
    import numpy as np

    from uavplan.instance import KIND_B, KIND_V, arrival_passes

    child = node.failure if failed else node.success
    row, child_row = instance.index_of(node.point), instance.index_of(child.point)
    distance = float(np.linalg.norm(instance.coordinates[child_row] - instance.coordinates[row]))
    v, h = vertical + distance * instance.limits.delta, horizontal + distance * instance.limits.delta
    kind = int(instance.kinds[child_row])
    if not arrival_passes(kind, v, h, instance.limits.as_tuple()):
        return []
    if kind == KIND_B:
        return [(mass, length + distance)]
    good = (0.0, h) if kind == KIND_V else (v, 0.0)
    if not instance.unreliable[child_row]:
        return _enumerate(instance, child, *good, mass, length + distance)
    p, r = instance.p_success, instance.fail_residual
    out = _enumerate(instance, child, *good, mass * p, length + distance)
    if child.failure is not None:
        bad = (min(v, r), h) if kind == KIND_V else (v, min(h, r))
        out += _enumerate(instance, child, *bad, mass * (1 - p), length + distance, failed=True)
    return out


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 100_000), p=st.sampled_from([0.8, 0.5]), residual=st.sampled_from([5.0, 1.0, 12.0]),
       length=st.sampled_from([40_000.0, 30_000.0]))
def test_policy_equals_brute_force_over_all_policies(seed, p, residual, length):
    instance = _small(seed, p, residual, length=length)
    probability, weighted = best_policy_by_brute_force(instance)
    found = solve_adaptive(instance)
    if probability == 0.0:
        assert found.root is None and found.optimal
        return
    assert found.optimal and not found.evaluation.revisits
    assert found.evaluation.probability == pytest.approx(probability, abs=1e-12)
    assert found.evaluation.expected_length == pytest.approx(weighted / probability, rel=1e-9)
    outcomes = _enumerate(instance, found.root)
    assert sum(mass for mass, _ in outcomes) == pytest.approx(found.evaluation.probability, abs=1e-12)
    assert sum(mass * length for mass, length in outcomes) / probability == pytest.approx(
        found.evaluation.expected_length, rel=1e-12)
    assert max(length for _, length in outcomes) == pytest.approx(found.evaluation.worst_case_length, rel=1e-12)
    if found.upper_policy is not None:
        repaired = evaluate_policy(instance, found.upper_policy)
        assert repaired.probability == 1.0 and not repaired.revisits
        assert repaired.expected_length == pytest.approx(found.upper_bound, rel=1e-12)
        assert found.upper_bound >= found.evaluation.expected_length * (1 - 1e-12)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 100_000), p=st.sampled_from([0.8, 0.5]))
@example(seed=17279, p=0.5)  # thousands of retry labels: the pairs must stop at the label limit
@example(seed=1020, p=0.5)  # the retries that give up never settle: the search stops at its stage limit
def test_revisit_policy_against_brute_force_of_bounded_depth(seed, p):
    instance = _small(seed, p, corrections=5, length=30_000.0)
    depth = 6
    probability, weighted = best_policy_by_brute_force(instance, allow_revisits=True, depth=depth)
    found = solve_adaptive(instance, allow_revisits=True, max_labels=50_000)
    elementary = solve_adaptive(instance)
    if not found.optimal:
        # Where no probability-1 policy exists, retries that give up grow the search: it stops
        # at its label limit or its stage limit, and says which.
        assert "label limit" in found.message or "not settled after" in found.message
        assert elementary.evaluation is None or elementary.evaluation.probability < 1.0
        return
    if found.root is None:
        assert probability == 0.0
        return
    got = (found.evaluation.probability, found.evaluation.expected_length)
    # Revisits can only help, and the best policy of bounded depth can only be worse.
    assert got[0] >= probability - 1e-12
    if elementary.root is not None:
        assert got[0] >= elementary.evaluation.probability - 1e-12
        if got[0] == pytest.approx(elementary.evaluation.probability, abs=1e-12):
            assert got[1] <= elementary.evaluation.expected_length * (1 + 1e-12)
    if got[0] == pytest.approx(probability, abs=1e-12) and probability > 0:
        assert got[1] <= weighted / probability * (1 + 1e-9)
        if _depth(found.root) <= depth:
            assert got[1] == pytest.approx(weighted / probability, rel=1e-9)


def test_pairs_count_against_the_label_limit():
    # Seed 17279 at p = 0.5 keeps thousands of give-up labels at one point; one stage paired
    # them into 29,637 pairs with a limit of 2,000 labels (and hung at 50,000).
    instance = _small(17279, 0.5, corrections=5, length=30_000.0)
    compiled = solve_adaptive(instance, allow_revisits=True, max_labels=2_000)
    built = []

    class Counted(PythonRelaxation):
        def _pairs(self, *arguments):
            out = super()._pairs(*arguments)
            built.append(len(out))
            return out

    found = optimal_policy(instance, allow_revisits=True, max_labels=2_000, relaxation=Counted)
    assert not found.complete and "label limit 2,000" in found.reason
    assert found.labels <= 2_000
    assert built and max(built) <= 2_000
    # The kernel stops at the same label (without the limit on pairs it would go on creating labels).
    assert (compiled.optimal, compiled.message, compiled.labels) == (found.complete, found.reason, found.labels)


def _canonical(root, table):
    """A number per distinct subtree (``table`` shared between the trees compared), so that two
    policies compare in time linear in their DAGs (children numbered first: a post-order)."""
    numbers, stack = {}, [(root, False)]
    while stack:
        node, expanded = stack.pop()
        if id(node) in numbers:
            continue
        children = [child for child in (node.success, node.failure) if child is not None]
        if not expanded:
            stack.append((node, True))
            stack.extend((child, False) for child in children)
            continue
        key = (node.point, numbers.get(id(node.success)), numbers.get(id(node.failure)))
        numbers[id(node)] = table.setdefault(key, len(table))
    return numbers[id(root)]


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 100_000), p=st.sampled_from([0.8, 0.5, 0.7]), residual=st.sampled_from([5.0, 1.0, 12.0]),
       give_up=st.booleans(), learnt=st.integers(0, 3))
def test_the_compiled_search_is_the_python_search_label_for_label(seed, p, residual, give_up, learnt):
    from uavplan.solvers.exact import adaptive

    instance = _small(seed, p, residual, corrections=5)
    memory = [0] * len(instance.kinds)
    for _ in range(learnt):  # memory as the relaxations grow it
        answer = adaptive.Relaxation(instance, give_up, memory, 10_000).run()
        branches = repeating_branches(instance, answer.root) if answer.root is not None and answer.complete else {}
        if not branches:
            break
        adaptive._learn(instance, memory, branches)
    for limit in (10_000, 300):
        compiled = adaptive.Relaxation(instance, give_up, memory, limit, upper=True).run()
        python = PythonRelaxation(instance, give_up, memory, limit, upper=True).run()
        assert (compiled.labels, compiled.probability, compiled.expected_weighted, compiled.complete,
                compiled.reason) == (python.labels, python.probability, python.expected_weighted, python.complete,
                                     python.reason)
        table = {}
        for mine, reference in ((compiled.root, python.root), (compiled.upper_root, python.upper_root)):
            assert (mine is None) == (reference is None)
            if mine is not None:
                assert _canonical(mine, table) == _canonical(reference, table)


def _arrival_minima(instance):
    """Per point, the least vertical and the least horizontal error on arrival over every
    elementary flight from A that passes every check (every correction succeeding), by
    depth-first enumeration: inf where no flight arrives."""
    import numpy as np

    from uavplan.instance import KIND_B, KIND_V, arrival_passes

    n, limits = instance.n, instance.limits.as_tuple()
    least = np.full((2, n), math.inf)
    coordinates, a = instance.coordinates, instance.a_index

    def fly(path, vertical, horizontal):
        p = path[-1]
        for q in range(n):
            if q in path or q == a:
                continue
            distance = float(np.linalg.norm(coordinates[q] - coordinates[p]))
            v, h = vertical + distance * instance.limits.delta, horizontal + distance * instance.limits.delta
            kind = int(instance.kinds[q])
            if not arrival_passes(kind, v, h, limits):
                continue
            least[0, q], least[1, q] = min(least[0, q], v), min(least[1, q], h)
            if kind != KIND_B:
                fly(path + [q], *((0.0, h) if kind == KIND_V else (v, 0.0)))

    least[:, a] = 0.0
    fly([a], 0.0, 0.0)
    return least


def _one_error_floors(instance):
    """The floors by Bellman-Ford over every pair of points (not the candidate legs' lists), each
    error alone on legs no longer than both limits at their end allow: the reference the
    Dijkstra kernel is checked against."""
    import numpy as np

    from uavplan.instance import KIND_B, KIND_H, KIND_V

    coordinates, kinds, limits = instance.coordinates, instance.kinds, instance.limits
    distance = np.linalg.norm(coordinates[:, None, :] - coordinates[None, :, :], axis=2)
    floors = np.full((2, instance.n), math.inf)
    for error, reset, own in ((0, KIND_V, (limits.alpha1, limits.beta1)), (1, KIND_H, (limits.alpha2, limits.beta2))):
        best = floors[error]
        best[instance.a_index] = 0.0
        for _ in range(instance.n):
            for u in range(instance.n):
                if not math.isfinite(best[u]) or kinds[u] == KIND_B:
                    continue
                after = 0.0 if (u == instance.a_index or kinds[u] == reset) else best[u]
                for w in range(instance.n):
                    if w == u or w == instance.a_index or distance[u, w] > limits.leg_radius(int(kinds[w])):
                        continue
                    limit = limits.theta if kinds[w] == KIND_B else own[0] if kinds[w] == KIND_V else own[1]
                    arrival = after + distance[u, w] * limits.delta
                    if arrival <= limit and arrival < best[w]:
                        best[w] = arrival
    return floors


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 100_000), length=st.sampled_from([40_000.0, 30_000.0, 20_000.0]))
def test_arrival_floors_lie_below_every_flight(seed, length):
    # A label whose box lies below its point's floor is dropped: a floor above some flight's
    # arrival error would drop a usable subtree, a floor of 0 would drop nothing.
    import numpy as np

    from uavplan.solvers.exact.adaptive_kernel import arrival_floors
    from uavplan.solvers.field import compiled_field

    instance = _small(seed, corrections=6, length=length)
    f = compiled_field(instance)
    floors = np.array(arrival_floors(f))
    least = _arrival_minima(instance)
    rows = instance.kinds != 0  # every point but A
    assert np.all(floors[:, rows] <= least[:, rows] + 1e-9)
    # ... and they are the one-error shortest flights (inf only where no flight arrives).
    reference = _one_error_floors(instance)
    assert np.array_equal(np.isinf(floors), np.isinf(reference))
    finite = np.isfinite(reference)
    assert np.allclose(floors[finite], reference[finite], rtol=1e-12, atol=1e-12)


def test_the_arrival_floors_drop_labels_not_policies(dataset2, monkeypatch):
    # The revisit relaxation of dataset 2: the same policy from 25,058 labels instead of 40,661.
    import numpy as np

    from uavplan.solvers.exact import adaptive

    memory = [0] * dataset2.n
    with_floors = adaptive.Relaxation(dataset2, False, memory, 1_000_000).run()
    monkeypatch.setattr(adaptive, "arrival_floors", lambda *arguments: (np.zeros(dataset2.n), np.zeros(dataset2.n)))
    without = adaptive.Relaxation(dataset2, False, memory, 1_000_000).run()
    assert with_floors.complete and without.complete
    assert with_floors.expected_weighted == without.expected_weighted
    assert (with_floors.labels, without.labels) == (25_058, 40_661)


def _depth(node):
    children = [child for child in (node.success, node.failure) if child is not None]
    return 1 + max(map(_depth, children)) if children else 0


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 100_000))
def test_with_every_point_reliable_the_policy_is_the_shortest_route(seed):
    instance = _small(seed, share=0.0)
    found = solve_adaptive(instance)
    shortest = solve_exact(instance)
    if not shortest.feasible:
        assert found.root is None
        return
    assert found.evaluation.probability == 1.0 and found.evaluation.branches == 1
    assert found.evaluation.expected_length == pytest.approx(shortest.length, rel=1e-12)
    assert found.evaluation.worst_case_length == pytest.approx(shortest.length, rel=1e-12)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 100_000))
def test_probability_one_exactly_when_a_robust_route_exists(seed):
    instance = _small(seed, share=0.7)
    found = solve_adaptive(instance)
    robust = solve_exact(instance, ExactConfig(objective="robust"))
    assert (found.root is not None and found.evaluation.probability == 1.0) == robust.feasible
    if robust.feasible:
        assert found.evaluation.expected_length <= robust.length * (1 + 1e-12)


def test_official_datasets(dataset1, dataset2):
    for instance in (dataset1, dataset2):
        nominal = solve_exact(instance).length
        robust = solve_exact(instance, ExactConfig(objective="robust")).length
        found = solve_adaptive(instance, allow_revisits=True)
        assert found.optimal and found.evaluation.probability == 1.0 and found.allow_revisits
        assert nominal <= found.evaluation.expected_length <= robust
        assert found.evaluation.revisits == (instance is dataset2)
    # Dataset 1: the relaxation's policy visits no point twice, so it is the optimum of both models.
    elementary = solve_adaptive(dataset1)
    assert elementary.optimal and not elementary.evaluation.revisits and not elementary.allow_revisits
    assert round(elementary.evaluation.expected_length, 2) == 104_019.50
    assert round(solve_adaptive(dataset2, allow_revisits=True).evaluation.expected_length, 2) == 144_136.64


def test_a_search_that_cannot_close_says_so(dataset2):
    # Without revisits dataset 2 needs remembered points whose masks grow the search past its
    # limit, and a tree search (five states per label) that the early relaxations do not close.
    found = solve_adaptive(dataset2, max_labels=100_000)
    assert not found.optimal and found.root is None and "label limit 100,000 reached" in found.message
    assert "the tree search stopped at its limit of 500,000 states" in found.message


def test_a_stopped_search_keeps_the_bound_its_relaxations_proved(dataset2):
    # The revisit relaxation (144,136.64 m) settles first; the next ones, whose memory forbids
    # the likeliest retries, settle inside 700,000 labels and prove more (150,811.24 m before
    # labels below the arrival floors were dropped, 151,142.48 m with them, 151,894.17 m since
    # memory grows only where the likeliest repeating branches pass), and the tree searches
    # from them, stopped at 3,500,000 states, more again (151,943.28 m).
    revisits = solve_adaptive(dataset2, allow_revisits=True).evaluation.expected_length
    robust = solve_exact(dataset2, ExactConfig(objective="robust")).length
    found = solve_adaptive(dataset2, max_labels=700_000)
    assert not found.optimal and found.root is None and found.tree_states > 3_500_000
    assert revisits * (1 + 1e-9) < found.lower_bound <= robust
    assert found.runs >= 3 and round(found.lower_bound, 2) == 151_943.28
    # The revisit relaxation's labels also give an elementary policy, far below the robust route.
    repaired = evaluate_policy(dataset2, found.upper_policy)
    assert repaired.probability == 1.0 and not repaired.revisits
    assert repaired.expected_length == pytest.approx(found.upper_bound, rel=1e-12)
    assert found.lower_bound < found.upper_bound < robust and round(found.upper_bound, 2) == 151_986.44


def test_a_stopped_search_repairs_the_last_settled_relaxation(dataset2):
    # With no room for the tree search, 26 relaxations settle within the label limit; the first
    # one's labels repair to 151,986.44 m, the last one's, whose memory forbids more repeats, to
    # 151,946.86 m.
    found = optimal_policy(dataset2, max_states=1)
    assert not found.complete and found.root is None and found.runs > 1  # several relaxations settled
    repaired = evaluate_policy(dataset2, found.upper_root)
    assert repaired.probability == 1.0 and not repaired.revisits
    assert repaired.expected_length == pytest.approx(found.upper_bound, rel=1e-12)
    assert round(found.lower_bound, 2) == 151_932.64 and round(found.upper_bound, 2) == 151_946.86


def test_a_tree_search_that_finds_no_elementary_policy_always_arriving_leaves_it_to_giving_up():
    # Seed 17 at p = 0.5, residual 1: retrying failed points always arrives, but no policy that
    # visits every point at most once arrives at all; the tree search from the revisit
    # relaxation finds every state's bound infinite, and the search goes on.
    instance = _small(17, 0.5, 1.0)
    assert solve_adaptive(instance, allow_revisits=True).evaluation.probability == 1.0
    assert best_policy_by_brute_force(instance)[0] == 0.0
    found = optimal_policy(instance, tree_after=0)
    assert found.complete and found.root is None and found.tree_states > 0 and found.reason == "no route reaches B"


def test_dataset_2_without_revisits_is_proven_by_the_tree_search(dataset2):
    # Relaxations until 2,000,000 labels (22 of them, 151,930.44 m), then the tree search closes
    # the last one: 151,944.71 m, between the shortest route and the robust one, every outcome
    # counted one by one.
    found = solve_adaptive(dataset2)
    assert found.optimal and found.root is not None and not found.allow_revisits and found.tree_states > 0
    outcome = found.evaluation
    assert outcome.probability == 1.0 and not outcome.revisits
    assert round(outcome.expected_length, 2) == 151_944.71
    assert found.lower_bound == pytest.approx(outcome.expected_length, rel=1e-12)
    outcomes = _enumerate(dataset2, found.root)
    assert math.fsum(mass for mass, _ in outcomes) == pytest.approx(1.0, abs=1e-12)
    assert math.fsum(mass * length for mass, length in outcomes) == pytest.approx(outcome.expected_length, rel=1e-12)
    nominal = solve_exact(dataset2).length
    robust = solve_exact(dataset2, ExactConfig(objective="robust")).length
    revisits = solve_adaptive(dataset2, allow_revisits=True).evaluation.expected_length
    assert nominal < revisits < outcome.expected_length < robust


@pytest.mark.parametrize("relaxation", [None, PythonRelaxation], ids=["kernel", "oracle"])
@pytest.mark.parametrize("seed, p, residual", [(192, 0.8, 5.0), (248, 0.8, 12.0), (192, 0.5, 12.0), (784, 0.8, 5.0),
                                               (1274, 0.8, 5.0), (1939, 0.8, 5.0), (2590, 0.8, 5.0)])
def test_the_tree_search_reaches_the_elementary_optimum(seed, p, residual, relaxation):
    # Fields whose revisit relaxation retries a point: the tree search run right after it
    # (tree_after 0) gives the brute-force optimum, from the kernel's labels and from the
    # Python oracle's (whose masks it does not read).
    instance = _small(seed, p, residual)
    found = optimal_policy(instance, tree_after=0, relaxation=relaxation)
    assert found.complete and found.tree_states > 0 and found.runs == 1
    outcome = evaluate_policy(instance, found.root)
    probability, weighted = best_policy_by_brute_force(instance)
    assert outcome.probability == probability == 1.0 and not outcome.revisits
    assert outcome.expected_length == pytest.approx(weighted, rel=1e-9)
    assert found.lower_bound == pytest.approx(weighted, rel=1e-9)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 100_000), p=st.sampled_from([0.8, 0.5]), residual=st.sampled_from([5.0, 1.0, 12.0]),
       states=st.sampled_from([1, 5, 40, 20_000]))
@example(seed=192, p=0.8, residual=5.0, states=5)
@example(seed=1274, p=0.8, residual=5.0, states=40)
@example(seed=17, p=0.5, residual=1.0, states=20_000)  # retries arrive always, no elementary policy arrives
def test_a_tree_search_stopped_or_not_never_bounds_above_the_optimum(seed, p, residual, states):
    # With the tree search tried after every relaxation's first settling (tree_after 0), and
    # stopped at a few states or not: the answer is still the brute-force optimum (where no
    # policy always arrives, the tree search of the probability-1 relaxation finds nothing and
    # the search goes on with giving up), and the bound never lies above it.
    instance = _small(seed, p, residual)
    found = optimal_policy(instance, tree_after=0, max_states=states)
    probability, weighted = best_policy_by_brute_force(instance)
    assert found.complete and found.lower_bound < math.inf
    if probability == 0.0:
        assert found.root is None
        return
    outcome = evaluate_policy(instance, found.root)
    assert not outcome.revisits and outcome.probability == pytest.approx(probability, abs=1e-12)
    assert outcome.expected_length == pytest.approx(weighted / probability, rel=1e-9)
    if probability == 1.0:
        assert found.lower_bound <= weighted * (1 + 1e-9)


def _summaries(kind, point, first, second):
    """Per label, by recursion over its children: the set of points its subtree flies to and
    whether some branch repeats one (the reference for subtree_points)."""
    from uavplan.solvers.exact.adaptive_kernel import ARRIVAL_END, ARRIVAL_ONE

    def branches(label):  # every branch of the subtree as the list of its points
        if kind[label] == ARRIVAL_END:
            return [[point[label]]]
        children = [first[label]] if kind[label] == ARRIVAL_ONE or second[label] < 0 else [first[label], second[label]]
        return [[point[label]] + branch for child in children for branch in branches(child)]

    out = []
    for label in range(len(kind)):
        every = branches(label)
        out.append(({q for branch in every for q in branch}, all(len(set(b)) == len(b) for b in every)))
    return out


@settings(max_examples=80, deadline=None)
@given(data=st.data(), n=st.integers(2, 130))
def test_subtree_points_against_the_branches_one_by_one(data, n):
    import numpy as np

    from uavplan.solvers.exact.adaptive_kernel import ARRIVAL_END, ARRIVAL_ONE, ARRIVAL_PAIR, subtree_points

    count = data.draw(st.integers(1, 30))
    kind, point, first, second = [], [], [], []
    for label in range(count):
        arrival = ARRIVAL_END if label == 0 else data.draw(st.sampled_from([ARRIVAL_END, ARRIVAL_ONE, ARRIVAL_PAIR]))
        kind.append(arrival)
        point.append(data.draw(st.integers(0, n - 1)))
        first.append(-1 if arrival == ARRIVAL_END else data.draw(st.integers(0, label - 1)))
        second.append(data.draw(st.integers(-1, label - 1)) if arrival == ARRIVAL_PAIR else -1)
    arrays = [np.array(column, np.int64) for column in (kind, point, first, second)]
    points, plain = subtree_points(*arrays, n)
    for label, (visited, elementary) in enumerate(_summaries(kind, point, first, second)):
        got = {q for q in range(n) if (int(points[label, q // 64]) >> (q % 64)) & 1}
        assert got == visited and bool(plain[label]) == elementary


def test_points_inside_cycles():
    b = PolicyNode(9)
    retry = PolicyNode(3, b, PolicyNode(4, PolicyNode(3, b, None)))  # 3 fails, 4, 3 again
    assert points_inside_cycles(PolicyNode(0, retry)) == {4: {3}}
    assert points_inside_cycles(PolicyNode(0, PolicyNode(3, b, PolicyNode(4, b)))) == {}
    # A point on the branch that comes back is inside; the same point elsewhere is not.
    shared = PolicyNode(5, b)
    assert points_inside_cycles(PolicyNode(0, PolicyNode(3, shared, PolicyNode(4, PolicyNode(5, PolicyNode(3, b)))))) \
        == {4: {3}, 5: {3}}


def _retries(dataset1):
    """Unreliable u tried three times, through reliable r after each of the first two failures,
    and 'other' after the third: (root, u, r, B)."""
    unreliable = [int(i) for i, u in zip(dataset1.ids, dataset1.unreliable) if u]
    reliable = [int(i) for i, u, k in zip(dataset1.ids, dataset1.unreliable, dataset1.kinds) if not u and k in (1, 2)]
    u, r, other = unreliable[0], reliable[0], reliable[1]
    b = PolicyNode(612)
    last = PolicyNode(u, b, PolicyNode(other, b))
    second = PolicyNode(u, b, PolicyNode(r, last))
    return PolicyNode(0, PolicyNode(u, b, PolicyNode(r, second))), u, r, b


def test_repeat_mass_is_the_probability_of_reaching_a_visit_that_comes_back(dataset1):
    root, u, r, b = _retries(dataset1)
    # u's first visit (reached with probability 1) and second (after one failure: 0.2) each have
    # a visit of u below; so has r's first visit (0.2).
    assert repeat_mass(dataset1, root) == pytest.approx({u: 1.0 + 0.2, r: 0.2})
    assert repeat_mass(dataset1, PolicyNode(0, PolicyNode(u, b, PolicyNode(r, b)))) == {}


def test_repeating_branches_weigh_each_branch(dataset1):
    root, u, r, b = _retries(dataset1)
    # u comes back after one failure (0.2) and after two (0.04), each time through r; r comes
    # back only after two failures, through u's second visit; 'other' is after the last u.
    found = repeating_branches(dataset1, root)
    assert found.keys() == {u, r}
    assert found[u][0] == pytest.approx(0.24) and found[u][1] == pytest.approx({r: 0.24})
    assert found[r][0] == pytest.approx(0.04) and found[r][1] == pytest.approx({u: 0.04})
    assert repeating_branches(dataset1, PolicyNode(0, PolicyNode(u, b, PolicyNode(r, b)))) == {}


def _branches(instance, node, probability=1.0, path=(), root=True):
    """Every branch of a policy one by one (no sharing): (probability, points); a branch that
    gives up after a failure ends where it gives up."""
    path = path + (node.point,)
    unreliable = not root and bool(instance.unreliable[instance.index_of(node.point)])
    share = instance.p_success if unreliable else 1.0
    children = [(child, weight) for child, weight in ((node.success, share), (node.failure, 1.0 - instance.p_success))
                if child is not None]
    if not children:
        yield probability, path
    elif unreliable and node.failure is None:
        yield probability * (1.0 - instance.p_success), path
    for child, weight in children:
        yield from _branches(instance, child, probability * weight, path, False)


def _random_policy(instance, seed, depth=7):
    """A random decision tree over few points (so branches repeat them), sharing some subtrees:
    only its shape matters here, not whether it can be flown."""
    import numpy as np

    rng = np.random.default_rng(seed)
    middle = [int(i) for i, k in zip(instance.ids, instance.kinds) if k in (1, 2)][:4]
    end = PolicyNode(int(instance.ids[instance.b_index]))
    built: list[PolicyNode] = []

    def grow(level):
        if level == depth or rng.uniform() < 0.15:
            return end
        if built and rng.uniform() < 0.2:
            return built[rng.integers(len(built))]
        point = middle[rng.integers(len(middle))]
        if instance.unreliable[instance.index_of(point)]:
            node = PolicyNode(point, grow(level + 1), grow(level + 1) if rng.uniform() < 0.8 else None)
        else:
            node = PolicyNode(point, grow(level + 1))
        built.append(node)
        return node

    return PolicyNode(int(instance.ids[instance.a_index]), grow(0))


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 100_000), p=st.sampled_from([0.8, 0.5]))
def test_repeating_branches_against_the_branches_one_by_one(seed, p):
    instance = _small(seed, p, share=0.5, corrections=6)
    root = _random_policy(instance, seed)
    second: dict[int, float] = {}
    between: dict[int, dict[int, float]] = {}
    for probability, path in _branches(instance, root):
        for position, point in enumerate(path):
            if point in path[:position]:
                second[point] = second.get(point, 0.0) + probability
            for j in set(path[:position]) & set(path[position + 1:]) - {point}:
                between.setdefault(j, {})[point] = between.get(j, {}).get(point, 0.0) + probability
    got = repeating_branches(instance, root)
    assert got.keys() == second.keys()
    for j in got:
        assert got[j][0] == pytest.approx(second[j], rel=1e-9)
        assert got[j][1] == pytest.approx(between.get(j, {}), rel=1e-9)


@pytest.mark.parametrize("seed, p, residual", [(192, 0.8, 5.0), (248, 0.8, 12.0), (192, 0.5, 12.0)])
def test_memory_grown_from_repeated_branches_reaches_the_elementary_optimum(seed, p, residual):
    # Fields where the revisit relaxation retries a point, so a second run with memory is needed.
    instance = _small(seed, p, residual)
    relaxed = solve_adaptive(instance, allow_revisits=True)
    found = solve_adaptive(instance)
    assert relaxed.evaluation.revisits and found.runs >= 2 and found.optimal and not found.evaluation.revisits
    probability, weighted = best_policy_by_brute_force(instance)
    assert found.evaluation.probability == probability == 1.0
    assert found.evaluation.expected_length == pytest.approx(weighted, rel=1e-9)
    assert relaxed.evaluation.expected_length < found.evaluation.expected_length
    assert found.lower_bound == pytest.approx(found.evaluation.expected_length, rel=1e-9)


@pytest.mark.parametrize("seed, exact", [(192, True), (784, True), (1274, False), (1939, True), (2590, True)])
def test_the_policy_repaired_from_the_relaxation_is_elementary_and_above_the_optimum(seed, exact):
    # Fields whose revisit relaxation retries a point: its labels give an elementary policy,
    # sometimes the optimum itself (``exact``), never below it.
    instance = _small(seed)
    assert solve_adaptive(instance, allow_revisits=True).evaluation.revisits
    found = solve_adaptive(instance)
    assert found.optimal and found.upper_policy is not None
    repaired = evaluate_policy(instance, found.upper_policy)
    assert repaired.probability == 1.0 and not repaired.revisits
    assert repaired.expected_length == pytest.approx(found.upper_bound, rel=1e-12)
    probability, weighted = best_policy_by_brute_force(instance)
    assert probability == 1.0 and found.upper_bound >= weighted * (1 - 1e-12)
    assert (found.upper_bound == pytest.approx(weighted, rel=1e-9)) == exact


def test_a_fixed_route_as_a_policy_has_the_route_probability(dataset1):
    route = [0, 503, 200, 80, 237, 170, 278, 369, 214, 397, 612]
    outcome = evaluate_policy(dataset1, policy_of_route(dataset1, route))
    assert outcome.probability == pytest.approx(success_probability(dataset1, route), abs=1e-12)
    assert outcome.nominal_route == tuple(route) and not outcome.revisits


def test_malformed_policies_are_refused(dataset1):
    b = PolicyNode(612)
    with pytest.raises(RouteError, match="not A"):
        evaluate_policy(dataset1, PolicyNode(503, b))
    with pytest.raises(RouteError, match="not in the field"):
        evaluate_policy(dataset1, PolicyNode(0, PolicyNode(99_999, b)))
    with pytest.raises(RouteError, match="no next point"):
        evaluate_policy(dataset1, PolicyNode(0, PolicyNode(503)))
    reliable = next(int(i) for i, u, k in zip(dataset1.ids, dataset1.unreliable, dataset1.kinds) if not u and k in (1, 2))
    with pytest.raises(RouteError, match="reliable"):
        evaluate_policy(dataset1, PolicyNode(0, PolicyNode(reliable, b, b)))
    with pytest.raises(ConfigError, match="drop --allow-revisits"):  # turns fly elementary branches
        solve_adaptive(dataset1.with_options(turn_radius=200.0), allow_revisits=True)
    assert math.isinf(evaluate_policy(dataset1, PolicyNode(0, b)).expected_length)  # B out of reach


def test_more_remembered_points_than_the_kernel_holds_is_said_not_searched():
    # The kernel's masks are one int64: a relaxation remembering 64 points is refused in words.
    from uavplan.solvers.exact import adaptive

    instance = small_instance(4, corrections=70)
    memory = [(1 << 64) - 1] * instance.n
    found = adaptive.Relaxation(instance, True, memory, 1_000).run()
    assert not found.complete and found.root is None
    assert found.reason == "more than 63 remembered points (the search's masks hold 63)"
    assert "masks" not in PythonRelaxation(instance, True, memory, 1_000).run().reason  # the oracle's masks have no width


def test_seed_2520_with_a_large_residual_reaches_the_brute_force_optimum():
    # Found by a hypothesis test (which draws seed 2520 rarely): two policies at A of the same
    # probability 0.768, one of them summed to 0.7680000000000001 and 1,102 m longer on average.
    # An exact comparison of probabilities kept and chose the longer one.
    instance = _small(2520, 0.8, 12.0)
    probability, weighted = best_policy_by_brute_force(instance)
    for found in (optimal_policy(instance), optimal_policy(instance, relaxation=PythonRelaxation)):
        outcome = evaluate_policy(instance, found.root)
        assert outcome.probability == pytest.approx(probability, abs=1e-12)
        assert outcome.expected_length == pytest.approx(weighted / probability, rel=1e-9)

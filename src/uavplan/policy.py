"""Adaptive policies: decision trees that choose the next point after each correction's outcome.

A fixed route is flown whatever happens; a policy reacts. Each node of a policy is a point
(ids, as in routes); a reliable point has one child, an unreliable point a child after success
and a child after failure (or none: the flight gives up there), and every leaf is B. The root
is A. Equal subtrees may be one object, so a policy is a DAG read as a tree.

:func:`evaluate_policy` flies every outcome exactly (straight legs): the probability of
arriving with every check passed, the expected length given arrival (at probability 1 the
plain expected length), the worst-case length over arriving outcomes, the route flown when
every correction succeeds, and whether some branch visits a point twice.

Examples
--------
>>> from uavplan import load_instance
>>> from uavplan.policy import PolicyNode, evaluate_policy, policy_of_route
>>> field = load_instance("gmcm2019-1")
>>> policy = policy_of_route(field, [0, 503, 200, 80, 237, 170, 278, 369, 214, 397, 612])
>>> outcome = evaluate_policy(field, policy)
>>> round(outcome.probability, 6), round(outcome.expected_length, 2)
(0.512, 103516.89)
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .errors import RouteError
from .instance import KIND_A, KIND_B, KIND_H, KIND_V, Instance, arrival_passes

__all__ = ["PolicyBranch", "PolicyNode", "PolicyEvaluation", "evaluate_policy", "instance_leaving_with",
           "policy_branch", "policy_of_route", "points_inside_cycles", "repeat_mass", "repeated_points",
           "repeating_branches"]


@dataclass(frozen=True, eq=False)
class PolicyNode:
    """One node: ``point`` (an id), ``success`` (the only child of a reliable point, the child
    after success at an unreliable one), ``failure`` (the child after failure; None gives up)."""

    point: int
    success: "PolicyNode | None" = None
    failure: "PolicyNode | None" = None


@dataclass(frozen=True)
class PolicyEvaluation:
    """What flying a policy gives, every outcome enumerated (see :func:`evaluate_policy`)."""

    probability: float
    expected_length: float  # given arrival; inf when the probability is 0
    worst_case_length: float  # over the arriving outcomes
    nominal_route: tuple[int, ...]  # every correction succeeding
    nominal_length: float
    nodes: int  # distinct nodes of the DAG
    branches: int  # leaves of the tree it stands for (arrivals and give-ups)
    revisits: bool  # some branch visits a point twice
    violation: str | None = None  # the first failed check met, if any


def _row(instance: Instance, point: int, where: str) -> int:
    if isinstance(point, bool) or not isinstance(point, (int, np.integer)):
        raise RouteError(f"{where}: {point!r} is not an integer point id")
    try:
        return int(instance.index_of(int(point)))
    except KeyError:
        raise RouteError(f"{where}: point {point} is not in the field") from None


def _walk(root: PolicyNode):
    """Every distinct node once (iterative: policies can be deep)."""
    seen: dict[int, PolicyNode] = {}
    stack = [root]
    while stack:
        node = stack.pop()
        if id(node) in seen:
            continue
        seen[id(node)] = node
        stack.extend(child for child in (node.success, node.failure) if child is not None)
    return list(seen.values())


def _validate(instance: Instance, root: PolicyNode) -> dict[int, int]:
    """Row of each node's point; the shape rules of a policy.

    Raises
    ------
    RouteError
        A root that is not A, a leaf that is not B, a reliable point with a failure child.
    """
    rows = {}
    for node in _walk(root):
        row = _row(instance, node.point, "policy")
        rows[id(node)] = row
        kind = int(instance.kinds[row])
        if node is root:
            if kind != KIND_A:
                raise RouteError(f"policy: the root is point {node.point}, not A")
        elif kind == KIND_A:
            raise RouteError("policy: A appears below the root")
        if kind == KIND_B:
            if node.success is not None or node.failure is not None:
                raise RouteError("policy: B has children")
            continue
        if node.success is None:
            raise RouteError(f"policy: point {node.point} has no next point (only B ends a branch)")
        if node.failure is not None and not bool(instance.unreliable[row]):
            raise RouteError(f"policy: point {node.point} is reliable but has a failure child")
    return rows


def policy_of_route(instance: Instance, route: Sequence[int]) -> PolicyNode:
    """The policy that flies ``route`` whatever happens (ids, A to B).

    Raises
    ------
    RouteError
        A malformed route.
    """
    indices = instance.route_indices(route)
    node = None
    for index in reversed(indices):
        point = int(instance.ids[index])
        unreliable = bool(instance.unreliable[index]) and int(instance.kinds[index]) in (KIND_V, KIND_H)
        node = PolicyNode(point, node, node if unreliable else None)
    return node


def _topological(root: PolicyNode) -> list[PolicyNode]:
    """Nodes with every parent before its children."""
    order: list[PolicyNode] = []
    state: dict[int, int] = {}
    stack = [(root, False)]
    while stack:
        node, done = stack.pop()
        if done:
            order.append(node)
            continue
        if id(node) in state:
            continue
        state[id(node)] = 1
        stack.append((node, True))
        stack.extend((child, False) for child in (node.success, node.failure) if child is not None)
    return order[::-1]


def evaluate_policy(instance: Instance, root: PolicyNode) -> PolicyEvaluation:
    """Fly ``root`` through every outcome, exactly, in the instance's flight model.

    Every check is the route check (:func:`uavplan.instance.arrival_passes`); a branch whose
    check fails, or that gives up after a failure, does not arrive. With a turning radius each
    leg leaves with the heading its branch arrived with (:func:`uavplan.flight.fly_leg`: the
    legs of a route, flown one by one). The outcomes of equal (node, errors, heading) triples
    are evaluated once.

    Raises
    ------
    RouteError
        A policy of the wrong shape (see :class:`PolicyNode`) or naming a point not in the field.
    """
    rows = _validate(instance, root)
    lim = instance.limits.as_tuple()
    delta = lim[5]
    p = float(instance.p_success)
    residual = float(instance.fail_residual)
    coordinates = instance.coordinates
    memo: dict[tuple, tuple[float, float, float]] = {}
    violations: list[str] = []

    from .flight import fly_leg, straight_leg

    turning = instance.flight.turning

    def leg(parent: PolicyNode, child: PolicyNode, heading) -> tuple[float, tuple | None]:
        if not turning:
            return straight_leg(instance, rows[id(parent)], rows[id(child)]), None
        return fly_leg(instance, rows[id(parent)], rows[id(child)], heading)

    def after(node: PolicyNode, failed: bool, vertical: float, horizontal: float,
              heading) -> tuple[float, float, float]:
        """(P, E[remaining length; arrive], worst remaining) after the correction outcome."""
        key = (id(node), failed, vertical, horizontal, heading)
        if key in memo:
            return memo[key]
        child = node.failure if failed else node.success
        distance, arrival = leg(node, child, heading)
        if not math.isfinite(distance):  # inside the turning circle: this branch cannot fly on
            if not violations:
                violations.append(f"leg {node.point} -> {child.point}: inside the turning circle")
            memo[key] = (0.0, 0.0, -math.inf)
            return memo[key]
        step = (distance + instance.tracking_margin) * delta
        memo[key] = arrive(child, vertical + step, horizontal + step, distance, arrival)
        return memo[key]

    def arrive(node: PolicyNode, vertical: float, horizontal: float, distance: float, heading):
        row = rows[id(node)]
        kind = int(instance.kinds[row])
        if not arrival_passes(kind, vertical, horizontal, lim):
            if not violations:
                violations.append(f"point {node.point}: errors ({vertical:.3f}, {horizontal:.3f}) on arrival")
            return 0.0, 0.0, -math.inf
        if kind == KIND_B:
            return 1.0, distance, distance
        success_state = (0.0, horizontal) if kind == KIND_V else (vertical, 0.0)
        good = after(node, False, *success_state, heading)
        if not bool(instance.unreliable[row]):
            return good[0], good[1] + distance * good[0], good[2] + distance
        if node.failure is None:
            bad = (0.0, 0.0, -math.inf)
        else:
            failure_state = (min(vertical, residual), horizontal) if kind == KIND_V else (vertical,
                                                                                           min(horizontal, residual))
            bad = after(node, True, *failure_state, heading)
        probability = p * good[0] + (1.0 - p) * bad[0]
        weighted = p * good[1] + (1.0 - p) * bad[1]
        return probability, weighted + distance * probability, max(good[2], bad[2]) + distance

    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(limit, 20_000))
    start = instance.initial_heading if turning else None
    try:
        probability, weighted, worst = after(root, False, 0.0, 0.0, None if start is None else tuple(start))
    finally:
        sys.setrecursionlimit(limit)
    nominal = [root.point]
    node = root
    while node.success is not None:
        node = node.success
        nominal.append(node.point)
    nominal_rows = [instance.index_of(point) for point in nominal]
    if turning:
        from .flight import flown_legs

        nominal_length = float(np.sum(flown_legs(instance, nominal_rows).lengths))
    elif instance.flight.limited:
        nominal_length = float(sum(straight_leg(instance, start, end) for start, end in zip(nominal_rows,
                                                                                            nominal_rows[1:])))
    else:
        nominal_length = float(np.sum(np.linalg.norm(np.diff(coordinates[nominal_rows], axis=0), axis=1)))
    nodes, branches = _size(instance, root, rows)
    return PolicyEvaluation(
        probability=float(min(1.0, probability)),
        expected_length=weighted / probability if probability > 0 else math.inf,
        worst_case_length=worst if probability > 0 else math.inf,
        nominal_route=tuple(nominal), nominal_length=nominal_length, nodes=nodes, branches=branches,
        revisits=bool(repeated_points(root)), violation=violations[0] if violations else None,
    )


@dataclass(frozen=True)
class PolicyBranch:
    """Where a policy stands after the outcomes observed in flight (:func:`policy_branch`).

    Attributes
    ----------
    outcomes : tuple of (int, bool)
        The outcomes as observed, ``(point, succeeded)``, in flight order.
    failures : tuple of int
        The points whose correction failed, in flight order: the mission to fly now is the
        one after the last of them (none: the nominal mission).
    start : int
        A, or the last failed point: the mission to fly now starts right after it.
    start_errors : (float, float)
        The errors leaving ``start`` (its failure's, ``min(e, r)`` for the error it corrects).
    route : tuple of int
        The mission to fly now: ``start``, then the policy's points while every correction
        succeeds, to B.
    nodes : tuple of PolicyNode
        The policy's node of each point of ``route``.
    probability : float
        The probability of the outcomes observed (every success left out counted as one).
    gives_up : bool
        The policy has no continuation after the last failure: no flight from there arrives
        (``route`` is then the failed point alone).
    evaluation : uavplan.route.RouteEvaluation or None
        The mission's evaluation from ``start_errors`` (None where the policy gives up): its
        length, and whether it arrives with every check kept.
    start_heading : (float, float, float) or None
        With a turning radius, the heading the vehicle passed ``start`` with, which the
        continuation's first leg leaves with (None: straight legs, or the nominal mission).
    """

    outcomes: tuple[tuple[int, bool], ...]
    failures: tuple[int, ...]
    start: int
    start_errors: tuple[float, float]
    route: tuple[int, ...]
    nodes: tuple[PolicyNode, ...]
    probability: float
    gives_up: bool = False
    evaluation: object = None
    start_heading: tuple[float, float, float] | None = None

    @property
    def continuation(self) -> bool:
        """Whether the mission to fly starts after a failure (not the nominal one from A)."""
        return bool(self.failures)

    def mission_instance(self, instance: Instance) -> Instance:
        """``instance`` as the mission to fly sees it: with a turning radius, a continuation's
        first leg leaves its failed point with the heading the vehicle passed it with (the
        instance's initial heading is the first leg's)."""
        return instance_leaving_with(instance, self.start_heading)


def instance_leaving_with(instance: Instance, heading) -> Instance:
    """``instance`` whose routes' first leg leaves with ``heading`` (None: unchanged)."""
    if heading is None or not instance.flight.turning:
        return instance
    return instance.with_options(initial_heading=tuple(float(value) for value in heading))


def _success_chain(node: PolicyNode | None, first: PolicyNode | None = None) -> list[PolicyNode]:
    """``first`` (where given), then ``node`` and its success children to the leaf."""
    chain = [first] if first is not None else []
    while node is not None:
        chain.append(node)
        node = node.success
        if len(chain) > 1_000_000:
            raise RouteError("policy: a branch of more than 1,000,000 points (a cycle?)")
    return chain


def policy_branch(instance: Instance, root: PolicyNode, outcomes: Sequence[tuple[int, bool]]) -> PolicyBranch:
    """The mission to fly after ``outcomes``, the outcomes observed so far in flight.

    The vehicle flies the nominal mission (every correction succeeding) from A; after a
    failed correction at q it flies q's continuation, the policy's branch after that failure,
    again with every later correction assumed to succeed, and so on. ``outcomes`` are
    ``(point, succeeded)`` pairs in flight order; each point must lie ahead on the mission
    being flown, and a success may be left out (a point passed without an outcome succeeded).

    Notes
    -----
    The walk takes one mission at a time: the mission's route is evaluated from its start
    errors (:func:`uavplan.route.evaluate_route`, the route check itself), each outcome is
    found among the points ahead, and a failure starts the next mission with the errors the
    failure leaves. So the branch is computed from the points it passes, never from the
    whole tree: a policy of any size answers at once.

    Raises
    ------
    RouteError
        A policy of the wrong shape; an outcome for a point not ahead on the mission being
        flown (a point already passed, twice reported, or on another branch), for B, or a
        failure of a reliable point; an outcome after a failure the policy gives up on; a
        mission of the policy that fails a check before an outcome reported after it.

    Examples
    --------
    >>> from uavplan import load_instance
    >>> from uavplan.policy import policy_branch, policy_of_route
    >>> field = load_instance("gmcm2019-1")
    >>> policy = policy_of_route(field, [0, 503, 200, 80, 237, 170, 278, 369, 214, 397, 612])
    >>> branch = policy_branch(field, policy, [(200, False)])
    >>> branch.start, branch.route[:3], round(branch.probability, 2), branch.evaluation.feasible
    (200, (200, 80, 237), 0.16, True)
    >>> policy_branch(field, policy, [(503, False)]).evaluation.violation  # this route cannot lose 503
    'point 80 (H): vertical 21.61 > beta1 20'
    """
    from .route import evaluate_route

    rows = _validate(instance, root)
    p, residual = float(instance.p_success), float(instance.fail_residual)
    observed: list[tuple[int, bool]] = []
    failures: list[int] = []
    chain = _success_chain(root)
    start_errors: tuple[float, float] | None = None
    heading = None  # the heading leaving the mission's first point (a continuation's, with turns)
    position, probability, gives_up = 0, 1.0, False
    evaluation = None
    for point, succeeded in outcomes:
        name = f"--outcomes {point}={'ok' if succeeded else 'fail'}"
        if gives_up:
            raise RouteError(f"{name}: the policy gives up after the failed correction at {failures[-1]}; no "
                             f"outcome follows it")
        ahead = [node.point for node in chain[position + 1:]]
        if point not in ahead:
            mission = _mission_name(chain, failures)
            shown = ", ".join(str(q) for q in ahead[:8]) + (", ..." if len(ahead) > 8 else "")
            raise RouteError(f"{name}: point {point} is not ahead on {mission} (its points ahead: {shown})")
        target = position + 1 + ahead.index(point)
        row = rows[id(chain[target])]
        kind = int(instance.kinds[row])
        if kind == KIND_B:
            raise RouteError(f"{name}: B makes no correction; outcomes are for correction points")
        unreliable = bool(instance.unreliable[row])
        if not succeeded and not unreliable:
            raise RouteError(f"{name}: point {point} is reliable; its correction does not fail")
        if evaluation is None:
            evaluation = _mission_evaluation(instance_leaving_with(instance, heading), chain, start_errors,
                                             evaluate_route)
        if not evaluation.feasible and target >= [node.point for node in chain].index(evaluation.violation_id):
            raise RouteError(f"{name}: {_mission_name(chain, failures)} fails its check at point "
                             f"{evaluation.violation_id} ({evaluation.violation}), before this outcome")
        probability *= p ** sum(bool(instance.unreliable[rows[id(node)]]) for node in chain[position + 1:target])
        observed.append((int(point), bool(succeeded)))
        if succeeded:
            probability *= p if unreliable else 1.0
            position = target
            continue
        probability *= 1.0 - p
        failures.append(int(point))
        row_of = evaluation.rows[target]
        start_errors = _after_failure(row_of.kind, row_of.vertical_before, row_of.horizontal_before, residual)
        if instance.flight.turning:
            heading = tuple(float(value) for value in evaluation.headings[target])
        node = chain[target]
        if node.failure is None:
            gives_up = True
            chain, position = [node], 0
            continue
        chain, position, evaluation = _success_chain(node.failure, node), 0, None
    if evaluation is None and not gives_up:
        evaluation = _mission_evaluation(instance_leaving_with(instance, heading), chain, start_errors,
                                         evaluate_route)
    start = chain[0].point
    return PolicyBranch(tuple(observed), tuple(failures), int(start), start_errors or (0.0, 0.0),
                        tuple(int(node.point) for node in chain), tuple(chain), float(probability), gives_up,
                        None if gives_up else evaluation, heading)


def _mission_name(chain: list[PolicyNode], failures: list[int]) -> str:
    return "the nominal mission" if not failures else f"the continuation after {failures[-1]}"


def _mission_evaluation(instance: Instance, chain: list[PolicyNode], start_errors, evaluate_route):
    """The evaluation of one mission of a policy (from A, or from a failed point's errors)."""
    return evaluate_route(instance, [node.point for node in chain], probability=False, start=start_errors)


def _after_failure(kind: str, vertical: float, horizontal: float, residual: float) -> tuple[float, float]:
    """The errors a failed correction leaves: ``min(e, residual)`` for the error the point
    corrects (``kind`` V or H), the other one untouched."""
    if kind == "V":
        return (min(vertical, residual), horizontal)
    return (vertical, min(horizontal, residual))


def _size(instance: Instance, root: PolicyNode, rows: dict[int, int]) -> tuple[int, int]:
    order = _topological(root)
    leaves: dict[int, int] = {}
    for node in reversed(order):
        if node.success is None:
            leaves[id(node)] = 1
            continue
        count = leaves[id(node.success)]
        if bool(instance.unreliable[rows[id(node)]]) and int(instance.kinds[rows[id(node)]]) in (KIND_V, KIND_H):
            count += leaves[id(node.failure)] if node.failure is not None else 1
        leaves[id(node)] = count
    return len(order), leaves[id(root)]


def _points_below(order: list[PolicyNode]) -> dict[int, frozenset]:
    """The points strictly below every node (by id), from nodes in topological order."""
    below: dict[int, frozenset] = {}
    for node in reversed(order):
        below[id(node)] = frozenset().union(*(below[id(child)] | {child.point}
                                              for child in (node.success, node.failure) if child is not None))
    return below


def points_inside_cycles(root: PolicyNode) -> dict[int, set[int]]:
    """For every point that lies strictly between two visits of a point j on some branch, the
    set of such j (a branch ``j ... x ... j`` puts j in the set of x). Empty exactly when no
    branch repeats a point."""
    order = _topological(root)
    below = _points_below(order)
    above: dict[int, frozenset] = {id(root): frozenset()}
    inside: dict[int, set[int]] = {}
    for node in order:
        mine = above.get(id(node), frozenset())
        both = mine & below[id(node)]
        if both:
            inside.setdefault(node.point, set()).update(both)
        for child in (node.success, node.failure):
            if child is not None:
                above[id(child)] = above.get(id(child), frozenset()) | mine | {node.point}
    return inside


def repeat_mass(instance: Instance, root: PolicyNode) -> dict[int, float]:
    """For every point some branch visits twice: the probability of reaching a node of it that
    has another visit below (one pass over the DAG in topological order)."""
    order = _topological(root)
    below = _points_below(order)
    p = float(instance.p_success)
    reach = {id(root): 1.0}
    mass: dict[int, float] = {}
    for node in order:
        here = reach.get(id(node), 0.0)
        if node.point in below[id(node)]:
            mass[node.point] = mass.get(node.point, 0.0) + here
        unreliable = node is not root and bool(instance.unreliable[instance.index_of(node.point)])
        for child, share in ((node.success, p if unreliable else 1.0), (node.failure, 1.0 - p)):
            if child is not None:
                reach[id(child)] = reach.get(id(child), 0.0) + here * share
    return mass


def repeated_points(root: PolicyNode) -> set[int]:
    """Points some branch visits twice, from the points below each node (a policy is a DAG,
    so this never walks the branches one by one)."""
    order = _topological(root)
    below = _points_below(order)
    return {node.point for node in order if node.point in below[id(node)]}


def repeating_branches(instance: Instance, root: PolicyNode) -> dict[int, tuple[float, dict[int, float]]]:
    """For every point j some branch visits twice: the probability of arriving at a visit of
    j after an earlier one (summed over such visits), and for every point x
    strictly between two visits of j on some branch, the probability of such branches.

    Notes
    -----
    Branch probabilities multiply along a branch, so both come from two passes over the DAG
    in topological order, one column per repeated point: downwards, the probability of
    reaching each node after a visit of j; upwards, the probability that the flight on from
    each node visits j again. A branch ``j ... x ... j`` of probability q adds q to the
    product of the two at x. Unlike :func:`repeat_mass`, a visit with a repeat only on some
    unlikely branch below weighs what that branch weighs.

    Examples
    --------
    Point 2 of dataset 1 is unreliable (success 0.8); after a failure the policy flies to
    point 1 and tries 2 again:

    >>> from uavplan import load_instance
    >>> from uavplan.policy import PolicyNode, repeating_branches
    >>> end = PolicyNode(612)
    >>> retry = PolicyNode(2, end, PolicyNode(1, PolicyNode(2, end)))
    >>> second, inside = repeating_branches(load_instance("gmcm2019-1"), PolicyNode(0, retry))[2]
    >>> round(second, 6), {x: round(q, 6) for x, q in inside.items()}
    (0.2, {1: 0.2})
    """
    repeated = sorted(repeated_points(root))
    if not repeated:
        return {}
    order = _topological(root)
    column = {point: k for k, point in enumerate(repeated)}
    index = {id(node): i for i, node in enumerate(order)}
    p = float(instance.p_success)
    parents, children, shares = [], [], []  # the DAG's edges, parents in topological order
    for i, node in enumerate(order):
        unreliable = node is not root and bool(instance.unreliable[instance.index_of(node.point)])
        for child, share in ((node.success, p if unreliable else 1.0), (node.failure, 1.0 - p)):
            if child is not None:
                parents.append(i)
                children.append(index[id(child)])
                shares.append(share)
    # Levels (longest path from the root): a node's parents all lie on lower levels, so each
    # pass runs level by level, one array operation per level instead of one per edge.
    level = [0] * len(order)
    for parent, child in zip(parents, children):
        level[child] = max(level[child], level[parent] + 1)
    parents, children, shares, level = np.array(parents), np.array(children), np.array(shares), np.array(level)
    own = np.array([column.get(node.point, -1) for node in order])
    # Probabilities, and beside them whether a branch exists at all (a probability of a branch
    # hundreds of failures deep is 0.0 in floating point, the branch is still there).
    reach = np.zeros(len(order))
    reach[0] = 1.0
    after = np.zeros((len(order), len(repeated)))  # reached after a visit of column j
    after_any = np.zeros((len(order), len(repeated)), bool)
    by_parent = np.argsort(level[parents], kind="stable")
    for group in np.split(by_parent, np.flatnonzero(np.diff(level[parents][by_parent])) + 1):
        up, down, share = parents[group], children[group], shares[group]
        passing, passing_any = after[up], after_any[up]  # copies (fancy indexing)
        visit = np.flatnonzero(own[up] >= 0)
        passing[visit, own[up][visit]], passing_any[visit, own[up][visit]] = reach[up][visit], True
        np.add.at(reach, down, share * reach[up])
        np.add.at(after, down, share[:, None] * passing)
        np.logical_or.at(after_any, down, passing_any)
    again = np.zeros((len(order), len(repeated)))  # flies on to a visit of column j
    again_any = np.zeros((len(order), len(repeated)), bool)
    by_child = np.argsort(-level[children], kind="stable")
    for group in np.split(by_child, np.flatnonzero(np.diff(level[children][by_child])) + 1):
        up, down, share = parents[group], children[group], shares[group]
        onwards, onwards_any = again[down], again_any[down]
        visit = np.flatnonzero(own[down] >= 0)
        onwards[visit, own[down][visit]], onwards_any[visit, own[down][visit]] = 1.0, True
        np.add.at(again, up, share[:, None] * onwards)
        np.logical_or.at(again_any, up, onwards_any)
    between = after * again
    inside_any = after_any & again_any
    visits = np.flatnonzero(own >= 0)
    inside_any[visits, own[visits]] = False  # strictly between
    second = np.zeros(len(repeated))
    np.add.at(second, own[visits], after[visits, own[visits]])
    out: dict[int, tuple[float, dict[int, float]]] = {}
    for k, point in enumerate(repeated):
        inside: dict[int, float] = {}
        for i in np.flatnonzero(inside_any[:, k]):
            inside[order[i].point] = inside.get(order[i].point, 0.0) + float(between[i, k])
        out[point] = (float(second[k]), inside)
    return out

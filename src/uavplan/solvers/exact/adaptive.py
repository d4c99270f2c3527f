"""The optimal adaptive policy: the next point chosen after every correction's outcome.

A fixed route cannot react when an unreliable correction fails; a UAV that learns the outcome
on arrival can. A *policy* is a decision tree: each node is a point, a reliable node has one
child, an unreliable node a success child and a failure child, and every leaf is B. The
policy is judged lexicographically: the highest probability of arriving at B with every check
passed, then the least expected flown length over the arriving outcomes
(``E[length; arrive]``, which at probability 1 is the plain expected length).

Notes
-----
*Subtrees as labels.* Errors are known after every outcome, so a subtree that starts after
the correction at point q has a fixed arrival probability and expected length for every
entering error state inside a box ``v <= Sv, h <= Sh``: each check on each branch bounds one
error, and ``min(e, r)`` after a failure is monotone. A label at q is ``(P, W, Sv, Sh, mask)``
with ``W = E[length; arrive]``; it dominates another at q when it has no lower P, no higher W,
a box at least as large (measured on the errors q can leave: 0 or at most ``r`` for the error
q corrects, at most q's arrival limit for the other) and a mask that is a subset (see
*Revisits*).

*Backward label correcting.* Labels start at B and grow towards A:

1. *combination at the arrival point p*: a reliable p keeps one child label; an unreliable p
   pairs a child for the success state ``(0, h)`` with a child for the failure state
   ``(min(v, r), h)`` (or, where no probability-1 continuation is needed, with *giving up*:
   probability 0, no length). The pair's probability and length are the outcome-weighted sums,
   and its arrival box is what p's check and both children accept.
2. *extension to every predecessor q*: the leg's error ``d delta`` shrinks the box, the leg
   adds ``d P`` to W, and a box that no longer holds q's own post-correction state is dropped,
   as is one below q's *floors*: the least error of each kind that any flight from A leaves q
   with (a failure leaves at least what a success does; :func:`.adaptive_kernel.arrival_floors`).
3. *settling*: a label dominated at its point is dropped; otherwise it is kept, and the kept
   labels it dominates are dropped.

*Stages that carry their labels over.* Labels are taken in increasing W within a stage. A
label kept at an unreliable point waits for the next stage, which pairs it with every label
kept there (in both roles) and extends only those new pairs; the search stops when a stage
keeps nothing new at an unreliable point. Pairing is not monotone (a pair can be cheaper than
its dearer child), so a kept label may later turn out to be dominated, which costs time, never
optimality: extension and pairing preserve dominance, so every subtree is dominated by a kept
one. For the same reason a label built from a label since dropped is skipped when it comes
off the heap: the dropped label's dominator is extended and paired too, and what it gives
dominates the skipped label, and the relaxations create far fewer labels. The best
label at A (highest P, then lowest W) is the optimal policy. Comparisons resolve 1e-12
relative, in P as in W: one probability summed over the branches in two orders differs in its
last bits, and an exact comparison would prefer a longer policy for that rounding. Stage k holds the subtrees with
up to k unreliable visits per branch; retry loops (revisit model) settle when their gain falls
below the 1e-12 relative resolution of the comparison.

*Revisits.* Labels may visit a point again on the same branch (a failed point retried after
flying away and back, each visit's outcome independent): that is the ``allow_revisits`` model.
Without it every branch must be elementary. The search solves relaxations that only forbid
some repeats, growing them until the answer repeats nothing (decremental state-space
relaxation): each point q has a *memory* ``N(q)``, and a label at q records the points of
``N(q)`` its subtree visits (its mask; a remembered point may not be prepended, and dominance
needs a subset of the mask). This is ng-route memory over subtrees: a branch ``j ... j`` is
forbidden when j is remembered at every point between its two visits. The first relaxation
remembers nothing (the revisit model itself); after each, for the five points j that the
answer revisits with the highest probability, the point x that the most probable branches ``j
... x ... j`` pass learns j (see ``_learn``). Each relaxation's value is a lower bound of the
elementary optimum, and the first answer without a repeat is that optimum.

*Closing a relaxation: the tree search.* Growing memory alone stalls where the repeats left
sit on branches reached with very small probability: every relaxation then costs more labels
and gains less. So,
once the relaxations have created half the label limit (or stop), a best-first search over the
decision tree itself (AO*, :mod:`.policy_tree_kernel`) closes the last settled one: a state is
a point just corrected, its errors and its branch's points; its bound is the least W of the
relaxation's kept labels there whose box holds the errors and whose mask avoids the branch (an
elementary continuation is a subtree of the relaxation, so a label that dominates it is among
them); the state is solved when one of the least such labels repeats nothing and avoids the
branch. The search expands the unsolved tips of the best partial policy until A's state is
solved: its value is then the elementary optimum, proven (``uavplan bench adaptive`` measures
what it takes on the official datasets).

*Probability first.* When a probability-1 policy exists (exactly when a robust route exists:
its all-failure branch is one), labels that give up are useless; the search then keeps only
probability-1 labels, which is much smaller. Otherwise it runs with giving up allowed.

References
----------
.. [1] G. Righini and M. Salani, "New dynamic programming algorithms for the resource
   constrained elementary shortest path problem", Networks 51(3), 155-170, 2008
   (decremental state-space relaxation).
.. [2] R. Baldacci, A. Mingozzi and R. Roberti, "New route relaxation and pricing strategies
   for the vehicle routing problem", Operations Research 59(5), 1269-1283, 2011 (ng-routes).
.. [3] N. J. Nilsson, *Principles of Artificial Intelligence*, Tioga, 1980, chapter 3 (AO*).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ...config import AdaptiveConfig
from ...errors import ConfigError
from ...flight import straight_length
from ...instance import KIND_H, KIND_V, Instance
from ...policy import PolicyEvaluation, PolicyNode, evaluate_policy, repeating_branches
from ..field import compiled_field, field_arrays
from ..status import STATUS_DONE, STATUS_LIMIT, STATUS_UNSETTLED
from .adaptive_kernel import ADAPTIVE_LABEL, ARRIVAL_END, ARRIVAL_ONE, arrival_floors, policy_search, subtree_points
from .policy_tree_kernel import tree_search

__all__ = ["AdaptivePolicy", "Arrival", "Label", "PolicySearch", "optimal_policy", "optimal_turning_policy",
           "solve_adaptive_policy", "solve_adaptive"]

# Box slacks are compared exactly, without a tolerance: a slack ``cap - step`` is at least 0
# exactly when ``step <= cap``, so a leg at a limit is decided as the route check decides it.


@dataclass(frozen=True)
class PolicySearch:
    """Outcome of :func:`optimal_policy`."""

    root: PolicyNode | None
    probability: float
    expected_weighted: float  # E[length; arrive]
    labels: int
    runs: int
    critical: int
    complete: bool
    reason: str = ""
    lower_bound: float = 0.0  # at probability 1: no policy of the model is shorter on average
    upper_root: PolicyNode | None = None  # an elementary probability-1 policy (see Relaxation.elementary)
    upper_bound: float = math.inf  # its expected length
    tree_states: int = 0  # states of the tree search that closes a relaxation (0: none ran)


class Arrival(NamedTuple):
    """What a label's subtree does at its next point ``point``: ends there (``ARRIVAL_END``, at
    B), flies on with one child label ``first`` (``ARRIVAL_ONE``), or pairs a success child
    ``first`` with a failure child ``second`` (``ARRIVAL_PAIR``; -1: giving up)."""

    kind: int
    point: int
    first: int = -1
    second: int = -1


class Label(NamedTuple):
    """A subtree that starts after the correction at ``node``: its arrival probability, its
    ``weighted`` length E[length; arrive], the box ``v <= sv, h <= sh`` of entering errors it
    holds for, the remembered points it visits (``mask``) and its ``arrival``."""

    probability: float
    weighted: float
    sv: float
    sh: float
    mask: int
    node: int
    arrival: Arrival


def optimal_policy(instance: Instance, allow_revisits: bool = False, max_labels: int = 4_000_000,
                   max_critical: int = 60, tree_after: int | None = None,
                   max_states: int | None = None, relaxation: type[Relaxation] | None = None) -> PolicySearch:
    """The optimal adaptive policy of ``instance`` (straight legs).

    ``relaxation`` is the class that runs one relaxation (:class:`Relaxation`, the compiled
    search, by default; the test suite passes its Python oracle of the same search).

    Without revisits, once the relaxations have created ``tree_after`` labels (half of
    ``max_labels`` by default) or stop, the tree search (:func:`_tree_search`) closes the
    last settled one, with at most ``max_states`` states (by default five per label of
    ``max_labels``, at most 60,000,000: 20,000,000 at the default limit, about 1.5 GB).
    The flight model is not checked here: the registry refuses a turning radius (the heading
    is not part of the state) before this runs.
    """
    n = len(instance.kinds)
    relaxation = relaxation or Relaxation
    tree_after = max_labels // 2 if tree_after is None else tree_after
    # Five states per label, at most 60,000,000 (about 4 GB); state numbers are int32.
    max_states = min(5 * max_labels, 60_000_000) if max_states is None else min(max_states, 2**31 - 1)
    memory = [0] * n  # the revisit model: nothing remembered
    total = runs = tree_states = 0
    lower_bound = 0.0
    upper: tuple[PolicyNode | None, float] = (None, math.inf)
    settled, settled_run, tree_run = None, 0, 0  # the last settled relaxation whose answer repeats points
    tree_note = ""

    def close(final: bool) -> PolicySearch | None:
        """The tree search from the last settled relaxation (and, where the search stops, its
        repair): the proven policy, or None with the bounds improved."""
        nonlocal lower_bound, upper, tree_states, tree_run, tree_note
        if settled is None:
            return None
        if final and settled_run > 1:
            upper = min(upper, _repaired(instance, settled), key=lambda bound: bound[1])
        if tree_run == settled_run:
            return None
        tree_run = settled_run
        root, bound, states = _tree_search(instance, settled, max_states)
        tree_states += states
        if bound == math.inf:  # no elementary policy always arrives: the model's value is another
            return None
        lower_bound = max(lower_bound, bound)
        if root is None:
            tree_note = f"; the tree search stopped at its limit of {max_states:,} state{'' if max_states == 1 else 's'}"
            return None
        value = evaluate_policy(instance, root)
        if value.probability < 1.0 - 1e-12 or value.revisits:
            raise RuntimeError("the tree search built a policy that repeats a point or may fail")  # cannot happen
        return PolicySearch(root, 1.0, bound, total, runs, _remembered(memory), True, "", bound, root,
                            value.expected_length, tree_states)

    for give_up in (False, True):
        settled = None  # a relaxation with giving up is not one the tree search closes
        if give_up and not allow_revisits:
            # Giving up makes retry loops pay a little more probability at every stage, so
            # the relaxation would grow without settling: unreliable points are remembered
            # everywhere from the start.
            unreliable = sum(1 << int(q) for q in np.flatnonzero(instance.unreliable))
            memory = [bits | unreliable for bits in memory]
        while True:
            want_upper = not allow_revisits and not give_up and upper[0] is None
            searcher = relaxation(instance, give_up, memory, max_labels - total, upper=want_upper)
            search = searcher.run()
            runs += 1
            total += search.labels
            if search.upper_root is not None:
                upper = _checked_upper(instance, search.upper_root)
            if search.root is None or not search.complete or allow_revisits:
                if not search.complete and (proven := close(final=True)) is not None:
                    return proven
                break
            if not give_up:  # every label has probability 1: a relaxation's value bounds the model's
                lower_bound = max(lower_bound, search.expected_weighted)
            branches = repeating_branches(instance, search.root)
            if not branches:
                break
            if not give_up:
                settled, settled_run = searcher, runs
                if total >= tree_after and tree_run == 0 and (proven := close(final=False)) is not None:
                    return proven
            _learn(instance, memory, branches)
            if _remembered(memory) > max_critical:
                if not give_up and (proven := close(final=True)) is not None:
                    return proven
                return PolicySearch(None, 0.0, 0.0, total, runs, _remembered(memory), False,
                                    f"more than {_points(max_critical)}{tree_note}", lower_bound, *upper, tree_states)
        if search.root is not None or not search.complete:
            reason = search.reason
            if not search.complete and reason.startswith("label limit"):
                reason = f"label limit {max_labels:,} reached with {_points(_remembered(memory))}{tree_note}"
            root = search.root if search.complete else None  # an unsettled answer proves nothing
            return PolicySearch(root, search.probability if root else 0.0, search.expected_weighted if root else 0.0,
                                total, runs, _remembered(memory), search.complete, reason, lower_bound, *upper,
                                tree_states)
    return PolicySearch(None, 0.0, 0.0, total, runs, _remembered(memory), True, "no route reaches B",
                        tree_states=tree_states)


def optimal_turning_policy(instance: Instance, max_labels: int = 4_000_000,
                           max_states: int | None = None) -> PolicySearch:
    """The optimal probability-1 adaptive policy of ``instance`` with its turning radius (and
    any climb and descent limits), proven.

    Notes
    -----
    The heading a branch arrives with decides its next leg, so subtrees are no longer labels
    of a point and errors alone. The search keeps what holds:

    1. *The straight relaxation.* The field without the radius (limits, margin and all else
       kept) is searched backward as :func:`optimal_policy` does, in the revisit model
       (nothing remembered), keeping only probability-1 labels. A turn-aware leg is no shorter
       than the straight one (and a climb within limits no shorter than its straight flight),
       and longer legs leave larger errors, so every turn-aware policy from a state is a
       straight one no shorter: the least label that holds a state's errors bounds its value
       from below. No probability-1 label at A: no policy arrives surely, with or without turns.
    2. *The tree search with headings* (:func:`.policy_tree_kernel.tree_search`, ``turning``):
       AO* over the decision tree, each state keeping the heading it arrived with, every leg
       flown from it in the field's flight model, bounded by the labels and solved only where
       its best partial policy reaches B on every branch. A's value is then the optimum.

    Where the tree search stops at ``max_states`` (five per label of ``max_labels`` by
    default, at most 60,000,000), the result is incomplete with A's bound as a lower bound.
    Policies that may not arrive are not searched with turns: where no probability-1 policy
    exists, the result is incomplete (nothing is proven) and says so.
    """
    n = len(instance.kinds)
    max_states = min(5 * max_labels, 60_000_000) if max_states is None else min(max_states, 2**31 - 1)
    straight = instance.with_options(turn_radius=0.0)
    searcher = Relaxation(straight, False, [0] * n, max_labels)
    search = searcher.run()
    if not search.complete:
        return PolicySearch(None, 0.0, 0.0, search.labels, 1, 0, False,
                            f"the straight relaxation bounding the turn-aware search: {search.reason}")
    # No probability-1 policy: the optimum gives up on some branch, which this search does not
    # cover, so nothing is proven (complete False).
    scope = "with a turning radius the adaptive policy is searched among policies that always arrive"
    if search.root is None:
        return PolicySearch(None, 0.0, 0.0, search.labels, 1, 0, False,
                            f"no policy arrives with probability 1, even with straight legs; {scope}")
    root, bound, states = _tree_search(instance, searcher, max_states, turning=True)
    if bound == math.inf:
        return PolicySearch(None, 0.0, 0.0, search.labels, 1, 0, False,
                            f"no policy arrives with probability 1 with this turning radius; {scope}",
                            tree_states=states)
    if root is None:
        return PolicySearch(None, 0.0, 0.0, search.labels, 1, 0, False,
                            f"the tree search stopped at its limit of {max_states:,} states", bound,
                            tree_states=states)
    return PolicySearch(root, 1.0, bound, search.labels, 1, 0, True, "", bound, tree_states=states)


def _tree_search(instance: Instance, searcher: Relaxation, max_states: int,
                 turning: bool = False) -> tuple[PolicyNode | None, float, int]:
    """The optimal elementary policy, by the best-first search over its decision tree
    (:mod:`.policy_tree_kernel`) bounded by a settled relaxation's labels: ``(policy, lower
    bound, states)``, the policy None where ``max_states`` states did not close it.

    ``turning``: ``instance`` has a turning radius and ``searcher`` relaxed it without one; the
    tree search flies every leg from the heading its state arrived with.

    Notes
    -----
    Only the labels kept when the relaxation settled bound the states (every subtree of the
    relaxation is dominated by one of them), a small share of the labels the relaxation
    created. A tip that one of its least labels solves continues as that label's subtree.
    """
    f = searcher.f
    n = len(f.kinds)
    records, points, plain = searcher.summaries()
    ids, starts = _by_point(records, (records["probability"] == 1.0) & (searcher.kept == 1), n)
    # Per point, the points it remembers with their compact bits (a search whose masks are not
    # compact leaves them out, which only weakens the bounds).
    remembered = _remembered_points(searcher.memory, n) if searcher.compact_masks else []
    memory_indptr, memory_point, memory_bit = [0], [], []
    for q in range(n):
        for bit, point in enumerate(remembered):
            if (searcher.memory[q] >> point) & 1:
                memory_point.append(point)
                memory_bit.append(bit)
        memory_indptr.append(len(memory_point))
    column = lambda values: np.ascontiguousarray(values[ids])  # noqa: E731
    arguments = (starts, column(records["weighted"]), column(records["sv"]), column(records["sh"]),
                 column(records["mask"]), column(plain), column(points), np.array(memory_indptr, np.int64),
                 np.array(memory_point, np.int64), np.array(memory_bit, np.int64), int(max_states))
    if turning:  # the field's own legs, with its radius
        status, states, count, actions = tree_search(compiled_field(instance), *arguments, turning=True)
    else:
        status, states, count, actions = tree_search(searcher.core, *arguments)
    bound = float(states[0]["bound"])
    if status != STATUS_DONE or bound == math.inf:
        return None, bound, int(count)

    def node(state: int) -> PolicyNode:
        """The node of the point the policy flies to after ``state``, with its subtree."""
        record = states[state]
        if not record["expanded"]:
            if turning:  # cannot happen: a turn-aware state is solved by its expansion only
                raise RuntimeError("the turn-aware tree search left a state of its policy unexpanded")
            return searcher._next(int(ids[record["label"]]))
        action = actions[record["best"]]
        point = int(instance.ids[action["point"]])
        if action["success"] < 0:
            return PolicyNode(point)
        failure = node(int(action["failure"])) if action["failure"] >= 0 else None
        return PolicyNode(point, node(int(action["success"])), failure)

    try:
        return PolicyNode(int(instance.ids[f.a]), node(0)), bound, int(count)
    except RecursionError:  # a policy deeper than Python's stack: no proof here, nothing wrong
        return None, bound, int(count)


class Relaxation:
    """One backward search of one relaxation (see the module Notes), run by
    :func:`.adaptive_kernel.policy_search`; its labels are read as :class:`Label` records."""

    #: The labels' masks are the kernel's compact bits of the remembered points.
    compact_masks = True
    #: The kernel's masks are one int64: at most this many points remembered.
    max_remembered = 63

    def __init__(self, instance: Instance, give_up: bool, memory: list[int], max_labels: int, max_stages: int = 400,
                 upper: bool = False):
        f = field_arrays(instance)
        self.f = f
        self.core = compiled_field(instance)  # what the kernels read
        self.upper = upper
        self.kinds = f.kinds
        self.unreliable = f.unreliable
        self.lim = f.lim
        self.delta = float(f.lim[5])
        self.p = float(f.p_success)
        self.residual = float(f.fail_residual)
        self.give_up = give_up
        n = len(f.kinds)
        # memory[q]: the points (bits by row) a label at q remembers from its subtree; a
        # remembered point may not be prepended (ng-route memory over subtrees; all zero is
        # the revisit model, every point remembered everywhere the elementary one).
        self.memory = list(memory)
        self.max_labels = max_labels
        self.max_stages = max_stages
        # Per point: caps of the post-correction state (what dominance measures).
        self.cap_v = [0.0] * n
        self.cap_h = [0.0] * n
        for q in range(n):
            kind = int(f.kinds[q])
            unreliable = bool(f.unreliable[q])
            if kind == KIND_V:
                self.cap_v[q] = float(min(f.lim[0], self.residual)) if unreliable else 0.0
                self.cap_h[q] = float(f.lim[1])
            elif kind == KIND_H:
                self.cap_v[q] = float(f.lim[2])
                self.cap_h[q] = float(min(f.lim[3], self.residual)) if unreliable else 0.0
        # Per point: the least errors any flight leaves it with (a failure leaves at least what a
        # success does): the error the point corrects is 0, the other one at least its floor.
        arrival_v, arrival_h = arrival_floors(self.core)
        self.floor_v = np.where(f.kinds == KIND_V, 0.0, arrival_v).tolist()
        self.floor_h = np.where(f.kinds == KIND_H, 0.0, arrival_h).tolist()
        self.labels = _LabelView(np.empty(0, ADAPTIVE_LABEL))
        self.unsettled = False
        self.nodes: dict[int, PolicyNode] = {}
        self.ids = instance.ids
        self.answer: int | None = None  # the answer's label at A, once settled at probability 1
        self.kept: np.ndarray | None = None  # 1 for every label kept when the search settled

    def settle(self) -> list[int]:
        """Runs the stages until they keep nothing new at an unreliable point (or
        ``max_stages`` ran: ``unsettled``); returns the labels kept at A, sets ``labels`` and
        ``kept``, and raises MemoryError at the label limit."""
        n = len(self.kinds)
        remembered = _remembered_points(self.memory, n)
        bit_of = np.full(n, -1, np.int64)
        bit_of[remembered] = np.arange(len(remembered))
        memory = np.array([sum(1 << int(bit_of[r]) for r in remembered if (bits >> r) & 1) for bits in self.memory],
                          np.int64)
        theta = math.nextafter(float(self.lim[4]), -math.inf)
        status, records, count, kept_at_a, self.kept = policy_search(
            self.core, theta, memory, bit_of, np.array(self.cap_v), np.array(self.cap_h), np.array(self.floor_v),
            np.array(self.floor_h), bool(self.give_up), int(self.max_labels), int(self.max_stages))
        self.labels = _LabelView(records[:count])
        if status == STATUS_LIMIT:
            raise MemoryError
        self.unsettled = status == STATUS_UNSETTLED
        return [int(label_id) for label_id in kept_at_a]

    def run(self) -> PolicySearch:
        remembered = _remembered(self.memory)
        if remembered > self.max_remembered:
            return PolicySearch(None, 0.0, 0.0, 0, 1, remembered, False,
                                f"more than {_points(self.max_remembered)} (the search's masks hold "
                                f"{self.max_remembered})")
        try:
            kept_at_a = self.settle()
        except MemoryError:
            return PolicySearch(None, 0.0, 0.0, len(self.labels), 1, remembered, False,
                                f"label limit {self.max_labels:,} reached with {_points(remembered)}")
        best = _best_at_a([self.labels[label_id] for label_id in kept_at_a], kept_at_a)
        self.answer = best[2] if best is not None and best[0] == 1.0 and not self.unsettled else None
        root = self._tree(best[2]) if best is not None else None
        probability, weighted = (best[0], best[1]) if best is not None else (0.0, 0.0)
        if self.unsettled:
            return PolicySearch(root, probability, weighted, len(self.labels), 1, remembered, False,
                                f"not settled after {self.max_stages} stages")
        upper_root = self.elementary(best[2]) if self.upper and best is not None and best[0] == 1.0 else None
        return PolicySearch(root, probability, weighted, len(self.labels), 1, remembered, True,
                            "" if root is not None else "no policy", upper_root=upper_root)

    def elementary(self, root_label: int) -> PolicyNode | None:
        """An elementary probability-1 policy built from this search's labels (an upper bound
        when the answer repeats points; None where none is found or the answer is elementary).

        Notes
        -----
        Every label, kept or dominated, is a subtree whose W holds for every entering state in
        its box. Walking the answer from A with the flown errors and the points of the branch so
        far, a label whose points avoid the branch and whose own branches repeat nothing is used
        as it is. Otherwise there are two candidates: the label repaired further down (the
        repeats of dataset 2 sit on branches reached with probability about 0.0003), and the
        cheapest label at the same point, with a box that holds the state, that needs no repair.
        The cheaper one is taken (W adds up along the walk, so it is known at once).

        Each label's points and whether it repeats one come from one pass of
        :func:`.adaptive_kernel.subtree_points`; the cheapest usable label at a point is found
        by a numpy scan of that point's labels in increasing W. The policy is elementary and
        arrives with probability 1, so its expected length bounds the optimum from above, and
        it is often much shorter than the robust route's.
        """
        f = self.f
        records, points, plain = self.summaries()
        if plain[root_label]:
            return None  # the answer itself repeats nothing
        weighted, box_v, box_h = records["weighted"], records["sv"], records["sh"]
        # Per point: its probability-1 labels in increasing W, with the columns the scan reads.
        ids, starts = _by_point(records, records["probability"] == 1.0, len(self.kinds))
        scan = (ids, weighted[ids], box_v[ids], box_h[ids], plain[ids], points[ids])
        coordinates = f.coords
        limited = f.climb_limit_deg < 90.0 or f.descent_limit_deg < 90.0
        words = points.shape[1]

        def usable(label_id, visited):
            return plain[label_id] and not (points[label_id] & visited).any()

        def cheapest(point, vertical, horizontal, visited, below):
            """The first usable label at ``point`` in increasing W whose box holds the state
            and whose W is below ``below``, or -1."""
            lo, hi = starts[point], starts[point + 1]
            label_ids, w, sv, sh, elementary, bits = (column[lo:hi] for column in scan)
            candidates = np.flatnonzero((sv >= vertical) & (sh >= horizontal) & elementary & (w < below))
            for chunk in range(0, len(candidates), 256):
                some = candidates[chunk:chunk + 256]
                clear = ~(bits[some] & visited).any(axis=1)
                if clear.any():
                    return int(label_ids[some[np.argmax(clear)]])
            return -1

        def choose(label_id, point, vertical, horizontal, visited):
            """(node, W) after ``point`` for the state there, or None."""
            if usable(label_id, visited):
                return self._next(label_id), float(weighted[label_id])
            options = []
            if box_v[label_id] >= vertical and box_h[label_id] >= horizontal:
                repaired = flown(label_id, point, vertical, horizontal, visited)
                if repaired is not None:
                    options.append(repaired)
            other_id = cheapest(point, vertical, horizontal, visited, options[0][1] if options else math.inf)
            if other_id >= 0:
                options.append((self._next(other_id), float(weighted[other_id])))
            return min(options, key=lambda option: option[1]) if options else None

        def flown(label_id, point, vertical, horizontal, visited):
            record = records[label_id]
            kind, nxt = int(record["kind"]), int(record["point"])
            chord = coordinates[nxt] - coordinates[point]
            distance = (straight_length(chord, f.climb_limit_deg, f.descent_limit_deg) if limited
                        else float(np.linalg.norm(chord)))
            if kind == ARRIVAL_END:
                return PolicyNode(int(self.ids[nxt])), distance
            word, bit = divmod(nxt, 64)
            if (int(visited[word]) >> bit) & 1:
                return None
            step = (distance + float(f.lim[6])) * self.delta
            v, h = vertical + step, horizontal + step
            seen = visited.copy()
            seen[word] |= np.uint64(1 << bit)
            good = (0.0, h) if int(self.kinds[nxt]) == KIND_V else (v, 0.0)
            success = choose(int(record["first"]), nxt, *good, seen)
            if success is None:
                return None
            if kind == ARRIVAL_ONE:
                return PolicyNode(int(self.ids[nxt]), success[0]), distance + success[1]
            bad = (min(v, self.residual), h) if int(self.kinds[nxt]) == KIND_V else (v, min(h, self.residual))
            second = int(record["second"])
            failure = choose(second, nxt, *bad, seen) if second >= 0 else None
            if failure is None:
                return None
            return (PolicyNode(int(self.ids[nxt]), success[0], failure[0]),
                    distance + self.p * success[1] + (1.0 - self.p) * failure[1])

        a = int(f.a)
        start = np.zeros(words, np.uint64)
        start[a // 64] = np.uint64(1 << (a % 64))
        try:
            found = flown(root_label, a, 0.0, 0.0, start)
        except RecursionError:  # a policy deeper than Python's stack: no bound, nothing wrong
            return None
        return None if found is None else PolicyNode(int(self.ids[a]), found[0])

    def summaries(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The labels as kernel records, each label's points (bits by row) and whether it
        repeats none (:func:`.adaptive_kernel.subtree_points`)."""
        records = self.labels.records
        points, plain = subtree_points(records["kind"], records["point"], records["first"], records["second"],
                                       len(self.kinds))
        return records, points, plain

    def _tree(self, label_id: int) -> PolicyNode:
        """The policy of the root label at A."""
        return PolicyNode(int(self.ids[self.f.a]), self._next(label_id))

    def _next(self, label_id: int) -> PolicyNode:
        """The node of the point a label flies to next, with its subtree (one object per label:
        subtrees that labels share stay shared)."""
        if label_id in self.nodes:
            return self.nodes[label_id]
        arrival = self.labels[label_id].arrival
        point = int(self.ids[arrival.point])
        if arrival.kind == ARRIVAL_END:
            node = PolicyNode(point)
        elif arrival.kind == ARRIVAL_ONE:
            node = PolicyNode(point, self._next(arrival.first))
        else:
            node = PolicyNode(point, self._next(arrival.first),
                              self._next(arrival.second) if arrival.second >= 0 else None)
        self.nodes[label_id] = node
        return node


def _best_at_a(labels: list[Label], ids: list[int]) -> tuple[float, float, int] | None:
    """``(probability, weighted, label id)`` of the best label at A: the highest probability,
    then the least W among the labels whose probability is within 1e-12 relative of it (the
    kernel's settling treats such probabilities as equal; an exact comparison would pick a
    longer policy for a last-bit gain).

    Examples
    --------
    >>> from uavplan.solvers.exact.adaptive import Arrival, Label
    >>> at_a = [Label(0.768, 300.0, 0.0, 0.0, 0, 0, Arrival(0, 0)),
    ...         Label(0.7680000000000001, 310.0, 0.0, 0.0, 0, 0, Arrival(0, 0)),
    ...         Label(0.5, 100.0, 0.0, 0.0, 0, 0, Arrival(0, 0))]
    >>> _best_at_a(at_a, [4, 5, 6])
    (0.768, 300.0, 4)
    """
    if not labels:
        return None
    highest = max(label.probability for label in labels)
    floor = highest - 1e-12 * highest
    label, label_id = min(((label, label_id) for label, label_id in zip(labels, ids) if label.probability >= floor),
                          key=lambda pair: (pair[0].weighted, -pair[0].probability))
    return label.probability, label.weighted, label_id


class _LabelView:
    """The kernel's label records read as :class:`Label` records (the mask in the kernel's
    compact bits)."""

    def __init__(self, records: np.ndarray):
        self.records = records

    def __len__(self) -> int:
        return len(self.records)

    def __getitem__(self, label_id: int) -> Label:
        # One tolist per record: reading its fields one by one costs ten times as much.
        probability, weighted, sv, sh, mask, node, kind, point, first, second = self.records[label_id].tolist()
        return Label(probability, weighted, sv, sh, mask, node, Arrival(kind, point, first, second))


def _by_point(records: np.ndarray, selected: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The selected labels by point, each point's in increasing W (ties by label number):
    ``ids`` and the cuts ``starts`` (point q's are ``ids[starts[q]:starts[q + 1]]``)."""
    ids = np.flatnonzero(selected)
    ids = ids[np.lexsort((ids, records["weighted"][ids], records["node"][ids]))]
    return ids, np.searchsorted(records["node"][ids], np.arange(n + 1))


def _learn(instance: Instance, memory: list[int], branches: dict[int, tuple[float, dict[int, float]]],
           count: int = 5) -> None:
    """ng-route augmentation, one step at a time: for each of the ``count`` points j that the
    answer revisits with the highest probability (``branches`` from
    :func:`uavplan.policy.repeating_branches`), the point x that the most probable branches
    ``j ... x ... j`` pass (ties all) and that does not remember j yet learns j.

    Learning j only where its likeliest cycles pass keeps each relaxation small (masks grow only
    where the answer needs them), so more relaxations fit in the same labels than when j is
    learnt at every x inside its cycles, whose masks grow so varied that dominance fails
    sooner. (The ng-route relaxation: Baldacci, Mingozzi and Roberti 2011, in the module's
    References.)"""
    learnt = 0
    for point in sorted(branches, key=lambda j: (-branches[j][0], j)):
        bit = 1 << instance.index_of(point)
        waiting = {x: mass for x, mass in branches[point][1].items() if not memory[instance.index_of(x)] & bit}
        if not waiting:
            continue
        heaviest = max(waiting.values())
        for x, mass in waiting.items():
            if mass >= heaviest:
                memory[instance.index_of(x)] |= bit
        learnt += 1
        if learnt == count:
            return
    if not learnt:
        raise RuntimeError("a repeated branch whose points all remember the repeated point")  # cannot happen


def _points(count: int) -> str:
    return f"{count} remembered point{'' if count == 1 else 's'}"


def _union(memory: list[int]) -> int:
    """The points some label remembers, as bits by row."""
    union = 0
    for bits in memory:
        union |= bits
    return union


def _remembered_points(memory: list[int], n: int) -> list[int]:
    """The points some label remembers, in row order: the kernel's compact bit of the k-th is k."""
    union = _union(memory)
    return [q for q in range(n) if (union >> q) & 1]


def _remembered(memory: list[int]) -> int:
    """How many points some label remembers (the critical points of the relaxation)."""
    return _union(memory).bit_count()


def _repaired(instance: Instance, searcher: Relaxation) -> tuple[PolicyNode | None, float]:
    """The elementary policy repaired from a settled relaxation's labels, checked (the first
    relaxation's is repaired as it runs; where the search stops, the last settled one's is
    repaired too, and the better of the two is the upper bound: a later relaxation forbids more
    repeats, so its repair usually costs less)."""
    if searcher.answer is None:
        return None, math.inf
    root = searcher.elementary(searcher.answer)
    return _checked_upper(instance, root) if root is not None else (None, math.inf)


def _checked_upper(instance: Instance, root: PolicyNode) -> tuple[PolicyNode | None, float]:
    """The repaired policy and its expected length as flown through every outcome; it is a
    bound only if it arrives with probability 1 and repeats nothing (never trusted unflown)."""
    evaluation = evaluate_policy(instance, root)
    if evaluation.probability < 1.0 - 1e-12 or evaluation.revisits:
        return None, math.inf
    return root, evaluation.expected_length


@dataclass(frozen=True)
class AdaptivePolicy:
    """The optimal adaptive policy and what proves it (from :func:`solve_adaptive`)."""

    root: PolicyNode | None
    evaluation: PolicyEvaluation | None
    optimal: bool
    allow_revisits: bool
    labels: int
    runs: int
    critical: int
    seconds: float
    message: str = ""
    lower_bound: float = 0.0  # at probability 1: proven below every policy's expected length
    # Without revisits, where a relaxation's answer repeats points: an elementary probability-1
    # policy built from its labels (the first relaxation that yields one), and its expected
    # length (above the optimum).
    upper_policy: PolicyNode | None = None
    upper_bound: float = math.inf
    tree_states: int = 0  # states of the tree search that closed (or tried to close) a relaxation


def solve_adaptive_policy(instance: Instance, config: AdaptiveConfig | None = None,
                          rng: np.random.Generator | None = None) -> AdaptivePolicy:
    """The optimal adaptive policy of ``instance`` (the registry's ``adaptive-policy`` method:
    :func:`optimal_policy` with straight legs, :func:`optimal_turning_policy` with a turning
    radius), flown through every outcome by :func:`uavplan.policy.evaluate_policy` to state
    its numbers. ``rng`` is unused (the method is deterministic).

    Call it through :func:`uavplan.solve` (``algorithm="adaptive"``) or
    :func:`uavplan.solvers.exact.solve_adaptive`. Where the search stops without a proof on a
    field where no route reaches B even when every correction succeeds
    (:func:`~uavplan.solvers.exact.search.reaches_b`), that is the answer, proven, with its
    reason.

    Examples
    --------
    >>> import uavplan
    >>> found = uavplan.solve(uavplan.load_instance("gmcm2019-1"), "adaptive")
    >>> found.optimal, round(found.evaluation.probability, 6), round(found.evaluation.expected_length, 2)
    (True, 1.0, 104019.5)
    """
    import time

    config = config or AdaptiveConfig()
    start = time.perf_counter()
    if instance.flight.turning:
        if config.allow_revisits:
            raise ConfigError("the adaptive policy with a turning radius flies elementary branches: drop "
                              "--allow-revisits")
        search = optimal_turning_policy(instance, max_labels=config.max_labels)
    else:
        search = optimal_policy(instance, allow_revisits=config.allow_revisits, max_labels=config.max_labels,
                                max_critical=config.max_critical)
    if search.root is None and not search.complete:
        from .search import infeasible_reason, reaches_b

        if not reaches_b(instance):  # the search stopped, but nothing could have arrived: say so, proven
            return AdaptivePolicy(None, None, True, bool(config.allow_revisits), search.labels, search.runs,
                                  search.critical, time.perf_counter() - start,
                                  "no route reaches B even when every correction succeeds: "
                                  + infeasible_reason(instance, False).removeprefix("no feasible route: "))
    evaluation = evaluate_policy(instance, search.root) if search.root is not None else None
    return AdaptivePolicy(search.root, evaluation, bool(search.complete), bool(config.allow_revisits), search.labels,
                          search.runs, search.critical, time.perf_counter() - start, search.reason,
                          search.lower_bound, search.upper_root, search.upper_bound, search.tree_states)


def solve_adaptive(instance: Instance, allow_revisits: bool = False, max_labels: int = 4_000_000) -> AdaptivePolicy:
    """The earlier spelling of :func:`uavplan.solvers.exact.solve_adaptive` (kept working; the
    package's function goes through the registry)."""
    package = sys.modules[__package__]  # the package is imported before any of its modules
    return package.solve_adaptive(instance, allow_revisits=allow_revisits, max_labels=max_labels)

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
q corrects, at most q's arrival limit for the other) and no more critical points.

*Backward label correcting.* Labels start at B and grow towards A:

1. *combination at the arrival point p*: a reliable p keeps one child label; an unreliable p
   pairs a child for the success state ``(0, h)`` with a child for the failure state
   ``(min(v, r), h)`` (or, where no probability-1 continuation is needed, with *giving up*:
   probability 0, no length). The pair's probability and length are the outcome-weighted sums,
   and its arrival box is what p's check and both children accept.
2. *extension to every predecessor q*: the leg's error ``d delta`` shrinks the box, the leg
   adds ``d P`` to W, and a box that no longer holds q's own post-correction state is dropped.
3. *settling*: a label dominated at its point is dropped; otherwise it is kept and, at an
   unreliable point, paired with every kept label there in the other role.

Labels are taken in increasing W. Pairing is not monotone (a pair can be cheaper than its
dearer child), so this is label correcting, not setting: a kept label may later turn out to be
dominated, which costs time, never optimality. The best label at A (highest P, then lowest W)
is the optimal policy: at every node, the best subtree for the state there is a kept label.

*Revisits.* Labels may visit a point again on the same branch (a failed point retried after
flying away and back, each visit's outcome independent): that is the ``allow_revisits`` model.
Without it every branch must be elementary. The revisit model is a relaxation of it, so the
search starts there and, as long as some branch of the answer repeats a point, makes the
repeated points *critical* (labels record which critical points their subtree visits, a
predecessor already in the mask cannot be prepended, and dominance needs a subset): decremental
state-space relaxation over subtrees.

*Probability first.* When a probability-1 policy exists (exactly when a robust route exists:
its all-failure branch is one), labels that give up are useless; the search then keeps only
probability-1 labels, which is much smaller. Otherwise it runs with giving up allowed.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np

from ...instance import KIND_H, KIND_V, Instance
from ...policy import PolicyEvaluation, PolicyNode, evaluate_policy, repeated_points
from ..field import field_arrays

__all__ = ["AdaptivePolicy", "PolicySearch", "optimal_policy", "solve_adaptive"]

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


# A label: (P, W, Sv, Sh, mask, node, arrival); arrival is what happens at the next point p:
# ("end", B), ("one", p, child label at p) or ("pair", p, success label, failure label or -1).


def optimal_policy(instance: Instance, allow_revisits: bool = False, max_labels: int = 1_200_000,
                   max_critical: int = 60) -> PolicySearch:
    """The optimal adaptive policy of ``instance`` (straight legs).

    Raises
    ------
    ConfigError
        A turning radius (the heading is not part of the state).
    """
    from ...errors import ConfigError

    if instance.turn_radius > 0:
        raise ConfigError("the adaptive policy is exact in the straight model only: drop --turn-radius")
    critical: list[int] = []
    total = runs = 0
    for give_up in (False, True):
        if give_up and not allow_revisits:
            # Giving up makes retry loops pay a little more probability at every stage, so
            # the relaxation would grow without settling: unreliable points start critical.
            critical = sorted(set(critical) | {int(q) for q in np.flatnonzero(instance.unreliable)})
        while True:
            search = _search(instance, give_up, critical, max_labels - total)
            runs += 1
            total += search.labels
            if search.root is None or not search.complete or allow_revisits:
                break
            twice = sorted({instance.index_of(point) for point in repeated_points(search.root)} - set(critical))
            if not twice:
                break
            if len(critical) + len(twice) > max_critical:
                return PolicySearch(search.root, search.probability, search.expected_weighted, total, runs,
                                    len(critical), False, "too many critical points")
            critical.extend(twice)
        if search.root is not None or not search.complete:
            reason = search.reason
            if not search.complete and reason.startswith("label limit"):
                reason = f"label limit {max_labels:,} reached with {len(critical)} critical points"
            return PolicySearch(search.root, search.probability, search.expected_weighted, total, runs,
                                len(critical), search.complete, reason)
    return PolicySearch(None, 0.0, 0.0, total, runs, len(critical), True, "no route reaches B")


class _Search:
    """One staged backward search (see the module Notes)."""

    def __init__(self, instance: Instance, give_up: bool, critical: list[int], max_labels: int, max_stages: int):
        f = field_arrays(instance)
        self.f = f
        self.kinds = f.kinds
        self.unreliable = f.unreliable
        self.lim = f.lim
        self.delta = float(f.lim[5])
        self.p = float(f.p_success)
        self.residual = float(f.fail_residual)
        self.give_up = give_up
        self.bit = {point: 1 << position for position, point in enumerate(critical)}
        self.max_labels = max_labels
        self.max_stages = max_stages
        n = len(f.kinds)
        # Per point: caps of the post-correction state (what dominance measures).
        self.cap_v = np.zeros(n)
        self.cap_h = np.zeros(n)
        for q in range(n):
            kind = int(f.kinds[q])
            unreliable = bool(f.unreliable[q])
            if kind == KIND_V:
                self.cap_v[q] = min(f.lim[0], self.residual) if unreliable else 0.0
                self.cap_h[q] = f.lim[1]
            elif kind == KIND_H:
                self.cap_v[q] = f.lim[2]
                self.cap_h[q] = min(f.lim[3], self.residual) if unreliable else 0.0
        self.labels: list[tuple] = []
        self.nodes: dict[int, PolicyNode] = {}
        self.ids = instance.ids
        self.unreliable_points = [int(q) for q in np.flatnonzero(f.unreliable) if f.kinds[q] in (KIND_V, KIND_H)]

    def _dominated(self, kept, label) -> bool:
        """Phase 3: whether a kept label at the label's point is at least as good."""
        probability, weighted, sv, sh, mask, node = label[:6]
        cv, ch = self.cap_v[node], self.cap_h[node]
        sv, sh = min(sv, cv), min(sh, ch)
        for other_id in kept[node]:
            other = self.labels[other_id]
            if (other[0] >= probability and other[1] <= weighted + 1e-12 * weighted
                    and min(other[2], cv) >= sv and min(other[3], ch) >= sh
                    and (other[4] & ~mask) == 0):
                return True
        return False

    def _pairs(self, p: int, kept_p: list[int]):
        """Phase 1 at an unreliable point p: the arrival structures that pair a success child
        and a failure child (or giving up) from the previous stage's labels at p."""
        kind = int(self.kinds[p])
        own = self.bit.get(p, 0)
        labels = [self.labels[i] for i in kept_p]
        order = sorted(range(len(labels)), key=lambda i: labels[i][1])
        groups: dict[int, list[int]] = {}
        for i in order:  # the staircase below needs equal masks and probabilities
            groups.setdefault((labels[i][4], labels[i][0]), []).append(i)
        carried = 3 if kind == KIND_V else 2  # the error p does not correct: h at a V point
        failures = list(range(len(labels))) + ([-1] if self.give_up else [])
        out = []
        for j in failures:
            failure = labels[j] if j >= 0 else None
            limit = failure[carried] if failure is not None else math.inf
            for members in groups.values():
                # Success children in increasing W: only a larger carried slack can pay.
                best = -math.inf
                for i in members:
                    success = labels[i]
                    if success[carried] <= best:
                        continue
                    best = success[carried]
                    mask = success[4] | (failure[4] if failure is not None else 0)
                    if not mask & own:
                        caps = _caps(kind, self.lim, success[2], success[3], self.residual, failure)
                        if caps is not None:
                            if failure is None:
                                probability, weighted = self.p * success[0], self.p * success[1]
                            else:
                                probability = self.p * success[0] + (1.0 - self.p) * failure[0]
                                weighted = self.p * success[1] + (1.0 - self.p) * failure[1]
                            out.append((weighted, probability, caps[0], caps[1], mask | own,
                                        ("pair", p, kept_p[i], kept_p[j] if j >= 0 else -1)))
                    if best >= limit:
                        break
        return out

    def _extend(self, heap, node, probability, weighted, cap_v, cap_h, mask, arrival) -> None:
        """Phase 2: the labels at every predecessor of ``node`` that fly to it next."""
        f = self.f
        for edge in range(f.reverse_indptr[node], f.reverse_indptr[node + 1]):
            q = int(f.reverse_indices[edge])
            if q == f.b or (mask & self.bit.get(q, 0)):
                continue
            d = float(f.reverse_chords[edge])
            step = d * self.delta
            sv, sh = cap_v - step, cap_h - step
            if sv < 0.0 or sh < 0.0:
                continue
            # The mask holds the critical points after q (q itself is not in it).
            self.labels.append((probability, weighted + d * probability, sv, sh, mask, q, arrival))
            heapq.heappush(heap, (weighted + d * probability, len(self.labels) - 1))

    def _stage(self, previous: list[list[int]] | None) -> list[list[int]]:
        """One label setting over subtrees with at most one more unreliable visit per branch
        than ``previous`` (None: none at all)."""
        f = self.f
        kept: list[list[int]] = [[] for _ in range(len(self.kinds))]
        heap: list[tuple[float, int]] = []
        theta = math.nextafter(float(self.lim[4]), -math.inf)
        sources = [(0.0, 1.0, theta, theta, 0, ("end", int(f.b)))]
        if previous is not None:
            for p in self.unreliable_points:
                sources.extend(self._pairs(p, previous[p]))
        # Sources are arrival structures; a negative id marks them in the heap.
        for position, source in enumerate(sources):
            heapq.heappush(heap, (source[0], -1 - position))
        while heap:
            _, label_id = heapq.heappop(heap)
            if label_id < 0:
                weighted, probability, cap_v, cap_h, mask, arrival = sources[-1 - label_id]
                self._extend(heap, arrival[1], probability, weighted, cap_v, cap_h, mask, arrival)
                continue
            label = self.labels[label_id]
            node = label[5]
            if self._dominated(kept, label):
                continue
            kept[node].append(label_id)
            if len(self.labels) > self.max_labels:
                raise MemoryError
            if node == f.a or self.unreliable[node]:
                continue  # unreliable points continue only through pairs, in the next stage
            kind = int(self.kinds[node])
            if label[4] & self.bit.get(node, 0):
                continue
            caps = _caps(kind, self.lim, label[2], label[3], 0.0, None)
            if caps is not None:
                self._extend(heap, node, label[0], label[1], caps[0], caps[1], label[4] | self.bit.get(node, 0),
                             ("one", node, label_id))
        return kept

    def run(self) -> PolicySearch:
        f = self.f
        previous = None
        best = None
        for stage in range(self.max_stages):
            try:
                kept = self._stage(previous)
            except MemoryError:
                return PolicySearch(None, 0.0, 0.0, len(self.labels), stage + 1, len(self.bit), False,
                                    f"label limit {self.max_labels:,} reached with {len(self.bit)} critical points")
            for label_id in kept[int(f.a)]:
                label = self.labels[label_id]
                if best is None or (label[0], -label[1]) > (best[0], -best[1]):
                    best = (label[0], label[1], label_id)
            if previous is not None and all(self._signature(kept[p]) == self._signature(previous[p])
                                            for p in self.unreliable_points):
                break
            previous = kept
        else:
            return PolicySearch(self._tree(best[2]) if best else None, best[0] if best else 0.0,
                                best[1] if best else 0.0, len(self.labels), self.max_stages, len(self.bit), False,
                                f"not settled after {self.max_stages} stages")
        if best is None:
            return PolicySearch(None, 0.0, 0.0, len(self.labels), 1, len(self.bit), True, "no policy")
        return PolicySearch(self._tree(best[2]), best[0], best[1], len(self.labels), 1, len(self.bit), True)

    def _signature(self, kept_p: list[int]):
        return sorted(self.labels[i][:5] for i in kept_p)

    def _tree(self, label_id: int) -> PolicyNode:
        """The policy of the root label at A."""
        return PolicyNode(int(self.ids[self.f.a]), self._next(label_id))

    def _next(self, label_id: int) -> PolicyNode:
        """The node of the point a label flies to next, with its subtree (one object per label:
        subtrees that labels share stay shared)."""
        if label_id in self.nodes:
            return self.nodes[label_id]
        arrival = self.labels[label_id][6]
        point = int(self.ids[arrival[1]])
        if arrival[0] == "end":
            node = PolicyNode(point)
        elif arrival[0] == "one":
            node = PolicyNode(point, self._next(arrival[2]))
        else:
            _, _, success_id, failure_id = arrival
            node = PolicyNode(point, self._next(success_id), self._next(failure_id) if failure_id >= 0 else None)
        self.nodes[label_id] = node
        return node


def _caps(kind: int, lim, sv_success: float, sh_success: float, residual: float, failure):
    """Arrival caps (v, h) at a correction point of ``kind`` whose success state continues with
    a box (sv_success, sh_success) and whose failure state (``failure`` a label, None for
    giving up or a reliable point) continues with the failure label's box; None if impossible."""
    if kind == KIND_V:
        if sv_success < 0.0:
            return None
        cap_v, cap_h = float(lim[0]), min(float(lim[1]), sh_success)
        if failure is not None:
            if failure[2] < residual:
                cap_v = min(cap_v, failure[2])
            cap_h = min(cap_h, failure[3])
    else:
        if sh_success < 0.0:
            return None
        cap_v, cap_h = min(float(lim[2]), sv_success), float(lim[3])
        if failure is not None:
            if failure[3] < residual:
                cap_h = min(cap_h, failure[3])
            cap_v = min(cap_v, failure[2])
    if cap_v < 0.0 or cap_h < 0.0:
        return None
    return cap_v, cap_h


def _search(instance: Instance, give_up: bool, critical: list[int], max_labels: int,
            max_stages: int = 400) -> PolicySearch:
    return _Search(instance, give_up, critical, max_labels, max_stages).run()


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


def solve_adaptive(instance: Instance, allow_revisits: bool = False, max_labels: int = 1_200_000) -> AdaptivePolicy:
    """The optimal adaptive policy of ``instance`` (straight legs), flown through every
    outcome by :func:`uavplan.policy.evaluate_policy` to state its numbers.

    Raises
    ------
    ConfigError
        A turning radius (the heading is not part of the state).

    Examples
    --------
    >>> from uavplan import load_instance
    >>> from uavplan.solvers.exact.adaptive import solve_adaptive
    >>> found = solve_adaptive(load_instance("gmcm2019-1"))
    >>> found.optimal, round(found.evaluation.probability, 6), round(found.evaluation.expected_length, 2)
    (True, 1.0, 104019.5)
    """
    import time

    start = time.perf_counter()
    search = optimal_policy(instance, allow_revisits=allow_revisits, max_labels=max_labels)
    evaluation = evaluate_policy(instance, search.root) if search.root is not None else None
    return AdaptivePolicy(search.root, evaluation, bool(search.complete), bool(allow_revisits), search.labels,
                          search.runs, search.critical, time.perf_counter() - start, search.reason)

"""Test oracle: one relaxation of the adaptive policy's backward search, in Python.

:class:`PythonRelaxation` runs the search of :func:`uavplan.solvers.exact.adaptive_kernel.policy_search`
written out again in plain Python (heapq, lists and sets), label for label: the same labels,
created in the same order, the same heap order and the same kept lists. It is the package's
:class:`~uavplan.solvers.exact.adaptive.Relaxation` with its kernel call replaced, so
``optimal_policy(instance, relaxation=PythonRelaxation)`` runs the whole adaptive solve on it.
Its masks are bits by row, not the kernel's compact bits (``compact_masks`` False), so it
remembers any number of points.
"""

from __future__ import annotations

import heapq
import math

import numpy as np

from uavplan.instance import KIND_V
from uavplan.solvers.exact.adaptive import Arrival, Label, Relaxation
from uavplan.solvers.exact.adaptive_kernel import ADAPTIVE_LABEL, ARRIVAL_END, ARRIVAL_ONE, ARRIVAL_PAIR, subtree_points

__all__ = ["PythonRelaxation"]


class PythonRelaxation(Relaxation):
    """One relaxation's search in Python (see the module docstring)."""

    compact_masks = False
    max_remembered = 10**9

    def settle(self) -> list[int]:
        self.labels: list[Label] = []
        self.dead: set[int] = set()
        kept = self._incremental()
        self.kept = np.zeros(len(self.labels), np.uint8)
        for ids in kept:
            self.kept[ids] = 1
        return kept[int(self.f.a)]

    def summaries(self):
        records = np.zeros(len(self.labels), ADAPTIVE_LABEL)  # masks left 0: the repair reads no mask
        for label_id, label in enumerate(self.labels):
            arrival = label.arrival
            records[label_id] = (label.probability, label.weighted, label.sv, label.sh, 0, label.node, arrival.kind,
                                 arrival.point, arrival.first, arrival.second)
        points, plain = subtree_points(records["kind"], records["point"], records["first"], records["second"],
                                       len(self.kinds))
        return records, points, plain

    # The phases, as the kernel runs them.

    def _extend(self, heap, node, probability, weighted, cap_v, cap_h, mask, arrival) -> None:
        """Extension: the labels at every predecessor of ``node`` that fly to it next."""
        f = self.f
        for edge in range(f.reverse_indptr[node], f.reverse_indptr[node + 1]):
            q = int(f.reverse_indices[edge])
            if q == f.b or (mask >> q) & 1:
                continue
            d = float(f.reverse_chords[edge])
            step = d * self.delta
            sv, sh = cap_v - step, cap_h - step
            if sv < 0.0 or sh < 0.0:
                continue
            sv, sh = min(sv, self.cap_v[q]), min(sh, self.cap_h[q])
            if sv < self.floor_v[q] or sh < self.floor_h[q]:
                continue
            self.labels.append(Label(probability, weighted + d * probability, sv, sh, mask & self.memory[q], q,
                                     arrival))
            heapq.heappush(heap, (weighted + d * probability, len(self.labels) - 1))

    def _pair(self, p: int, success_id: int, failure_id: int):
        """Pairing for one pair at unreliable p (``failure_id`` -1: giving up): a source
        ``(W, P, cap_v, cap_h, mask, arrival)``, or None."""
        success = self.labels[success_id]
        failure = self.labels[failure_id] if failure_id >= 0 else None
        own = 1 << p
        mask = success.mask | (failure.mask if failure is not None else 0)
        if mask & own:
            return None
        caps = _caps(int(self.kinds[p]), self.lim, success.sv, success.sh, self.residual, failure)
        if caps is None:
            return None
        if failure is None:
            probability, weighted = self.p * success.probability, self.p * success.weighted
        else:
            probability = self.p * success.probability + (1.0 - self.p) * failure.probability
            weighted = self.p * success.weighted + (1.0 - self.p) * failure.weighted
        return (weighted, probability, caps[0], caps[1], mask | own, Arrival(ARRIVAL_PAIR, p, success_id, failure_id))

    def _keep(self, kept, label_id) -> bool:
        """Settling: keep a label unless a kept label at its point is at least as good, and drop
        the kept labels it is at least as good as."""
        labels = self.labels
        label = labels[label_id]
        here = kept[label.node]
        tolerance = label.weighted + 1e-12 * label.weighted
        beaten = []
        for position, other_id in enumerate(here):
            other = labels[other_id]
            if other.weighted <= tolerance:
                if (other.probability >= label.probability - 1e-12 * label.probability and other.sv >= label.sv
                        and other.sh >= label.sh and (other.mask & ~label.mask) == 0):
                    return False
            if (label.weighted <= other.weighted and label.probability >= other.probability - 1e-12 * other.probability
                    and label.sv >= other.sv
                    and label.sh >= other.sh and (label.mask & ~other.mask) == 0):
                beaten.append(position)
        for position in reversed(beaten):
            self.dead.add(here[position])
            del here[position]
        here.append(label_id)
        return True

    def _orphan(self, arrival: Arrival) -> bool:
        """Whether a label was built from a label that has since been dropped as dominated."""
        if arrival.kind == ARRIVAL_ONE:
            return arrival.first in self.dead
        if arrival.kind == ARRIVAL_PAIR:
            return arrival.first in self.dead or arrival.second in self.dead
        return False

    def _pairs(self, p: int, kept_p: list[int], new: set[int], room: int) -> list[tuple]:
        """Pairing at unreliable p for one stage: the pairs with a new label in either role;
        more than ``room`` of them raises MemoryError (pairs count against the label limit)."""
        carried = "sh" if int(self.kinds[p]) == KIND_V else "sv"  # the error p does not correct
        successes = []
        staircase: list[tuple[float, float, int]] = []
        for success_id in sorted(kept_p, key=lambda i: self.labels[i].weighted):
            success = self.labels[success_id]
            slack = getattr(success, carried)
            if not any(probability >= success.probability and kept_slack >= slack and (mask & ~success.mask) == 0
                       for probability, kept_slack, mask in staircase):
                staircase.append((success.probability, slack, success.mask))
                successes.append(success_id)
        failures = list(kept_p) + ([-1] if self.give_up else [])
        out = []
        for failure_id in failures:
            failure = self.labels[failure_id] if failure_id >= 0 else None
            limit = getattr(failure, carried) if failure is not None else math.inf
            failure_mask = failure.mask if failure is not None else 0
            failure_new = failure_id in new
            accepted: list[tuple[float, float, int]] = []
            for success_id in successes:
                success = self.labels[success_id]
                slack, mask = min(getattr(success, carried), limit), success.mask | failure_mask
                if any(probability >= success.probability and kept_slack >= slack and (kept_mask & ~mask) == 0
                       for probability, kept_slack, kept_mask in accepted):
                    continue
                source = self._pair(p, success_id, failure_id)
                if source is None:
                    continue
                accepted.append((success.probability, slack, mask))
                if failure_new or success_id in new:
                    out.append(source)
                    if len(out) > room:
                        raise MemoryError
        return out

    def _incremental(self) -> list[list[int]]:
        """The stages: each pairs, at every unreliable point, the labels the previous stage kept
        there with every label kept there, and extends only those pairs; it stops when a stage
        keeps no new label at an unreliable point."""
        f = self.f
        kept: list[list[int]] = [[] for _ in range(len(self.kinds))]
        theta = math.nextafter(float(self.lim[4]), -math.inf)
        sources = [(0.0, 1.0, theta, theta, 0, Arrival(ARRIVAL_END, int(f.b)))]
        for _stage in range(self.max_stages):
            heap = [(source[0], -1 - position) for position, source in enumerate(sources)]
            heapq.heapify(heap)
            fresh: dict[int, list[int]] = {}
            while heap:
                _, label_id = heapq.heappop(heap)
                if label_id < 0:
                    weighted, probability, cap_v, cap_h, mask, arrival = sources[-1 - label_id]
                    if not self._orphan(arrival):
                        self._extend(heap, arrival.point, probability, weighted, cap_v, cap_h, mask, arrival)
                    continue
                label = self.labels[label_id]
                node = label.node
                if self._orphan(label.arrival) or not self._keep(kept, label_id):
                    continue
                if len(self.labels) > self.max_labels:
                    raise MemoryError
                if node == f.a:
                    continue
                if self.unreliable[node]:
                    fresh.setdefault(node, []).append(label_id)
                    continue  # paired in the next stage
                if (label.mask >> node) & 1:
                    continue
                caps = _caps(int(self.kinds[node]), self.lim, label.sv, label.sh, 0.0, None)
                if caps is not None:
                    self._extend(heap, node, label.probability, label.weighted, caps[0], caps[1],
                                 label.mask | (1 << node), Arrival(ARRIVAL_ONE, node, label_id))
            sources = []
            for p, new in fresh.items():
                new_set = {i for i in new if i not in self.dead}
                if new_set:
                    sources.extend(self._pairs(p, kept[p], new_set, self.max_labels - len(self.labels) - len(sources)))
            if not sources:
                return kept
        self.unsettled = True
        return kept


def _caps(kind: int, lim, sv_success: float, sh_success: float, residual: float, failure: Label | None):
    """Arrival caps (v, h) at a correction point of ``kind`` whose success state continues with
    a box (sv_success, sh_success) and whose failure state continues with ``failure``'s box
    (None: giving up, or a reliable point); None if impossible."""
    if kind == KIND_V:
        if sv_success < 0.0:
            return None
        cap_v, cap_h = float(lim[0]), min(float(lim[1]), sh_success)
        if failure is not None:
            if failure.sv < residual:
                cap_v = min(cap_v, failure.sv)
            cap_h = min(cap_h, failure.sh)
    else:
        if sh_success < 0.0:
            return None
        cap_v, cap_h = min(float(lim[2]), sv_success), float(lim[3])
        if failure is not None:
            if failure.sh < residual:
                cap_h = min(cap_h, failure.sh)
            cap_v = min(cap_v, failure.sv)
    if cap_v < 0.0 or cap_h < 0.0:
        return None
    return cap_v, cap_h


"""The turn-aware cost-to-go: the straight cost-to-go plus a floor on every turn the suffix
must fly (see :mod:`.turn_bound_kernel`), a lower bound on every continuation in the
turn-aware model that the branch and bound keys partial routes by."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...config import ExactConfig
from ...instance import Instance
from ..field import compiled_field
from ..status import STATUS_DONE
from .bound import SLACK_TOLERANCE, StraightBound
from .branch_kernel import TurnTable, no_turn_table
from .turn_bound_kernel import prefix_search, turn_search

__all__ = ["TurnBound", "turn_bound", "uses_turn_floors"]


@dataclass(frozen=True)
class TurnBound:
    """The table of :func:`turn_bound` and what building it took."""

    table: TurnTable
    prefix_labels: int
    labels: int


def uses_turn_floors(instance: Instance) -> bool:
    """Whether turn floors apply: a turning radius in the exact model (the paper's
    approximation can fly a turn shorter than its chord, so it keeps the straight bound; with
    flight-path limits turns are level, which the floors' geometry does not describe, and the
    straight bound over the legs flown straight within the limits is the one that holds)."""
    flight = instance.flight
    return flight.turning and not flight.approximate_turns and not flight.limited


def turn_bound(instance: Instance, straight: StraightBound, upper_bound: float,
               config: ExactConfig | None = None) -> TurnBound:
    """Backward label setting over legs with turn floors, cut at ``upper_bound``.

    Only suffixes that some straight prefix (a forward search cut by ``straight``) can join
    below ``upper_bound`` are kept, so the search covers the near-optimal corridor only.

    Raises
    ------
    MemoryError
        The search needs more than ``config.max_labels`` labels.

    Examples
    --------
    >>> from uavplan import load_instance
    >>> from uavplan.solvers.exact.bound import straight_bound
    >>> field = load_instance("gmcm2019-1").with_options(turn_radius=200)
    >>> bound = turn_bound(field, straight_bound(field, upper_bound=104_000), 104_000)
    >>> bound.table.use, bound.labels > 0
    (True, True)
    """
    config = config or ExactConfig()
    if not uses_turn_floors(instance) or not math.isfinite(upper_bound):
        return TurnBound(no_turn_table(instance.n), 0, 0)
    field = compiled_field(instance, config.legs)
    prefixes, prefix_created = prefix_search(field, straight.table(), float(upper_bound),
                                             SLACK_TOLERANCE)
    node, length, residual = prefixes["node"], prefixes["length"], prefixes["residual"]
    order = np.lexsort((length, node))
    prefix_pointer = _pointer(node[order], instance.n)
    labels, created, status = turn_search(field, prefix_pointer, np.ascontiguousarray(length[order]),
                                          np.ascontiguousarray(residual[order]), float(upper_bound),
                                          int(config.max_labels), SLACK_TOLERANCE)
    if status != STATUS_DONE:
        raise MemoryError(f"the turn-aware bound needs more than {config.max_labels} labels")
    return TurnBound(_grouped(labels, instance.n), int(prefix_created), int(created))


def _pointer(sorted_points: np.ndarray, n: int) -> np.ndarray:
    pointer = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(sorted_points, minlength=n), out=pointer[1:])
    return pointer


def _grouped(labels: np.ndarray, n: int) -> TurnTable:
    """Labels sorted by (point, first leg, length); groups of a point by their shortest label."""
    if len(labels) == 0:  # no suffix joins a prefix below the cut: every key is infinite
        empty = np.zeros(0, np.int64)
        return TurnTable(True, np.zeros(n + 1, np.int64), empty, empty, empty, np.zeros(0), np.zeros(0), np.zeros(0),
                         np.zeros(0))
    labels = labels[np.lexsort((labels["length"], labels["next"], labels["node"]))]
    node, first = labels["node"], labels["next"]
    starts = np.flatnonzero(np.r_[True, (node[1:] != node[:-1]) | (first[1:] != first[:-1])])
    ends = np.r_[starts[1:], len(labels)]
    shortest = labels["length"][starts]
    order = np.lexsort((shortest, node[starts]))
    starts, ends, shortest = starts[order], ends[order], shortest[order]
    return TurnTable(True, _pointer(node[starts], n), np.ascontiguousarray(first[starts]),
                     np.ascontiguousarray(starts.astype(np.int64)), np.ascontiguousarray(ends.astype(np.int64)),
                     np.ascontiguousarray(shortest), np.ascontiguousarray(labels["length"]),
                     np.ascontiguousarray(labels["slack"]), np.ascontiguousarray(labels["room"]))

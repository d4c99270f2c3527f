"""Kernel (in the compiled core, ``src/core/branch.cpp``) of the best-first branch and bound
over elementary partial routes, which proves turn-aware optima (and works in the straight
model too).

A partial route ending at p with length L, errors (v, h) and heading u gets the key ``L +
bound``: the straight-model shortest suffix from p that admits its uncorrected error
(:mod:`.bound_kernel`) and, when a turn table is given, the larger turn-aware cost-to-go of
:mod:`.turn_bound_kernel` (its first leg flown exactly from u, every later turn at its floor).
Both never exceed the length of any completion, so when the smallest key reaches the
incumbent's length, the incumbent is optimal. No dominance between partial routes is used,
so nothing depends on headings being comparable.

Phases of :func:`branch_and_bound` for every partial route it pops: *stop test* (the key
reached the incumbent: proven; the expansion limit: not proven), *marking* (the points on the
route, so children stay elementary) and *extension* (every leg to an unvisited point, the
route's arrival at B updating the incumbent).
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from ... import _core

__all__ = ["Bound", "TurnTable", "no_turn_table", "branch_and_bound"]

Bound = namedtuple("Bound", ["pointer", "length", "slack", "count", "use_count", "slack_tolerance"])
Bound.__doc__ = """The cost-to-go table of :func:`bound_lookup`: per point (``pointer``) the
permanent backward labels sorted by length, with slacks and corrections."""

TurnTable = namedtuple("TurnTable", ["use", "point_start", "group_next", "group_start", "group_end",
                                     "group_shortest", "length", "slack", "room"])
TurnTable.__doc__ = """The turn-aware cost-to-go of :func:`.turn_bound_kernel.turn_lookup`: the
labels of the backward search over legs, grouped by first leg (``group_next``: its end point)
and the groups of a point (``point_start``) in increasing shortest label; ``use`` False: none."""


def no_turn_table(n: int) -> TurnTable:
    """The table of a search without turn floors (straight model, or the paper's approximation)."""
    empty = np.zeros(0, np.int64)
    nothing = np.zeros(0)
    return TurnTable(False, np.zeros(n + 1, np.int64), empty, empty, empty, nothing, nothing, nothing, nothing)


def branch_and_bound(field: _core.Field, bound: Bound, turns: TurnTable, robust: bool, max_corrections: int,
                     upper_bound: float, max_nodes: int):
    """Best-first branch and bound over elementary partial routes in the field's flight model.

    Returns
    -------
    route : int64 array of point indices of the best route found (empty if none)
    best_length : float
    lower_bound : float
        Smallest key left when the search stopped (``>= best_length`` when proven).
    expanded, created, status
    """
    route, best, lower, expanded, created, status = _core.branch_and_bound(
        field, bound.pointer, bound.length, bound.slack, bound.count, bool(bound.use_count),
        float(bound.slack_tolerance), bool(turns.use), turns.point_start, turns.group_next, turns.group_start,
        turns.group_end, turns.group_shortest, turns.length, turns.slack, turns.room, bool(robust),
        int(max_corrections), float(upper_bound), int(max_nodes))
    return route, float(best), float(lower), int(expanded), int(created), int(status)

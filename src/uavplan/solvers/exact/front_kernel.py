"""Kernel of the exact (success probability, length) front, straight legs and turn-aware, in
the compiled core (``src/core/front.cpp``).

Labels are partial routes with the distribution of their error states (states ``(v, h)`` with
masses; the mass lost to failed checks is gone, so the total is the probability that every
check so far passed). They are expanded best-first by length plus the straight cost-to-go of
their most permissive state (consistent, so labels reach B in increasing length); a label
reaching B with a probability above every earlier one is a front point.

Phases of :func:`front_search` for every label it pops: *arrival at B* (a new front point),
*probability cut* (a label no more probable than the best at B cannot reach the front:
probability only falls as a route grows), *settling* (a permanent label at the point that is
no longer and gives every down-set of error states at least as much mass dominates it) and
*extension* (each leg propagates the distribution; cycles through the label's own path are
noted for the caller to make elementary).

With a turning radius the settling is unsound (a label's suffix is flown differently from
another heading), so the turn-aware search (:func:`turn_aware_front`) skips it and is a
best-first branch and bound over elementary partial routes instead, as the turn-aware length
proof is: a label carries its arrival heading, each leg is flown turn-aware, revisits are
skipped, the straight cost-to-go stays a lower bound, and the search ends once a route at B
has probability 1. Both are one loop, so every step they share is written once.
"""

from __future__ import annotations

import numpy as np

from ... import _core

__all__ = ["FRONT_LABEL", "front_search", "reliability_front", "turn_aware_front"]

#: A front label: point, parent label, length, probability so far, its states in the pool
#: (``start``, ``count``), visited critical points, depth, the next permanent label at its point
#: (straight legs), its arrival heading (turn-aware).
FRONT_LABEL = np.dtype([
    ("node", np.int64), ("parent", np.int64), ("length", np.float64), ("probability", np.float64),
    ("start", np.int64), ("count", np.int64), ("mask", np.int64), ("depth", np.int64),
    ("next_permanent", np.int64), ("hx", np.float64), ("hy", np.float64), ("hz", np.float64),
])


def front_search(field: _core.Field, bound, critical_bit, use_masks: bool, max_labels: int, cycle_abort: int,
                 turn_aware: bool):
    """The front search of both flight models (see the module docstring); ``turn_aware``
    flies legs with the field's radius, skips the settling and revisits, and stops at a route
    of probability 1. ``bound`` is a :class:`~.branch_kernel.Bound`."""
    raw, front, created, expanded, status, cycle_points = _core.front_search(
        field, bound.pointer, bound.length, bound.slack, bound.count, bool(bound.use_count),
        float(bound.slack_tolerance), np.ascontiguousarray(critical_bit, dtype=np.int64), bool(use_masks),
        int(max_labels), int(cycle_abort), bool(turn_aware))
    return raw.view(FRONT_LABEL), front, int(created), int(expanded), int(status), cycle_points


def reliability_front(field: _core.Field, bound, critical_bit, use_masks: bool, max_labels: int, cycle_abort: int):
    """Every (success probability, length) pair of the front, straight legs.

    Points may repeat (a relaxation), but a label with more corrections than the field has
    points is cut, so the search ends. A cycle through reliable points keeps the probability
    and need not be dominated, so cycles can make it long: a label returning to a point of
    its own path marks the point in ``cycle_points``, and once ``cycle_abort`` labels exist
    with cycles seen the run stops (``STATUS_CYCLES``) for the caller to make them elementary.

    Returns
    -------
    labels : FRONT_LABEL records of the created labels
    front : int64 labels at B, in increasing length and probability
    created, expanded, status, cycle_points
    """
    return front_search(field, bound, critical_bit, use_masks, max_labels, cycle_abort, False)


def turn_aware_front(field: _core.Field, bound, max_labels: int):
    """Every (success probability, length) pair of the front, legs flown turn-aware, over
    elementary partial routes (``bound`` the straight cost-to-go). Returns what
    :func:`reliability_front` returns but ``cycle_points``."""
    labels, front, created, expanded, status, _ = front_search(field, bound, np.full(field.n, -1, np.int64), False,
                                                               max_labels, np.iinfo(np.int64).max, True)
    return labels, front, created, expanded, status

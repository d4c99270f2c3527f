"""Kernel of the backward label setting (in the compiled core, ``src/core/bound.cpp``): the
straight-model cost-to-go of every point, the bound of the turn-aware proof and of the
reliability front.

A label at point p is ``(L, S, k)``: after the correction at p, if the error p did not correct
is at most S, a suffix of L metres with k corrections reaches B feasibly. The arrival set of
every suffix is a rectangle, so one slack per label is exact: a V point m with suffix slack S
accepts arrival errors ``v <= alpha1, h <= min(alpha2, S)``; a predecessor V point at distance
d then needs ``d delta <= alpha1`` and leaves slack ``min(alpha2, S) - d delta``.

Phases of :func:`backward_search` for every label it pops: *settling* (a permanent label at
the point with at least this slack, and with corrections at most these, dominates it),
*arrival caps* (what the point accepts on arrival, given the label's slack) and *extension*
(every leg into the point from a predecessor that can meet the caps).
"""

from __future__ import annotations

import numpy as np

from ... import _core

__all__ = ["BOUND_LABEL", "backward_search", "bound_lookup"]

#: A label of the backward search: point, suffix length, slack, corrections (the core's
#: ``BoundLabel``, field for field).
BOUND_LABEL = np.dtype([("node", np.int64), ("length", np.float64), ("slack", np.float64),
                        ("corrections", np.int64)])


def backward_search(field: _core.Field, track_count: bool, upper_bound: float, max_labels: int,
                    slack_tolerance: float):
    """Label setting from B backwards over straight legs, relaxed (points may repeat).

    Labels are popped by L, so dominance is "a permanent label with slack at least S" (with
    corrections: also at most k). Suffixes whose length plus the chord from A reaches
    ``upper_bound`` are cut; a label with more corrections than the field has points is a
    relaxation cycle and is cut too, which keeps the search finite.

    Returns
    -------
    labels : BOUND_LABEL records of the permanent labels, in pop order
    created, status
    """
    raw, created, status = _core.backward_search(field, bool(track_count), float(upper_bound), int(max_labels),
                                                 float(slack_tolerance))
    return raw.view(BOUND_LABEL), int(created), int(status)


def bound_lookup(bound_ptr, bound_l, bound_s, bound_k, point, residual, corrections_left, use_count,
                 slack_tolerance) -> float:
    """Shortest straight suffix from ``point`` whose slack admits ``residual`` (and uses at most
    ``corrections_left`` corrections); ``inf`` if none. Labels of a point are sorted by length;
    without corrections their slacks increase too, so a binary search finds the answer."""
    return _core.bound_lookup(bound_ptr, bound_l, bound_s, bound_k, int(point), float(residual), int(corrections_left),
                              bool(use_count), float(slack_tolerance))

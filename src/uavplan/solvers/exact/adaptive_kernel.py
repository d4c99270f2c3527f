"""Kernel of the adaptive policy's backward search, in the compiled core
(``src/core/adaptive.cpp``).

The one implementation of one relaxation's search (:class:`uavplan.solvers.exact.adaptive.Relaxation`
reads its labels). The test suite keeps a Python oracle of it (``tests/adaptive_oracle.py``)
and checks on random fields that both give the same labels, created in the same order, the
same heap order (weighted length, then label number) and the same kept lists in the same
order.

Phases, in the order :func:`policy_search` runs them in every stage:

1. *pop*: the cheapest label or stage source (a pair, or the end at B in stage 0); one built
   from a label that has since been dropped as dominated is skipped;
2. *settling*: a label dominated by a kept label at its point is dropped; otherwise it is kept
   and the kept labels it dominates are dropped;
3. *extension*: a kept label at a reliable point is corrected there and extended to every
   predecessor whose box still holds a state some flight can leave it with; one at an
   unreliable point waits for the stage's end;
4. *pairing*: at every unreliable point that kept a new label, every kept label is paired
   with every other (a new one in at least one role), and with giving up where that is
   allowed; the pairs are the next stage's sources.

Remembered points (the relaxation's memory) are numbered compactly, so a mask is one int64:
``bit_of[q]`` is q's bit, -1 for a point nobody remembers.
"""

from __future__ import annotations

import numpy as np

from ... import _core

__all__ = ["ADAPTIVE_LABEL", "ARRIVAL_END", "ARRIVAL_ONE", "ARRIVAL_PAIR", "arrival_floors",
           "policy_search", "subtree_points"]

#: What the label's subtree does at its next point: ends at B, flies on with one child label,
#: or (unreliable) pairs a success child with a failure child.
ARRIVAL_END, ARRIVAL_ONE, ARRIVAL_PAIR = 0, 1, 2

#: A label at ``node``: probability, E[length; arrive], the box of entering errors, the
#: remembered points its subtree visits after ``node`` (compact bits), and its arrival
#: (``kind`` at ``point`` with children ``first`` and ``second``, -1 where none).
ADAPTIVE_LABEL = np.dtype([
    ("probability", np.float64), ("weighted", np.float64), ("sv", np.float64), ("sh", np.float64),
    ("mask", np.int64), ("node", np.int64), ("kind", np.int64), ("point", np.int64),
    ("first", np.int64), ("second", np.int64),
])


def arrival_floors(f: _core.Field) -> tuple[np.ndarray, np.ndarray]:
    """The least vertical and the least horizontal error with which any flight from A can
    arrive at each point (inf where none can), each found alone over the legs.

    A failed correction leaves an error at least as large as a successful one, so no branch of
    any policy arrives with less; and checking one error at a time only lets more flights
    through, so these are floors. A label whose box lies below its point's floor is useless.

    Label correcting, not Dijkstra: a point that resets the error passes on 0 whatever it was
    reached with, so a cheap arrival can be found after a dear one was passed on; a point is
    passed on again whenever its arrival error falls (one that resets, once).
    """
    return _core.arrival_floors(f)


def policy_search(f: _core.Field, theta, memory, bit_of, cap_v, cap_h, floor_v, floor_h, give_up, max_labels,
                  max_stages):
    """The backward search of one relaxation of the compiled field ``f`` (``give_up``: a failure may
    end the subtree).
    ``cap_*`` and ``floor_*`` bound the errors a label's box is measured on, per point: above,
    what the point can leave; below, what any flight can leave it with.

    Returns ``(status, labels, count, kept_at_a, kept)``: ``labels[:count]`` every label created
    (ADAPTIVE_LABEL records), ``kept_at_a`` the labels kept at A in their kept order, ``kept``
    1 for every label kept at the end (empty where the limit stopped the search).
    """
    status, raw, count, kept_at_a, kept = _core.policy_search(
        f, float(theta), np.ascontiguousarray(memory, dtype=np.int64), np.ascontiguousarray(bit_of, dtype=np.int64),
        np.ascontiguousarray(cap_v, dtype=np.float64), np.ascontiguousarray(cap_h, dtype=np.float64),
        np.ascontiguousarray(floor_v, dtype=np.float64), np.ascontiguousarray(floor_h, dtype=np.float64),
        bool(give_up), int(max_labels), int(max_stages))
    return int(status), raw.view(ADAPTIVE_LABEL), int(count), kept_at_a, kept


def subtree_points(kind, point, first, second, n):
    """Per label: the points its subtree flies to (bits by row, ``ceil(n / 64)`` words), and
    whether no branch of it repeats a point (``plain``).

    One pass in label order: a label is built from labels made before it, so its children are
    summarised when it is reached (a label whose child comes later is marked not plain, which
    only keeps it out of the repair that reads these arrays)."""
    column = lambda values: np.ascontiguousarray(values, dtype=np.int64)  # noqa: E731
    return _core.subtree_points(column(kind), column(point), column(first), column(second), int(n))

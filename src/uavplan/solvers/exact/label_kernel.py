"""The forward label setting's kernel: A*-ordered labels over (length, vertical error,
horizontal error[, corrections][, visited critical points]), in the compiled core
(``src/core/labels.cpp``).

Phases, in the order the kernel runs them for every label it pops:

1. *arrival at B*: a label at B ends the search (length objective) or extends the
   (corrections, length) front;
2. *settling*: a label dominated by a permanent label at its point is dropped, otherwise it
   becomes permanent (a staircase insert, or an append to the scanned list);
3. *extension*: every candidate leg out of the point gives a child label, kept when its
   arrival check passes, its bound can still beat the best route at B, and no permanent
   label at its point dominates it.

Labels are popped in nondecreasing ``length + |p - B|`` (a consistent bound), so every
permanent label at a point is no longer than any later one there and dominance reduces to
the errors (and corrections): a staircase query in O(log k), or a scan when corrections or
elementarity masks are resources. Without ``track_count`` the first label popped at B is the
shortest route; with it, labels popped at B with fewer corrections than every earlier one
form the (corrections, length) Pareto front, in increasing length. With a turn radius labels
carry their heading and legs are flown turn-aware; dominance then ignores the heading, so the
result is a good route, not a proof (see :mod:`.branch_kernel`).
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from ... import _core

__all__ = ["LABEL", "LabelOptions", "forward_search"]

#: A label of the forward label setting (and of the branch and bound's partial routes): the
#: point, the label it extends, its length, both errors after the point's correction, its
#: corrections, the critical points it visited (a bit mask), its arrival heading. The
#: compiled core's ``Label`` has this layout, field for field.
LABEL = np.dtype([
    ("node", np.int64), ("parent", np.int64), ("length", np.float64), ("vertical", np.float64),
    ("horizontal", np.float64), ("corrections", np.int64), ("mask", np.int64),
    ("hx", np.float64), ("hy", np.float64), ("hz", np.float64),
])
assert LABEL.itemsize == _core.LABEL_BYTES, "the compiled core's label layout differs from LABEL"

LabelOptions = namedtuple("LabelOptions", ["track_count", "robust", "use_masks", "critical_bit", "upper_bound",
                                           "max_labels"])
LabelOptions.__doc__ = """Settings of one forward label setting.

``track_count``: corrections are a resource (the Pareto front); ``robust``: every unreliable
correction fails; ``use_masks``: labels record the critical points of ``critical_bit`` (point ->
bit, -1 for none) and may not revisit them; ``upper_bound``: labels whose bound reaches it are
cut; ``max_labels``: the search stops (``STATUS_LIMIT``) when it has created this many."""


def forward_search(field: _core.Field, options: LabelOptions):
    """Run the label setting on a compiled field (:func:`uavplan.solvers.field.compiled_field`).

    Returns
    -------
    labels : LABEL records of the created labels
    front : int64 array of labels at B (one for the length objective)
    created, expanded, status
    """
    raw, front, created, expanded, status = _core.forward_search(
        field, bool(options.track_count), bool(options.robust), bool(options.use_masks),
        np.ascontiguousarray(options.critical_bit, dtype=np.int64), float(options.upper_bound),
        int(options.max_labels))
    return raw.view(LABEL), front, int(created), int(expanded), int(status)

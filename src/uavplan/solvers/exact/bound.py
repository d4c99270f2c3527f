"""The straight-model cost-to-go of every point: a lower bound on every continuation, in both
flight models (see :mod:`.bound_kernel`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...config import ExactConfig
from ...instance import Instance
from ..field import compiled_field
from ..status import STATUS_DONE
from .bound_kernel import bound_lookup, backward_search
from .branch_kernel import Bound

__all__ = ["StraightBound", "straight_bound", "SLACK_TOLERANCE"]

#: Error units by which the bound's checks are lenient, so rounding keeps it below true costs.
SLACK_TOLERANCE = 1e-9


@dataclass(frozen=True)
class StraightBound:
    """The straight-model cost-to-go of every point, from :func:`straight_bound`.

    For point p and the error r that p's correction did not zero, :meth:`lookup` gives the
    shortest straight, relaxed suffix from p to B that admits r: a lower bound on every
    continuation from p in both flight models.
    """

    pointer: np.ndarray
    length: np.ndarray
    slack: np.ndarray
    count: np.ndarray
    with_count: bool
    labels: int

    def table(self, use_count: bool | None = None) -> Bound:
        """The bundle the kernels read (``use_count`` None: whether corrections were tracked)."""
        count = self.with_count if use_count is None else bool(use_count)
        return Bound(self.pointer, self.length, self.slack, self.count, count, SLACK_TOLERANCE)

    def lookup(self, point: int, residual: float = 0.0, corrections_left: int | None = None) -> float:
        left = np.iinfo(np.int32).max if corrections_left is None else int(corrections_left)
        return float(bound_lookup(self.pointer, self.length, self.slack, self.count, int(point), float(residual), left,
                                  self.with_count, SLACK_TOLERANCE))


def straight_bound(instance: Instance, with_count: bool = False, upper_bound: float = math.inf,
                   config: ExactConfig | None = None) -> StraightBound:
    """Backward label setting from B over straight legs: the cost-to-go bound of every point.

    Points whose every route through them is at least ``upper_bound`` long get no labels.

    Raises
    ------
    MemoryError
        The search needs more than ``config.max_labels`` labels.
    """
    config = config or ExactConfig()
    labels, created, status = backward_search(compiled_field(instance, config.legs), bool(with_count),
                                              float(upper_bound), int(config.max_labels), SLACK_TOLERANCE)
    if status != STATUS_DONE:
        raise MemoryError(f"the straight bound needs more than {config.max_labels} labels")
    node, length, slack, count = labels["node"], labels["length"], labels["slack"], labels["corrections"]
    order = np.lexsort((length, node))
    node, length, slack, count = node[order], length[order], slack[order], count[order]
    pointer = np.zeros(instance.n + 1, dtype=np.int64)
    np.cumsum(np.bincount(node, minlength=instance.n), out=pointer[1:])
    return StraightBound(pointer, np.ascontiguousarray(length), np.ascontiguousarray(slack),
                         np.ascontiguousarray(count, dtype=np.int64), bool(with_count), int(created))

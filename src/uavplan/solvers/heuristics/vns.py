"""The variable neighbourhood search (the paper's Algorithm 2), one kernel for every objective.

:func:`vns_improve` tries the neighbourhoods in order (``shapes``, from
:mod:`.neighbourhoods`), takes the first improving move and restarts at the first
neighbourhood after every improvement, until no neighbourhood improves. Its phases:

1. *prefix walk* (in :func:`vns_improve`): positions from A to B, carrying the error-state
   distribution after the point before the position;
2. *block search* (:func:`_best_block`): the best block for the removed points, by a
   depth-first branch and bound over points that keep the projection order, cut when a
   lower bound (chords to the successor and along the fixed tail, plus the probability
   already lost times the penalty) reaches the current value;
3. *completion* (in :func:`_best_block`): the block flown into its successor and the fixed
   tail evaluated, giving the candidate's fitness.

Values are the objective's fitness ``length + (1 - P) * penalty`` (:mod:`.encoding`), so the
length objective (every correction succeeding: P is 1 or 0) and the reliability objective
(the distribution of outcomes) run the same code.

:func:`vns_sample` reads Algorithm 2 literally (``vns_moves="sampled"``): ``Sd' <- N_k(Sd)``
is one random feasible neighbour of ``N_k``, accepted if better (then back to ``N_1``), else
the next neighbourhood. Its phases: *draw a position*, *draw a block* (each point uniformly
among the usable legs of the one before, keeping the projection order), *evaluate*; draws
that give an infeasible route are repeated, up to ``attempts``.

Both kernels are the compiled core's (``src/core/vns.cpp``).
"""

from __future__ import annotations

import numpy as np

from ... import _core
from .draws import drawing_from

__all__ = ["vns_improve", "vns_sample"]


def vns_improve(field, mode: int, penalty: float, route: np.ndarray,
                shapes: np.ndarray) -> tuple[np.ndarray, float, int]:
    """Algorithm 2 on ``route`` (point rows, A to B): try each neighbourhood of ``shapes``
    (rows ``(removed, inserted)``, inserted at most 4) in order, take its first improving
    move, restart at the first after every improvement.

    Returns ``(route, value, evaluations)``; the value (the fitness) is never worse than the
    input's. A route no correction outcome makes feasible (P = 0) is returned as it is.

    Examples
    --------
    >>> import numpy as np
    >>> from uavplan import load_instance
    >>> from uavplan.solvers.field import compiled_field
    >>> from uavplan.solvers.heuristics.neighbourhoods import PAPER, shapes
    >>> instance = load_instance("gmcm2019-1")
    >>> field = compiled_field(instance)
    >>> straight = np.array([instance.a_index, instance.b_index])
    >>> route, value, evaluations = vns_improve(field, 0, 1e6, straight, shapes(PAPER))
    >>> route.tolist() == straight.tolist(), evaluations
    (True, 1)
    """
    return _core.vns_improve(field, mode, penalty, np.ascontiguousarray(route, dtype=np.int64), shapes)


def vns_sample(field, mode: int, penalty: float, route: np.ndarray, shapes: np.ndarray, rng: np.random.Generator,
               attempts: int) -> tuple[np.ndarray, float, int]:
    """Algorithm 2 with sampled neighbours: in each neighbourhood of ``shapes`` one random
    feasible neighbour is drawn (up to ``attempts`` draws); a better one is taken and the
    search restarts at the first neighbourhood, else it moves to the next.

    Returns ``(route, value, evaluations)``; the value is never worse than the input's.
    """
    with drawing_from(rng) as bit_generator:
        return _core.vns_sample(field, mode, penalty, np.ascontiguousarray(route, dtype=np.int64), shapes, bit_generator,
                                int(attempts))

"""Kernel of the elementary policy's best-first search over its decision tree (AO*), in the
compiled core (``src/core/adaptive.cpp``).

:func:`tree_search` closes what a relaxation of the backward search (``adaptive.py``) leaves
open: the relaxation's labels bound, from below, what an elementary policy can still fly from
any state, and the tree search expands the states where that bound is not yet met by an
elementary subtree.

A *state* is a node of the decision tree: a point q just corrected (or A), the errors it is
left with, and the points its branch has flown through (walked up the parent chain, never
stored). Its *bound* is the least W of the relaxation's labels at q whose box holds the errors
and whose mask avoids the branch's remembered points: an elementary continuation is a subtree
of the relaxation, so a label that dominates it is among these. The state is *solved* when one
of the least such labels repeats no point and visits none of the branch: that label is an
optimal elementary continuation, and its W the state's exact value.

Phases, in the order :func:`tree_search` runs them in every round:

1. *tips*: the unsolved unexpanded states of the best partial policy (from A, the best next
   point of every expanded state, both outcomes of an unreliable one);
2. *expansion*: every tip gets one action per leg to a point its branch has not flown through
   (and to B) whose arrival check passes, with a state per outcome, each bounded as above;
3. *backup*: the tips and their ancestors, deepest first, take the least action value (leg
   plus the outcome-weighted bounds of its states), never below their own bound; a state is
   solved when its best action's states are.

The search ends when A's state is solved: its best partial policy is then a whole elementary
policy whose expected length is A's bound, which lies below every other policy's.
"""

from __future__ import annotations

import numpy as np

from ... import _core

__all__ = ["POLICY_ACTION", "POLICY_STATE", "tree_search"]

#: A state of the decision tree: the point just corrected and the errors it leaves, its bound
#: and whether that bound is its exact value, the heading it arrived with (with a turning
#: radius; ``headed`` 0: none, A without an initial heading), its parent state and depth, its
#: actions (once expanded: ``first_action`` to ``first_action + action_count``, ``best`` the
#: least, -1 where none) and, where solved by a label, that label.
POLICY_STATE = np.dtype([
    ("v", np.float64), ("h", np.float64), ("bound", np.float64), ("hx", np.float64), ("hy", np.float64),
    ("hz", np.float64), ("point", np.int32), ("parent", np.int32),
    ("depth", np.int32), ("first_action", np.int32), ("action_count", np.int32), ("best", np.int32),
    ("label", np.int32), ("solved", np.uint8), ("expanded", np.uint8), ("headed", np.uint8),
])

#: An action of a state: fly ``length`` to ``point``; ``success`` (weight p at an unreliable
#: point, 1 at a reliable one) and ``failure`` are the states after it, -1 where none (B).
POLICY_ACTION = np.dtype([("length", np.float64), ("point", np.int32), ("success", np.int32), ("failure", np.int32)])


def tree_search(f: _core.Field, starts, weighted, box_v, box_h, masks, plain, points, memory_indptr, memory_point,
                memory_bit, max_states, turning: bool = False):
    """The best-first search from A over elementary policy states of the field ``f`` (see the
    module Notes).

    ``starts`` cuts the relaxation's probability-1 labels by point, each point's in increasing
    W, with their columns (``masks`` in the relaxation's compact bits, ``plain`` and ``points``
    from :func:`.adaptive_kernel.subtree_points`); ``memory_*`` lists, per point, the points it
    remembers and their compact bits. Returns ``(status, states, count, actions)``: state 0 is
    A's, solved unless more than ``max_states`` states were needed (``STATUS_LIMIT``).

    ``turning``: the field has a turning radius; each state keeps the heading it arrived with,
    every leg is flown from it in the field's flight model, and the labels (a relaxation of the
    field without the radius) bound the states without solving any: only B ends a branch.
    A turn-aware leg is no shorter than the straight one, and longer legs leave larger errors,
    so every turn-aware subtree is a straight one no shorter: the bounds hold.
    """
    status, states, count, actions = _core.tree_search(
        f, starts, weighted, box_v, box_h, masks, np.ascontiguousarray(plain, dtype=np.bool_),
        np.ascontiguousarray(points, dtype=np.uint64), memory_indptr, memory_point, memory_bit, int(max_states),
        bool(turning))
    return int(status), states.view(POLICY_STATE), int(count), actions.view(POLICY_ACTION)

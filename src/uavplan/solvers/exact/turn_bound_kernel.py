"""Kernels (in the compiled core, ``src/core/turn_bound.cpp``) of the turn-aware cost-to-go:
floors on what every turn costs, a forward straight prefix bound, and a backward label
setting over legs that adds the floors to the straight cost-to-go.

Why a turn floor needs more than one point. A leg flown with heading u toward a chord of
length L at angle w costs ``excess(L, w)`` metres more than the chord (PROBLEM.md; it grows
with w). The heading on arrival at m after a leg p -> m is the chord's direction turned on by
``beta = asin(R (1 - cos t) / |pm|)``, t the arc angle at p, away from the heading at p. So:

- *cone floor* of the turn at m toward s, knowing only p: ``beta <= asin(2R / |pm|)``, hence
  ``w >= angle(pm, ms) - asin(2R / |pm|)``;
- *four-point floor*, knowing o -> p -> m -> s: the heading at p lies within
  ``asin(2R / |op|)`` of the chord o -> p, which bounds the arc angle at p (so beta from both
  sides) and the side beta turns to. On a zigzag, beta adds to the next turn. On a
  24-degree turn after a 10 km leg, beta is about 0.1 degree, where the cone floor allows 2.3.

Legs shorter than 2R are impossible for w in ``(asin(L/2R), pi - asin(L/2R))``, so their
floor jumps to the far side of that gap (a U-turn loop).

Phases of :func:`turn_search` for every label it pops (a label is a suffix that starts at
point p with its first leg to m, whose leg after that goes to s): *dominance* (an earlier
label of the same leg p -> m with at least this slack and room, no longer, or shorter by at
least the most its pending floor can add), *settling*, and *extension* to every predecessor
o: the chord o -> p, the cone floor of the turn at p, the four-point floor of the turn at m
(it now knows o), the cone floor's error growth checked against the caps, and the cut by the
straight prefix bound of :func:`prefix_search`.
"""

from __future__ import annotations

import numpy as np

from ... import _core

__all__ = ["TURN_LABEL", "PREFIX_LABEL", "excess_of_turn", "excess_floor", "cone_floor", "four_point_floor",
           "prefix_search", "turn_search", "turn_lookup"]

#: A label of the backward search over legs: the suffix starts at ``node``, flies to ``next``,
#: then to ``after``; ``slack``/``room`` are what the uncorrected/corrected error at ``node``
#: may be; ``pending`` caps what the four-point floor may still add to the turn at ``next``.
TURN_LABEL = np.dtype([("node", np.int64), ("next", np.int64), ("after", np.int64), ("leg", np.int64),
                       ("length", np.float64), ("slack", np.float64), ("room", np.float64),
                       ("pending", np.float64)])

#: A label of the forward straight prefix search: shortest prefix to ``node`` leaving ``residual``.
PREFIX_LABEL = np.dtype([("node", np.int64), ("length", np.float64), ("residual", np.float64)])


def excess_of_turn(chord: float, angle: float, radius: float) -> float:
    """Metres a leg of ``chord`` flies beyond the chord when its heading is ``angle`` off it
    (exact model; at the edge of the impossible zone, its limit)."""
    return _core.excess_of_turn(float(chord), float(angle), float(radius))


def excess_floor(chord: float, angle: float, radius: float) -> float:
    """A floor on the excess of a leg of ``chord`` whose heading is at least ``angle`` off it."""
    return _core.excess_floor(float(chord), float(angle), float(radius))


def cone_floor(coords: np.ndarray, p: int, m: int, s: int, radius: float) -> tuple[float, float]:
    """Floor of the excess of leg m -> s arriving at m from p, whatever the heading at p, and
    a cap on what :func:`four_point_floor` can exceed it by: ``(floor, pending)``."""
    return _core.cone_floor(np.ascontiguousarray(coords, dtype=np.float64), int(p), int(m), int(s), float(radius))


def four_point_floor(coords: np.ndarray, o: int, p: int, m: int, s: int, radius: float) -> float:
    """Floor of the excess of leg m -> s after the legs o -> p -> m, whatever the heading at o.

    Notes
    -----
    1. The heading at p lies within ``eps = asin(2R/|op|)`` of the chord o -> p, so the angle
       w_p of the leg p -> m is ``theta_p +- eps`` and its arc angle t_p lies in
       ``[w_p low, w_p high + asin(2R/|pm|)]``; the deviation beta at m lies between the
       deviations of those arcs.
    2. beta turns the heading away from the heading at p, across the chord p -> m: along
       ``n``, the part of ``-u_p`` square to that chord. With u_p only known to ``eps``,
       ``n`` is known to ``gamma = asin(2 sin(eps/2) / |n_est|)``.
    3. The heading at m is ``cos(beta) c + sin(beta) n``; with the next chord at theta from c
       and ``kappa = n . e`` (e: the next chord's part square to c), ``cos w = cos(beta)
       cos(theta) + sin(beta) sin(theta) kappa``. The floor takes the largest kappa the
       uncertainty allows and the worst beta in its range: endpoints or the stationary point.
    """
    return _core.four_point_floor(np.ascontiguousarray(coords, dtype=np.float64), int(o), int(p), int(m), int(s),
                                  float(radius))


def prefix_search(field: _core.Field, bound, upper_bound: float, tolerance: float):
    """Forward label setting over straight legs: for every point, the shortest prefix from A
    for each residual error, keeping only prefixes that the straight cost-to-go ``bound``
    (a :class:`~.branch_kernel.Bound`) does not cut at ``upper_bound``.

    Returns the permanent :data:`PREFIX_LABEL` records and the labels created.
    """
    raw, created = _core.prefix_search(field, bound.pointer, bound.length, bound.slack, bound.count,
                                       bool(bound.use_count), float(bound.slack_tolerance), float(upper_bound),
                                       float(tolerance))
    return raw.view(PREFIX_LABEL), int(created)


def turn_search(field: _core.Field, prefix_pointer, prefix_lengths, prefix_residuals, upper_bound: float,
                max_labels: int, tolerance: float):
    """Backward label setting from B over legs, with turn floors (see the module's phases).

    Returns the permanent :data:`TURN_LABEL` records, the labels created and the status.
    """
    raw, created, status = _core.turn_search(field, prefix_pointer, prefix_lengths, prefix_residuals,
                                             float(upper_bound), int(max_labels), float(tolerance))
    return raw.view(TURN_LABEL), int(created), int(status)


def turn_lookup(table, coords, delta, radius, approximate, q, hx, hy, hz, use_heading, residual, tolerance) -> float:
    """Cost-to-go from ``q`` with arrival heading ``h`` and uncorrected error ``residual``:
    over the legs q -> s of the table, the first leg's exact excess (it knows the heading)
    plus the shortest suffix label that admits the errors that leg leaves; ``inf`` if none.

    ``table`` is a :class:`~.branch_kernel.TurnTable`; legs are grouped per point in
    increasing shortest label, so the scan stops when no group can do better.
    """
    return _core.turn_lookup(
        np.ascontiguousarray(coords, dtype=np.float64), float(delta), float(radius), bool(approximate), int(q),
        float(hx), float(hy), float(hz), bool(use_heading), float(residual), float(tolerance), bool(table.use),
        table.point_start, table.group_next, table.group_start, table.group_end, table.group_shortest, table.length,
        table.slack, table.room)

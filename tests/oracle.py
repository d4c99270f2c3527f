"""Test oracles: small random fields and brute-force enumeration of every elementary route.

The enumeration shares only the leg geometry (``flight.turn_leg``, itself tested against a
root finder) with the solvers; the checks and the error bookkeeping are written out again.
With flight-path limits the legs come from the second implementation in
``oracles/limits.py`` instead, which shares nothing with the core.
"""

from __future__ import annotations

import math

import numpy as np

from oracles.limits import limited_leg, straight_limited
from uavplan.flight import turn_leg
from uavplan.instance import KIND_A, KIND_B, KIND_H, KIND_V, Instance, Limits

SMALL_LIMITS = Limits(25, 15, 20, 25, 30, 0.001)


def small_instance(seed: int, corrections: int = 7, length: float = 45_000.0, width: float = 20_000.0,
                   height: float = 4_000.0, radius: float = 0.0, unreliable_share: float = 0.4,
                   limits: Limits = SMALL_LIMITS, max_climb: float | None = None,
                   max_descent: float | None = None) -> Instance:
    """A field of a few correction points between A and B ``length`` metres apart."""
    rng = np.random.default_rng(seed)
    points = rng.uniform(0, 1, size=(corrections, 3)) * np.array([length, width, height])
    coordinates = np.vstack([[0.0, width / 2, height / 2], points, [length, width / 2, height / 2]])
    kinds = np.concatenate([[KIND_A], rng.choice([KIND_V, KIND_H], size=corrections), [KIND_B]])
    flags = np.concatenate([[False], rng.uniform(size=corrections) < unreliable_share, [False]])
    return Instance(coordinates, kinds, flags, np.arange(corrections + 2), limits, name=f"small-{seed}",
                    turn_radius=radius, max_climb=max_climb, max_descent=max_descent)


def _passes(kind, vertical, horizontal, limits):
    if kind == KIND_V:
        return vertical <= limits.alpha1 and horizontal <= limits.alpha2
    if kind == KIND_H:
        return vertical <= limits.beta1 and horizontal <= limits.beta2
    return vertical < limits.theta and horizontal < limits.theta


def all_routes(instance: Instance, robust: bool = False):
    """Every feasible elementary route: list of (length, corrections, route ids).

    Depth-first over sequences of distinct points; a prefix whose check fails is cut (checks
    only look at the prefix). ``robust`` lets every unreliable correction fail.
    """
    limits = instance.limits
    a, b = instance.a_index, instance.b_index
    middle = [k for k in range(instance.n) if k not in (a, b)]
    found = []

    def extend(path, heading, length, vertical, horizontal):
        p = path[-1]
        for q in middle + [b]:
            if q in path:
                continue
            leg, new_heading = _leg(instance, heading, p, q)
            if not math.isfinite(leg):
                continue
            v = vertical + (leg + instance.tracking_margin) * limits.delta  # a margin: each leg flown longer
            h = horizontal + (leg + instance.tracking_margin) * limits.delta
            kind = instance.kinds[q]
            if not _passes(kind, v, h, limits):
                continue
            if q == b:
                route = [int(instance.ids[k]) for k in path + [q]]
                found.append((length + leg, len(path) - 1, route))
                continue
            fails = robust and instance.unreliable[q]
            if kind == KIND_V:
                v = min(v, instance.fail_residual) if fails else 0.0
            else:
                h = min(h, instance.fail_residual) if fails else 0.0
            extend(path + [q], new_heading, length + leg, v, h)

    extend([a], _start_heading(instance), 0.0, 0.0, 0.0)
    return found


def _start_heading(instance: Instance):
    """The heading leaving A: the initial heading (horizontal with limits), or None (free)."""
    heading = instance.initial_heading
    limited = instance.max_climb is not None or instance.max_descent is not None
    return heading[:2] if limited and heading is not None else heading


def _leg(instance: Instance, heading, p: int, q: int):
    """``(length, heading on arrival)`` of the leg between rows p and q leaving with ``heading``
    (None: free, and the straight model keeps None): with limits from ``oracles/limits.py``,
    else the core's turn leg (itself tested against a root finder)."""
    coordinates, radius = instance.coordinates, instance.turn_radius
    pp, qq = coordinates[p], coordinates[q]
    if instance.max_climb is not None or instance.max_descent is not None:
        leg, arrival = limited_leg(heading, pp, qq, radius, instance.max_climb, instance.max_descent)
        hx, hy, hz = (*arrival, 0.0) if arrival is not None else (0.0, 0.0, 0.0)
        return leg, ((hx, hy) if radius > 0 else None)
    if heading is None or radius <= 0:
        leg, _, hx, hy, hz, *_ = turn_leg(0, 0, 0, *pp, *qq, 0.0, False)
    else:
        leg, _, hx, hy, hz, *_ = turn_leg(*heading, *pp, *qq, radius, instance.approximate_turns)
    return leg, ((hx, hy, hz) if radius > 0 else None)


def pareto_front(routes):
    """Non-dominated (corrections, length) pairs, in increasing length."""
    front = []
    for length, corrections, _ in sorted(routes, key=lambda r: (r[0], r[1])):
        if not front or corrections < front[-1][0]:
            front.append((corrections, length))
    return front


def decimal_length(instance: Instance, route):
    """Straight length (a Decimal) of a route in 50-digit arithmetic (an oracle for rounding)."""
    from decimal import Decimal, localcontext

    with localcontext() as context:
        context.prec = 50
        points = [instance.coordinates[instance.index_of(point)] for point in route]
        total = Decimal(0)
        for p, q in zip(points, points[1:]):
            total += sum((Decimal(float(a)) - Decimal(float(b))) ** 2 for a, b in zip(p, q)).sqrt()
        return total


def success_probability_by_enumeration(instance: Instance, route) -> float:
    """The success probability by enumerating all 2^k outcomes (k unreliable points on the
    route); exponential by design, independent of the merging in uavplan.probability."""
    from itertools import product

    from uavplan.route import evaluate_route

    unreliable = [int(point) for point in route if instance.unreliable[instance.index_of(point)]]
    p = instance.p_success
    total = 0.0
    for outcome in product((False, True), repeat=len(unreliable)):
        failures = [point for point, fails in zip(unreliable, outcome) if fails]
        weight = float(np.prod([1.0 - p if fails else p for fails in outcome])) if outcome else 1.0
        if weight > 0 and evaluate_route(instance, route, failures=failures, probability=False).feasible:
            total += weight
    return total


def best_policy_by_brute_force(instance: Instance, allow_revisits: bool = False, depth: int | None = None):
    """The lexicographically best policy value ``(P, W)`` by trying every policy: from every
    state (point, errors after the outcome, points visited, and with a turning radius the
    heading it arrived with), every next point; W is E[length; arrive]. With
    ``allow_revisits`` the visited set is ignored and ``depth`` caps the legs of a branch (the
    best policy of at most that depth)."""
    coordinates, kinds = instance.coordinates, instance.kinds
    limits = instance.limits
    delta, p, residual = limits.delta, instance.p_success, instance.fail_residual
    n = instance.n
    memo = {}

    def value(point, vertical, horizontal, visited, left, heading=None):
        key = (point, vertical, horizontal, visited if not allow_revisits else left, heading)
        if key in memo:
            return memo[key]
        best = (0.0, 0.0)  # giving up
        if left > 0:
            for target in range(n):
                if kinds[target] == KIND_A or (not allow_revisits and visited >> target & 1):
                    continue
                if target == point:
                    continue
                if instance.turn_radius > 0:
                    distance, arrival = _leg(instance, heading, point, target)
                    if not math.isfinite(distance):
                        continue
                else:
                    distance = straight_limited(coordinates[point], coordinates[target], instance.max_climb,
                                                instance.max_descent)
                    arrival = None
                step = (distance + instance.tracking_margin) * delta
                v, h = vertical + step, horizontal + step
                if not _passes(kinds[target], v, h, limits):
                    continue
                if kinds[target] == KIND_B:
                    candidate = (1.0, distance)
                else:
                    seen = visited | (1 << target)
                    good_state = (0.0, h) if kinds[target] == KIND_V else (v, 0.0)
                    good = value(target, *good_state, seen, left - 1, arrival)
                    if instance.unreliable[target]:
                        bad_state = (min(v, residual), h) if kinds[target] == KIND_V else (v, min(h, residual))
                        bad = value(target, *bad_state, seen, left - 1, arrival)
                        probability = p * good[0] + (1 - p) * bad[0]
                        weighted = p * good[1] + (1 - p) * bad[1]
                    else:
                        probability, weighted = good
                    candidate = (probability, weighted + distance * probability)
                if candidate[0] > best[0] + 1e-12 or (abs(candidate[0] - best[0]) <= 1e-12 and candidate[1] < best[1]):
                    best = candidate
        memo[key] = best
        return best

    start = _start_heading(instance) if instance.turn_radius > 0 else None
    return value(instance.a_index, 0.0, 0.0, 1 << instance.a_index, depth if depth is not None else n,
                 None if start is None else tuple(start))


def brute_force(instance: Instance, objective: str):
    """The optimum of ``objective`` by enumeration, in the shape :func:`uavplan.testing.check_solver`
    holds claims against: a Result (with its front for the front objectives), or for
    ``adaptive`` an object with ``root`` (None when no policy arrives) and ``evaluation``."""
    from types import SimpleNamespace

    from uavplan.solvers.result import Result

    if objective == "adaptive":
        probability, weighted = best_policy_by_brute_force(instance)
        evaluation = SimpleNamespace(probability=probability,
                                     expected_length=weighted / probability if probability else math.inf)
        return SimpleNamespace(root=object() if probability > 0 else None, evaluation=evaluation)
    robust = objective in ("robust", "robust-corrections")
    routes = all_routes(instance, robust=robust)
    if not routes:
        return Result.infeasible("brute force", objective, "no route")

    def entry(length, corrections, route, probability=None):
        return Result(route=tuple(route), length=length, corrections=corrections, feasible=True,
                      algorithm="brute force", objective=objective, optimal=True, success_probability=probability)

    if objective in ("length", "robust"):
        return entry(*min(routes, key=lambda r: (r[0], r[1])))
    if objective in ("corrections", "robust-corrections"):
        return entry(*min(routes, key=lambda r: (r[1], r[0])))
    if objective == "pareto":
        front, fewest = [], math.inf
        for length, corrections, route in sorted(routes, key=lambda r: (r[0], r[1])):
            if corrections < fewest:
                front.append(entry(length, corrections, route))
                fewest = corrections
        return front[0].with_changes(front=tuple(front))
    if objective == "reliability":
        front, best = [], -1.0
        for length, corrections, route in sorted(routes, key=lambda r: (r[0], r[1])):
            probability = success_probability_by_enumeration(instance, route)
            if probability > best + 1e-12:
                front.append(entry(length, corrections, route, probability))
                best = probability
        return front[-1].with_changes(front=tuple(front))
    raise ValueError(f"no brute force for {objective}")

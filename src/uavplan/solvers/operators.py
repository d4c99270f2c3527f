"""Operators shared by GAVNS and the plain GA, on numpy arrays for the whole population.

A chromosome is a 0-1 row over all points of the field (file order, A and B genes fixed to 1);
the population is a ``(population, n)`` uint8 array. The route of a chromosome visits its
chosen correction points ordered by their projection on AB. Everything that touches a route
is a numba kernel taking a :class:`FieldArrays` bundle; random choices take the run's
``numpy.random.Generator`` (numba advances the same generator state).

What the paper (section 3) leaves open, and what we chose:

- *Candidate sphere* (Eq. 24, ``r = min(zeta1 - phi', zeta2 - gamma') / delta`` with zeta the
  limits of the next correction type). The paper's symbols swap vertical and horizontal; we
  pair each limit with its own error, ``r = min(limit_v - v, limit_h - h) / delta``, the exact
  reach of a point of that type. In the turn-aware model a candidate must also pass the
  turning-radius filter (Eq. 19, not inside the turning circle) and be reachable within limits
  by its flown length.
- *Candidates with K <= 0* (behind the current point along AB) get probability 0 in Eq. 26; if
  the preferred type has no candidate ahead, the other type is tried; if neither has one, the
  construction stops and B is appended (an infeasible individual, penalised).
- *Reselected mutation* (Table 1): position1 is a uniformly chosen correction point of the
  route; position2 is drawn, with Eq. 26's projection-proportional probability, from the
  candidates of position1's type in the hemisphere position1 was chosen from (ahead of its
  predecessor, within the predecessor's candidate sphere). position1 becomes 0 and position2
  becomes 1, so the count of chosen points of that type is kept. With no such candidate the
  common mutation flips position1.
- *Common mutation* (plain GA): one uniformly chosen correction gene is flipped, applied to an
  individual with probability Pm as the paper applies its mutation.
- *Linear-rank selection*: selection probability proportional to rank (worst 1, best N),
  sampled with replacement into the mating pool.
- *VNS neighbourhoods* N1-N3 replace 1-3 consecutive points; the replacement block is the best
  of all candidate blocks (a small branch and bound over points that keep the projection
  order), positions are scanned from A to B and the first improving position is taken. N4-N6
  delete 1-3 consecutive points, first improvement. Algorithm 2 restarts at N1 on improvement.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numba
import numpy as np

from ..instance import KIND_H, KIND_V, Instance
from ._kernels import arrival_ok, fly, grow_float, grow_int

__all__ = [
    "FieldArrays",
    "field_arrays",
    "decode",
    "evaluate_route",
    "evaluate_population",
    "construct_individual",
    "initial_population",
    "linear_rank_selection",
    "single_point_crossover",
    "common_mutation",
    "reselect_mutation",
    "vns_improve",
    "route_to_genes",
]

FieldArrays = namedtuple(
    "FieldArrays",
    ["coords", "kinds", "lim", "radius", "approximate", "heading0", "has_heading0", "a", "b", "projection",
     "order", "indptr", "indices", "chords", "unreliable", "robust", "fail_residual", "p_success"],
)


def field_arrays(instance: Instance, robust: bool = False) -> FieldArrays:
    """Bundle the arrays the kernels need."""
    from .exact import legs_for

    coordinates = instance.coordinates
    a, b = instance.a_index, instance.b_index
    axis = coordinates[b] - coordinates[a]
    axis = axis / np.linalg.norm(axis)
    projection = (coordinates - coordinates[a]) @ axis
    order = np.argsort(projection, kind="stable").astype(np.int64)
    legs = legs_for(instance)
    heading = np.asarray(instance.initial_heading if instance.initial_heading is not None else (0.0, 0.0, 0.0),
                         dtype=np.float64)
    return FieldArrays(
        coordinates, instance.kinds, np.array(instance.limits.as_tuple()), float(instance.turn_radius),
        bool(instance.approximate_turns), heading, instance.initial_heading is not None, np.int64(a), np.int64(b),
        projection, order, legs.indptr, legs.indices, legs.lengths, instance.unreliable, bool(robust),
        float(instance.fail_residual), float(instance.p_success),
    )


# -- routes ------------------------------------------------------------------------------------

@numba.njit(cache=True, nogil=True)
def _chord(coords, p, q):
    cx = coords[q, 0] - coords[p, 0]
    cy = coords[q, 1] - coords[p, 1]
    cz = coords[q, 2] - coords[p, 2]
    return math.sqrt(cx * cx + cy * cy + cz * cz)


@numba.njit(cache=True, nogil=True)
def _step(f, p, q, chord, vertical, horizontal, hx, hy, hz):
    """Fly p -> q, check q, apply q's correction.

    Returns ``(leg, vertical, horizontal, hx, hy, hz, ok)``; ``ok`` False if the leg is
    impossible or q's check fails.
    """
    turning = f.radius > 0.0 and (p != f.a or f.has_heading0)
    leg, ax, ay, az = fly(f.coords, p, q, chord, hx, hy, hz, turning, f.radius, f.approximate)
    if not leg < math.inf:
        return leg, vertical, horizontal, hx, hy, hz, False
    delta = f.lim[5]
    new_v = vertical + leg * delta
    new_h = horizontal + leg * delta
    kind = f.kinds[q]
    ok = arrival_ok(kind, new_v, new_h, f.lim)
    if kind == KIND_V:
        new_v = min(new_v, f.fail_residual) if (f.robust and f.unreliable[q]) else 0.0
    elif kind == KIND_H:
        new_h = min(new_h, f.fail_residual) if (f.robust and f.unreliable[q]) else 0.0
    return leg, new_v, new_h, ax, ay, az, ok


@numba.njit(cache=True, nogil=True)
def decode(f, genes, route):
    """Write the route of ``genes`` (A, chosen points by projection, B) into ``route``;
    returns its number of points."""
    route[0] = f.a
    count = 1
    for position in range(f.order.shape[0]):
        point = f.order[position]
        if genes[point] and point != f.a and point != f.b:
            route[count] = point
            count += 1
    route[count] = f.b
    return count + 1


@numba.njit(cache=True, nogil=True)
def evaluate_route(f, route, count):
    """Length (m) and feasibility of ``route[:count]``; the length is computed to the end
    even past a failed check (``inf`` only for an impossible turn)."""
    length = 0.0
    vertical = 0.0
    horizontal = 0.0
    hx = f.heading0[0]
    hy = f.heading0[1]
    hz = f.heading0[2]
    feasible = True
    for position in range(1, count):
        p = route[position - 1]
        q = route[position]
        leg, vertical, horizontal, hx, hy, hz, ok = _step(f, p, q, _chord(f.coords, p, q), vertical, horizontal,
                                                          hx, hy, hz)
        if not leg < math.inf:
            return math.inf, False
        length += leg
        if not ok:
            feasible = False
    return length, feasible


@numba.njit(cache=True, nogil=True)
def evaluate_population(f, population, penalty):
    """Lengths, feasibility and penalised fitness (``length + M`` if infeasible) of every row."""
    size = population.shape[0]
    lengths = np.empty(size)
    feasible = np.empty(size, np.bool_)
    fitness = np.empty(size)
    route = np.empty(population.shape[1] + 2, np.int64)
    for individual in range(size):
        count = decode(f, population[individual], route)
        length, ok = evaluate_route(f, route, count)
        lengths[individual] = length
        feasible[individual] = ok
        fitness[individual] = length if ok else (length + penalty if length < math.inf else math.inf)
    return lengths, feasible, fitness


@numba.njit(cache=True, nogil=True)
def route_to_genes(f, route, count, genes):
    genes[:] = 0
    for position in range(count):
        genes[route[position]] = 1


# -- initialisation: the space-vector projection heuristic (Eqs. 21-26) -------------------------

@numba.njit(cache=True, nogil=True)
def _candidates(f, current, kind, vertical, horizontal, hx, hy, hz, used, out_points, out_weights):
    """Points of ``kind`` in the candidate sphere of ``current`` (Eq. 24), ahead along AB
    (Eq. 25, K > 0), passing the turning filter and reachable within limits.
    Returns how many were written; weights are the projections K."""
    delta = f.lim[5]
    if kind == KIND_V:
        reach = min(f.lim[0] - vertical, f.lim[1] - horizontal) / delta
    else:
        reach = min(f.lim[2] - vertical, f.lim[3] - horizontal) / delta
    count = 0
    if reach < 0.0:
        return 0
    base = f.projection[current]
    for edge in range(f.indptr[current], f.indptr[current + 1]):
        q = f.indices[edge]
        if f.kinds[q] != kind or used[q]:
            continue
        chord = f.chords[edge]
        if chord > reach * (1.0 + 1e-12) + 1e-9:
            continue
        weight = f.projection[q] - base
        if weight <= 0.0:
            continue
        # The exact check (flown length in the turn-aware model, where the turning-radius
        # filter also applies) decides; the sphere above only filters.
        leg, _, _, _, _, _, ok = _step(f, current, q, chord, vertical, horizontal, hx, hy, hz)
        if not ok:
            continue
        out_points[count] = q
        out_weights[count] = weight
        count += 1
    return count


@numba.njit(cache=True, nogil=True)
def _draw_weighted(rng, weights, count):
    total = 0.0
    for k in range(count):
        total += weights[k]
    threshold = rng.random() * total
    running = 0.0
    for k in range(count):
        running += weights[k]
        if threshold < running:
            return k
    return count - 1


@numba.njit(cache=True, nogil=True)
def construct_individual(f, rng, genes, backtracks):
    """One individual by the space-vector projection heuristic; returns True if it reached B
    within the limits.

    ``backtracks`` 0 is the paper's construction: at a dead end (no candidate of either type
    ahead) it stops and B is appended. With a positive budget (gavns+) a dead end steps back
    and draws another candidate there, preferred type first, until a route reaches B or the
    budget of steps back is spent: a randomised depth-first search, complete for routes
    that move forward along AB.
    """
    n = f.coords.shape[0]
    genes[:] = 0
    genes[f.a] = 1
    genes[f.b] = 1
    used = np.zeros(n, np.bool_)
    used[f.a] = True
    points = np.empty(n, np.int64)
    weights = np.empty(n)
    # Stack of open choices: per depth the candidates (preferred type first) in a flat buffer.
    stack_points = np.empty(4 * n, np.int64)
    stack_weights = np.empty(4 * n)
    stack_top = 0
    depth_start = np.empty(n + 1, np.int64)
    depth_count = np.empty(n + 1, np.int64)
    depth_preferred = np.empty(n + 1, np.int64)
    depth_point = np.empty(n + 1, np.int64)
    depth_v = np.empty(n + 1)
    depth_h = np.empty(n + 1)
    depth_hx = np.empty(n + 1)
    depth_hy = np.empty(n + 1)
    depth_hz = np.empty(n + 1)
    depth = 0
    depth_point[0] = f.a
    depth_v[0] = 0.0
    depth_h[0] = 0.0
    depth_hx[0] = f.heading0[0]
    depth_hy[0] = f.heading0[1]
    depth_hz[0] = f.heading0[2]
    depth_count[0] = -1  # candidates not listed yet
    steps_back = 0
    while depth >= 0:
        current = depth_point[depth]
        vertical = depth_v[depth]
        horizontal = depth_h[depth]
        hx = depth_hx[depth]
        hy = depth_hy[depth]
        hz = depth_hz[depth]
        if depth_count[depth] < 0:
            # Step 4 first: can the current point reach B?
            _, _, _, _, _, _, ok = _step(f, current, f.b, _chord(f.coords, current, f.b), vertical, horizontal,
                                         hx, hy, hz)
            if ok:
                return True
            # Step 1 (Eq. 21): correct next the error with the smaller margin.
            margin_v = min(f.lim[0], f.lim[2]) - vertical
            margin_h = min(f.lim[1], f.lim[3]) - horizontal
            kind = KIND_H if margin_v > margin_h else KIND_V
            other = KIND_V if kind == KIND_H else KIND_H
            # Step 2 (Eq. 24 and the turning filter): the preferred type, then the other.
            preferred = _candidates(f, current, kind, vertical, horizontal, hx, hy, hz, used, points, weights)
            if stack_top + n > stack_points.shape[0]:
                stack_points = grow_int(stack_points, stack_top + n)
                stack_weights = grow_float(stack_weights, stack_top + n)
            depth_start[depth] = stack_top
            for k in range(preferred):
                stack_points[stack_top + k] = points[k]
                stack_weights[stack_top + k] = weights[k]
            count = preferred
            if preferred == 0 or backtracks > 0:
                extra = _candidates(f, current, other, vertical, horizontal, hx, hy, hz, used, points, weights)
                if stack_top + count + extra > stack_points.shape[0]:
                    stack_points = grow_int(stack_points, stack_top + count + extra)
                    stack_weights = grow_float(stack_weights, stack_top + count + extra)
                for k in range(extra):
                    stack_points[stack_top + count + k] = points[k]
                    stack_weights[stack_top + count + k] = weights[k]
                count += extra
            depth_count[depth] = count
            depth_preferred[depth] = preferred if preferred > 0 else count
            stack_top += count
        start = depth_start[depth]
        preferred = depth_preferred[depth]
        # Step 3 (Eqs. 25-26): draw among the untried candidates of the preferred type (then
        # of the other type), with probability proportional to the projection.
        total = 0.0
        for k in range(preferred):
            total += stack_weights[start + k]
        if total <= 0.0 and preferred < depth_count[depth]:
            depth_preferred[depth] = depth_count[depth]
            preferred = depth_count[depth]
            for k in range(preferred):
                total += stack_weights[start + k]
        if total <= 0.0:
            # Dead end.
            if backtracks <= 0 or steps_back >= backtracks or depth == 0:
                return False
            steps_back += 1
            stack_top = depth_start[depth]
            depth -= 1
            used[current] = False
            genes[current] = 0
            continue
        choice = _draw_weighted(rng, stack_weights[start:start + preferred], preferred)
        chosen = stack_points[start + choice]
        stack_weights[start + choice] = 0.0
        if backtracks <= 0:
            # The paper's construction never revisits a choice.
            for k in range(depth_count[depth]):
                stack_weights[start + k] = 0.0
        _, new_v, new_h, ax, ay, az, _ = _step(f, current, chosen, _chord(f.coords, current, chosen), vertical,
                                               horizontal, hx, hy, hz)
        genes[chosen] = 1
        used[chosen] = True
        depth += 1
        depth_point[depth] = chosen
        depth_v[depth] = new_v
        depth_h[depth] = new_h
        depth_hx[depth] = ax
        depth_hy[depth] = ay
        depth_hz[depth] = az
        depth_count[depth] = -1
    return False


@numba.njit(cache=True, nogil=True)
def initial_population(f, rng, size, backtracks):
    population = np.zeros((size, f.coords.shape[0]), np.uint8)
    for individual in range(size):
        construct_individual(f, rng, population[individual], backtracks)
    return population


# -- selection, crossover, mutation ---------------------------------------------------------------

def linear_rank_selection(fitness: np.ndarray, pool_size: int, rng: np.random.Generator) -> np.ndarray:
    """Indices of the mating pool: probability proportional to rank (worst 1, best N)."""
    order = np.argsort(-fitness, kind="stable")  # worst first
    ranks = np.empty(fitness.shape[0])
    ranks[order] = np.arange(1, fitness.shape[0] + 1)
    return rng.choice(fitness.shape[0], size=pool_size, replace=True, p=ranks / ranks.sum())


def single_point_crossover(pool: np.ndarray, probability: float, rng: np.random.Generator,
                           gene_order: np.ndarray | None = None) -> np.ndarray:
    """Pairs (0, 1), (2, 3), ... exchange their tails after a random cut with probability Pc.

    ``gene_order`` lists the genes in chromosome order (default: point order of the file).
    A and B genes are 1 in every parent, so every child keeps them.
    """
    children = pool.copy()
    pairs = children.shape[0] // 2
    genes = children.shape[1]
    crossing = rng.random(pairs) < probability
    cuts = rng.integers(1, genes, size=pairs)
    for pair in np.flatnonzero(crossing):
        first, second, cut = 2 * pair, 2 * pair + 1, cuts[pair]
        tail = np.arange(cut, genes) if gene_order is None else gene_order[cut:]
        swapped = children[first, tail].copy()
        children[first, tail] = children[second, tail]
        children[second, tail] = swapped
    return children


def common_mutation(population: np.ndarray, probability: float, correction_genes: np.ndarray,
                    rng: np.random.Generator) -> np.ndarray:
    """Flip one uniformly chosen correction gene of each individual chosen with probability Pm."""
    chosen = np.flatnonzero(rng.random(population.shape[0]) < probability)
    positions = correction_genes[rng.integers(0, correction_genes.shape[0], size=chosen.shape[0])]
    population[chosen, positions] ^= 1
    return chosen


@numba.njit(cache=True, nogil=True)
def reselect_mutation(f, rng, genes):
    """The paper's reselected mutation of one individual, in place; returns 1 if a point was
    reselected, 0 if the common mutation was applied."""
    n = f.coords.shape[0]
    route = np.empty(n + 2, np.int64)
    count = decode(f, genes, route)
    if count <= 2:
        # No correction point to reselect: flip a random correction gene.
        while True:
            position = rng.integers(0, n)
            if position != f.a and position != f.b:
                genes[position] ^= 1
                return 0
    slot = 1 + rng.integers(0, count - 2)
    position1 = route[slot]
    # State after the predecessor's correction.
    vertical = 0.0
    horizontal = 0.0
    hx = f.heading0[0]
    hy = f.heading0[1]
    hz = f.heading0[2]
    for k in range(1, slot):
        _, vertical, horizontal, hx, hy, hz, _ = _step(f, route[k - 1], route[k], _chord(f.coords, route[k - 1], route[k]),
                                                       vertical, horizontal, hx, hy, hz)
    predecessor = route[slot - 1]
    used = np.zeros(n, np.bool_)
    for k in range(count):
        used[route[k]] = True
    points = np.empty(n, np.int64)
    weights = np.empty(n)
    found = _candidates(f, predecessor, f.kinds[position1], vertical, horizontal, hx, hy, hz, used, points, weights)
    if found == 0:
        genes[position1] = 0
        return 0
    position2 = points[_draw_weighted(rng, weights, found)]
    genes[position1] = 0
    genes[position2] = 1
    return 1


# -- variable neighbourhood search (Algorithm 2) --------------------------------------------------

@numba.njit(cache=True, nogil=True)
def _suffix_length(f, route, count, start, vertical, horizontal, hx, hy, hz):
    """Length from route[start] to the end given the state after route[start]'s correction;
    ``inf`` if a check fails."""
    length = 0.0
    for position in range(start + 1, count):
        p = route[position - 1]
        q = route[position]
        leg, vertical, horizontal, hx, hy, hz, ok = _step(f, p, q, _chord(f.coords, p, q), vertical, horizontal,
                                                          hx, hy, hz)
        if not ok:
            return math.inf
        length += leg
    return length


@numba.njit(cache=True, nogil=True)
def _best_block(f, route, count, slot, removed, size, used, prefix_length, vertical, horizontal, hx, hy, hz,
                best_total, best_block, low, evaluations, tail_chords):
    """Best block of ``size`` points (1-4) replacing the ``removed`` points route[slot:slot+removed],
    by depth-first branch and bound over points that keep the projection order between the
    block's neighbours. Iterative (an explicit stack): numba cannot cache recursive functions.

    Returns ``(best_total, evaluations)``; ``best_block`` holds the best block if one beat
    the incoming ``best_total``.
    """
    successor = route[slot + removed]
    high = f.projection[successor] if successor != f.b else math.inf
    # The route after the successor is fixed: its chords bound its flown length from below.
    tail = tail_chords[slot + removed]
    block = np.empty(4, np.int64)
    edge_at = np.empty(4, np.int64)
    edge_end = np.empty(4, np.int64)
    level_length = np.empty(4)
    level_v = np.empty(4)
    level_h = np.empty(4)
    level_hx = np.empty(4)
    level_hy = np.empty(4)
    level_hz = np.empty(4)
    level_low = np.empty(4)
    level_point = np.empty(4, np.int64)
    level_point[0] = route[slot - 1]
    level_length[0] = prefix_length
    level_v[0] = vertical
    level_h[0] = horizontal
    level_hx[0] = hx
    level_hy[0] = hy
    level_hz[0] = hz
    level_low[0] = low
    edge_at[0] = f.indptr[level_point[0]]
    edge_end[0] = f.indptr[level_point[0] + 1]
    depth = 0
    while depth >= 0:
        if edge_at[depth] >= edge_end[depth]:
            depth -= 1
            if depth >= 0:
                used[block[depth]] = False
            continue
        edge = edge_at[depth]
        edge_at[depth] += 1
        q = f.indices[edge]
        if used[q] or q == f.b:
            continue
        projection = f.projection[q]
        if not (projection > level_low[depth] and projection < high):
            continue
        chord = f.chords[edge]
        # Lower bound: chord to q, chord on to the successor, the fixed tail's chords.
        if level_length[depth] + chord + _chord(f.coords, q, successor) + tail >= best_total:
            continue
        leg, new_v, new_h, ax, ay, az, ok = _step(f, level_point[depth], q, chord, level_v[depth], level_h[depth],
                                                  level_hx[depth], level_hy[depth], level_hz[depth])
        if not ok:
            continue
        block[depth] = q
        if depth + 1 < size:
            used[q] = True
            depth += 1
            level_point[depth] = q
            level_length[depth] = level_length[depth - 1] + leg
            level_v[depth] = new_v
            level_h[depth] = new_h
            level_hx[depth] = ax
            level_hy[depth] = ay
            level_hz[depth] = az
            level_low[depth] = projection
            edge_at[depth] = f.indptr[q]
            edge_end[depth] = f.indptr[q + 1]
            continue
        # A complete block: fly into the successor and on to B.
        evaluations += 1
        leg_out, out_v, out_h, bx, by, bz, ok = _step(f, q, successor, _chord(f.coords, q, successor), new_v, new_h,
                                                      ax, ay, az)
        if not ok:
            continue
        rest = _suffix_length(f, route, count, slot + removed, out_v, out_h, bx, by, bz)
        total = level_length[depth] + leg + leg_out + rest
        if total < best_total:
            best_total = total
            best_block[:size] = block[:size]
    return best_total, evaluations


@numba.njit(cache=True, nogil=True)
def tail_chords(f, route, count):
    """``out[i]``: the sum of the chords from route[i] to the end (a lower bound on flying it)."""
    out = np.zeros(count)
    for position in range(count - 2, -1, -1):
        out[position] = out[position + 1] + _chord(f.coords, route[position], route[position + 1])
    return out


@numba.njit(cache=True, nogil=True)
def splice(route, count, slot, removed, block, size, out):
    """Write ``route`` with route[slot:slot+removed] replaced by ``block[:size]`` into ``out``;
    returns the new count."""
    written = 0
    for position in range(slot):
        out[written] = route[position]
        written += 1
    for offset in range(size):
        out[written] = block[offset]
        written += 1
    for position in range(slot + removed, count):
        out[written] = route[position]
        written += 1
    return written


@numba.njit(cache=True, nogil=True)
def neighbourhood_shape(k):
    """``(removed, size)`` of N_k: N1-N3 replace k points by k, N4-N6 delete k - 3, N7-N9
    replace k - 6 points by one more."""
    if k <= 3:
        return k, k
    if k <= 6:
        return k - 3, 0
    return k - 6, k - 5


@numba.njit(cache=True, nogil=True)
def _neighbour(f, route, count, k, current):
    """First improving neighbour of ``route`` in N_k; returns
    ``(found, new_route, new_count, new_length, evaluations)``.

    N1-N3 replace 1-3 consecutive points by the best block of as many points; N4-N6 delete
    1-3 consecutive points (the paper's six). N7-N9 (gavns+ only) replace 1-3 consecutive
    points by the best block of one point more, the move the paper's set lacks: none of
    N1-N6 can add a correction point.
    """
    n = f.coords.shape[0]
    evaluations = 0
    removed, size = neighbourhood_shape(k)
    used = np.zeros(n, np.bool_)
    for position in range(count):
        used[route[position]] = True
    best_block = np.empty(4, np.int64)
    candidate = np.empty(count + 4, np.int64)
    tails = tail_chords(f, route, count)
    # Walk positions from A to B carrying the state after route[slot - 1].
    prefix_length = 0.0
    vertical = 0.0
    horizontal = 0.0
    hx = f.heading0[0]
    hy = f.heading0[1]
    hz = f.heading0[2]
    for slot in range(1, count - removed):
        if slot > 1:
            p = route[slot - 2]
            q = route[slot - 1]
            leg, vertical, horizontal, hx, hy, hz, ok = _step(f, p, q, _chord(f.coords, p, q), vertical, horizontal,
                                                              hx, hy, hz)
            if not ok:
                break  # the rest of an infeasible route cannot be repaired by later moves
            prefix_length += leg
        if size > 0:
            for offset in range(removed):
                used[route[slot + offset]] = False
            total, evaluations = _best_block(f, route, count, slot, removed, size, used, prefix_length, vertical,
                                             horizontal, hx, hy, hz, current, best_block,
                                             f.projection[route[slot - 1]] if slot > 1 else -math.inf, evaluations,
                                             tails)
            for offset in range(removed):
                used[route[slot + offset]] = True
            if total < current:
                new_count = splice(route, count, slot, removed, best_block, size, candidate)
                return True, candidate[:new_count].copy(), new_count, total, evaluations
        else:
            new_count = splice(route, count, slot, removed, best_block, 0, candidate)
            evaluations += 1
            length, feasible = evaluate_route(f, candidate, new_count)
            if feasible and length < current:
                return True, candidate[:new_count].copy(), new_count, length, evaluations
    return False, route, count, current, evaluations


@numba.njit(cache=True, nogil=True)
def vns_improve(f, route, count, neighbourhoods):
    """Algorithm 2 on a feasible route: try N1..N<neighbourhoods> (6: the paper's; 9: with the
    growing blocks of gavns+), restart at N1 after every improvement.

    Returns ``(route, count, length, evaluations)``; the result is never worse than the input.
    """
    length, feasible = evaluate_route(f, route, count)
    evaluations = 1
    if not feasible:
        return route[:count].copy(), count, length, evaluations
    current_route = route[:count].copy()
    k = 1
    while k <= neighbourhoods:
        found, new_route, new_count, new_length, used = _neighbour(f, current_route, count, k, length)
        evaluations += used
        if found and new_length < length:
            current_route = new_route
            count = new_count
            length = new_length
            k = 1
        else:
            k += 1
    return current_route, count, length, evaluations

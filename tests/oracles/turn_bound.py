"""The numba kernel as it was in src before the compiled core: the oracle the compiled one must
agree with to the bit (tests/core)."""

from __future__ import annotations

import math

import numba
import numpy as np

from uavplan.instance import KIND_B, KIND_H, KIND_V
from oracles.primitives import STATUS_DONE, STATUS_LIMIT, append, arrival_ok, grow, heap_pop, heap_push, turn_leg
from oracles.bound import _arrival_caps, _predecessor_slack, bound_lookup
from uavplan.solvers.exact.turn_bound_kernel import PREFIX_LABEL, TURN_LABEL

__all__ = ["TURN_LABEL", "PREFIX_LABEL", "excess_of_turn", "excess_floor", "cone_floor", "four_point_floor",
           "prefix_search", "prefix_lookup", "turn_search", "turn_lookup"]


#: Angles are taken this much in the floor's favour of the flight (rounding never raises it).
_ANGLE_SAFETY = 1e-9


@numba.njit(nogil=True)
def excess_of_turn(chord, angle, radius):
    """The numba kernel ``excess_of_turn`` replaced: see the src module's docstring."""
    if angle <= 0.0:
        return 0.0
    sin_w = math.sin(angle)
    tangent_squared = max(0.0, chord * chord - 2.0 * radius * chord * sin_w)
    tangent = math.sqrt(tangent_squared)
    a = chord * math.cos(angle)
    b = radius - chord * sin_w
    turn = math.asin(min(1.0, radius / math.sqrt(radius * radius + tangent_squared))) - math.atan2(b, a)
    if turn < 0.0:
        turn = 0.0 if turn > -1e-12 else turn + 2.0 * math.pi
    return radius * turn + tangent - chord


@numba.njit(nogil=True)
def excess_floor(chord, angle, radius):
    """The numba kernel ``excess_floor`` replaced: see the src module's docstring."""
    angle = min(angle, math.pi) - _ANGLE_SAFETY
    if angle <= 0.0:
        return 0.0
    if chord < 2.0 * radius:
        gap = math.asin(chord / (2.0 * radius))
        if angle > gap - _ANGLE_SAFETY:
            angle = min(math.pi, max(angle, math.pi - gap + _ANGLE_SAFETY))
    floor = excess_of_turn(chord, angle, radius) * (1.0 - 1e-9) - 1e-6
    return floor if floor > 0.0 else 0.0


@numba.njit(nogil=True, no_cpython_wrapper=True)
def _direction(coords, a, b):
    x = coords[b, 0] - coords[a, 0]
    y = coords[b, 1] - coords[a, 1]
    z = coords[b, 2] - coords[a, 2]
    norm = math.sqrt(x * x + y * y + z * z)
    if norm == 0.0:  # coincident points: no direction, and every floor through them is 0
        return 0.0, 0.0, 0.0, 0.0
    return x / norm, y / norm, z / norm, norm


@numba.njit(nogil=True, no_cpython_wrapper=True)
def _angle(ax, ay, az, bx, by, bz):
    return math.acos(min(1.0, max(-1.0, ax * bx + ay * by + az * bz)))


@numba.njit(nogil=True, no_cpython_wrapper=True)
def _deviation(chord, turn, radius):
    """Angle between the arrival heading and the chord after an arc of ``turn`` radians."""
    return math.asin(min(1.0, radius * (1.0 - math.cos(turn)) / chord))


@numba.njit(nogil=True, no_cpython_wrapper=True)
def _widest_deviation(chord, radius):
    """The most the arrival heading can lie off a chord (any arc): ``asin(2R / chord)``."""
    if chord <= 2.0 * radius * (1.0 + 1e-9):
        return math.pi
    return math.asin(2.0 * radius / chord) + _ANGLE_SAFETY


@numba.njit(nogil=True)
def cone_floor(coords, p, m, s, radius):
    """The numba kernel ``cone_floor`` replaced: see the src module's docstring."""
    ux, uy, uz, to_m = _direction(coords, p, m)
    vx, vy, vz, to_s = _direction(coords, m, s)
    theta = _angle(ux, uy, uz, vx, vy, vz)
    widest = _widest_deviation(to_m, radius)
    low = excess_floor(to_s, theta - widest, radius)
    high = excess_floor(to_s, min(math.pi, theta + widest) + 2 * _ANGLE_SAFETY, radius) / (1.0 - 1e-9) + 2e-6
    return low, max(0.0, high - low) + 1e-6


@numba.njit(nogil=True)
def four_point_floor(coords, o, p, m, s, radius):
    """The numba kernel ``four_point_floor`` replaced: see the src module's docstring."""
    ax, ay, az, to_p = _direction(coords, o, p)
    cx, cy, cz, to_m = _direction(coords, p, m)
    dx, dy, dz, to_s = _direction(coords, m, s)
    if to_p <= 2.0 * radius * (1.0 + 1e-9) or to_m <= 2.0 * radius * (1.0 + 1e-9) or to_s == 0.0:
        return 0.0
    theta = _angle(cx, cy, cz, dx, dy, dz)
    # 1. The arc angle at p, and the deviation beta it gives at m.
    eps = _widest_deviation(to_p, radius)
    theta_p = _angle(ax, ay, az, cx, cy, cz)
    turn_low = max(0.0, theta_p - eps)
    turn_high = min(math.pi, theta_p + eps) + _widest_deviation(to_m, radius)
    beta_low = _deviation(to_m, turn_low, radius)
    if turn_high >= math.pi:
        beta_high = _widest_deviation(to_m, radius)
        beta_low = min(beta_low, math.asin(min(1.0, radius * (1.0 - math.cos(turn_high)) / to_m)))
    else:
        beta_high = _deviation(to_m, turn_high, radius)
    beta_low = max(0.0, beta_low * (1.0 - 1e-9) - _ANGLE_SAFETY)
    beta_high = beta_high * (1.0 + 1e-9) + _ANGLE_SAFETY
    # 2. The side beta turns to.
    along = ax * cx + ay * cy + az * cz
    nx, ny, nz = along * cx - ax, along * cy - ay, along * cz - az
    n_norm = math.sqrt(nx * nx + ny * ny + nz * nz)
    sin_theta = math.sin(theta)
    kappa = 1.0
    shift = 2.0 * math.sin(eps / 2.0)
    if n_norm > shift * (1.0 + 1e-6) + 1e-12 and sin_theta > 1e-9:
        gamma = math.asin(min(1.0, shift / n_norm)) + _ANGLE_SAFETY
        along_next = dx * cx + dy * cy + dz * cz
        ex, ey, ez = dx - along_next * cx, dy - along_next * cy, dz - along_next * cz
        e_norm = math.sqrt(ex * ex + ey * ey + ez * ez)
        if e_norm > 0.0:
            phi = _angle(nx / n_norm, ny / n_norm, nz / n_norm, ex / e_norm, ey / e_norm, ez / e_norm)
            kappa = math.cos(max(0.0, phi - gamma))
    # 3. The smallest angle w at m: the largest cos w over beta in its range.
    cos_theta = math.cos(theta)
    largest = max(math.cos(beta_low) * cos_theta + math.sin(beta_low) * sin_theta * kappa,
                  math.cos(beta_high) * cos_theta + math.sin(beta_high) * sin_theta * kappa)
    stationary = math.atan2(kappa * sin_theta, cos_theta)
    if beta_low < stationary < beta_high:
        largest = max(largest, math.cos(stationary) * cos_theta + math.sin(stationary) * sin_theta * kappa)
    return excess_floor(to_s, math.acos(min(1.0, largest)), radius)


@numba.njit(nogil=True)
def prefix_search(f, bound, upper_bound, tolerance):
    """The numba kernel ``prefix_search`` replaced: see the src module's docstring."""
    n = f.coords.shape[0]
    delta = f.lim[5]
    margin = f.lim[6]  # the tracking margin, read once: the loops write arrays it might alias
    best_residual = np.full(n, math.inf)
    labels = np.empty(1024, PREFIX_LABEL)
    permanent = np.empty(1024, np.int64)
    permanent_size = 0
    keys = np.empty(1024)
    values = np.empty(1024, np.int64)
    labels[0].node = f.a
    labels[0].length = 0.0
    labels[0].residual = 0.0
    created = 1
    keys, values, heap_size = heap_push(keys, values, 0, 0.0, 0)
    while heap_size > 0:
        _, label, heap_size = heap_pop(keys, values, heap_size)
        p = labels[label].node
        residual = labels[label].residual
        if best_residual[p] <= residual:
            continue
        best_residual[p] = residual
        permanent, permanent_size = append(permanent, permanent_size, label)
        length = labels[label].length
        kind_p = f.kinds[p]
        for edge in range(f.indptr[p], f.indptr[p + 1]):
            q = f.indices[edge]
            step = (f.chords[edge] + margin) * delta
            vertical = step if kind_p != KIND_H else residual + step
            horizontal = step if kind_p != KIND_V else residual + step
            kind = f.kinds[q]
            if kind == KIND_B or not arrival_ok(kind, vertical - tolerance, horizontal - tolerance, f.lim):
                continue
            new_residual = horizontal if kind == KIND_V else vertical
            new_length = length + f.chords[edge]
            if best_residual[q] <= new_residual:
                continue
            rest = bound_lookup(bound.pointer, bound.length, bound.slack, bound.count, q, new_residual, 1 << 30,
                                bound.use_count, tolerance)
            if new_length + rest >= upper_bound:
                continue
            # Storing the label: the steps of bound_kernel's, on this search's record.
            if created == labels.shape[0]:
                labels = grow(labels, created + 1)
            labels[created].node = q
            labels[created].length = new_length
            labels[created].residual = new_residual
            keys, values, heap_size = heap_push(keys, values, heap_size, new_length, created)
            created += 1
    return labels[permanent[:permanent_size]], created


@numba.njit(nogil=True)
def prefix_lookup(pointer, lengths, residuals, point, slack):
    """Shortest straight prefix to ``point`` leaving at most ``slack`` (labels of a point are
    sorted by length, so their residuals decrease: a binary search); ``inf`` if none."""
    low = pointer[point]
    high = pointer[point + 1]
    end = high
    while low < high:
        middle = (low + high) >> 1
        if residuals[middle] > slack:
            low = middle + 1
        else:
            high = middle
    return lengths[low] if low < end else math.inf


@numba.njit(nogil=True, no_cpython_wrapper=True)
def _leg_into(kind, step, cap_v, cap_h):
    """``(slack, room)`` a point of ``kind`` keeps when a leg of ``step`` error units leads
    into these caps: what its uncorrected (:func:`.bound_kernel._predecessor_slack`) and its
    corrected error may be; slack -1: impossible."""
    slack = _predecessor_slack(kind, step, cap_v, cap_h)
    if slack < 0.0:
        return -1.0, -1.0
    corrected = cap_v if kind == KIND_V else (cap_h if kind == KIND_H else min(cap_v, cap_h))
    return slack, corrected - step


@numba.njit(nogil=True, no_cpython_wrapper=True)
def _dominated(labels, head, chain, leg, after, length, slack, room):
    walker = head[leg]
    while walker >= 0:
        other = labels[walker]
        if other.slack >= slack and other.room >= room:
            if other.length + (0.0 if other.after == after else other.pending) <= length:
                return True
        walker = chain[walker]
    return False


@numba.njit(nogil=True)
def turn_search(f, prefix_pointer, prefix_lengths, prefix_residuals, upper_bound, max_labels, tolerance):
    """The numba kernel ``turn_search`` replaced: see the src module's docstring."""
    delta = f.lim[5]
    margin = f.lim[6]  # the tracking margin, read once: the loops write arrays it might alias
    radius = f.radius
    legs = f.reverse_indices.shape[0]
    head = np.full(legs + 1, -1, np.int64)  # the leg p -> m of a label: its index among the reverse legs
    chain = np.full(1024, -1, np.int64)
    labels = np.empty(1024, TURN_LABEL)
    permanent = np.empty(1024, np.int64)
    permanent_size = 0
    keys = np.empty(1024)
    values = np.empty(1024, np.int64)
    root = labels[0]
    root.node, root.next, root.after, root.leg = f.b, -1, -1, legs
    root.length, root.slack, root.room, root.pending = 0.0, f.lim[4], f.lim[4], 0.0
    created = 1
    keys, values, heap_size = heap_push(keys, values, 0, 0.0, 0)
    status = STATUS_DONE
    while heap_size > 0:
        _, label, heap_size = heap_pop(keys, values, heap_size)
        current = labels[label]
        # Dominance.
        if _dominated(labels, head, chain, current.leg, current.after, current.length, current.slack, current.room):
            continue
        # Settling.
        if label >= chain.shape[0]:
            chain = grow(chain, label + 1)
        chain[label] = head[current.leg]
        head[current.leg] = label
        permanent, permanent_size = append(permanent, permanent_size, label)
        # Plain copies: growing the store inside the loop would leave a record view dangling.
        p, m, s = current.node, current.next, current.after
        base_length, base_slack, base_room = current.length, current.slack, current.room
        if p == f.a:
            continue
        # Extension to every predecessor o.
        cap_v, cap_h = _arrival_caps(f.lim, f.kinds[p], base_slack, tolerance)
        # The cone floor of the turn at m does not depend on o: what the four-point floor adds to it does.
        cone_m = cone_floor(f.coords, p, m, s, radius)[0] if m >= 0 and s >= 0 else 0.0
        for edge in range(f.reverse_indptr[p], f.reverse_indptr[p + 1]):
            o = f.reverse_indices[edge]
            chord = f.reverse_chords[edge]
            # Cheap cuts first: the floors only lengthen the suffix and shrink its slack.
            slack, room = _leg_into(f.kinds[o], (chord + margin) * delta, cap_v, cap_h)
            if slack < 0.0 or base_length + chord + prefix_lookup(prefix_pointer, prefix_lengths, prefix_residuals, o,
                                                                  slack + tolerance) >= upper_bound:
                continue
            turn_p = pending = turn_m = 0.0
            if m >= 0:
                turn_p, pending = cone_floor(f.coords, o, p, m, radius)
                if s >= 0:
                    turn_m = max(0.0, four_point_floor(f.coords, o, p, m, s, radius) - cone_m)
            growth = turn_p * delta  # the leg p -> m is at least this much longer: both errors grow
            if growth > base_room + tolerance:
                continue
            if growth > 0.0:
                grown_v, grown_h = _arrival_caps(f.lim, f.kinds[p], base_slack - growth, tolerance)
                slack, room = _leg_into(f.kinds[o], (chord + margin) * delta, grown_v, grown_h)
                if slack < 0.0:
                    continue
            length = base_length + chord + turn_p + turn_m
            if length + prefix_lookup(prefix_pointer, prefix_lengths, prefix_residuals, o, slack + tolerance) \
                    >= upper_bound:
                continue
            if _dominated(labels, head, chain, edge, m, length, slack, room):
                continue
            if created == labels.shape[0]:
                labels = grow(labels, created + 1)
            new = labels[created]
            new.node, new.next, new.after, new.leg = o, p, m, edge
            new.length, new.slack, new.room, new.pending = length, slack, room, pending
            keys, values, heap_size = heap_push(keys, values, heap_size, length, created)
            created += 1
            if created >= max_labels:
                status = STATUS_LIMIT
                break
        if status == STATUS_LIMIT:
            break
    return labels[permanent[:permanent_size]], created, status


@numba.njit(nogil=True)
def turn_lookup(table, coords, delta, radius, approximate, q, hx, hy, hz, use_heading, residual, tolerance):
    """The numba kernel ``turn_lookup`` replaced: see the src module's docstring."""
    best = math.inf
    for group in range(table.point_start[q], table.point_start[q + 1]):
        if table.group_shortest[group] >= best:
            break
        excess = 0.0
        s = table.group_next[group]
        if use_heading and s >= 0:
            leg = turn_leg(hx, hy, hz, coords[q, 0], coords[q, 1], coords[q, 2], coords[s, 0], coords[s, 1],
                           coords[s, 2], radius, approximate)[0]
            chord = math.sqrt((coords[s, 0] - coords[q, 0]) ** 2 + (coords[s, 1] - coords[q, 1]) ** 2
                              + (coords[s, 2] - coords[q, 2]) ** 2)
            excess = max(0.0, (leg - chord) * (1.0 - 1e-9) - 1e-6)
        slack_needed = residual + excess * delta - tolerance
        room_needed = excess * delta - tolerance
        for position in range(table.group_start[group], table.group_end[group]):
            value = table.length[position] + excess
            if value >= best:
                break
            if table.slack[position] >= slack_needed and table.room[position] >= room_needed:
                best = value
                break
    return best

"""The numba primitives the oracles share (growable stores, the binary heap, the leg flown
between two points, the arrival check, the step of an error-state distribution), as they
were in src before the compiled core; the core's own are in ``src/core/core.hpp`` and
``src/core/ga_detail.hpp``. Conventions are the core's (``lim``, kind codes, the first leg
from A straight unless an initial heading is given)."""

from __future__ import annotations

import math

import numba
import numpy as np

from uavplan.instance import KIND_H, KIND_V, arrival_passes
from uavplan.solvers.status import STATUS_CYCLES, STATUS_DONE, STATUS_LIMIT, STATUS_UNSETTLED
from uavplan.objectives import EVALUATION_ALL_FAIL, EVALUATION_DISTRIBUTION

__all__ = ["turn_leg", "STATUS_DONE", "STATUS_LIMIT", "STATUS_CYCLES", "STATUS_UNSETTLED", "grow",
           "append", "heap_push", "heap_pop", "push_label", "arrival_ok", "chord", "fly", "leg_from", "distances_to",
           "propagate", "total_mass"]


@numba.njit(nogil=True)
def turn_leg(ux, uy, uz, px, py, pz, qx, qy, qz, radius, approximate):
    """:func:`uavplan.flight.turn_leg` (same arguments, same eight results) for the numba
    oracles: the compiled core's ``turn_leg`` line for line (tests/core/test_core.py checks
    that both agree to the bit)."""
    cx = qx - px
    cy = qy - py
    cz = qz - pz
    chord = math.sqrt(cx * cx + cy * cy + cz * cz)
    if chord == 0.0:
        # Already there: nothing flown, heading unchanged.
        return 0.0, 0.0, ux, uy, uz, 0.0, 0.0, 0.0
    if radius <= 0.0:
        return chord, 0.0, cx / chord, cy / chord, cz / chord, 0.0, 0.0, 0.0
    along = ux * cx + uy * cy + uz * cz
    cos_w = along / chord
    if cos_w > 1.0:
        cos_w = 1.0
    elif cos_w < -1.0:
        cos_w = -1.0
    # Component of c perpendicular to u; its length is L sin w, computed directly for accuracy.
    nx = cx - along * ux
    ny = cy - along * uy
    nz = cz - along * uz
    perpendicular = math.sqrt(nx * nx + ny * ny + nz * nz)
    sin_w = perpendicular / chord
    if sin_w > 1.0:
        sin_w = 1.0
    w = math.atan2(sin_w, cos_w)
    if perpendicular <= 1e-12 * chord:
        if cos_w > 0.0:
            return chord, 0.0, ux, uy, uz, 0.0, 0.0, 0.0
        # q straight behind: any turning plane will do; take one deterministically.
        if abs(ux) <= abs(uy) and abs(ux) <= abs(uz):
            ax, ay, az = 1.0, 0.0, 0.0
        elif abs(uy) <= abs(uz):
            ax, ay, az = 0.0, 1.0, 0.0
        else:
            ax, ay, az = 0.0, 0.0, 1.0
        nx = uy * az - uz * ay
        ny = uz * ax - ux * az
        nz = ux * ay - uy * ax
        perpendicular = math.sqrt(nx * nx + ny * ny + nz * nz)
        sin_w = 0.0
    nx /= perpendicular
    ny /= perpendicular
    nz /= perpendicular
    tangent_squared = chord * chord - 2.0 * radius * chord * sin_w
    if tangent_squared < 0.0:
        return math.inf, 0.0, ux, uy, uz, nx, ny, nz
    tangent = math.sqrt(tangent_squared)
    a = chord * cos_w
    b = radius - chord * sin_w
    centre_distance = math.sqrt(radius * radius + tangent_squared)
    t = math.asin(min(1.0, radius / centre_distance)) - math.atan2(b, a)
    if t < 0.0:
        t = 0.0 if t > -1e-12 else t + 2.0 * math.pi
    hx = math.cos(t) * ux + math.sin(t) * nx
    hy = math.cos(t) * uy + math.sin(t) * ny
    hz = math.cos(t) * uz + math.sin(t) * nz
    norm = math.sqrt(hx * hx + hy * hy + hz * hz)
    hx /= norm
    hy /= norm
    hz /= norm
    arc_angle = w if approximate else t
    return radius * arc_angle + tangent, t, hx, hy, hz, nx, ny, nz


#: instance.arrival_passes compiled: the one arrival check of every kernel.
arrival_ok = numba.njit(nogil=True)(arrival_passes)


@numba.njit(nogil=True, no_cpython_wrapper=True)
def grow(store, needed):
    """``store`` (any 1-D array, records included) copied into one with room for ``needed``
    entries (at least doubled, so appends stay amortised O(1))."""
    out = np.empty(max(needed, 2 * store.shape[0], 16), dtype=store.dtype)
    for k in range(store.shape[0]):  # a loop: a slice assignment would compile numba's shape-error messages
        out[k] = store[k]
    return out


@numba.njit(nogil=True, no_cpython_wrapper=True)
def append(store, size, value):
    """Put ``value`` at ``store[size]`` (growing the store if full); returns ``(store, size + 1)``."""
    if size == store.shape[0]:
        store = grow(store, size + 1)
    store[size] = value
    return store, size + 1


@numba.njit(nogil=True, no_cpython_wrapper=True)
def _before(key_a, value_a, key_b, value_b):
    """The heap's order: by key, ties by value (as Python's heapq orders ``(key, value)``
    tuples, so that equal keys leave in the order their values give, not as the heap's shape
    happens to hold them)."""
    return key_a < key_b or (key_a == key_b and value_a < value_b)


@numba.njit(nogil=True, no_cpython_wrapper=True)
def heap_push(keys, values, size, key, value):
    """Push ``(key, value)``; returns the (possibly reallocated) arrays and the new size. The one
    binary heap of every kernel."""
    if size == keys.shape[0]:
        keys = grow(keys, size + 1)
        values = grow(values, size + 1)
    position = size
    while position > 0:
        parent = (position - 1) >> 1
        if not _before(key, value, keys[parent], values[parent]):
            break
        keys[position] = keys[parent]
        values[position] = values[parent]
        position = parent
    keys[position] = key
    values[position] = value
    return keys, values, size + 1


@numba.njit(nogil=True, no_cpython_wrapper=True)
def push_label(keys, values, size, key, created, max_labels):
    """Push the label just created (number ``created``) with ``key``; returns the heap, the
    new label count and the status (``STATUS_LIMIT`` once ``max_labels`` labels exist)."""
    keys, values, size = heap_push(keys, values, size, key, created)
    created += 1
    return keys, values, size, created, STATUS_LIMIT if created >= max_labels else STATUS_DONE


@numba.njit(nogil=True, no_cpython_wrapper=True)
def heap_pop(keys, values, size):
    """Pop the smallest key; returns ``(key, value, new_size)``."""
    top_key = keys[0]
    top_value = values[0]
    size -= 1
    if size > 0:
        key = keys[size]
        value = values[size]
        position = np.int64(0)
        while True:
            child = 2 * position + 1
            if child >= size:
                break
            if child + 1 < size and _before(keys[child + 1], values[child + 1], keys[child], values[child]):
                child += 1
            if not _before(keys[child], values[child], key, value):
                break
            # Sift down (heap_push sifts up with the same two moves).
            keys[position], values[position] = keys[child], values[child]
            position = child
        keys[position] = key
        values[position] = value
    return top_key, top_value, size


@numba.njit(nogil=True, no_cpython_wrapper=True)
def chord(coords, p, q):
    """Straight distance (m) from point p to point q."""
    cx = coords[q, 0] - coords[p, 0]
    cy = coords[q, 1] - coords[p, 1]
    cz = coords[q, 2] - coords[p, 2]
    return math.sqrt(cx * cx + cy * cy + cz * cz)


@numba.njit(nogil=True, no_cpython_wrapper=True)
def distances_to(coords, point):
    """Straight distance from every point to ``point``."""
    n = coords.shape[0]
    out = np.empty(n)
    for i in range(n):
        dx = coords[point, 0] - coords[i, 0]
        dy = coords[point, 1] - coords[i, 1]
        dz = coords[point, 2] - coords[i, 2]
        out[i] = math.sqrt(dx * dx + dy * dy + dz * dz)
    return out


@numba.njit(nogil=True, no_cpython_wrapper=True)
def fly(coords, p, q, chord_length, hx, hy, hz, turning, radius, approximate):
    """Length and arrival heading of the leg p -> q; ``turning`` False flies the chord."""
    if not turning:
        if chord_length > 0.0:
            return (
                chord_length,
                (coords[q, 0] - coords[p, 0]) / chord_length,
                (coords[q, 1] - coords[p, 1]) / chord_length,
                (coords[q, 2] - coords[p, 2]) / chord_length,
            )
        return chord_length, hx, hy, hz
    length, _, ax, ay, az, _, _, _ = turn_leg(
        hx, hy, hz, coords[p, 0], coords[p, 1], coords[p, 2], coords[q, 0], coords[q, 1], coords[q, 2],
        radius, approximate,
    )
    return length, ax, ay, az


@numba.njit(nogil=True, no_cpython_wrapper=True)
def leg_from(coords, flight, p, q, chord_length, hx, hy, hz):
    """The leg p -> q in the flight model ``flight = (a, radius, approximate, has_heading0)``
    (straight out of A without an initial heading)."""
    a, radius, approximate, has_heading0 = flight
    turning = radius > 0.0 and (p != a or has_heading0)
    return fly(coords, p, q, chord_length, hx, hy, hz, turning, radius, approximate)


@numba.njit(nogil=True, no_cpython_wrapper=True)
def propagate(mode, kind, unreliable, lim, p_success, fail_residual, step, in_v, in_h, in_m, count,
              out_v, out_h, out_m):
    """Fly a leg adding ``step`` (error units) to every state of a distribution, check the
    arrival, correct; returns the number of states written to ``out_*``.

    ``mode`` (objectives.EVALUATION_*) says what a correction at an unreliable point does:
    nominal, it succeeds; all-fail, it fails (the error becomes ``min(e, fail_residual)``);
    distribution, it splits each state into success (weight ``p``) and failure
    (``1 - p``), merging equal states. States failing the check are dropped with their mass,
    so the total mass is the probability that every check so far passed. ``out_*`` need room
    for ``2 * count`` states in the distribution mode, ``count`` otherwise.
    """
    correcting = kind == KIND_V or kind == KIND_H
    splits = mode == EVALUATION_DISTRIBUTION and unreliable and correcting
    fails = mode == EVALUATION_ALL_FAIL and unreliable and correcting
    written = 0
    for s in range(count):
        vertical = in_v[s] + step
        horizontal = in_h[s] + step
        if not arrival_ok(kind, vertical, horizontal, lim):
            continue
        mass = in_m[s]
        for branch in range(2):
            if branch == 0:
                weight = p_success if splits else 1.0
                failed = fails
            else:
                if not splits:
                    break
                weight = 1.0 - p_success
                failed = True
            if weight <= 0.0:
                continue
            new_v = vertical
            new_h = horizontal
            if kind == KIND_V:
                new_v = min(vertical, fail_residual) if failed else 0.0
            elif kind == KIND_H:
                new_h = min(horizontal, fail_residual) if failed else 0.0
            merged = False
            for k in range(written):
                if out_v[k] == new_v and out_h[k] == new_h:
                    out_m[k] += mass * weight
                    merged = True
                    break
            if not merged:
                out_v[written] = new_v
                out_h[written] = new_h
                out_m[written] = mass * weight
                written += 1
    return written


@numba.njit(nogil=True, no_cpython_wrapper=True)
def total_mass(masses, count):
    """Probability held by a distribution (its total mass, at most 1)."""
    total = 0.0
    for k in range(count):
        total += masses[k]
    return min(total, 1.0)


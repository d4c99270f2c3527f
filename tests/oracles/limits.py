"""A second implementation of the leg with flight-path limits (docs/model.md, "Climb and
descent limits"), written from the geometry rather than from the core's formulas: the level
turn by the tangent construction (the turning circle's centre, the tangent point from q), the
helix by counting whole turns. Plain Python floats; agreement with the core is to rounding,
not to the bit.
"""

from __future__ import annotations

import math

__all__ = ["limited_leg", "straight_limited"]


def _tangent(degrees: float | None) -> float:
    return math.inf if degrees is None or degrees >= 90.0 else math.tan(math.radians(degrees))


def _helix(flat: float, dz: float, climb: float | None, descent: float | None, radius: float) -> float:
    """Horizontal metres of helix: whole turns of radius >= R adding what the leg lacks."""
    slope = _tangent(climb) if dz > 0 else _tangent(descent)
    if dz == 0 or math.isinf(slope):
        return 0.0
    missing = abs(dz) / slope - flat
    if missing <= 0:
        return 0.0
    if radius <= 0:
        return missing
    turns = max(1, math.floor(missing / (2 * math.pi * radius)))
    helix_radius = max(radius, missing / (2 * math.pi * turns))
    return 2 * math.pi * helix_radius * turns


def straight_limited(p, q, climb: float | None, descent: float | None) -> float:
    """The leg p -> q flown straight (no turning radius) within the limits."""
    dx, dy, dz = (float(b) - float(a) for a, b in zip(p, q))
    flat = math.hypot(dx, dy)
    helix = _helix(flat, dz, climb, descent, 0.0)
    return math.hypot(flat + helix, dz) if helix else math.sqrt(dx * dx + dy * dy + dz * dz)


def limited_leg(heading, p, q, radius: float, climb: float | None, descent: float | None):
    """``(length, arrival heading)`` of the leg p -> q from the horizontal ``heading`` (None:
    free, straight toward q), with level turns of radius ``radius`` (0: straight legs).
    ``length`` is inf when q lies inside the turning circle."""
    dx, dy, dz = (float(b) - float(a) for a, b in zip(p, q))
    flat = math.hypot(dx, dy)
    if heading is None or radius <= 0 or flat == 0:
        new_heading = (dx / flat, dy / flat) if flat > 0 else heading
        helix = _helix(flat, dz, climb, descent, radius)
        length = math.hypot(flat + helix, dz) if helix else math.sqrt(dx * dx + dy * dy + dz * dz)
        return length, new_heading
    ux, uy = heading
    norm = math.hypot(ux, uy)
    ux, uy = ux / norm, uy / norm
    cross = ux * dy - uy * dx
    along = ux * dx + uy * dy
    if abs(cross) <= 1e-12 * flat and along > 0:  # dead ahead: no turn
        helix = _helix(flat, dz, climb, descent, radius)
        length = math.hypot(flat + helix, dz) if helix else math.sqrt(dx * dx + dy * dy + dz * dz)
        return length, (ux, uy)
    side = 1.0 if cross >= 0 else -1.0  # left (counter-clockwise) when q lies to the left
    nx, ny = -side * uy, side * ux  # toward the centre
    cx, cy = radius * nx, radius * ny  # the centre, p at the origin
    wx, wy = dx - cx, dy - cy
    distance = math.hypot(wx, wy)
    if distance < radius * (1 - 1e-12):
        return math.inf, heading
    distance = max(distance, radius)
    # The tangent point T: (T - c) makes the angle acos(R / |q - c|) with (q - c), on the
    # side that the turning direction leaves from.
    spread = math.acos(min(1.0, radius / distance))
    direction = math.atan2(wy, wx) - side * spread
    tx, ty = cx + radius * math.cos(direction), cy + radius * math.sin(direction)
    start = math.atan2(-cy, -cx)  # the angle of p seen from the centre
    turn = (side * (direction - start)) % (2 * math.pi)
    if turn > 2 * math.pi - 1e-12:
        turn = 0.0
    straight = math.hypot(dx - tx, dy - ty)
    horizontal = radius * turn + straight
    new_heading = ((dx - tx) / straight, (dy - ty) / straight) if straight > 0 else (
        -side * math.sin(direction), side * math.cos(direction))
    helix = _helix(horizontal, dz, climb, descent, radius)
    return math.hypot(horizontal + helix, dz), new_heading

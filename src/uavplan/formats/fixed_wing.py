"""The fixed-wing shape of a mission (the ``px4`` and ``ardupilot`` profiles): a take-off to a
safe height near home, a climb-out to A within the climb limit, and after B a landing whose
descent stays within the descent limit, ending on the ground.

- **Take-off.** Home is on the ground below A. The take-off point lies behind A, on the line
  of the route's first leg, ``takeoff_height`` above home and as far from it as a climb at the
  climb limit needs; the take-off item climbs there (so even the take-off is no steeper than
  the limit).
- **Climb-out.** From the take-off point, heading along the first leg, a leg flown within the
  limits (:func:`uavplan.flight.level_geometry`) to A: a helix of whole turns above the
  take-off point where the climb needs more distance than the way to A gives, then straight
  to A at the climb's one angle. It arrives at A on the route's first heading.
- **Landing.** After B, heading as the route arrives there, a leg within the descent limit to
  a touchdown point on the ground (home's height) straight ahead: as far as a descent at the
  limit needs, at most :data:`LONGEST_APPROACH`, the rest of the height lost in a helix above
  B first. ``DO_LAND_START`` marks where the sequence starts (ArduPlane's automatic landing and
  a return with a mission landing look for it), and ``NAV_LAND`` is at the touchdown, 0 m
  above home.

Angles are the field's, as the plan's are (with ``--altitude tangent`` the field's up leans from
the local vertical away from the origin: docs/missions.md). The limits are the flight model's
(``--max-climb``, ``--max-descent`` or ``--aircraft``), else
:data:`~uavplan.formats.autopilots.DEFAULT_CLIMB_DEG` and ``DEFAULT_DESCENT_DEG`` (5 degrees,
PX4's default landing slope). A climb of kilometres at a few degrees is tens of kilometres of
flight: the helices' radius is the plan's turning radius (else
:data:`~uavplan.formats.autopilots.DEFAULT_MANOEUVRE_RADIUS`), widened until the helix needs no
more than :data:`MOST_TURNS` turns, so the mission keeps to a few hundred items. Helices
become waypoints on lines tangent to them, as the route's own do
(:meth:`uavplan.flight.LegGeometry.tangent_vertices`), none more than
:data:`WAYPOINT_STEP_DEVIATION` off.

References: PX4 User Guide, "Mission Mode (Fixed-wing)" and "Landing (Fixed-wing)"; ArduPilot
Plane documentation, "Automatic Landing" (``DO_LAND_START``).
"""

from __future__ import annotations

import math

import numpy as np

from ..geodesy import Origin, at_height
from .autopilots import DEFAULT_CLIMB_DEG, DEFAULT_DESCENT_DEG, DEFAULT_MANOEUVRE_RADIUS

__all__ = ["limits_of", "manoeuvre_radius", "departure", "arrival", "LONGEST_APPROACH",
           "WAYPOINT_STEP_DEVIATION", "MOST_TURNS"]

#: The longest straight final approach of a landing (m): a longer descent loses its height in
#: a helix above B first.
LONGEST_APPROACH = 4_000.0
#: How far (m) the take-off's and landing's helix waypoints may stray from the helix.
WAYPOINT_STEP_DEVIATION = 20.0
#: The most turns of a take-off's or landing's helix: a longer climb widens it instead.
MOST_TURNS = 6


def limits_of(instance) -> tuple[float, float]:
    """The climb and descent limits (degrees) of the take-off and the landing: the flight
    model's, else the defaults."""
    flight = instance.flight
    return (flight.max_climb if flight.max_climb is not None else DEFAULT_CLIMB_DEG,
            flight.max_descent if flight.max_descent is not None else DEFAULT_DESCENT_DEG)


def manoeuvre_radius(instance, height: float = 0.0, distance: float = 0.0, limit_deg: float = 90.0) -> float:
    """The turning radius of a take-off's or landing's helix (m): the plan's (else the
    default), widened until changing ``height`` metres at ``limit_deg`` beyond ``distance``
    metres of straight flight takes at most :data:`MOST_TURNS` turns."""
    radius = instance.turn_radius if instance.turn_radius > 0 else DEFAULT_MANOEUVRE_RADIUS
    if limit_deg < 90.0 and height > 0:
        missing = abs(height) / math.tan(math.radians(limit_deg)) - distance
        radius = max(radius, missing / (2.0 * math.pi * MOST_TURNS))
    return radius


def _heading(vector) -> np.ndarray:
    horizontal = np.array([float(vector[0]), float(vector[1])])
    norm = float(np.hypot(*horizontal))
    return horizontal / norm if norm > 0 else np.array([1.0, 0.0])


def _vertices(leg) -> list[np.ndarray]:
    """The waypoints of a take-off or landing leg between its ends: its curves' tangent lines."""
    from ..flight import tangent_steps

    points = []
    for _, radius, angle, before in leg.curves():
        points += list(leg.tangent_vertices(radius, angle, before, tangent_steps(radius, angle,
                                                                                WAYPOINT_STEP_DEVIATION)))
    return points


def departure(instance, a_point: np.ndarray, first_heading, home: np.ndarray, takeoff_height: float
              ) -> tuple[np.ndarray, list[np.ndarray]]:
    """The take-off point and the climb-out's waypoints before A (local metres), for a route
    leaving A along ``first_heading`` from ``home`` (local metres, on the ground below A)."""
    climb, descent = limits_of(instance)
    heading = _heading(first_heading)
    behind = takeoff_height / math.tan(math.radians(climb))  # the take-off itself within the climb limit
    takeoff = np.array([float(a_point[0] - heading[0] * behind), float(a_point[1] - heading[1] * behind),
                        float(home[2] + takeoff_height)])
    from ..flight import level_geometry

    radius = manoeuvre_radius(instance, float(a_point[2] - takeoff[2]), behind, climb)
    leg = level_geometry(takeoff, a_point, heading, radius, climb, descent)
    return takeoff, _vertices(leg)


def arrival(instance, b_point: np.ndarray, last_heading, home_height: float,
            origin: Origin) -> tuple[list[np.ndarray], np.ndarray]:
    """The landing's waypoints after B and the touchdown point (local metres), for a route
    arriving at B along ``last_heading``."""
    climb, descent = limits_of(instance)
    heading = _heading(last_heading)
    below = at_height(float(b_point[0]), float(b_point[1]), home_height, origin)
    height = float(b_point[2] - below[2])
    approach = min(max(height, 0.0) / math.tan(math.radians(descent)), LONGEST_APPROACH)
    approach = max(approach, 1.0)
    touchdown = at_height(float(b_point[0] + heading[0] * approach), float(b_point[1] + heading[1] * approach),
                          home_height, origin)
    from ..flight import level_geometry

    radius = manoeuvre_radius(instance, height, approach, descent)
    leg = level_geometry(b_point, touchdown, heading, radius, climb, descent)
    return _vertices(leg), touchdown

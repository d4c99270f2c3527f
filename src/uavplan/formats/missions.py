"""Missions a flight controller loads: a route placed on the Earth and written as a
QGroundControl ``.plan``, a MAVLink ``QGC WPL 110`` waypoint file, GeoJSON or KML; and the way
back, from a ``.plan`` or ``.waypoints`` file to a route of the field.

A mission is built from a route in five steps (:func:`build_mission`):

1. **Points.** A first, then each correction point (its id, kind and reliability kept), B
   last. A turn-aware leg adds its arc as waypoints (see step 2) and its tangent point, so
   that an autopilot flying straight from waypoint to waypoint flies the planned path. With
   climb and descent limits, a steep leg adds its helix's waypoints first, right after the
   point it starts from.
2. **Arcs.** Each arc is cut into equal steps, enough that no chord strays more than the
   arc tolerance from the arc (the sagitta ``R (1 - cos(step / 2))``) *and* that the chords
   of all arcs together are at most the arc tolerance shorter than the arcs: the
   discretised path's length stays within the tolerance of the solved length. With climb and
   descent limits, helices and arcs are drawn by tangent lines instead (vertices just outside
   the circle; :meth:`uavplan.flight.LegGeometry.tangent_vertices`), each at least as long as
   the curve it stands for, so that no segment is steeper than the limits; their total is at
   most the arc tolerance longer than the curves.
3. **Splits.** A leg longer than the autopilot allows between waypoints
   (:mod:`uavplan.formats.autopilots`) is cut into equal pieces along the same straight
   line: the path, its length and so every error stay as planned.
4. **Earth.** Local east-north-up metres become WGS84 positions around the field's origin
   (:mod:`uavplan.geodesy`; ``tangent`` or ``level`` altitudes).
5. **Completion and checks.** A home (on the ground below A, at the origin's height, unless
   given), a takeoff at A or an airborne start, every waypoint flown through with an explicit
   acceptance radius, and the action at B (land, loiter or return to launch); for a fixed-wing
   profile (``px4``, ``ardupilot``) the take-off climbs to a safe height near home and a
   climb-out reaches A within the climb limit, a speed item sets the airspeed, and the landing
   is a sequence after ``DO_LAND_START`` descending within the descent limit to ``NAV_LAND`` on
   the ground (:mod:`uavplan.formats.fixed_wing`). Then the autopilot's limits are checked on
   the Earth positions, and what cannot be met is refused in one line naming it.

Heights, per format:

- ``.plan`` and ``.waypoints``: MAVLink frame 3 (``GLOBAL_RELATIVE_ALT``), metres above the
  home position (the home's own height, written as the planned home's altitude, is
  ellipsoidal: uavplan does not model the geoid).
- GeoJSON: ``[longitude, latitude, height]`` with the height above the WGS84 ellipsoid, as
  RFC 7946 defines it.
- KML: ``altitudeMode absolute`` with the ellipsoidal height. KML viewers read absolute as
  above mean sea level; the two differ by the geoid separation at the origin (tens of metres),
  which uavplan does not model. Give the origin's height above sea level to view it right.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from ..errors import InstanceError, RouteError
from ..geodesy import Origin, at_height, check_heights, to_geodetic, to_local
from ..instance import KIND_A, KIND_B, Instance
from .autopilots import AutopilotProfile, MissionOptions


def escape(text: str) -> str:
    """``&``, ``<`` and ``>`` as XML entities (what ``xml.sax.saxutils.escape`` does; importing
    it loads urllib and the email parser, a tenth of an export's start-up)."""
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


__all__ = ["MISSION_FORMATS", "MissionPoint", "Mission", "MissionOptions", "build_mission", "mission_text",
           "write_mission", "read_mission_route", "read_mission_waypoints", "mission_format"]

#: Mission file types by extension.
MISSION_FORMATS = {
    ".plan": "QGroundControl plan (JSON)",
    ".waypoints": "MAVLink waypoint file (QGC WPL 110)",
    ".geojson": "GeoJSON (RFC 7946)",
    ".kml": "KML",
}
#: MAVLink's MAV_CMD_NAV_WAYPOINT and MAV_FRAME_GLOBAL / GLOBAL_RELATIVE_ALT / MISSION.
NAV_WAYPOINT, FRAME_GLOBAL, FRAME_RELATIVE, FRAME_MISSION = 16, 0, 3, 2
#: MAVLink's MAV_CMD_NAV_LOITER_UNLIM, NAV_RETURN_TO_LAUNCH, NAV_LAND and NAV_TAKEOFF.
NAV_LOITER_UNLIM, NAV_RETURN_TO_LAUNCH, NAV_LAND, NAV_TAKEOFF = 17, 20, 21, 22
#: MAVLink's MAV_CMD_DO_CHANGE_SPEED and MAV_CMD_DO_LAND_START.
DO_CHANGE_SPEED, DO_LAND_START = 178, 189
#: QGroundControl's vehicleType of a fixed-wing aircraft (MAV_TYPE_FIXED_WING).
VEHICLE_FIXED_WING = 1
#: The MAVLink command of each action at B.
END_COMMANDS = {"land": NAV_LAND, "loiter": NAV_LOITER_UNLIM, "rtl": NAV_RETURN_TO_LAUNCH}
#: QGroundControl's MAV_AUTOPILOT_GENERIC and MAV_TYPE_GENERIC: the plan names no vehicle.
FIRMWARE_GENERIC, VEHICLE_GENERIC = 0, 0


@dataclass(frozen=True)
class MissionPoint:
    """One waypoint: its local position (m), what it is (``role``: ``A``, ``correction``,
    ``arc``, ``tangent``, ``split``, ``B``) and, for a point of the field, its id, kind and
    reliability."""

    local: tuple[float, float, float]
    role: str
    point_id: int | None = None
    kind: str | None = None
    unreliable: bool = False

    @property
    def name(self) -> str:
        if self.point_id is None:
            return self.role
        flag = " unreliable" if self.unreliable else ""
        return f"{self.kind} {self.point_id}{flag}"

    def as_dict(self) -> dict:
        data = {"role": self.role}
        if self.point_id is not None:
            data.update(id=self.point_id, kind=self.kind, unreliable=self.unreliable)
        return data


# The docstring's Attributes read like RouteEvaluation's (uavplan.route): both list their fields.
@dataclass(frozen=True)
class Mission:
    """A route as waypoints on the Earth.

    Attributes
    ----------
    points : tuple of MissionPoint
    latitude, longitude, height : numpy.ndarray
        WGS84 degrees and metres above the ellipsoid, one per point.
    origin : Origin
    home : tuple of 3 floats
        WGS84 latitude, longitude and ellipsoidal height of home, which the relative altitudes
        are measured from.
    options : MissionOptions
        The autopilot, start, action at B, acceptance radius and arc tolerance.
    changes : tuple of str
        What completing the mission for its autopilot changed or added, one line each.
    evaluation : uavplan.route.RouteEvaluation
        The route's evaluation in the field (errors, lengths, feasibility).
    planned_length : float
        The solved length (m) in the field's model.
    path_length : float
        The length of the waypoint polyline in local metres (arcs as chords).
    earth_length : float
        The length of the waypoint polyline between the WGS84 positions (straight lines in
        Earth-centred coordinates): equal to ``path_length`` in ``tangent`` mode, and the
        curvature's difference in ``level`` mode.
    arc_tolerance : float
    """

    points: tuple[MissionPoint, ...]
    latitude: np.ndarray = field(repr=False)
    longitude: np.ndarray = field(repr=False)
    height: np.ndarray = field(repr=False)
    origin: Origin
    evaluation: object = field(repr=False)
    planned_length: float
    path_length: float
    earth_length: float
    arc_tolerance: float
    name: str = "uavplan route"
    home: tuple[float, float, float] | None = None
    options: MissionOptions = field(default_factory=MissionOptions)
    changes: tuple[str, ...] = ()
    limited: bool = False  # planned within climb and descent limits (helices, level turns)
    route_span: tuple[int, int] | None = None  # the points of A and of B (None: the first and the last)
    end_limits: tuple[float, float] | None = None  # the take-off's and landing's climb and descent limits
    # A continuation: the errors leaving its first point, which the vehicle has passed (its
    # correction failed there), so the mission's first item is the point after it.
    start_errors: tuple[float, float] | None = None
    outcomes: str | None = None  # the outcomes that lead to it (--outcomes' spelling)
    extra_length_margin: float | None = None  # a continuation's (uavplan.route.extra_length_margin)
    start_heading: tuple[float, float, float] | None = None  # a turn-aware continuation's, leaving its first point

    @property
    def continuation(self) -> bool:
        """Whether the mission starts in flight, past the point whose correction failed."""
        return self.start_errors is not None

    @property
    def home_position(self) -> tuple[float, float, float]:
        """Home (latitude, longitude, ellipsoidal height): ``home``, else the origin."""
        return self.home if self.home is not None else (self.origin.latitude, self.origin.longitude,
                                                        self.origin.altitude)

    @property
    def relative_altitude(self) -> np.ndarray:
        """Heights above home's, for MAVLink frame 3."""
        return self.height - self.home_position[2]

    @property
    def span(self) -> tuple[int, int]:
        """The indices of A's and B's points: the route between them, the take-off's and the
        landing's points around it."""
        return self.route_span if self.route_span is not None else (0, len(self.points) - 1)

    def items(self) -> list[tuple[int, int | None]]:
        """The mission's items in order, ``(command, point)`` (``point`` None: an item without a
        position). A generic mission: the takeoff at A (a start by takeoff, where the autopilot
        takes it as an item), a waypoint per point, and the action at B (return to launch has
        no position). A fixed-wing one: the takeoff at its take-off point, the speed item, a
        waypoint per point (the climb-out's, the route's, the landing's), and after B either
        ``DO_LAND_START`` and ``NAV_LAND`` at the touchdown, or the loiter or return."""
        profile = self.options.profile
        last = len(self.points) - 1
        passed = 1 if self.continuation else 0  # a continuation's first point is behind the vehicle
        if not profile.fixed_wing:
            items = [(NAV_TAKEOFF, 0)] if self.options.start == "takeoff" and profile.items_for_ends else []
            items += [(NAV_WAYPOINT, number) for number in range(passed, len(self.points))]
            if profile.items_for_ends:
                command = END_COMMANDS[self.options.at_b]
                items.append((command, None if command == NAV_RETURN_TO_LAUNCH else last))
            return items
        first, b_point = self.span
        items = []
        if self.points[0].role == "takeoff":
            items.append((NAV_TAKEOFF, 0))
        items.append((DO_CHANGE_SPEED, None))
        items += [(NAV_WAYPOINT, number) for number in range(1 if items[0][0] == NAV_TAKEOFF else passed,
                                                             b_point + 1)]
        if self.points[last].role == "touchdown":
            items.append((DO_LAND_START, b_point))
            items += [(NAV_WAYPOINT, number) for number in range(b_point + 1, last)]
            items.append((NAV_LAND, last))
        else:
            command = END_COMMANDS[self.options.at_b]
            items.append((command, None if command == NAV_RETURN_TO_LAUNCH else b_point))
        return items

    @property
    def flown_length(self) -> float:
        """The whole mission's length on the Earth (m): the take-off's climb-out, the route
        and the landing."""
        return _earth_length(self.latitude, self.longitude, self.height)

    def flight_time(self, wind: tuple[float, float] | None = None) -> float:
        """Seconds from the take-off point (or A) to the touchdown (or B) at the airspeed, in
        ``wind`` (m/s, degrees from north it blows from) where given: the wind triangle on every
        segment."""
        return flight_seconds(np.column_stack([self.latitude, self.longitude, self.height]), self.options.airspeed,
                              wind)

    def summary(self) -> str:
        """One line: what the heights are, and how far the mission's length is from the plan."""
        arcs = sum(point.role == "arc" for point in self.points)
        splits = sum(point.role == "split" for point in self.points)
        helices = sum(point.role == "helix" for point in self.points)
        difference = self.earth_length - self.planned_length
        added = (f", {helices} on helices" if helices else "") + (f", {splits} splitting long legs" if splits else "")
        line = (f"{len(self.points)} waypoints ({arcs} on arcs{added}), origin {self.origin.latitude:.7f}, "
                f"{self.origin.longitude:.7f}, {self.origin.altitude:g} m; altitude {self.origin.mode}: ")
        if self.origin.mode == "tangent":
            line += "heights of the tangent plane, lengths exact on the Earth"
        else:
            line += "z above the origin's level everywhere"
        line += f"; flown length {self.earth_length:,.3f} m, {difference:+,.3f} m against the plan"
        if self.options.profile.fixed_wing:
            first, b_point = self.span
            climb, landing = first, len(self.points) - 1 - b_point
            line += (f"; take-off and climb-out {climb} waypoint{'s' if climb != 1 else ''}, landing "
                     f"{landing} after B" if climb or landing else "")
        return line


def build_mission(instance: Instance, route: Sequence[int], origin: Origin | None = None,
                  arc_tolerance: float | None = None, options: MissionOptions | None = None,
                  start: tuple[float, float] | None = None) -> Mission:
    """Place ``route`` on the Earth as a complete mission (see the module's Notes).

    Parameters
    ----------
    instance : Instance
    route : sequence of int
        Point ids from A to B; it must be flyable (an infeasible route is exported, with its
        evaluation saying why; a leg that cannot be flown is refused).
    origin : Origin, optional
        The field's place; default ``instance.origin``.
    arc_tolerance : float, optional
        Metres: the most a chord may stray from its arc, and the most the discretised path may
        be shorter than the planned one (default ``options.arc_tolerance``, 1 m).
    options : MissionOptions, optional
        The autopilot whose limits the mission meets, the start, the action at B, the
        acceptance radius and home (default: generic, takeoff, loiter at B, 5 m, below A).
    start : (vertical, horizontal), optional
        A continuation (:mod:`uavplan.formats.contingency`): ``route`` starts at the point the
        vehicle is at, with these errors (see :func:`uavplan.route.evaluate_route`).

    Raises
    ------
    InstanceError
        No origin, a tolerance that is not a positive number, or a limit of the autopilot
        the mission cannot meet (named).
    RouteError
        The route is not a route of the field, or one of its legs cannot be flown.

    Examples
    --------
    >>> from uavplan import load_instance
    >>> from uavplan.geodesy import Origin
    >>> field = load_instance("gmcm2019-1")
    >>> mission = build_mission(field, [0, 503, 69, 506, 28, 183, 194, 450, 594, 397, 612],
    ...                         Origin(30.0, 110.0, 0.0))
    >>> len(mission.points), abs(mission.earth_length - mission.planned_length) < 1e-6
    (11, True)
    >>> mission.points[1].name, round(float(mission.relative_altitude[0]))  # A: 50 km out, the plane is 197 m up
    ('V 503 unreliable', 5197)
    >>> [command for command, _ in mission.items()][:2], mission.items()[-1][0]  # takeoff, waypoints, loiter
    ([22, 16], 17)
    """
    from ..flight import leg_geometries
    from ..route import evaluate_route, extra_length_margin

    origin = origin if origin is not None else instance.origin
    if origin is None:
        raise InstanceError("a mission needs the field's place on the Earth: give --origin LAT,LON[,ALT]")
    if arc_tolerance is not None and (isinstance(arc_tolerance, bool) or not isinstance(arc_tolerance, (int, float))
                                      or not arc_tolerance > 0 or not math.isfinite(arc_tolerance)):
        raise InstanceError(f"arc tolerance must be a positive number of metres, got {arc_tolerance!r}")
    options = options or MissionOptions()
    if arc_tolerance is not None and arc_tolerance != options.arc_tolerance:
        from dataclasses import replace

        options = replace(options, arc_tolerance=float(arc_tolerance))
    arc_tolerance = options.arc_tolerance
    profile = options.profile
    evaluation = evaluate_route(instance, route, probability=False, start=start)
    indices = instance.route_indices(route, from_a=start is None)
    legs = leg_geometries(instance, indices)
    for position, leg in enumerate(legs):
        if not leg.flyable:
            raise RouteError(f"leg {route[position]} -> {route[position + 1]} cannot be flown "
                             f"(inside the turning circle, R {instance.turn_radius:g} m); nothing to export")
    if instance.flight.limited:
        points = _level_points(instance, indices, legs, float(arc_tolerance))
    else:
        steps = _arc_steps(legs, float(arc_tolerance))
        points = [_field_point(instance, indices[0])]
        for position, leg in enumerate(legs):
            if leg.has_arc:
                angles = np.linspace(0.0, leg.turn_angle, steps[position] + 1)[1:-1]
                points += [MissionPoint(_triple(leg.arc_point(angle)), "arc") for angle in angles]
                points.append(MissionPoint(_triple(leg.tangent_point), "tangent"))
            points.append(_field_point(instance, indices[position + 1]))
    if options.home is not None:
        home = tuple(float(value) for value in options.home)
    else:  # on the ground below A, at the origin's height: the one height of the ground uavplan knows
        below = at_height(points[0].local[0], points[0].local[1], origin.altitude, origin)
        latitude, longitude, _ = (float(np.asarray(values)[0]) for values in to_geodetic(below[None, :], origin))
        home = (latitude, longitude, float(origin.altitude))
    points, span = _fixed_wing_ends(instance, options, legs, points, home, origin, start is not None)
    points, split_legs = _split_long_legs(points, profile)
    span = (next(k for k, point in enumerate(points) if point is span[0]),
            next(k for k, point in enumerate(points) if point is span[1]))
    local = np.array([point.local for point in points])
    latitude, longitude, height = (np.asarray(values, dtype=np.float64) for values in to_geodetic(local, origin))
    check_heights(height, f"the mission of {instance.name}")
    route = slice(span[0], span[1] + 1)
    mission = Mission(points=tuple(points), latitude=latitude, longitude=longitude, height=height, origin=origin,
                      evaluation=evaluation, planned_length=float(evaluation.length),
                      path_length=_polyline_length(local[route]),
                      earth_length=_earth_length(latitude[route], longitude[route], height[route]),
                      arc_tolerance=float(arc_tolerance), name=str(instance.name), home=home, options=options,
                      limited=instance.flight.limited, route_span=span,
                      end_limits=fixed_wing_limits(instance) if profile.fixed_wing else None,
                      start_errors=None if start is None else (float(start[0]), float(start[1])),
                      extra_length_margin=None if start is None else extra_length_margin(instance, evaluation),
                      start_heading=(tuple(float(value) for value in instance.initial_heading)
                                     if start is not None and instance.flight.turning
                                     and instance.initial_heading is not None else None))
    _check_limits(mission, profile, continuation=start is not None)
    changes = _changes(mission, profile, split_legs)
    if start is not None and profile.max_first_leg is not None:
        changes.append(f"a continuation starts where the vehicle is: {profile.named('max_first_leg')} is checked "
                       f"against home on upload, so allow it on the vehicle before uploading this mission in flight")
    return replace_changes(mission, changes)


def fixed_wing_limits(instance: Instance) -> tuple[float, float]:
    from .fixed_wing import limits_of

    return limits_of(instance)


def _fixed_wing_ends(instance: Instance, options: MissionOptions, legs, points: list[MissionPoint],
                     home: tuple[float, float, float], origin: Origin, continuation: bool):
    """``points`` with a fixed-wing profile's take-off and climb-out before A (not for a
    continuation, which starts in the air) and its landing after B (``--at-b land``); and the
    points of A and B, whatever comes around them."""
    span = (points[0], points[-1])
    if not options.profile.fixed_wing:
        return points, span
    from . import fixed_wing

    first = legs[0].heading_out if legs and legs[0].heading_out is not None else \
        np.subtract(points[-1].local, points[0].local)
    if options.start == "takeoff" and not continuation:
        first_leg = np.subtract(legs[0].end, legs[0].start) if legs else first
        home_local = to_local(*([value] for value in home), origin)[0]
        takeoff, climb = fixed_wing.departure(instance, np.array(points[0].local), first_leg, home_local,
                                              options.takeoff_height)
        points = ([MissionPoint(_triple(takeoff), "takeoff")] + [MissionPoint(_triple(vertex), "climb-out")
                                                                 for vertex in climb] + points)
    if options.at_b == "land":
        last = legs[-1].heading_out if legs and legs[-1].heading_out is not None else first
        descent, touchdown = fixed_wing.arrival(instance, np.array(points[-1].local), last, home[2], origin)
        points = points + [MissionPoint(_triple(vertex), "landing") for vertex in descent] + \
            [MissionPoint(_triple(touchdown), "touchdown")]
    return points, span


def flight_seconds(positions: np.ndarray, airspeed: float, wind: tuple[float, float] | None = None) -> float:
    """Seconds to fly the geodetic polyline ``positions`` (n x 3: latitude, longitude, height)
    at the true ``airspeed`` (m/s), in a steady ``wind`` (m/s, degrees from north it blows from)
    where given: on each segment the ground speed of the wind triangle along it.

    Raises
    ------
    InstanceError
        A wind the aircraft cannot make headway against on some segment.
    """
    import pymap3d

    lat, lon, height = positions[:, 0], positions[:, 1], positions[:, 2]
    east, north, up = (np.asarray(values) for values in
                       pymap3d.geodetic2enu(lat[1:], lon[1:], height[1:], lat[:-1], lon[:-1], height[:-1]))
    across = np.hypot(east, north)
    length = np.sqrt(across ** 2 + up ** 2)
    if wind is None or wind[0] == 0:
        return float(length.sum() / airspeed)
    towards = math.radians(wind[1] + 180.0)
    wind_east, wind_north = wind[0] * math.sin(towards), wind[0] * math.cos(towards)
    seconds = 0.0
    for east_k, north_k, across_k, length_k in zip(east, north, across, length):
        if across_k <= 0:
            seconds += length_k / airspeed
            continue
        horizontal = airspeed * across_k / length_k  # the airspeed's horizontal part on this segment
        along = (wind_east * east_k + wind_north * north_k) / across_k
        side = (wind_north * east_k - wind_east * north_k) / across_k
        if abs(side) >= horizontal or along + math.sqrt(horizontal ** 2 - side ** 2) <= 0:
            raise InstanceError(f"a wind of {wind[0]:g} m/s from {wind[1]:g} degrees: the aircraft cannot make headway "
                                f"on a leg of the mission at {airspeed:g} m/s")
        seconds += across_k / (along + math.sqrt(horizontal ** 2 - side ** 2))
    return float(seconds)


def replace_changes(mission: Mission, changes: Sequence[str]) -> Mission:
    from dataclasses import replace

    return replace(mission, changes=tuple(changes))


def _split_long_legs(points: list[MissionPoint], profile: AutopilotProfile) -> tuple[list[MissionPoint], int]:
    """Legs longer than ``profile.max_leg`` cut into equal pieces along the same straight line
    (horizontal or 3-D length as the profile measures it; a thousandth to spare for the
    Earth's positions, checked after): the points, and how many legs were cut."""
    if profile.max_leg is None:
        return points, 0
    limit = profile.max_leg * (1.0 - 1e-3)
    out, cut = [points[0]], 0
    for point in points[1:]:
        start, end = np.array(out[-1].local), np.array(point.local)
        step = end - start
        distance = float(np.linalg.norm(step if profile.legs_in_3d else step[:2]))
        pieces = max(1, math.ceil(distance / limit))
        if pieces > 1:
            cut += 1
            out += [MissionPoint(_triple(start + step * (k / pieces)), "split") for k in range(1, pieces)]
        out.append(point)
    return out, cut


def _leg_distances(mission: Mission, in_3d: bool) -> np.ndarray:
    """Distances on the Earth between consecutive waypoints (each in the east-north-up frame
    of the first of the two)."""
    import pymap3d

    lat, lon, height = mission.latitude, mission.longitude, mission.height
    east, north, up = pymap3d.geodetic2enu(lat[1:], lon[1:], height[1:], lat[:-1], lon[:-1], height[:-1])
    squares = np.asarray(east) ** 2 + np.asarray(north) ** 2 + (np.asarray(up) ** 2 if in_3d else 0.0)
    return np.sqrt(squares)


def _home_distance(mission: Mission, number: int, in_3d: bool = False) -> float:
    import pymap3d

    home = mission.home_position
    east, north, up = pymap3d.geodetic2enu(mission.latitude[number], mission.longitude[number],
                                           mission.height[number], *home)
    return float(math.sqrt(east ** 2 + north ** 2 + (up ** 2 if in_3d else 0.0)))


def _check_limits(mission: Mission, profile: AutopilotProfile, continuation: bool = False) -> None:
    """Refuse, in one line naming the limit, a mission the profile does not allow (a
    ``continuation`` starts where the vehicle already is: no distance from home to check)."""
    where = f"--autopilot {profile.name}"
    items = len(mission.items())
    if profile.max_items is not None and items > profile.max_items:
        raise InstanceError(f"{where}: the mission needs {items:,} items, more than {profile.named('max_items')} "
                            f"allows{_fewer_items_hint(mission)}")
    legs = _leg_distances(mission, profile.legs_in_3d)
    measure = "3-D" if profile.legs_in_3d else "horizontal"
    if profile.max_leg is not None and legs.size and float(legs.max()) > profile.max_leg:
        worst = int(np.argmax(legs))
        raise InstanceError(f"{where}: waypoints {worst + 1} and {worst + 2} are {float(legs[worst]):,.1f} m apart "
                            f"({measure}); {profile.named('max_leg')}")
    if profile.min_leg > 0 and legs.size and float(legs.min()) < profile.min_leg:
        worst = int(np.argmin(legs))
        raise InstanceError(f"{where}: waypoints {worst + 1} and {worst + 2} are {float(legs[worst]):,.2f} m apart "
                            f"({measure}); {profile.named('min_leg')} is the least")
    if profile.max_first_leg is not None and not continuation:
        first = _home_distance(mission, 0)
        if first > profile.max_first_leg:
            raise InstanceError(f"{where}: the first waypoint is {first:,.1f} m from home (horizontal); "
                                f"{profile.named('max_first_leg')}: fly from nearer, or drop --home")
    if profile.max_total is not None:
        total = (_home_distance(mission, 0, True) + float(_leg_distances(mission, True).sum())
                 + _home_distance(mission, len(mission.points) - 1, True))
        if total > profile.max_total:
            raise InstanceError(f"{where}: the mission flies {total / 1000:,.1f} km from home and back "
                                f"({mission.earth_length / 1000:,.1f} km of route); {profile.named('max_total')}")
    if profile.altitude_range is not None:
        relative = mission.relative_altitude
        low, high = profile.altitude_range
        if float(relative.min()) < low or float(relative.max()) > high:
            worst = int(np.argmax(np.maximum(relative - high, low - relative)))
            raise InstanceError(f"{where}: waypoint {worst + 1} is {float(relative[worst]):,.1f} m relative to home; "
                                f"{profile.named('altitude_range')}")


def _fewer_items_hint(mission: Mission) -> str:
    arcs = sum(point.role == "arc" for point in mission.points)
    return f" ({arcs:,} of them on arcs: a larger --arc-tolerance needs fewer)" if arcs else ""


def _changes(mission: Mission, profile: AutopilotProfile, split_legs: int) -> list[str]:
    """What completing the mission for ``profile`` added or changed, for the export to say."""
    options, points = mission.options, mission.points
    lines = []
    splits = sum(point.role == "split" for point in points)
    if splits:
        lines.append(f"split {split_legs:,} leg{'s' if split_legs != 1 else ''} longer than {profile.max_leg:,.0f} m "
                     f"into {splits:,} added waypoints on the same straight lines (length and errors unchanged)")
    arcs = sum(point.role == "arc" for point in points)
    if arcs and not mission.limited:
        lines.append(f"turns as {arcs:,} arc waypoints, no chord more than {options.arc_tolerance:g} m from its arc")
    helices = sum(point.role == "helix" for point in points)
    if mission.limited and (arcs or helices):
        lines.append(f"level turns and helices as {arcs + helices:,} waypoints on lines tangent to them, none more "
                     f"than {options.arc_tolerance:g} m off, no segment steeper than the leg it is on")
    home = ("on the ground below A, at the origin's height" if options.home is None
            else "the nominal mission's" if mission.continuation else "at --home")
    first, b_point = mission.span
    if profile.fixed_wing and points[0].role == "takeoff":
        climb, descent = limits_of_mission(mission)
        start = (f"takeoff to {float(mission.relative_altitude[0]):,.0f} m above home, {_home_distance(mission, 0):,.0f} m "
                 f"from it; climb-out to A within {climb:g} degrees ({first - 1} waypoints)")
    elif mission.continuation:
        route = mission.evaluation.route
        start = (f"a continuation: airborne past point {route[0]}, whose correction failed, with errors "
                 f"{mission.start_errors[0]:.3f}, {mission.start_errors[1]:.3f}; it flies from where it is to point "
                 f"{route[1] if len(route) > 1 else route[0]} (no takeoff item)")
    elif options.start == "takeoff":
        start = (f"takeoff at A to {float(mission.relative_altitude[0]):,.1f} m"
                 + ("" if profile.items_for_ends else " (the autopilot's own takeoff: not an item)"))
    else:
        start = "airborne at A (no takeoff item)"
    if profile.fixed_wing and points[-1].role == "touchdown":
        climb, descent = limits_of_mission(mission)
        action = (f"land: DO_LAND_START at B, descent within {descent:g} degrees ({len(points) - 2 - b_point} "
                  f"waypoints) to NAV_LAND on the ground {_distance(mission, b_point, len(points) - 1):,.0f} m from B")
    else:
        action = {"land": "land at B", "loiter": "loiter at B", "rtl": "return to launch after B"}[options.at_b]
    if not profile.items_for_ends:
        action += " (the mission's finish action, not an item)"
    speed = f"; airspeed {options.airspeed:g} m/s (DO_CHANGE_SPEED)" if profile.fixed_wing else ""
    lines.append(f"home {home}; {start}; {action}{speed}; every waypoint flown through, acceptance radius "
                 f"{options.acceptance_radius:g} m")
    if not profile.honours_acceptance_radius:
        lines.append(f"{profile.title} fixed-wing switches waypoints at its own guidance distance, not at the items' "
                     f"acceptance radius (param 2), which it ignores")
    return lines


def limits_of_mission(mission: Mission) -> tuple[float, float]:
    """The climb and descent limits the mission's take-off and landing were built with."""
    return mission.end_limits if mission.end_limits is not None else (0.0, 0.0)


def _distance(mission: Mission, first: int, second: int) -> float:
    """Horizontal metres on the Earth between two of the mission's points."""
    import pymap3d

    east, north, _ = pymap3d.geodetic2enu(mission.latitude[second], mission.longitude[second], mission.height[second],
                                          mission.latitude[first], mission.longitude[first], mission.height[first])
    return float(math.hypot(float(east), float(north)))


def _triple(vector) -> tuple[float, float, float]:
    return (float(vector[0]), float(vector[1]), float(vector[2]))


def _field_point(instance: Instance, index: int) -> MissionPoint:
    kind = int(instance.kinds[index])
    role = "A" if kind == KIND_A else "B" if kind == KIND_B else "correction"
    return MissionPoint(_triple(instance.coordinates[index]), role, int(instance.ids[index]), instance.kind_name(index),
                        bool(instance.unreliable[index]))


#: The most arc waypoints a mission may hold: far beyond what any autopilot takes (QGroundControl
#: plans and MAVLink missions hold a few hundred to a few thousand items).
MAX_ARC_WAYPOINTS = 100_000


def _least_steps(leg, tolerance: float, budget: float) -> float:
    """A lower estimate of the chords an arc needs: the sagitta bound and the shortfall bound
    ``R a^3 / (24 k^2) <= budget`` (the first terms of their series), before any is built."""
    radius, angle = leg.radius, leg.turn_angle
    sagitta = angle / (2.0 * math.acos(max(-1.0, 1.0 - tolerance / radius)))
    shortfall = math.sqrt(radius * angle ** 3 / (24.0 * budget)) if budget > 0 else math.inf
    return max(sagitta, 0.5 * shortfall)


def _arc_steps(legs, tolerance: float) -> list[int]:
    """Steps per arc: each chord within ``tolerance`` of its arc, and the chords' total
    shortfall against the arcs at most ``tolerance`` (shared out by turn angle).

    Raises
    ------
    InstanceError
        A tolerance that would need more than :data:`MAX_ARC_WAYPOINTS` waypoints.
    """
    total_angle = sum(leg.turn_angle for leg in legs if leg.has_arc)
    needed = sum(_least_steps(leg, tolerance, tolerance * leg.turn_angle / total_angle) for leg in legs
                 if leg.has_arc)
    if needed > MAX_ARC_WAYPOINTS:
        raise InstanceError(f"--arc-tolerance {tolerance:g} m would need about {needed:,.0f} arc waypoints, more "
                            f"than the {MAX_ARC_WAYPOINTS:,} a mission may hold; give a larger tolerance (1 m "
                            f"needs a few per turn)")
    steps = []
    for leg in legs:
        if not leg.has_arc:
            steps.append(0)
            continue
        radius, angle = leg.radius, leg.turn_angle
        count = max(1, len(leg.arc_points(tolerance)) - 1)  # the sagitta bound
        budget = tolerance * angle / total_angle

        def shortfall(k: int) -> float:
            return radius * angle - 2.0 * radius * k * math.sin(angle / (2.0 * k))

        while shortfall(count) > budget and count < 1_000_000:
            count *= 2
        low = max(1, count // 2)  # the least count within budget lies in (count / 2, count]
        while low < count:
            middle = (low + count) // 2
            if shortfall(middle) <= budget:
                count = middle
            else:
                low = middle + 1
        steps.append(count)
    return steps


def _level_points(instance: Instance, indices, legs, tolerance: float) -> list[MissionPoint]:
    """The waypoints of legs flown within climb and descent limits: after each leg's start, its
    helix (role ``helix``) and arc (``arc``) as tangent lines, the arc's end (``tangent``), then
    the leg's end. Each curve gets the steps that keep its vertices within ``tolerance`` of it
    and its excess length within its share (by angle) of ``tolerance``.

    Raises
    ------
    InstanceError
        A tolerance that would need more than :data:`MAX_ARC_WAYPOINTS` waypoints.
    """
    from ..flight import tangent_steps

    curves = [(position, piece) for position, leg in enumerate(legs) for piece in leg.curves()]
    total_angle = sum(angle for _, (_, _, angle, _) in curves)
    steps = {}
    for position, (role, radius, angle, before) in curves:
        budget = tolerance * angle / total_angle

        def excess(count: int) -> float:
            return 2.0 * radius * count * math.tan(angle / (2.0 * count)) - radius * angle

        count = tangent_steps(radius, angle, tolerance)
        if excess(count) > budget:
            # the excess is about R a^3 / (12 k^2): start near the count that meets the budget
            count = max(count, math.ceil(math.sqrt(radius * angle ** 3 / (12.0 * budget))))
            while excess(count) > budget and count < MAX_ARC_WAYPOINTS:
                count += max(1, count // 16)
        steps[(position, role)] = count
    needed = sum(steps.values())
    if needed > MAX_ARC_WAYPOINTS:
        raise InstanceError(f"--arc-tolerance {tolerance:g} m would need about {needed:,} helix and arc waypoints, "
                            f"more than the {MAX_ARC_WAYPOINTS:,} a mission may hold; give a larger tolerance")
    points = [_field_point(instance, indices[0])]
    for position, leg in enumerate(legs):
        for role, radius, angle, before in leg.curves():
            vertices = leg.tangent_vertices(radius, angle, before, steps[(position, role)])
            points += [MissionPoint(_triple(vertex), role) for vertex in vertices[:-1]]
            points.append(MissionPoint(_triple(vertices[-1]), "tangent" if role == "arc" else "helix"))
        points.append(_field_point(instance, indices[position + 1]))
    return points


def _polyline_length(points: np.ndarray) -> float:
    return float(np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)))


def _earth_length(latitude, longitude, height) -> float:
    import pymap3d

    x, y, z = pymap3d.geodetic2ecef(latitude, longitude, height)
    return _polyline_length(np.column_stack([x, y, z]))


# --- writers ---------------------------------------------------------------------------------

def mission_format(path: str | os.PathLike) -> str:
    """The mission format of ``path`` by its extension.

    Raises
    ------
    InstanceError
        An extension that is not one of :data:`MISSION_FORMATS`.
    """
    suffix = Path(path).suffix.lower()
    if suffix not in MISSION_FORMATS:
        raise InstanceError(f"{path}: unknown mission type {suffix or '(none)'!r} "
                            f"(expected {', '.join(MISSION_FORMATS)})")
    return suffix


def mission_text(mission: Mission, suffix: str) -> str:
    """The mission as the text of a ``suffix`` file (one of :data:`MISSION_FORMATS`)."""
    writers = {".plan": _plan_text, ".waypoints": _waypoints_text, ".geojson": _geojson_text, ".kml": _kml_text}
    return writers[suffix](mission)


def write_mission(path: str | os.PathLike, mission: Mission) -> None:
    """Write ``mission`` to ``path``, the format by its extension, safely (see
    :func:`uavplan.formats.safe_write.output_file`)."""
    from .safe_write import write_text

    write_text(path, mission_text(mission, mission_format(path)), what=str(path))


def _metadata(mission: Mission) -> dict:
    from ..version import __version__

    evaluation = mission.evaluation
    options = mission.options
    latitude, longitude, height = mission.home_position
    continuation = {}
    if mission.continuation:
        margin = mission.extra_length_margin
        continuation = {"continuation": {
            "after_failed_correction_at": int(evaluation.route[0]), "start_errors": list(mission.start_errors),
            "outcomes": mission.outcomes,
            "first_waypoint": int(evaluation.route[1]) if len(evaluation.route) > 1 else None,
            "extra_length_margin_m": margin, "takeover_distance_m": margin / 2,
            "start_heading": list(mission.start_heading) if mission.start_heading is not None else None,
            "how_to_fly": "upload it when the correction at the failed point is seen to fail, and fly it from its "
                          "first item within takeover_distance_m of flight past that point; the vehicle flies from "
                          "where it is to the first waypoint"}}
    return {"generator": f"uavplan {__version__}", "route": list(evaluation.route), **continuation,
            "planned_length_m": mission.planned_length, "flown_length_m": mission.earth_length,
            "feasible": evaluation.feasible, "violation": evaluation.violation,
            "origin": mission.origin.as_dict(), "arc_tolerance_m": mission.arc_tolerance,
            "home": {"latitude": latitude, "longitude": longitude, "height_m": height},
            "autopilot": options.autopilot, "start": options.start, "at_b": options.at_b,
            "acceptance_radius_m": options.acceptance_radius, "changes": list(mission.changes),
            "airspeed_mps": float(options.airspeed), "mission_length_m": mission.flown_length,
            "flight_time_s": mission.flight_time(),
            "altitude_reference": "above home's height (MAVLink frame 3); home's height is ellipsoidal"}


def _mavlink_items(mission: Mission) -> list[tuple[int, int, list, dict]]:
    """Each item as ``(command, frame, params, tag)``: MAVLink's seven parameters (a waypoint
    flown through: no hold, the acceptance radius, pass radius 0) and uavplan's tag."""
    relative = mission.relative_altitude
    radius = float(mission.options.acceptance_radius)
    out = []
    for command, number in mission.items():
        if command == DO_CHANGE_SPEED:  # airspeed (speed type 0), the throttle left to the autopilot (-1)
            out.append((command, FRAME_MISSION, [0, float(mission.options.airspeed), -1, 0, 0, 0, 0],
                        {"role": "speed"}))
            continue
        if number is None:  # return to launch: no position
            out.append((command, FRAME_MISSION, [0, 0, 0, 0, 0, 0, 0], {"role": "rtl"}))
            continue
        position = [float(mission.latitude[number]), float(mission.longitude[number]), float(relative[number])]
        point = mission.points[number]
        # yaw (param 4) is NaN everywhere: the autopilot's own heading (MAVLink: NaN keeps the yaw mode)
        if command == NAV_WAYPOINT:
            out.append((command, FRAME_RELATIVE, [0, radius, 0, math.nan, *position], point.as_dict()))
        elif command == NAV_TAKEOFF:
            out.append((command, FRAME_RELATIVE, [0, 0, 0, math.nan, *position], {"role": "takeoff"}))
        elif command == DO_LAND_START:  # the sequence's start, at B (where a return looks for it)
            out.append((command, FRAME_RELATIVE, [0, 0, 0, 0, *position], {"role": "land start"}))
        elif command == NAV_LAND:
            out.append((command, FRAME_RELATIVE, [0, 0, 0, math.nan, position[0], position[1], 0.0],
                        {"role": "land"}))  # on the ground: 0 m above home
        else:  # loiter unlimited at B, the autopilot's loiter radius (param 3 = 0)
            out.append((command, FRAME_RELATIVE, [0, 0, 0, math.nan, *position], {"role": "loiter"}))
    return out


def _plan_text(mission: Mission) -> str:
    items = []
    for number, (command, frame, params, tag) in enumerate(_mavlink_items(mission)):
        params = [None if isinstance(value, float) and math.isnan(value) else value for value in params]  # JSON null
        items.append({
            "AMSLAltAboveTerrain": None, "Altitude": params[6], "AltitudeMode": 1, "autoContinue": True,
            "command": command, "doJumpId": number + 1, "frame": frame, "params": params, "type": "SimpleItem",
            "uavplan": tag,
        })
    home = list(mission.home_position)
    profile = mission.options.profile
    plan = {
        "fileType": "Plan", "version": 1, "groundStation": "uavplan",
        "mission": {"version": 2, "firmwareType": profile.firmware,
                    "vehicleType": VEHICLE_FIXED_WING if profile.fixed_wing else VEHICLE_GENERIC,
                    "cruiseSpeed": float(mission.options.airspeed), "hoverSpeed": 5, "globalPlanAltitudeMode": 1,
                    "plannedHomePosition": home, "items": items},
        "geoFence": {"circles": [], "polygons": [], "version": 2},
        "rallyPoints": {"points": [], "version": 2},
        "uavplan": _metadata(mission),
    }
    return json.dumps(plan, indent=2) + "\n"


def _waypoints_text(mission: Mission) -> str:
    latitude, longitude, height = mission.home_position
    lines = ["QGC WPL 110",
             "\t".join(["0", "1", str(FRAME_GLOBAL), str(NAV_WAYPOINT), "0", "0", "0", "0", repr(latitude),
                        repr(longitude), repr(height), "1"])]
    for number, (command, frame, params, _) in enumerate(_mavlink_items(mission), 1):
        lines.append("\t".join([str(number), "0", str(frame), str(command), *(repr(float(value)) if isinstance(
            value, float) else str(value) for value in params), "1"]))
    return "\n".join(lines) + "\n"


def _geojson_text(mission: Mission) -> str:
    coordinates = [[float(mission.longitude[k]), float(mission.latitude[k]), float(mission.height[k])]
                   for k in range(len(mission.points))]
    features = [{"type": "Feature", "geometry": {"type": "LineString", "coordinates": coordinates},
                 "properties": {"name": mission.name, **_metadata(mission),
                                "altitude_reference": "height above the WGS84 ellipsoid"}}]
    rows = iter(mission.evaluation.rows)
    for number, point in enumerate(mission.points):
        if point.point_id is None:
            continue
        row = next(rows)
        properties = {"name": point.name, **point.as_dict(), "vertical_before": row.vertical_before,
                      "horizontal_before": row.horizontal_before, "vertical_after": row.vertical_after,
                      "horizontal_after": row.horizontal_after, "leg_length_m": row.leg_length,
                      "cumulative_length_m": row.cumulative_length, "failed_check": row.note}
        features.append({"type": "Feature", "geometry": {"type": "Point", "coordinates": coordinates[number]},
                         "properties": properties})
    from .results import dumps

    return dumps({"type": "FeatureCollection", "features": features}) + "\n"


def _kml_text(mission: Mission) -> str:
    def position(k: int) -> str:
        return f"{float(mission.longitude[k])!r},{float(mission.latitude[k])!r},{float(mission.height[k])!r}"

    path = " ".join(position(k) for k in range(len(mission.points)))
    description = (f"planned {mission.planned_length:,.3f} m; heights above the WGS84 ellipsoid (KML reads "
                   f"absolute as above sea level: they differ by the geoid separation)")
    marks = []
    rows = iter(mission.evaluation.rows)
    for number, point in enumerate(mission.points):
        if point.point_id is None:
            continue
        row = next(rows)
        data = "".join(f'<Data name="{name}"><value>{escape(_kml_value(value))}</value></Data>' for name, value in (
            ("id", point.point_id), ("kind", point.kind), ("unreliable", point.unreliable),
            ("vertical_before", row.vertical_before), ("horizontal_before", row.horizontal_before),
            ("leg_length_m", row.leg_length), ("cumulative_length_m", row.cumulative_length)))
        marks.append(f"<Placemark><name>{escape(point.name)}</name><ExtendedData>{data}</ExtendedData>"
                     f"<Point><altitudeMode>absolute</altitudeMode><coordinates>{position(number)}</coordinates>"
                     f"</Point></Placemark>")
    return ('<?xml version="1.0" encoding="UTF-8"?>\n<kml xmlns="http://www.opengis.net/kml/2.2"><Document>'
            f"<name>{escape(mission.name)}</name><Placemark><name>route</name>"
            f"<description>{escape(description)}</description><LineString><altitudeMode>absolute</altitudeMode>"
            f"<coordinates>{path}</coordinates></LineString></Placemark>{''.join(marks)}</Document></kml>\n")


# --- reading a mission back ------------------------------------------------------------------

def _kml_value(value) -> str:
    """A KML ExtendedData value: booleans as XML Schema's true/false, not Python's True/False."""
    return ("true" if value else "false") if isinstance(value, (bool, np.bool_)) else str(value)


def _count(count: int, noun: str) -> str:
    return f"{count:,} {noun}{'' if count == 1 else 's'}"


#: How near (m) an untagged waypoint of a straight-leg mission may come to a field point, without
#: matching it, before it is taken for that point moved rather than a waypoint added by hand.
MOVED_POINT_DISTANCE = 100.0


def read_mission_route(path: str | os.PathLike, instance: Instance, origin: Origin | None = None,
                       tolerance: float = 1.0) -> tuple[list[int], list[str]]:
    """The route of ``instance`` that a ``.plan`` or ``.waypoints`` file flies, with notes.

    Each waypoint is taken back to local metres (around ``origin``, else the field's, else the
    plan's own, else the one that puts the file's home below A, where uavplan puts it) and
    matched to the field point within ``tolerance`` metres; waypoints that match none (arc
    points, splits, or points added by hand) are left out of the route and counted in the
    notes. A waypoint that uavplan wrote as a field point but that has moved away from it
    is an error.

    Raises
    ------
    InstanceError
        The file is not a mission of this kind, or it lacks an origin.
    RouteError
        A moved field point, or a route that does not start at A and end at B.
    """
    local, tags, _ = read_mission_waypoints(path, instance, origin)
    from scipy.spatial import cKDTree

    tree = cKDTree(instance.coordinates)
    distances, rows = tree.query(local, k=1)
    route, unmatched = [], 0
    for number, (distance, row, tag) in enumerate(zip(distances, rows, tags), 1):
        point_id = int(instance.ids[row])
        tagged = isinstance(tag, dict) and isinstance(tag.get("id"), int) and not isinstance(tag.get("id"), bool)
        if tagged and tag.get("role") in ("A", "B", "correction"):
            if tag["id"] != point_id or distance > tolerance:
                wanted = instance.index_of(tag["id"]) if tag["id"] in instance.ids else None
                if wanted is None:
                    raise RouteError(f"{path}: waypoint {number} was point {tag['id']}, which this field lacks: a "
                                     f"mission for another field?")
                away = f"{float(np.linalg.norm(local[number - 1] - instance.coordinates[wanted])):,.3f} m from it"
                raise RouteError(f"{path}: waypoint {number} was point {tag['id']}, now {away} "
                                 f"(tolerance {tolerance:g} m)")
        if distance <= tolerance:
            if not route or route[-1] != point_id:
                route.append(point_id)
        elif (not tagged and instance.flight_model == "straight" and distance <= MOVED_POINT_DISTANCE
              and not _between_neighbours(local, number - 1, tolerance)):
            # An untagged file (.waypoints) of straight legs has no arc points: a waypoint this near a
            # field point, not on it and not on the straight line between its neighbours (where a
            # long leg's split puts one), is that point moved, as the .plan's tags would say.
            raise RouteError(f"{path}: waypoint {number} is {distance:,.3f} m from point {point_id}, the nearest "
                             f"field point (tolerance {tolerance:g} m): was it moved? (--match-tolerance M takes "
                             f"a looser match)")
        else:
            unmatched += 1
    notes = [f"{_count(len(local), 'waypoint')} read, {len(route)} matched to field points within {tolerance:g} m"]
    if unmatched:
        notes.append(f"{_count(unmatched, 'waypoint')} {'matches' if unmatched == 1 else 'match'} no point (arcs, "
                     f"tangent points or points added by hand); "
                     f"the evaluation flies the model's legs between the matched points")
    return route, notes


def read_mission_continuation(path: str | os.PathLike):
    """Where a continuation written by uavplan starts: ``(failed point, (vertical, horizontal),
    heading)`` from a ``.plan`` file's ``uavplan.continuation`` (``heading`` the one it leaves
    the failed point with, None without a turning radius; None for a mission from A, or a
    file that does not say: a ``.waypoints`` file has no room for it).

    Raises
    ------
    InstanceError
        A ``continuation`` entry that is malformed.
    """
    from .files import read_bytes

    if mission_format(path) != ".plan":
        return None
    try:
        plan = json.loads(read_bytes(Path(path), 64 << 20, "mission file").decode("utf-8"))
    except (ValueError, UnicodeDecodeError):
        return None  # read_mission_waypoints says what is wrong with the file
    entry = (plan.get("uavplan") or {}).get("continuation") if isinstance(plan, dict) else None
    if entry is None:
        return None
    try:
        point, errors = entry["after_failed_correction_at"], entry["start_errors"]
        if isinstance(point, bool) or not isinstance(point, int) or len(errors) != 2:
            raise ValueError
        errors = (float(errors[0]), float(errors[1]))
        if not all(math.isfinite(value) and value >= 0 for value in errors):
            raise ValueError
        heading = entry.get("start_heading")
        if heading is not None:
            heading = tuple(float(value) for value in heading)
            if len(heading) != 3 or not all(math.isfinite(value) for value in heading) or not any(heading):
                raise ValueError
    except (KeyError, TypeError, ValueError):
        raise InstanceError(f"{path}: its uavplan 'continuation' entry is not a failed point, two start "
                            f"errors and a heading or null") from None
    return int(point), errors, heading


def read_mission_waypoints(path: str | os.PathLike, instance: Instance, origin: Origin | None = None
                           ) -> tuple[np.ndarray, list, Origin]:
    """The waypoints of a ``.plan`` or ``.waypoints`` file in ``instance``'s local metres, in
    flight order, with each one's uavplan tag (a dict, or None) and the origin used (``origin``,
    else the field's, else the plan's own, else the one that puts the file's home below A).

    Raises
    ------
    InstanceError
        The file is not a mission of this kind, has no waypoints, or lacks an origin.
    """
    from .files import read_bytes

    suffix = mission_format(path)
    if suffix not in (".plan", ".waypoints"):
        raise InstanceError(f"{path}: a route can be read back from .plan or .waypoints, not {suffix}")
    raw = read_bytes(Path(path), 64 << 20, "mission file")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as error:
        raise InstanceError(f"{path}: mission file is not UTF-8 text (byte {error.start})") from None
    home, items, written = (_plan_items if suffix == ".plan" else _waypoint_items)(text, str(path))
    origin = origin or instance.origin or written
    if origin is None:
        if home is None:
            raise InstanceError(f"{path}: the file has no home position; give --origin LAT,LON[,ALT]")
        origin = origin_below_a(home, instance)
    if not items:
        raise InstanceError(f"{path}: the mission has no waypoints")
    latitude, longitude, height, tags = zip(*items)
    return to_local(latitude, longitude, height, origin), list(tags), origin


def origin_below_a(home: Sequence[float], instance: Instance) -> Origin:
    """The origin (tangent mode) that puts ``home`` on the ground below A, where uavplan puts
    home by default: at the origin's height (so the origin's height is home's), and its
    latitude and longitude the fixed point of moving the origin by what the mapped home misses
    (the map is nearly a translation in the origin, so a few steps reach 1e-13 degrees)."""
    x, y = (float(value) for value in instance.coordinates[instance.a_index][:2])
    target = np.array([float(value) for value in home])
    guess = target[:2].copy()
    for _ in range(20):
        origin = Origin(float(guess[0]), float(guess[1]), float(target[2]))
        below = at_height(x, y, target[2], origin)
        mapped = np.array([float(np.asarray(value)[0]) for value in to_geodetic(below[None, :], origin)])[:2]
        miss = target[:2] - mapped
        guess = guess + miss
        if abs(miss[0]) < 1e-13 and abs(miss[1]) < 1e-13:
            break
    return Origin(float(guess[0]), float(guess[1]), float(target[2]))


def _between_neighbours(local: np.ndarray, index: int, tolerance: float) -> bool:
    """Whether waypoint ``index`` lies within ``tolerance`` of the straight segment between the
    waypoints before and after it (a point splitting a long leg)."""
    if index == 0 or index + 1 >= len(local):
        return False
    start, end, point = local[index - 1], local[index + 1], local[index]
    step = end - start
    along = float(np.clip(np.dot(point - start, step) / max(float(np.dot(step, step)), 1e-12), 0.0, 1.0))
    return float(np.linalg.norm(start + along * step - point)) <= tolerance


def _plan_items(text: str, where: str):
    try:
        plan = json.loads(text)
        if plan.get("fileType") != "Plan":
            raise ValueError("fileType is not 'Plan'")
        mission = plan["mission"]
        home_values = mission.get("plannedHomePosition")
        home = tuple(float(value) for value in home_values) if home_values else None
        items = []
        for item in mission["items"]:
            if item.get("type") != "SimpleItem" or item.get("command") != NAV_WAYPOINT:
                continue
            params, frame = item["params"], item.get("frame", FRAME_RELATIVE)
            latitude, longitude, altitude = float(params[4]), float(params[5]), float(params[6])
            items.append(_item(latitude, longitude, altitude, frame, home, where, item.get("uavplan")))
        written = (plan.get("uavplan") or {}).get("origin")
        return home, items, Origin.from_dict(written) if isinstance(written, dict) else None
    except (ValueError, KeyError, TypeError, IndexError, AttributeError) as error:
        if isinstance(error, InstanceError):
            raise
        raise InstanceError(f"{where}: not a QGroundControl plan uavplan can read ({type(error).__name__}: "
                            f"{error})") from None


def _waypoint_items(text: str, where: str):
    lines = text.splitlines()
    if not lines or lines[0].strip() != "QGC WPL 110":
        raise InstanceError(f"{where}: line 1: expected 'QGC WPL 110'")
    home, items = None, []
    for number, line in enumerate(lines[1:], 2):
        if not line.strip() or line.startswith("#"):
            continue
        cells = line.split()
        try:
            if len(cells) != 12:
                raise ValueError(f"{len(cells)} columns, expected 12")
            index, frame, command = int(cells[0]), int(cells[2]), int(cells[3])
            latitude, longitude, altitude = float(cells[8]), float(cells[9]), float(cells[10])
        except ValueError as error:
            raise InstanceError(f"{where}: line {number}: {error}") from None
        if index == 0 and home is None:
            home = (latitude, longitude, altitude)
            continue
        if command == NAV_WAYPOINT:
            items.append(_item(latitude, longitude, altitude, frame, home, f"{where}: line {number}", None))
    return home, items, None


def _item(latitude, longitude, altitude, frame, home, where, tag):
    if frame == FRAME_RELATIVE:
        if home is None:
            raise InstanceError(f"{where}: relative altitudes without a home position")
        height = home[2] + altitude
    elif frame == FRAME_GLOBAL:
        height = altitude
    else:
        raise InstanceError(f"{where}: frame {frame} is not read (use 0 global or 3 relative altitude)")
    if not (-90 <= latitude <= 90 and -180 <= longitude <= 180 and math.isfinite(height)):
        raise InstanceError(f"{where}: position {latitude}, {longitude}, {altitude} is not on the Earth")
    return latitude, longitude, height, tag

"""What each autopilot's mission format and defaults allow, and the options of a complete mission.

A route becomes a mission an autopilot accepts in three moves (:func:`uavplan.formats.missions.build_mission`):
the mission is completed (a home, a takeoff or an airborne start at A, an explicit acceptance
radius on every waypoint, an action at B), legs longer than the profile allows are split into
waypoints along the same straight line, and the result is checked against the profile; what
cannot be met is refused in one line naming the limit.

The limits of each profile, with their sources, are the table of ``docs/missions.md``:

- ``generic``: no limit; the mission as planned.
- ``px4``: at most 500 mission items (``NUM_MISSIONS_SUPPORTED`` since PX4 v1.13; it was
  2,000), at most 900 m between waypoints (``MIS_DIST_WPS``'s default, which PX4 long
  carried; kept as the conservative limit) and from home to the first waypoint
  (``MIS_DIST_1WP``'s default).
- ``ardupilot``: at most 700 mission items (the mission storage of Pixhawk-class boards
  holds about 724 commands of 14 bytes; more only with missions on an SD card); no distance
  limit between waypoints.
- ``dji``: DJI's waypoint missions (Mobile SDK ``DJIWaypointMission``, Onboard SDK): 2 to 99
  waypoints, 0.5 to 2,000 m between adjacent waypoints (in 3-D), altitudes from -200 to
  500 m relative to the take-off point, and at most 60 km in all counting the legs from home
  to the first waypoint and from the last one back (100 km on newer A3/N3 firmware); the
  take-off and the action at the end are settings of the mission, not items.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import InstanceError

__all__ = ["AutopilotProfile", "AUTOPILOTS", "MissionOptions", "START_MODES", "END_ACTIONS", "autopilot_profile"]

#: How a mission starts: a takeoff item at A, or the vehicle already flying at A.
START_MODES = ("takeoff", "airborne")
#: What the vehicle does at B: land there, loiter there, or return to launch (home).
END_ACTIONS = ("land", "loiter", "rtl")


@dataclass(frozen=True)
class AutopilotProfile:
    """The limits an autopilot's missions impose (None: no limit).

    ``max_items`` counts every mission item (takeoff and the action at B included where they
    are items); ``max_leg`` and ``min_leg`` bound the distance between consecutive waypoints,
    horizontal or in 3-D (``legs_in_3d``); ``max_first_leg`` the horizontal distance from home
    to the first waypoint; ``max_total`` the whole flight, the legs from home and back home
    included; ``altitude_range`` the altitudes relative to home. ``items_for_ends``: the
    takeoff and the action at B are mission items (MAVLink) rather than mission settings.
    """

    name: str
    title: str
    max_items: int | None = None
    max_leg: float | None = None
    min_leg: float = 0.0
    legs_in_3d: bool = False
    max_first_leg: float | None = None
    max_total: float | None = None
    altitude_range: tuple[float, float] | None = None
    items_for_ends: bool = True
    limit_names: tuple[tuple[str, str], ...] = ()

    def named(self, limit: str) -> str:
        """The documented name of a limit (a parameter or an SDK rule), for messages."""
        return dict(self.limit_names).get(limit, limit)


AUTOPILOTS = {
    "generic": AutopilotProfile("generic", "no autopilot's limits: the mission as planned"),
    "px4": AutopilotProfile(
        "px4", "PX4", max_items=500, max_leg=900.0, max_first_leg=900.0,
        limit_names=(("max_items", "NUM_MISSIONS_SUPPORTED (500 mission items)"),
                     ("max_leg", "MIS_DIST_WPS (900 m between waypoints)"),
                     ("max_first_leg", "MIS_DIST_1WP (900 m from home to the first waypoint)"))),
    "ardupilot": AutopilotProfile(
        "ardupilot", "ArduPilot", max_items=700,
        limit_names=(("max_items", "the mission storage of Pixhawk-class boards (about 700 items)"),)),
    "dji": AutopilotProfile(
        "dji", "DJI waypoint mission", max_items=99, max_leg=2000.0, min_leg=0.5, legs_in_3d=True,
        max_total=60_000.0, altitude_range=(-200.0, 500.0), items_for_ends=False,
        limit_names=(("max_items", "99 waypoints per DJI waypoint mission"),
                     ("max_leg", "2,000 m between adjacent DJI waypoints"),
                     ("min_leg", "0.5 m between adjacent DJI waypoints"),
                     ("max_total", "60 km per DJI waypoint mission, home legs included"),
                     ("altitude_range", "altitudes from -200 to 500 m relative to the take-off point"))),
}


def autopilot_profile(name: str) -> AutopilotProfile:
    """The profile named ``name`` (one of :data:`AUTOPILOTS`).

    Raises
    ------
    InstanceError
        An unknown name.
    """
    if name not in AUTOPILOTS:
        raise InstanceError(f"unknown autopilot {name!r} (expected {', '.join(AUTOPILOTS)})")
    return AUTOPILOTS[name]


@dataclass(frozen=True)
class MissionOptions:
    """How a route is completed into a mission (every option validated when made).

    Parameters
    ----------
    autopilot : str
        The profile whose limits the mission must meet (:data:`AUTOPILOTS`).
    start : str
        ``takeoff`` (a takeoff item at A, climbing to A's altitude) or ``airborne`` (the vehicle
        is flying at A when the mission starts).
    at_b : str
        ``land``, ``loiter`` (unlimited, at B) or ``rtl`` (return to launch).
    acceptance_radius : float
        Metres: a waypoint is reached within this distance; every waypoint is flown through
        (MAVLink's pass radius 0, no hold).
    arc_tolerance : float
        Metres: the most an arc's chord strays from the arc, and the most the discretised
        path is shorter than the planned one.
    home : tuple of 3 floats or None
        WGS84 latitude, longitude, ellipsoidal height of home; None: on the ground below A
        (the field's z = 0 under A).

    Raises
    ------
    InstanceError
        An unknown autopilot, start or action, or a radius or tolerance that is not a
        positive number (the acceptance radius may be 0).
    """

    autopilot: str = "generic"
    start: str = "takeoff"
    at_b: str = "loiter"
    acceptance_radius: float = 5.0
    arc_tolerance: float = 1.0
    home: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        autopilot_profile(self.autopilot)
        if self.start not in START_MODES:
            raise InstanceError(f"start must be one of {', '.join(START_MODES)}, got {self.start!r}")
        if self.at_b not in END_ACTIONS:
            raise InstanceError(f"the action at B must be one of {', '.join(END_ACTIONS)}, got {self.at_b!r}")
        for name, value, low in (("acceptance radius", self.acceptance_radius, 0.0),
                                 ("arc tolerance", self.arc_tolerance, None)):
            number = value if isinstance(value, (int, float)) and not isinstance(value, bool) else math.nan
            if not math.isfinite(number) or (number < low if low is not None else number <= 0) or number > 1e5:
                bound = "a non-negative" if low is not None else "a positive"
                raise InstanceError(f"{name} must be {bound} number of metres (at most 100 km), got {value!r}")

    @property
    def profile(self) -> AutopilotProfile:
        return AUTOPILOTS[self.autopilot]

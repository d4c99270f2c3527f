"""What each autopilot's mission format and defaults allow, and the options of a complete mission.

A route becomes a mission an autopilot accepts in three moves (:func:`uavplan.formats.missions.build_mission`):
the mission is completed (a home, a takeoff or an airborne start at A, an explicit acceptance
radius on every waypoint, an action at B), legs longer than the profile allows are split into
waypoints along the same straight line, and the result is checked against the profile; what
cannot be met is refused in one line naming the limit.

The limits of each profile, with their sources, are the table of ``docs/missions.md``:

- ``generic``: no limit; the mission as planned.
- ``px4``: at most 500 mission items (``NUM_MISSIONS_SUPPORTED`` since PX4 v1.13; it was
  2,000) and at most 900 m from home to the first waypoint (``MIS_DIST_1WP``'s default). No
  limit between waypoints: PX4 removed ``MIS_DIST_WPS`` in 2023 (v1.14); ``--max-leg M``
  splits legs for older firmware. A fixed-wing PX4 switches waypoints at its guidance's own
  distance, not at the item's acceptance radius (param 2), which it ignores.
- ``ardupilot``: at most 700 mission items (the mission storage of Pixhawk-class boards
  holds about 724 commands of 14 bytes; more only with missions on an SD card); no distance
  limit between waypoints. ArduPlane honours each item's acceptance radius, up to 255 m.
- ``dji`` (deprecated, removed in 0.3): DJI's waypoint missions' limits (Mobile SDK
  ``DJIWaypointMission``, Onboard SDK): 2 to 99 waypoints, 0.5 to 2,000 m between adjacent
  waypoints (in 3-D), altitudes from -200 to 500 m relative to the take-off point, and at most
  60 km in all; but the files uavplan writes (``.plan``, ``.waypoints``) are not files DJI's
  apps load, so the profile is withdrawn.

``px4`` and ``ardupilot`` are fixed-wing profiles: their missions take off to a safe height,
climb out to A within the climb limit, hold the airspeed from a speed item, and end with a
landing sequence (:mod:`uavplan.formats.fixed_wing`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import InstanceError

__all__ = ["AutopilotProfile", "AUTOPILOTS", "DEPRECATED_AUTOPILOTS", "MissionOptions", "START_MODES", "END_ACTIONS",
           "autopilot_profile", "DEFAULT_CLIMB_DEG", "DEFAULT_DESCENT_DEG", "DEFAULT_MANOEUVRE_RADIUS",
           "DEFAULT_AIRSPEED"]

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
    firmware: int = 0  # QGroundControl's firmwareType (MAV_AUTOPILOT): 0 generic, 12 PX4, 3 ArduPilot
    fixed_wing: bool = False  # the fixed-wing shape: take-off and climb-out, speed item, landing sequence
    max_acceptance_radius: float | None = None  # the most an item's acceptance radius may be (m)
    honours_acceptance_radius: bool = True  # whether it switches waypoints at the item's radius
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
        "px4", "PX4", max_items=500, max_first_leg=900.0, firmware=12, fixed_wing=True,
        honours_acceptance_radius=False,
        limit_names=(("max_items", "NUM_MISSIONS_SUPPORTED (500 mission items)"),
                     ("max_leg", "--max-leg"),
                     ("max_first_leg", "MIS_DIST_1WP (900 m from home to the first waypoint)"))),
    "ardupilot": AutopilotProfile(
        "ardupilot", "ArduPilot", max_items=700, firmware=3, fixed_wing=True, max_acceptance_radius=255.0,
        limit_names=(("max_items", "the mission storage of Pixhawk-class boards (about 700 items)"),
                     ("max_leg", "--max-leg"),
                     ("max_acceptance_radius", "ArduPlane's 255 m acceptance radius"))),
    "dji": AutopilotProfile(
        "dji", "DJI waypoint mission", max_items=99, max_leg=2000.0, min_leg=0.5, legs_in_3d=True,
        max_total=60_000.0, altitude_range=(-200.0, 500.0), items_for_ends=False,
        limit_names=(("max_items", "99 waypoints per DJI waypoint mission"),
                     ("max_leg", "2,000 m between adjacent DJI waypoints"),
                     ("min_leg", "0.5 m between adjacent DJI waypoints"),
                     ("max_total", "60 km per DJI waypoint mission, home legs included"),
                     ("altitude_range", "altitudes from -200 to 500 m relative to the take-off point"))),
}

#: Profiles kept for a release with a deprecation note: the profile, and why it goes.
DEPRECATED_AUTOPILOTS = {
    "dji": "--autopilot dji is deprecated and will be removed in uavplan 0.3: the files uavplan writes (.plan, "
           ".waypoints) are not files DJI's apps load (they take DJI's own WPML missions), so its limits are checked "
           "on a file no DJI aircraft flies",
}

#: Flight-path limits of the take-off's climb-out and the landing's descent when the plan has
#: none (degrees): gentle enough for any fixed-wing aircraft (PX4's FW_LND_ANG defaults to 5).
DEFAULT_CLIMB_DEG = 5.0
DEFAULT_DESCENT_DEG = 5.0
#: The turning radius of the take-off's and landing's helices when the plan has none (m).
DEFAULT_MANOEUVRE_RADIUS = 200.0
#: The default airspeed of a mission (m/s): the default aircraft's (uavplan aircraft).
DEFAULT_AIRSPEED = 45.0
#: The largest --arc-tolerance (m): a curve drawn coarser than 100 km is not the curve.
MAX_ARC_TOLERANCE = 1e5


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
        ``takeoff`` (a takeoff item: at A to A's altitude for a generic mission; for a
        fixed-wing profile, to ``takeoff_height`` near home, then the climb-out to A) or
        ``airborne`` (the vehicle is flying at A when the mission starts).
    at_b : str or None
        ``land``, ``loiter`` (unlimited, at B) or ``rtl`` (return to launch); None: ``land``
        for a fixed-wing profile (PX4's fixed-wing mission check asks for a landing), else
        ``loiter``.
    acceptance_radius : float
        Metres: a waypoint is reached within this distance; every waypoint is flown through
        (MAVLink's pass radius 0, no hold).
    arc_tolerance : float
        Metres: the most an arc's chord strays from the arc, and the most the discretised
        path is shorter than the planned one.
    home : tuple of 3 floats or None
        WGS84 latitude, longitude, ellipsoidal height of home; None: on the ground below A, at
        the origin's height (the ground's only known height).
    airspeed : float
        The true airspeed the mission is flown at (m/s): the speed item's, ``cruiseSpeed``, and
        the flight time's.
    takeoff_height : float
        A fixed-wing take-off's height above home (m), before the climb-out.
    max_leg : float or None
        Split legs longer than this (m) into waypoints along the same line (older firmware's
        limits); None: the profile's own.

    Raises
    ------
    InstanceError
        An unknown autopilot, start or action, or a radius or tolerance that is not a
        positive number (the acceptance radius may be 0).
    """

    autopilot: str = "generic"
    start: str = "takeoff"
    at_b: str | None = None
    acceptance_radius: float = 5.0
    arc_tolerance: float = 1.0
    home: tuple[float, float, float] | None = None
    airspeed: float = DEFAULT_AIRSPEED
    takeoff_height: float = 50.0
    max_leg: float | None = None

    def __post_init__(self) -> None:
        profile = autopilot_profile(self.autopilot)
        if self.start not in START_MODES:
            raise InstanceError(f"start must be one of {', '.join(START_MODES)}, got {self.start!r}")
        if self.at_b is None:
            object.__setattr__(self, "at_b", "land" if profile.fixed_wing else "loiter")
        if self.at_b not in END_ACTIONS:
            raise InstanceError(f"the action at B must be one of {', '.join(END_ACTIONS)}, got {self.at_b!r}")
        for name, value, low, high in (("acceptance radius", self.acceptance_radius, 0.0, 1e5),
                                       ("arc tolerance", self.arc_tolerance, None, MAX_ARC_TOLERANCE),
                                       ("take-off height", self.takeoff_height, None, 10_000.0)):
            number = value if isinstance(value, (int, float)) and not isinstance(value, bool) else math.nan
            if not math.isfinite(number) or (number < low if low is not None else number <= 0) or number > high:
                bound = "a non-negative" if low is not None else "a positive"
                raise InstanceError(f"{name} must be {bound} number of metres (at most {high / 1000:g} km), got "
                                    f"{value!r}")
        speed = self.airspeed if isinstance(self.airspeed, (int, float)) and not isinstance(self.airspeed, bool) \
            else math.nan
        if not (math.isfinite(speed) and 5.0 <= speed <= 150.0):
            raise InstanceError(f"airspeed must be a number of metres per second in [5, 150], got {self.airspeed!r}")
        if self.max_leg is not None:
            leg = self.max_leg if isinstance(self.max_leg, (int, float)) and not isinstance(self.max_leg, bool) \
                else math.nan
            if not (math.isfinite(leg) and 10.0 <= leg <= 1e7):
                raise InstanceError(f"max leg must be a number of metres in [10, 10,000 km], got {self.max_leg!r}")
        cap = profile.max_acceptance_radius
        if cap is not None and self.acceptance_radius > cap:
            raise InstanceError(f"acceptance radius {self.acceptance_radius:g} m: {profile.named('max_acceptance_radius')}"
                                f" is the most --autopilot {profile.name} takes")

    @property
    def profile(self) -> AutopilotProfile:
        """The autopilot's profile, with ``max_leg`` in place of its own limit when given."""
        profile = AUTOPILOTS[self.autopilot]
        if self.max_leg is not None:
            from dataclasses import replace

            profile = replace(profile, max_leg=float(self.max_leg))
        return profile

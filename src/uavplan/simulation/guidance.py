"""Path following: the guidance law that turns a mission's polyline into bank, climb and speed commands.

The mission is a polyline of waypoints (arc points and split points included), in the field's
local east-north-up metres. :class:`PathFollower` keeps the vehicle's progress along it and
gives, at each guidance step, three commands for the inner loops of the aircraft:

Lateral: L1 guidance (Park, Deyst and How 2004). A reference point sits on the path at a
distance ``l1_distance`` from the vehicle (ahead of the closest point on the path); with
``eta`` the angle from the horizontal velocity to the line of sight to that point, the lateral
acceleration command is ``2 V^2 sin(eta) / L1`` and the bank command ``atan(a / g)``, capped at
``max_bank_deg``. On a straight leg this converges on the line like a PD controller of
cross-track error; on a curve it anticipates the turn.

Vertical: the path's climb angle where the vehicle is, plus ``altitude_gain`` times the height
error (radians per metre), capped at ``max_climb_deg``: the aircraft follows the planned altitude
profile as closely as its climb performance lets it.

Speed: a constant true airspeed ``airspeed`` (m/s).

The follower never switches waypoints by an acceptance radius: it follows the path itself, so
the distance at which each correction point is passed measures the aircraft, not a switching
rule. Pure numpy; the aircraft lives in :mod:`uavplan.simulation.aircraft`.

References
----------
S. Park, J. Deyst and J. P. How, "A new nonlinear guidance logic for trajectory tracking", AIAA
Guidance, Navigation, and Control Conference, 2004, AIAA 2004-4900.

Examples
--------
>>> import numpy as np
>>> follower = PathFollower(np.array([[0.0, 0.0, 100.0], [1000.0, 0.0, 100.0]]), GuidanceLaw())
>>> command = follower.command(np.array([0.0, 20.0, 100.0]), np.array([40.0, 0.0, 0.0]))
>>> command.bank_rad > 0  # 20 m left of the line: bank right, towards it
True
>>> round(command.cross_track_m, 1), round(command.progress_m, 1)
(20.0, 0.0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError

__all__ = ["GuidanceLaw", "GuidanceCommand", "PathFollower", "GRAVITY"]

GRAVITY = 9.80665  # m/s^2


@dataclass(frozen=True)
class GuidanceLaw:
    """Settings of the guidance law (see the module's description).

    Raises
    ------
    ConfigError
        A setting outside its range.
    """

    l1_distance: float = 150.0  # m: the reference point's distance; shorter tracks tighter, longer is calmer
    max_bank_deg: float = 45.0
    airspeed: float = 45.0  # m/s, true airspeed held by the throttle
    max_climb_deg: float = 30.0  # the cap of the climb command: airframes.CLIMB_CAP_DEG, the envelopes' own
    altitude_gain: float = 0.01  # rad of climb per metre of height error

    def __post_init__(self):
        checks = (("l1_distance", 10.0, 10_000.0), ("max_bank_deg", 5.0, 70.0), ("airspeed", 20.0, 120.0),
                  ("max_climb_deg", 1.0, 30.0), ("altitude_gain", 0.0, 1.0))
        for name, low, high in checks:
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and low <= value <= high):
                raise ConfigError(f"guidance {name} must be a number in [{low:g}, {high:g}], got {value!r}")


@dataclass(frozen=True)
class GuidanceCommand:
    """What the guidance asks of the inner loops, and where the vehicle is against the path."""

    bank_rad: float  # positive: right wing down
    climb_rad: float  # flight-path angle, positive up
    airspeed: float  # m/s
    progress_m: float  # horizontal distance along the path to the closest point
    cross_track_m: float  # horizontal distance from the path
    height_error_m: float  # planned height there minus the vehicle's
    finished: bool  # the closest point is the path's end and the vehicle is past it


class PathFollower:
    """Follows a polyline of at least two points with :class:`GuidanceLaw` (see the module)."""

    def __init__(self, points: np.ndarray, law: GuidanceLaw):
        points = np.asarray(points, dtype=float)
        if points.ndim != 2 or points.shape[1] != 3 or len(points) < 2 or not np.isfinite(points).all():
            raise ConfigError(f"a path needs two or more finite (x, y, z) points, got shape {points.shape}")
        steps = np.diff(points, axis=0)
        horizontal = np.hypot(steps[:, 0], steps[:, 1])
        keep = np.concatenate([[True], horizontal > 1e-6])  # a waypoint straight above another adds no course
        self.points = points[keep]
        if len(self.points) < 2:
            raise ConfigError("the path has no horizontal extent")
        steps = np.diff(self.points, axis=0)
        self._lengths = np.hypot(steps[:, 0], steps[:, 1])
        self._start = np.concatenate([[0.0], np.cumsum(self._lengths)])
        self.length = float(self._start[-1])
        self.law = law
        self._segment = 0

    def position_at(self, progress: float) -> np.ndarray:
        """The path's point at ``progress`` metres (horizontal) along it, extended past the end."""
        segment = int(np.clip(np.searchsorted(self._start, progress, side="right") - 1, 0, len(self._lengths) - 1))
        fraction = (progress - self._start[segment]) / self._lengths[segment]
        return self.points[segment] + fraction * (self.points[segment + 1] - self.points[segment])

    def vertex_progress(self, targets: np.ndarray) -> np.ndarray:
        """For each target, the progress (m along the path) of the path's nearest waypoint: where
        along the path a route point the mission flies through lies."""
        targets = np.atleast_2d(np.asarray(targets, dtype=float))
        nearest = np.argmin(np.linalg.norm(self.points[None, :, :] - targets[:, None, :], axis=2), axis=1)
        return self._start[nearest]

    def _closest(self, position: np.ndarray) -> tuple[int, float]:
        """The segment and fraction of the closest point, searched forward from the last one
        (a few segments ahead), so a path that crosses itself is followed in order."""
        best, best_distance, best_fraction = self._segment, math.inf, 0.0
        last = len(self._lengths) - 1
        for segment in range(self._segment, min(self._segment + 8, last) + 1):
            start, end = self.points[segment, :2], self.points[segment + 1, :2]
            fraction = float(np.dot(position[:2] - start, end - start)) / self._lengths[segment] ** 2
            fraction = min(max(fraction, 0.0), 1.0 if segment < last else math.inf)
            distance = float(np.hypot(*(start + fraction * (end - start) - position[:2])))
            if distance < best_distance - 1e-9:
                best, best_distance, best_fraction = segment, distance, fraction
        self._segment = best
        return best, best_fraction

    def command(self, position: np.ndarray, velocity: np.ndarray) -> GuidanceCommand:
        """Commands for a vehicle at ``position`` (m) moving with ``velocity`` (m/s, east-north-up)."""
        law = self.law
        # 1. Where the vehicle is along the path.
        segment, fraction = self._closest(position)
        progress = self._start[segment] + fraction * self._lengths[segment]
        closest = self.position_at(progress)
        cross_track = float(np.hypot(*(closest[:2] - position[:2])))
        # 2. Lateral: the L1 reference point and the bank that steers onto it.
        ahead = math.sqrt(max(law.l1_distance ** 2 - cross_track ** 2, 0.0))
        reference = self.position_at(progress + ahead)
        sight = reference[:2] - position[:2]
        speed = float(np.hypot(velocity[0], velocity[1]))
        eta = math.atan2(velocity[0] * sight[1] - velocity[1] * sight[0], float(np.dot(velocity[:2], sight)))
        acceleration = 2.0 * speed * speed * math.sin(eta) / law.l1_distance
        limit = math.radians(law.max_bank_deg)
        bank = min(max(-math.atan(acceleration / GRAVITY), -limit), limit)  # sight to the left: bank left
        # 3. Vertical: the path's climb here, corrected by the height error.
        step = self.points[segment + 1] - self.points[segment]
        path_climb = math.atan2(step[2], self._lengths[segment])
        height_error = float(closest[2] - position[2])
        climb_limit = math.radians(law.max_climb_deg)
        climb = min(max(path_climb + law.altitude_gain * height_error, -climb_limit), climb_limit)
        finished = segment == len(self._lengths) - 1 and fraction >= 1.0
        return GuidanceCommand(bank, climb, law.airspeed, float(progress), cross_track, height_error, finished)

"""An aircraft's envelope, measured by flying it: the turning radius it holds, the steepest
climb and descent it keeps, and the tracking margin its flights need, over an altitude band.

Every number comes from flights in JSBSim with the flight check's own guidance and inner loops
(:mod:`.aircraft`), at the airframe's airspeed, on short test paths:

- **Turning radius.** A level path of a straight, a 270-degree arc of radius r and a straight,
  at the band's bottom and top, in calm air and in a wind of ``wind_speed`` (the 270 degrees
  meet it from every side). The radius is the smallest r on a grid of ``radius_step`` metres
  whose flights all stay within ``cross_track`` metres of the path.
- **Climb and descent.** A straight path level, then climbing (descending) at an angle g
  through ``height_change`` metres, then level, centred on each height of ``altitudes``; and the
  same climb as a helix of that turning radius. The aircraft keeps g when the height error
  never exceeds ``height_tolerance`` metres and its trend (a least-squares line) does not grow
  by more than ``drift`` metres over the climb's second half (a climb kept only for its first
  600 m, falling further behind on a longer one, is not kept), the airspeed over the climb's
  second half stays
  within ``slower`` below and ``faster`` above its own (a climb flown on the speed it loses,
  or a descent gaining it, is not kept: it runs out; the pull-up and the level-off may trade
  a little speed), and the track within twice ``cross_track`` of the path. The limit is
  the steepest g (to ``resolution`` degrees, found by bisection: an aircraft that keeps g keeps
  every shallower angle) kept at every height, straight and in the helix.
- **Tracking margin.** The most any passing flight at the envelope's edge (the turns of its
  radius; the climbs and descents within 2 degrees of its limits, whose helices are one or
  two turns) flew longer than its path (the track's length from start to end against the
  path's), doubled for what the tests do not fly (turbulence, longer legs), rounded up to
  10 m, at least 20 m. A helix of many turns at shallow angles is flown a little wide (some
  tens of metres a turn on the motorglider); a leg needs such a helix only where it climbs far
  more than its length allows.

The band is the heights the tests flew through. Deterministic: the flights have no
turbulence and no random input.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..errors import ConfigError
from .airframes import CLIMB_CAP_DEG, airframe

__all__ = ["EnvelopeSettings", "measure_envelope", "climb_path", "turn_path"]


@dataclass(frozen=True)
class EnvelopeSettings:
    """What the measurement flies (see the module)."""

    altitudes: tuple[float, ...] | None = None  # None: the airframe's own
    height_change: float = 600.0  # m climbed or descended by each test
    height_tolerance: float = 25.0  # m: the most a kept climb may fall behind its planned height
    drift: float = 2.0  # m: the most it may fall further behind over the climb's second half (steady state)
    slower: float = 3.0  # m/s: the most a kept climb may lose of the airspeed (after the start)
    faster: float = 5.0  # m/s: the most a kept descent may gain
    angles: tuple[float, float] = (1.0, 25.0)  # degrees: the bisection's bracket
    resolution: float = 0.5  # degrees
    radii: tuple[float, float] = (150.0, 1_000.0)  # m: the turning radii tried
    radius_step: float = 25.0
    cross_track: float = 15.0  # m: the most a held turn strays from its path
    wind_speed: float = 10.0  # m/s: the wind a held turn is flown in too
    max_bank_deg: float = 45.0  # the guidance's bank limit
    climb_cap_deg: float = CLIMB_CAP_DEG  # the guidance's climb command cap while measuring (the flight check's)

    def __post_init__(self) -> None:
        if self.altitudes is not None and (not self.altitudes or any(not math.isfinite(value)
                                                                     for value in self.altitudes)):
            raise ConfigError("envelope altitudes must be finite heights in metres")
        if not (0 < self.angles[0] < self.angles[1] < 60 and self.resolution > 0):
            raise ConfigError("envelope angles must be a bracket inside (0, 60) degrees and a positive resolution")


def _straight(start: np.ndarray, heading: np.ndarray, length: float, height_change: float = 0.0) -> np.ndarray:
    end = start + length * heading
    end[2] = start[2] + height_change
    return end


def climb_path(height: float, angle_deg: float, change: float, helix_radius: float = 0.0) -> np.ndarray:
    """A level kilometre and a half, then a climb (a negative ``angle_deg``: a descent) of
    ``change`` metres at ``angle_deg`` (straight, or a helix of ``helix_radius`` turning left),
    then a level kilometre and a half; centred on ``height``."""
    sign = 1.0 if angle_deg > 0 else -1.0
    low = height - sign * change / 2.0
    heading = np.array([1.0, 0.0, 0.0])
    points = [np.array([0.0, 0.0, low]), np.array([1_500.0, 0.0, low])]
    horizontal = change / math.tan(math.radians(abs(angle_deg)))
    if helix_radius > 0:
        steps = max(8, int(math.ceil(horizontal / helix_radius / 0.05)))
        centre = points[-1] + np.array([0.0, helix_radius, 0.0])
        for k in range(1, steps + 1):
            travelled = horizontal * k / steps
            angle = travelled / helix_radius
            points.append(centre + helix_radius * np.array([math.sin(angle), -math.cos(angle), 0.0])
                          + np.array([0.0, 0.0, sign * change * k / steps]))
        end = points[-1]
        heading = np.array([math.cos(horizontal / helix_radius), math.sin(horizontal / helix_radius), 0.0])
    else:
        end = _straight(points[-1], heading, horizontal, sign * change)
        points.append(end)
    points.append(_straight(end, heading, 1_500.0))
    return np.array(points)


def turn_path(height: float, radius: float) -> np.ndarray:
    """A level straight kilometre and a half, a 270-degree left arc of ``radius`` (chords
    within 0.5 m), and a straight kilometre and a half."""
    points = [np.array([0.0, 0.0, height]), np.array([1_500.0, 0.0, height])]
    step = 2.0 * math.acos(max(-1.0, 1.0 - 0.5 / radius))
    count = max(8, int(math.ceil(1.5 * math.pi / step)))
    centre = points[-1] + np.array([0.0, radius, 0.0])
    for k in range(1, count + 1):
        angle = 1.5 * math.pi * k / count
        points.append(centre + radius * np.array([math.sin(angle), -math.cos(angle), 0.0]))
    heading = np.array([math.cos(1.5 * math.pi), math.sin(1.5 * math.pi), 0.0])
    points.append(_straight(points[-1], heading, 1_500.0))
    return np.array(points)


class _Flights:
    """The test flights of one aircraft, each flown once (the same path flown twice is the same
    flight), and the extra length of every flight that passed."""

    def __init__(self, name: str, settings: EnvelopeSettings, progress: Callable[[str], None] | None):
        from ..geodesy import Origin

        from dataclasses import replace

        self.frame = airframe(name)
        self.settings = settings if settings.altitudes is not None else replace(settings,
                                                                                 altitudes=self.frame.altitudes)
        self.origin = Origin(30.0, 114.0, 0.0)
        self.progress = progress
        self.flown = 0
        self.extra: list[tuple[str, float, float]] = []  # (test, angle or radius, extra length)

    def fly(self, path: np.ndarray, wind: float = 0.0, wind_from: float = 0.0):
        from .aircraft import FlightSettings, fly_path

        law = self.frame.law(max_bank_deg=self.settings.max_bank_deg, max_climb_deg=self.settings.climb_cap_deg)
        track = fly_path(path, self.origin, FlightSettings(law=law, aircraft=self.frame.name, wind_speed=wind,
                                                           wind_from_deg=wind_from))
        self.flown += 1
        return track

    def record(self, track, path: np.ndarray, test: str, value: float) -> None:
        flown = float(np.sum(np.linalg.norm(np.diff(track.positions, axis=0), axis=1)))
        planned = float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))
        self.extra.append((test, value, flown - planned))

    def margin(self, radius: float, climb: float, descent: float) -> float:
        """The tracking margin from the flights at the envelope found (see the module)."""
        extras = [extra for test, value, extra in self.extra
                  if (test == "turn" and value == radius) or (test == "climb" and climb - 2.0 <= value <= climb)
                  or (test == "climb" and -descent <= value <= 2.0 - descent)]
        return max(20.0, 10.0 * math.ceil(2.0 * max(extras, default=0.0) / 10.0))

    def say(self, message: str) -> None:
        if self.progress is not None:
            self.progress(message)


def _holds_turn(flights: _Flights, radius: float) -> bool:
    settings = flights.settings
    for height in (min(settings.altitudes), max(settings.altitudes)):
        path = turn_path(height, radius)
        for wind in (0.0, settings.wind_speed):
            track = flights.fly(path, wind, 0.0)
            if track.status != "finished" or float(track.cross_track.max()) > settings.cross_track:
                return False
            flights.record(track, path, "turn", radius)
    return True


def _keeps(flights: _Flights, height: float, angle: float, helix_radius: float) -> bool:
    settings = flights.settings
    path = climb_path(height, angle, settings.height_change, helix_radius)
    track = flights.fly(path)
    horizontal = settings.height_change / math.tan(math.radians(abs(angle)))
    steady = (track.progress >= 1_500.0 + horizontal / 2.0) & (track.progress <= 1_500.0 + horizontal)
    speed = track.airspeed[steady] if steady.any() else track.airspeed
    # Falling behind in the steady half: the flown angle is shallower than g, and a longer
    # climb would fall further behind (the height error is planned minus flown). The trend is
    # a least-squares line over the half, so that a phugoid's swing is not taken for it.
    if steady.sum() >= 3:
        along, error = track.progress[steady], track.height_error[steady]
        trend = float(np.polyfit(along, error, 1)[0]) * float(along[-1] - along[0])
    else:
        trend = 0.0
    behind = (1.0 if angle > 0 else -1.0) * trend
    airspeed = flights.frame.airspeed
    kept = (track.status == "finished" and float(np.abs(track.height_error).max()) <= settings.height_tolerance
            and behind <= settings.drift
            and float(speed.min()) >= airspeed - settings.slower and float(speed.max()) <= airspeed + settings.faster
            and float(track.cross_track.max()) <= 2.0 * settings.cross_track)
    if kept:
        flights.record(track, path, "climb", angle)
    return kept


def _steepest(flights: _Flights, height: float, sign: float, helix_radius: float) -> float:
    """The steepest angle (degrees) kept at ``height`` climbing (``sign`` 1) or descending (-1)."""
    low, high = flights.settings.angles
    if not _keeps(flights, height, sign * low, helix_radius):
        return 0.0
    if _keeps(flights, height, sign * high, helix_radius):
        return high
    while high - low > flights.settings.resolution:
        middle = round((low + high) / 2.0 / flights.settings.resolution) * flights.settings.resolution
        if middle <= low or middle >= high:
            break
        if _keeps(flights, height, sign * middle, helix_radius):
            low = middle
        else:
            high = middle
    return low


def measure_envelope(name: str, settings: EnvelopeSettings = EnvelopeSettings(),
                     progress: Callable[[str], None] | None = None) -> dict:
    """Fly ``name``'s test flights and return its envelope as the aircraft table holds it
    (:meth:`uavplan.aircraft.Aircraft.as_dict`, less ``description``, ``default`` and
    ``measured``), with ``flights``, the number of test flights flown.

    Raises
    ------
    ConfigError
        An unknown airframe, or one that holds no turn within the radii tried.
    """
    flights = _Flights(name, settings, progress)
    settings = flights.settings
    radius = None
    candidate = settings.radii[0]
    while candidate <= settings.radii[1]:
        flights.say(f"{name}: turns of {candidate:g} m")
        if _holds_turn(flights, candidate):
            radius = candidate
            break
        candidate += settings.radius_step
    if radius is None:
        raise ConfigError(f"{name} holds no turn of {settings.radii[0]:g} to {settings.radii[1]:g} m")
    limits = {}
    for sign, key in ((1.0, "max_climb_deg"), (-1.0, "max_descent_deg")):
        steepest = []
        for height in settings.altitudes:
            for helix in (0.0, radius):
                flights.say(f"{name}: {'climbs' if sign > 0 else 'descents'} at {height:,.0f} m"
                            f"{' in a helix' if helix else ''}")
                steepest.append(_steepest(flights, height, sign, helix))
        limits[key] = min(steepest)
    margin = flights.margin(radius, limits["max_climb_deg"], limits["max_descent_deg"])
    half = settings.height_change / 2.0
    return {"name": name, "description": flights.frame.description, "airspeed_mps": flights.frame.airspeed,
            "bank_deg": settings.max_bank_deg,
            "turn_radius_m": radius, **limits, "tracking_margin_m": margin,
            "altitude_band_m": [min(settings.altitudes) - half, max(settings.altitudes) + half],
            "flights": flights.flown}

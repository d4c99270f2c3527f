"""Flying a path in JSBSim: an airframe's flight dynamics, inner loops, and the guidance law on top.

JSBSim (Berndt 2004; https://jsbsim.sourceforge.net) integrates the full six-degree-of-freedom
dynamics of an aircraft model (:mod:`.airframes`: uavplan's own motorglider, the default, or
JSBSim's Cessna 172 ``c172x``) with its engines, aerodynamics, mass and atmosphere. On top of it:

- **Guidance** (:mod:`uavplan.simulation.guidance`) at ``guidance_hz``: bank, climb and airspeed
  commands from L1 path following.
- **Inner loops** at JSBSim's own rate (120 Hz), with each airframe's gains: aileron from the
  bank error (PI, with roll-rate damping), elevator from the flight-path-angle error (PI, with
  pitch-rate damping; the elevator command is negative nose up), throttle of every engine from
  the airspeed error (PI around the trim), and where the airframe has them, spoilers from the
  airspeed above the command (a descent steeper than the glide). When the airspeed falls more
  than a few m/s below the command, the climb command is eased (an aircraft at full throttle
  trades height for speed, not the reverse), so the airframe's real climb performance shows in
  the report as a height error.

The vehicle starts airborne at the path's first point, heading along the first leg, trimmed
at the commanded airspeed where JSBSim's trim finds a trim. Winds (constant, ``wind``) and
turbulence (JSBSim's MIL-F-8785C model, ``turbulence``, drawn from ``seed``) are optional; both
are set after JSBSim's initial conditions are applied, which reset the atmosphere's wind, and
act from the first step. The run is deterministic for a given path, settings and seed.

References
----------
J. S. Berndt, "JSBSim: An open source flight dynamics model in C++", AIAA Modeling and
Simulation Technologies Conference, 2004, AIAA 2004-4923.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..errors import ConfigError, UavplanError
from ..geodesy import Origin, to_geodetic, to_local
from .airframes import Airframe, airframe
from .guidance import GuidanceLaw, PathFollower

__all__ = ["FlightSettings", "FlownTrack", "InnerLoops", "fly_path", "TURBULENCE", "require_jsbsim"]

FEET = 0.3048
KNOTS = 0.514444
#: MIL-F-8785C severities JSBSim's turbulence model takes, by name (0: none).
TURBULENCE = {"none": 0, "light": 3, "moderate": 4, "severe": 6}


def require_jsbsim():
    """The ``jsbsim`` module, or a one-line error saying how to install it."""
    try:
        import jsbsim
    except ImportError:
        raise UavplanError("uavplan simulate needs JSBSim: pip install \"uavplan[sim]\" (or pip install jsbsim)") \
            from None
    return jsbsim


@dataclass(frozen=True)
class FlightSettings:
    """What the simulated flight is flown with (see the module).

    Raises
    ------
    ConfigError
        A setting outside its range.
    """

    law: GuidanceLaw = field(default_factory=GuidanceLaw)
    aircraft: str = "motorglider"
    guidance_hz: float = 10.0
    wind_speed: float = 0.0  # m/s
    wind_from_deg: float = 0.0  # where the wind blows from, degrees clockwise from north
    turbulence: str = "none"
    seed: int = 0
    time_limit_factor: float = 3.0  # give up after this many times the path's length at the airspeed

    def __post_init__(self):
        if self.aircraft not in ("c172x", "motorglider"):
            raise ConfigError(f"aircraft {self.aircraft!r}: the flight check flies the c172x (the bundled "
                              f"JSBSim aircraft with a tuned set of inner loops)")
        if self.turbulence not in TURBULENCE:
            raise ConfigError(f"turbulence {self.turbulence!r}: choose {', '.join(TURBULENCE)}")
        for name, low, high in (("guidance_hz", 1.0, 120.0), ("wind_speed", 0.0, 40.0),
                                ("wind_from_deg", -360.0, 360.0), ("time_limit_factor", 1.2, 20.0)):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and low <= value <= high):
                raise ConfigError(f"{name} must be a number in [{low:g}, {high:g}], got {value!r}")
        if not isinstance(self.seed, int) or isinstance(self.seed, bool) or not 0 <= self.seed < 2**31:
            raise ConfigError(f"seed must be an integer in [0, 2^31), got {self.seed!r}")


@dataclass(frozen=True)
class FlownTrack:
    """The flown path, sampled at the guidance rate: local metres, and what the guidance saw."""

    times: np.ndarray  # s
    positions: np.ndarray  # (n, 3) local metres
    progress: np.ndarray  # m along the path (horizontal)
    cross_track: np.ndarray  # m
    height_error: np.ndarray  # m, planned minus flown
    airspeed: np.ndarray  # m/s, true
    bank_deg: np.ndarray
    status: str  # "finished", "time limit", "lost" (the aircraft left controlled flight) or "stopped"

    def as_dict(self) -> dict:
        return {"status": self.status, "samples": int(len(self.times)), "seconds": float(self.times[-1]),
                "worst_cross_track_m": float(self.cross_track.max()),
                "worst_height_error_m": float(np.abs(self.height_error).max()),
                "lowest_airspeed_m_s": float(self.airspeed.min())}


class InnerLoops:
    """Aileron, elevator, throttle (every engine) and spoilers from bank, climb and airspeed
    commands: PI loops with rate damping, with the airframe's gains."""

    def __init__(self, frame: Airframe, dt: float, throttle_trim: float):
        self.frame, self.gains, self.dt, self.throttle_trim = frame, frame.gains, dt, throttle_trim
        self.bank_sum = self.climb_sum = self.speed_sum = 0.0

    def apply(self, fdm, bank: float, climb: float, airspeed: float, velocity: np.ndarray) -> None:
        gains, dt = self.gains, self.dt
        speed = fdm["velocities/vt-fps"] * FEET  # true airspeed
        phi, roll_rate, pitch_rate = fdm["attitude/phi-rad"], fdm["velocities/p-rad_sec"], fdm["velocities/q-rad_sec"]
        bank_error = bank - phi
        self.bank_sum = min(max(self.bank_sum + bank_error * dt, -0.5), 0.5)
        fdm["fcs/aileron-cmd-norm"] = min(max(gains.bank * bank_error + gains.bank_integral * self.bank_sum
                                              - gains.roll_damping * roll_rate, -1.0), 1.0)
        gamma = math.atan2(velocity[2], max(math.hypot(velocity[0], velocity[1]), 1e-6))
        # a banked turn needs more lift for the same climb: a little more up-elevator
        climb_error = climb - gamma + gains.turn_lift * (1.0 / max(math.cos(phi), 0.3) - 1.0)
        self.climb_sum = min(max(self.climb_sum + climb_error * dt, -0.5), 0.5)
        fdm["fcs/elevator-cmd-norm"] = min(max(-(gains.climb * climb_error + gains.climb_integral * self.climb_sum)
                                               + gains.pitch_damping * pitch_rate, -1.0), 1.0)
        speed_error = airspeed - speed
        self.speed_sum = min(max(self.speed_sum + speed_error * dt, -20.0), 20.0)
        throttle = min(max(self.throttle_trim + gains.speed * speed_error + gains.speed_integral * self.speed_sum
                           + gains.climb_throttle * climb, 0.0), 1.0)
        for engine in range(self.frame.engines):
            fdm[f"fcs/throttle-cmd-norm[{engine}]"] = throttle
        if gains.sideslip or gains.yaw_damping:  # rudder: coordination and a yaw damper
            theta = fdm["attitude/theta-rad"]
            turning = 9.80665 * math.sin(phi) * math.cos(theta) / max(speed, 1.0)  # a coordinated turn's yaw rate
            fdm["fcs/rudder-cmd-norm"] = min(max(gains.yaw_damping * (fdm["velocities/r-rad_sec"] - turning)
                                                 - gains.sideslip * fdm["aero/beta-rad"], -1.0), 1.0)
        if gains.spoilers:  # faster than commanded with the throttle closed: spoilers out
            fdm["fcs/speedbrake-cmd-norm"] = min(max(-gains.spoilers * (speed_error + 1.0), 0.0), 1.0) \
                if throttle <= 0.0 else 0.0


def _start(jsbsim, points: np.ndarray, origin: Origin, settings: FlightSettings, scratch: str):
    """A JSBSim run of the airframe, airborne at the path's first point, trimmed where JSBSim
    can, engines running, wind and turbulence acting.

    The model's own output directive opens a CSV file whatever :meth:`disable_output` says, so
    its output path is ``scratch``, a private temporary folder removed after the flight: nothing
    is written into the user's folders."""
    frame = airframe(settings.aircraft)
    fdm = frame.load(jsbsim, scratch)
    if not fdm.load_model(frame.model):
        raise UavplanError(f"JSBSim could not load the {frame.name} model")
    fdm.disable_output()
    latitude, longitude, height = (float(np.asarray(value)[0]) for value in to_geodetic(points[:1], origin))
    first_leg = points[1] - points[0]
    heading = math.degrees(math.atan2(first_leg[0], first_leg[1])) % 360.0
    fdm["simulation/randomseed"] = settings.seed
    fdm["ic/lat-geod-deg"], fdm["ic/long-gc-deg"] = latitude, longitude
    fdm["ic/h-sl-ft"] = height / FEET
    fdm["ic/psi-true-deg"] = heading
    fdm["ic/vt-kts"] = settings.law.airspeed / KNOTS
    fdm["ic/gamma-deg"] = 0.0
    if not fdm.run_ic():
        raise UavplanError("JSBSim refused the initial conditions")
    fdm["propulsion/set-running"] = -1  # every engine
    for engine in range(frame.engines):
        fdm[f"fcs/throttle-cmd-norm[{engine}]"] = frame.throttle
        if frame.mixture is not None:
            fdm[f"fcs/mixture-cmd-norm[{engine}]"] = frame.mixture  # leaned for altitude
    if frame.trims:
        try:
            fdm["simulation/do_simple_trim"] = 1
        except Exception:  # an untrimmable start still flies: the inner loops take over from the first step
            pass
    _weather(fdm, settings)
    return fdm


def _weather(fdm, settings: FlightSettings) -> None:
    """The wind and the turbulence, set after the initial conditions (run_ic resets the wind)."""
    towards = math.radians(settings.wind_from_deg + 180.0)
    fdm["atmosphere/wind-north-fps"] = settings.wind_speed * math.cos(towards) / FEET
    fdm["atmosphere/wind-east-fps"] = settings.wind_speed * math.sin(towards) / FEET
    if TURBULENCE[settings.turbulence]:
        fdm["atmosphere/turb-type"] = 3  # MIL-F-8785C, as JSBSim's ttMilspec
        fdm["atmosphere/turbulence/milspec/windspeed_at_20ft_fps"] = max(settings.wind_speed, 5.0) / FEET
        fdm["atmosphere/turbulence/milspec/severity"] = TURBULENCE[settings.turbulence]


def fly_path(points: np.ndarray, origin: Origin, settings: FlightSettings = FlightSettings(),
             progress: Callable[[float, float], None] | None = None, switch: Callable | None = None) -> FlownTrack:
    """Fly the polyline ``points`` (local metres around ``origin``) and return the track;
    ``progress(done_m, total_m)`` hears how far along the path the aircraft is, once a second
    of simulated flight. ``switch(time, position, command)`` may hand over to another path in
    flight (a continuation: see :mod:`.policy_flight`).

    Raises
    ------
    UavplanError
        JSBSim is not installed or refuses the start.
    ConfigError
        A path of fewer than two distinct points.
    """
    import tempfile

    jsbsim = require_jsbsim()
    follower = PathFollower(points, settings.law)
    with tempfile.TemporaryDirectory(prefix="uavplan-jsbsim-") as scratch:
        fdm = _start(jsbsim, follower.points, origin, settings, scratch)
        try:
            return _fly(fdm, follower, origin, settings, progress, switch)
        finally:
            del fdm  # closes the model's output file before its folder goes


def _fly(fdm, follower: PathFollower, origin: Origin, settings: FlightSettings, progress,
         switch: Callable | None = None) -> FlownTrack:
    """The guidance loop: guidance steps, inner-loop steps between them, the track.

    ``switch(time, position, command)``, where given, is asked at every guidance step whether
    to fly another path from here on: it returns None, the new path's :class:`PathFollower`
    (the recorded progress then goes on from where the old path's stopped), or ``"stop"`` to
    end the flight there (status ``stopped``)."""
    dt = fdm.get_delta_t()
    steps = max(1, int(round(1.0 / (settings.guidance_hz * dt))))
    loops = InnerLoops(airframe(settings.aircraft), dt, float(fdm["fcs/throttle-cmd-norm[0]"]))
    time_limit = settings.time_limit_factor * follower.length / settings.law.airspeed + 120.0
    rows, status = [], "time limit"
    offset = 0.0  # the progress flown on the paths before this one

    def here() -> np.ndarray:
        return to_local(fdm["position/lat-geod-deg"], fdm["position/long-gc-deg"], fdm["position/h-sl-ft"] * FEET,
                        origin)[0]

    position = here()
    first_leg = follower.points[1, :2] - follower.points[0, :2]
    velocity = settings.law.airspeed * np.array([*first_leg / np.hypot(*first_leg), 0.0])
    while fdm.get_sim_time() < time_limit:
        # 1. Guidance at its own rate, from the position in the field's frame (on a new path
        #    where the switch says so).
        command = follower.command(position, velocity)
        if switch is not None:
            replacement = switch(fdm.get_sim_time(), position, command)
            if isinstance(replacement, str):  # "stop": the flight ends here
                rows.append((fdm.get_sim_time(), *position, offset + command.progress_m, command.cross_track_m,
                             command.height_error_m, fdm["velocities/vt-fps"] * FEET,
                             math.degrees(fdm["attitude/phi-rad"])))
                status = "stopped"
                break
            if replacement is not None:
                offset += command.progress_m
                follower = replacement
                time_limit = fdm.get_sim_time() + settings.time_limit_factor * follower.length / \
                    settings.law.airspeed + 120.0
                command = follower.command(position, velocity)
        rows.append((fdm.get_sim_time(), *position, offset + command.progress_m, command.cross_track_m,
                     command.height_error_m, fdm["velocities/vt-fps"] * FEET, math.degrees(fdm["attitude/phi-rad"])))
        if progress is not None and len(rows) % max(1, int(settings.guidance_hz)) == 0:
            progress(offset + command.progress_m, offset + follower.length)
        if command.finished:
            status = "finished"
            break
        if not math.isfinite(position[2]) or abs(command.cross_track_m) > 5_000 or fdm["velocities/vt-fps"] * FEET < 15:
            status = "lost"
            break
        slow = settings.law.airspeed - 4.0 - fdm["velocities/vt-fps"] * FEET
        climb = command.climb_rad - 0.02 * max(0.0, slow)
        # 2. The inner loops at JSBSim's rate, holding the commands until the next guidance step.
        for _ in range(steps):
            air = np.array([fdm["velocities/v-east-fps"], fdm["velocities/v-north-fps"],
                            -fdm["velocities/v-down-fps"]]) * FEET
            loops.apply(fdm, command.bank_rad, climb, command.airspeed, air)
            fdm.run()
        # 3. The new position; the velocity over the step, in the field's frame.
        previous, position = position, here()
        velocity = (position - previous) / (steps * dt)
    table = np.array(rows, dtype=float)
    return FlownTrack(table[:, 0], table[:, 1:4], table[:, 4], table[:, 5], table[:, 6], table[:, 7], table[:, 8],
                      status)

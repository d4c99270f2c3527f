"""The airframes the flight check flies, and how each is started and controlled.

An :class:`Airframe` is a JSBSim model (bundled with the ``jsbsim`` package, or one of
uavplan's own in ``airframes/``) with what flying it needs: its engines, whether it has a
mixture to lean and spoilers to descend with, and the gains of the inner loops of
:mod:`.aircraft`. Its envelope (turning radius, climb and descent limits, tracking margin,
altitude band) is measured by :mod:`.envelope` and kept in :mod:`uavplan.aircraft`'s table.

``motorglider`` is uavplan's own (``airframes/motorglider/motorglider.xml``: every number and
why is in its header): a 350 kg electric motorglider UAV that flies 45 m/s true from sea level
to 10 km, the competition fields' heights. ``c172x`` is JSBSim's Cessna 172, the flight check's
first aircraft: a light aircraft whose piston engine has little power left at 5 km.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..errors import ConfigError

__all__ = ["LoopGains", "Airframe", "AIRFRAMES", "airframe", "OWN_AIRFRAMES", "CLIMB_CAP_DEG"]

#: The folder of uavplan's own JSBSim models (aircraft in subfolders, engines in ``engine``).
OWN_AIRFRAMES = Path(__file__).parent / "airframes"

#: The most (degrees) the guidance commands the flight path up or down: the flight check flies
#: with the cap the envelopes are measured with (envelope.EnvelopeSettings.climb_cap_deg).
CLIMB_CAP_DEG = 30.0


@dataclass(frozen=True)
class LoopGains:
    """Gains of the inner loops (:class:`uavplan.simulation.aircraft.InnerLoops`)."""

    bank: float = 2.0  # aileron per radian of bank error
    bank_integral: float = 0.3
    roll_damping: float = 0.3  # aileron per rad/s of roll rate
    climb: float = 3.0  # elevator per radian of flight-path error
    climb_integral: float = 1.0
    pitch_damping: float = 0.5  # elevator per rad/s of pitch rate
    turn_lift: float = 0.05  # extra climb command per unit of (1/cos(bank) - 1)
    speed: float = 0.1  # throttle per m/s of airspeed error
    speed_integral: float = 0.02
    climb_throttle: float = 0.0  # throttle fed forward per radian of commanded climb (power before speed is lost)
    spoilers: float = 0.0  # spoiler per m/s of airspeed above the command (0: none)
    sideslip: float = 0.0  # rudder per radian of sideslip (turn coordination; 0: no rudder)
    yaw_damping: float = 0.0  # rudder per rad/s of yaw rate beyond a coordinated turn's (a yaw damper)


@dataclass(frozen=True)
class Airframe:
    """A JSBSim model and what flying it takes (see the module).

    Attributes
    ----------
    name : str
        As ``--aircraft`` spells it.
    model : str
        JSBSim's name of the model.
    own : bool
        One of uavplan's models (``airframes/``), else one bundled with ``jsbsim``.
    engines : int
        Engines to start and throttle.
    mixture : float or None
        The mixture of a piston engine, leaned for altitude (None: no mixture).
    gains : LoopGains
    throttle : float
        Throttle at the start, before the loops take over.
    trims : bool
        Whether JSBSim's trim finds its trim (an electric motor's propeller speed has no steady
        state for the trim to solve: the loops settle it in the first seconds instead).
    airspeed : float
        The true airspeed it is flown at (m/s).
    l1_distance : float
        The L1 distance its path following uses (m): long enough that the lateral loop does
        not outrun its roll response.
    altitudes : tuple of float
        The heights (m) its envelope is measured at (:mod:`.envelope`): where it flies.
    description : str
        What it is, in a line.
    """

    name: str
    model: str
    own: bool
    engines: int
    mixture: float | None
    gains: LoopGains
    throttle: float = 0.5
    trims: bool = True
    airspeed: float = 45.0
    l1_distance: float = 150.0
    altitudes: tuple[float, ...] = (400.0, 2_500.0, 5_000.0, 7_500.0, 9_900.0)
    description: str = ""

    def law(self, **changes):
        """The guidance law it is flown with (:class:`~uavplan.simulation.guidance.GuidanceLaw`),
        with ``changes`` in place of its own values."""
        from .guidance import GuidanceLaw

        # The climb command's cap is the one the envelope was measured with (EnvelopeSettings'
        # climb_cap_deg): a cap below the measured limits would hold a planned descent at the
        # limit shallower than planned, and the aircraft would fall behind for the whole leg.
        values = {"airspeed": self.airspeed, "l1_distance": self.l1_distance, "max_climb_deg": CLIMB_CAP_DEG}
        values.update({key: value for key, value in changes.items() if value is not None})
        return GuidanceLaw(**values)

    def load(self, jsbsim, scratch: str):
        """A JSBSim run of the model, its outputs in ``scratch`` (a private folder)."""
        jsbsim.FGJSBBase().debug_lvl = 0  # no start-up banner on standard output
        if self.own:
            fdm = jsbsim.FGFDMExec(str(OWN_AIRFRAMES))
            fdm.set_aircraft_path(".")
            fdm.set_engine_path("engine")
            fdm.set_systems_path("systems")
        else:
            fdm = jsbsim.FGFDMExec(None)  # None: the aircraft bundled with the jsbsim package
        fdm.set_debug_level(0)
        fdm.set_output_path(scratch)
        return fdm


#: The airframes the flight check flies, by name.
AIRFRAMES = {
    # The motorglider's roll is slow at 10 km (a fifth of sea level's air density at the same true
    # airspeed): a stiffer bank loop with less roll damping keeps the L1 loop from rocking; the
    # rudder coordinates turns and damps its weak Dutch roll.
    "motorglider": Airframe("motorglider", "motorglider", own=True, engines=2, mixture=None,
                            gains=LoopGains(bank=4.0, bank_integral=0.3, roll_damping=0.6, climb=3.0,
                                            climb_integral=1.0, pitch_damping=1.5, turn_lift=0.05, speed=0.08,
                                            speed_integral=0.02, climb_throttle=2.0, spoilers=0.3, sideslip=2.0,
                                            yaw_damping=1.0),
                            throttle=0.35, trims=False, airspeed=45.0, l1_distance=250.0,
                            description="uavplan's 350 kg electric motorglider UAV, 45 m/s from sea level to 10 km"),
    # The c172x's envelope is measured where a piston light aircraft flies at 45 m/s.
    "c172x": Airframe("c172x", "c172x", own=False, engines=1, mixture=0.87, gains=LoopGains(), throttle=0.7,
                      altitudes=(400.0, 1_500.0, 2_500.0, 3_500.0),
                      description="JSBSim's Cessna 172 (c172x), a piston light aircraft"),
}


def airframe(name: str) -> Airframe:
    """The airframe called ``name``.

    Raises
    ------
    ConfigError
        An unknown name.
    """
    if name not in AIRFRAMES:
        raise ConfigError(f"aircraft {name!r}: the flight check flies {', '.join(AIRFRAMES)}")
    return AIRFRAMES[name]

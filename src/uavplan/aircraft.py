"""The aircraft the flight check can fly, and their envelopes: what each can fly, as measured.

An :class:`Aircraft` is a flight model taken from a real airframe: the turning radius it
holds at its airspeed, the steepest climb and descent it keeps, the tracking margin its
flights need, and the band of heights over which those hold. ``--aircraft NAME`` plans with
them (flags given beside it take their place, but never beyond what the aircraft can do).

The numbers are not written by hand: ``uavplan aircraft measure NAME`` flies the aircraft in
JSBSim (:mod:`uavplan.simulation.envelope`) and writes them, with the command, the machine and
the date, into the table this module reads (``data/aircraft.json``). This module knows no
flight dynamics: it reads that table.

Examples
--------
>>> from uavplan.aircraft import aircraft, default_aircraft
>>> default_aircraft().name
'motorglider'
>>> sorted(aircraft("motorglider").flight_options())
['max_climb', 'max_descent', 'tracking_margin', 'turn_radius']
"""

from __future__ import annotations

import functools
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from .errors import InstanceError

__all__ = ["Aircraft", "aircraft", "aircraft_table", "default_aircraft", "TABLE"]

#: The measured envelopes (written by ``uavplan aircraft measure``).
TABLE = Path(__file__).parent / "data" / "aircraft.json"


@dataclass(frozen=True)
class Aircraft:
    """One aircraft's envelope.

    Attributes
    ----------
    name : str
        As ``--aircraft`` spells it.
    description : str
        What it is, in a line.
    default : bool
        The aircraft the flight check flies when none is named.
    airspeed_mps : float
        The true airspeed it is flown at (m/s).
    bank_deg : float
        The bank its turning radius is flown at (the guidance keeps the rest for wind).
    turn_radius_m : float
        The tightest turn it holds on a planned path at that airspeed and bank (m).
    max_climb_deg, max_descent_deg : float
        The steepest climb and descent it keeps on a planned path at that airspeed, throughout
        the altitude band (flight-path angles, degrees).
    tracking_margin_m : float
        Metres a leg may be flown longer than planned (the flights it was measured on, with room).
    altitude_band_m : (float, float)
        The heights (m above sea level) over which these limits were measured and hold.
    measured : dict
        How they were measured: the command, the date, the machine, JSBSim's version.
    """

    name: str
    description: str
    default: bool
    airspeed_mps: float
    bank_deg: float
    turn_radius_m: float
    max_climb_deg: float
    max_descent_deg: float
    tracking_margin_m: float
    altitude_band_m: tuple[float, float]
    measured: dict = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        for name in ("airspeed_mps", "bank_deg", "turn_radius_m", "max_climb_deg", "max_descent_deg",
                     "tracking_margin_m"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
                raise InstanceError(f"aircraft {self.name}: {name} must be a non-negative number, got {value!r}")
        low, high = self.altitude_band_m
        if not low < high:
            raise InstanceError(f"aircraft {self.name}: its altitude band must run upward, got {low}..{high}")

    def flight_options(self) -> dict:
        """The flight-model options it sets (:class:`~uavplan.model.FlightModel`'s names)."""
        return {"turn_radius": self.turn_radius_m, "max_climb": self.max_climb_deg,
                "max_descent": self.max_descent_deg, "tracking_margin": self.tracking_margin_m}

    def heights_outside(self, heights) -> list[float]:
        """Those of ``heights`` (m) outside its altitude band."""
        low, high = self.altitude_band_m
        return [float(height) for height in heights if not low <= float(height) <= high]

    def as_dict(self) -> dict:
        """The entry of ``uavplan aircraft --json`` (and of the table)."""
        return {"name": self.name, "description": self.description, "default": self.default,
                "airspeed_mps": self.airspeed_mps, "bank_deg": self.bank_deg, "turn_radius_m": self.turn_radius_m,
                "max_climb_deg": self.max_climb_deg, "max_descent_deg": self.max_descent_deg,
                "tracking_margin_m": self.tracking_margin_m, "altitude_band_m": list(self.altitude_band_m),
                "measured": dict(self.measured)}

    @classmethod
    def from_dict(cls, data: dict) -> "Aircraft":
        keys = ("name", "description", "default", "airspeed_mps", "bank_deg", "turn_radius_m", "max_climb_deg",
                "max_descent_deg", "tracking_margin_m", "altitude_band_m")
        missing = [key for key in keys if key not in data]
        if missing:
            raise InstanceError(f"aircraft entry {data.get('name', '?')!r}: no {missing[0]}")
        return cls(**{key: data[key] for key in keys if key != "altitude_band_m"},
                   altitude_band_m=tuple(float(value) for value in data["altitude_band_m"]),
                   measured=dict(data.get("measured") or {}))


@functools.lru_cache(maxsize=4)
def _read(path: str) -> tuple[Aircraft, ...]:
    data = json.loads(Path(path).read_text(encoding="utf-8"))
    return tuple(Aircraft.from_dict(item) for item in data["aircraft"])


def aircraft_table(path: str | Path | None = None) -> tuple[Aircraft, ...]:
    """Every aircraft of the table, the default first."""
    return tuple(sorted(_read(str(path or TABLE)), key=lambda item: not item.default))


def aircraft(name: str) -> Aircraft:
    """The aircraft called ``name``.

    Raises
    ------
    InstanceError
        An unknown name (the message lists the known ones).
    """
    table = {item.name: item for item in aircraft_table()}
    if name not in table:
        import difflib

        close = difflib.get_close_matches(str(name), table, n=1)
        hint = f" (did you mean {close[0]}?)" if close else ""
        raise InstanceError(f"no aircraft {name!r}{hint}; known: {', '.join(table)} (uavplan aircraft)")
    return table[name]


def default_aircraft() -> Aircraft:
    """The aircraft the flight check flies when none is named."""
    return next(item for item in aircraft_table() if item.default)

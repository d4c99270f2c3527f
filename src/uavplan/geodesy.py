"""A field's place on the Earth: local east-north-up metres and WGS84 latitude, longitude and
height.

uavplan solves in a flat Cartesian field (x east, y north, z up, metres). An :class:`Origin`
puts the field's (0, 0, 0) at a WGS84 latitude, longitude and ellipsoidal height. There are
two ways to map the rest of the field, and they differ by the Earth's curvature
(:data:`ALTITUDE_MODES`):

``tangent`` (the default)
    The field is the east-north-up tangent plane at the origin, and a local point is the point
    of space it names. Every solved 3-D length stays exact on the Earth. The plane's "up" leans
    away from the local vertical as the field goes on: its height above the ellipsoid grows as
    about ``d^2 / (2 R)``, so 100 km from the origin a point at z = 0 is some 785 m above the
    origin's level. Exported heights are that point's height (above the ellipsoid, or above the
    origin's height).
``level``
    Horizontal positions are those of the tangent plane, and the height is the origin's height
    plus z. The UAV holds the field's z above the origin's level everywhere, as an autopilot
    flying "relative altitude" does. Legs then differ from the planned lengths by the
    curvature: tens of centimetres per 10 km leg near the origin, metres far from it. The
    exports report the difference.

Conversions use pymap3d (pure Python, no compiled parts, maintained; its ``enu2geodetic`` and
``geodetic2enu`` are exact on the WGS84 ellipsoid, to better than a micrometre here). pyproj
would do the same through PROJ, at the cost of a binary dependency and its data files.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import InstanceError

__all__ = ["Origin", "at_height", "ALTITUDE_MODES", "HEIGHT_RANGE", "parse_origin", "to_geodetic", "to_local",
           "curvature_drop", "check_heights"]

ALTITUDE_MODES = ("tangent", "level")
#: Mean Earth radius (m), for the curvature estimates in messages only.
EARTH_RADIUS = 6_371_008.8
#: Heights above the WGS84 ellipsoid a placed field may reach (m): from below the lowest
#: land (the Dead Sea shore, about -430 m above sea level, and the geoid's -106 m) to the
#: top of the stratosphere, where no UAV this model describes flies.
HEIGHT_RANGE = (-1_000.0, 50_000.0)


@dataclass(frozen=True)
class Origin:
    """Where a field's local (0, 0, 0) lies: WGS84 latitude and longitude (degrees),
    ellipsoidal height (m), and how the rest of the field is mapped (``altitude``: one of
    :data:`ALTITUDE_MODES`).

    Raises
    ------
    InstanceError
        A latitude outside [-90, 90], a longitude outside [-180, 180], a height that is not
        finite, or an unknown altitude mode.

    Examples
    --------
    >>> Origin(30.0, 110.0, 0.0)
    Origin(latitude=30.0, longitude=110.0, altitude=0.0, mode='tangent')
    """

    latitude: float
    longitude: float
    altitude: float = 0.0
    mode: str = "tangent"

    def __post_init__(self) -> None:
        for name in ("latitude", "longitude", "altitude"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise InstanceError(f"origin {name} must be a finite number, got {value!r}")
            object.__setattr__(self, name, float(value))
        if not -90.0 <= self.latitude <= 90.0:
            raise InstanceError(f"origin latitude must lie in [-90, 90] degrees, got {self.latitude}")
        if not -180.0 <= self.longitude <= 180.0:
            raise InstanceError(f"origin longitude must lie in [-180, 180] degrees, got {self.longitude}")
        low, high = HEIGHT_RANGE
        if not low <= self.altitude <= high:
            raise InstanceError(f"origin height must lie in [{low:,.0f}, {high:,.0f}] m above the WGS84 ellipsoid, "
                                f"got {self.altitude:,g} m")
        if self.mode not in ALTITUDE_MODES:
            raise InstanceError(f"altitude mode must be one of {', '.join(ALTITUDE_MODES)}, got {self.mode!r}")

    def as_dict(self) -> dict:
        return {"latitude": self.latitude, "longitude": self.longitude, "altitude_m": self.altitude,
                "altitude_mode": self.mode}

    @classmethod
    def from_dict(cls, data: dict) -> "Origin":
        return cls(data["latitude"], data["longitude"], data.get("altitude_m", 0.0), data.get("altitude_mode", "tangent"))

    def with_mode(self, mode: str) -> "Origin":
        return Origin(self.latitude, self.longitude, self.altitude, mode)


def parse_origin(text: str, mode: str = "tangent", what: str = "--origin") -> Origin:
    """``LAT,LON[,ALT]`` (degrees, degrees, metres above the WGS84 ellipsoid) as an Origin.

    Raises
    ------
    InstanceError

    Examples
    --------
    >>> parse_origin("30.5, 110.25, 120").altitude
    120.0
    """
    parts = [part.strip() for part in str(text).split(",")]
    if len(parts) not in (2, 3) or not all(parts):
        raise InstanceError(f"{what} needs LAT,LON or LAT,LON,ALT (degrees, metres), got {text!r}")
    try:
        values = [float(part) for part in parts]
    except ValueError:
        raise InstanceError(f"{what} needs numbers LAT,LON[,ALT], got {text!r}") from None
    try:
        return Origin(*values, mode=mode) if len(values) == 3 else Origin(values[0], values[1], 0.0, mode)
    except InstanceError as error:  # the Origin speaks of an origin; name the option it came from
        message = str(error)
        raise InstanceError(f"{what}: {message[len('origin '):]}" if message.startswith("origin ")
                            else f"{what}: {message}") from None


def check_heights(heights: np.ndarray, what: str = "the placed field") -> None:
    """Refuse heights (m above the ellipsoid) outside :data:`HEIGHT_RANGE`, naming the first.

    Raises
    ------
    InstanceError
    """
    heights = np.asarray(heights, dtype=np.float64)
    low, high = HEIGHT_RANGE
    outside = np.flatnonzero(~((heights >= low) & (heights <= high)))
    if outside.size:
        first = int(outside[0])
        raise InstanceError(f"{what}: point {first} would be {heights[first]:,.1f} m above the WGS84 ellipsoid, "
                            f"outside [{low:,.0f}, {high:,.0f}] m (check --origin's height and the field's z)")


def to_geodetic(points: np.ndarray, origin: Origin) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Latitudes, longitudes (degrees) and ellipsoidal heights (m) of local ``points`` (n, 3)."""
    import pymap3d

    points = np.atleast_2d(np.asarray(points, dtype=np.float64))
    east, north, up = points[:, 0], points[:, 1], points[:, 2]
    if origin.mode == "tangent":
        return pymap3d.enu2geodetic(east, north, up, origin.latitude, origin.longitude, origin.altitude)
    latitude, longitude, _ = pymap3d.enu2geodetic(east, north, np.zeros_like(up), origin.latitude, origin.longitude,
                                                  origin.altitude)
    return latitude, longitude, origin.altitude + up


def at_height(x: float, y: float, height: float, origin: Origin) -> np.ndarray:
    """The local point (x, y, z) whose ellipsoidal height is ``height``: in ``tangent`` mode the
    plane's up leans from the vertical, so z is found by a few Newton steps (each height error
    moves it along the plane's up, nearly the vertical).

    Examples
    --------
    >>> origin = Origin(30.5, 114.3, 50.0)
    >>> point = at_height(0.0, 50_000.0, 50.0, origin)
    >>> round(float(point[2]), 1), round(float(to_geodetic(point[None, :], origin)[2][0]), 6)
    (-196.8, 50.0)
    """
    z = float(height - origin.altitude)
    for _ in range(4):
        _, _, reached = to_geodetic(np.array([[x, y, z]]), origin)
        miss = float(height - np.asarray(reached)[0])
        z += miss
        if abs(miss) < 1e-9:
            break
    return np.array([float(x), float(y), z])


def to_local(latitude, longitude, height, origin: Origin) -> np.ndarray:
    """Local east-north-up metres (n, 3) of WGS84 positions: the inverse of :func:`to_geodetic`."""
    import pymap3d

    latitude = np.atleast_1d(np.asarray(latitude, dtype=np.float64))
    longitude = np.atleast_1d(np.asarray(longitude, dtype=np.float64))
    height = np.atleast_1d(np.asarray(height, dtype=np.float64))
    if origin.mode == "tangent":
        east, north, up = pymap3d.geodetic2enu(latitude, longitude, height, origin.latitude, origin.longitude,
                                               origin.altitude)
        return np.column_stack([east, north, up])
    # level: find the height at which the position meets the tangent plane (up = 0); its east and
    # north are the point's, its z the height above the origin's.
    plane = np.full_like(latitude, origin.altitude)
    for _ in range(8):
        east, north, up = pymap3d.geodetic2enu(latitude, longitude, plane, origin.latitude, origin.longitude,
                                               origin.altitude)
        plane = plane - up
        if np.all(np.abs(up) < 1e-9):
            break
    return np.column_stack([east, north, height - origin.altitude])


def curvature_drop(distance: float) -> float:
    """How far (m) the tangent plane rises above the origin's level ``distance`` metres away."""
    return math.hypot(EARTH_RADIUS, distance) - EARTH_RADIUS

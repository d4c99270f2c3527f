"""The concerns an :class:`~uavplan.instance.Instance` bundles, each with one home.

- the *field*: points, kinds, ids, limits and where the limits came from
  (:class:`uavplan.instance.Instance` itself, with :class:`uavplan.instance.Limits`);
- the *flight model*, :class:`FlightModel`: straight legs, or a minimum turning radius (arc
  plus tangent) with an optional heading at A, and optional climb and descent limits (a leg
  steeper than the limit is flown with a helix);
- the *reliability model*, :class:`Reliability`: what an unreliable correction does (the
  per-point flags are the field's);
- the *placement* on the Earth, :class:`uavplan.geodesy.Origin`, which changes no solve.

``instance.flight``, ``instance.reliability`` and ``instance.origin`` give them;
``instance.with_flight(...)`` and ``instance.with_reliability(...)`` change one alone.

Examples
--------
>>> from uavplan.model import FlightModel, Reliability
>>> FlightModel(200).name, FlightModel().name, FlightModel(0, (1, 0, 0)).turning
('turning', 'straight', False)
>>> FlightModel(200, max_climb=10, max_descent=10).describe()
'turn radius 200 m, level turns, climb and descent at most 10 degrees'
>>> Reliability(p_success=0.8, fail_residual=5).describe()
'p_success=0.8, fail_residual=5'
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import InstanceError

__all__ = ["FLIGHT_MODELS", "FlightModel", "Reliability", "MAX_PATH_ANGLE", "MAX_TURN_RADIUS", "MAX_TRACKING_MARGIN"]

#: The flight models: straight legs, or legs flown with a minimum turning radius (arc plus
#: tangent). :attr:`FlightModel.name` says which one a field is flown in.
FLIGHT_MODELS = ("straight", "turning")

#: Flight-path limits are angles above 0 and below this many degrees.
MAX_PATH_ANGLE = 90.0
#: The largest turning radius and tracking margin (m): 1,000 km, well beyond any field's extent.
MAX_TURN_RADIUS = 1e6
MAX_TRACKING_MARGIN = 1e6


@dataclass(frozen=True)
class FlightModel:
    """How legs are flown.

    Parameters
    ----------
    turn_radius : float
        Minimum turning radius R in metres; 0 selects straight legs.
    initial_heading : tuple of 3 floats or None
        Heading at A with a turning radius (normalised); None leaves it free (first leg straight).
    approximate_turns : bool
        Use the paper's Eq. (6) leg length (turn angle taken as w) instead of the exact one.
    tracking_margin : float
        Metres each leg may be flown longer than planned (a vehicle off its path, a waypoint
        passed within its acceptance radius): the errors grow by ``(leg + margin) * delta``
        on every leg, so every check holds for such a flight. The length is still the planned one.
    max_climb, max_descent : float or None
        The steepest flight-path angle (degrees above 0 and below 90) at which the vehicle
        climbs, and descends; None (default) sets no limit. With either, a leg steeper than the
        limit is flown with a helix at the limit angle, and turns are level (the Dubins
        airplane; docs/model.md, "Climb and descent limits").

    Raises
    ------
    InstanceError
        A negative or non-finite radius or margin, a heading that is not a non-zero 3-vector
        (with limits: one with a horizontal part), a limit outside (0, 90) degrees, or the
        Eq. 6 approximation with limits.
    """

    turn_radius: float = 0.0
    initial_heading: tuple[float, float, float] | None = None
    approximate_turns: bool = False
    tracking_margin: float = 0.0
    max_climb: float | None = None
    max_descent: float | None = None

    def __post_init__(self) -> None:
        radius = finite_number(self.turn_radius)
        if radius is None or radius < 0 or radius > MAX_TURN_RADIUS:
            raise InstanceError(f"turn radius must be a non-negative number of metres (at most 1,000 km), got "
                                f"{self.turn_radius!r}")
        heading = self.initial_heading
        if heading is not None:
            import numpy as np  # here, not at the top: a help text or a bad argument needs no numpy

            try:
                heading = np.asarray(heading, dtype=np.float64)
            except (TypeError, ValueError):
                heading = np.zeros(0)
            norm = float(np.linalg.norm(heading)) if heading.shape == (3,) else 0.0
            if heading.shape != (3,) or not math.isfinite(norm) or norm == 0:
                raise InstanceError(f"initial heading must be a non-zero 3-vector, got {self.initial_heading!r}")
            heading = tuple(float(c) / norm for c in heading)
        margin = finite_number(self.tracking_margin)
        if margin is None or margin < 0 or margin > MAX_TRACKING_MARGIN:
            raise InstanceError(f"tracking margin must be a non-negative number of metres (at most 1,000 km), got "
                                f"{self.tracking_margin!r}")
        for name in ("max_climb", "max_descent"):
            value = getattr(self, name)
            if value is None:
                continue
            angle = finite_number(value)
            if angle is None or not 0.0 < angle < MAX_PATH_ANGLE:
                what = "climb" if name == "max_climb" else "descent"
                raise InstanceError(f"{what} limit must be an angle in degrees above 0 and below 90, got {value!r}")
            object.__setattr__(self, name, angle)
        limited = self.max_climb is not None or self.max_descent is not None
        if limited and self.approximate_turns:
            raise InstanceError("the Eq. 6 approximation (approximate turns) is the competition's turn model; it does "
                                "not combine with climb and descent limits")
        if limited and heading is not None and math.hypot(heading[0], heading[1]) < 1e-9:
            raise InstanceError(f"with climb and descent limits the heading at A must have a horizontal part (turns "
                                f"are level), got {self.initial_heading!r}")
        object.__setattr__(self, "turn_radius", radius)
        object.__setattr__(self, "initial_heading", heading)
        object.__setattr__(self, "approximate_turns", bool(self.approximate_turns))
        object.__setattr__(self, "tracking_margin", margin)

    @property
    def turning(self) -> bool:
        """Whether legs are flown with turns (a radius above 0): the one predicate of the flight
        model (a heading at A without a radius flies straight legs)."""
        return self.turn_radius > 0

    @property
    def name(self) -> str:
        """``turning`` or ``straight`` (one of :data:`FLIGHT_MODELS`)."""
        return "turning" if self.turning else "straight"

    @property
    def limited(self) -> bool:
        """Whether a climb or descent limit is set: the one predicate of the flight-path limits."""
        return self.max_climb is not None or self.max_descent is not None

    @property
    def limit_degrees(self) -> tuple[float, float]:
        """(climb, descent) limits as the compiled core takes them: 90 where there is none."""
        return (MAX_PATH_ANGLE if self.max_climb is None else self.max_climb,
                MAX_PATH_ANGLE if self.max_descent is None else self.max_descent)

    def as_dict(self) -> dict:
        """The flight model in the JSON contract (a result's ``flight_model``; docs/json.md)."""
        return {"turn_radius_m": self.turn_radius,
                "initial_heading": list(self.initial_heading) if self.initial_heading else None,
                "approximate_turns": self.approximate_turns, "tracking_margin_m": self.tracking_margin,
                "max_climb_deg": self.max_climb, "max_descent_deg": self.max_descent}

    @classmethod
    def from_dict(cls, data) -> "FlightModel":
        """The flight model a result's ``flight_model`` records; what it leaves out keeps its
        default (results written before a key existed read as they were planned).

        Raises
        ------
        InstanceError
            A value out of range, or ``data`` not a mapping.
        """
        if data is None:
            data = {}
        if not isinstance(data, dict):
            raise InstanceError(f"flight_model must be an object, got {type(data).__name__}")
        heading = data.get("initial_heading")
        try:
            heading = tuple(heading) if heading else None
        except TypeError:
            raise InstanceError(f"initial_heading must be three numbers, got {heading!r}") from None
        return cls(data.get("turn_radius_m", 0.0), heading, data.get("approximate_turns", False),
                   data.get("tracking_margin_m", 0.0), data.get("max_climb_deg"), data.get("max_descent_deg"))

    def limits_text(self) -> str:
        """The flight-path limits in words (empty without any): ``climb and descent at most 10
        degrees``."""
        if not self.limited:
            return ""
        if self.max_climb == self.max_descent:
            return f"climb and descent at most {self.max_climb:g} degrees"
        return ", ".join(f"{what} at most {value:g} degrees" for what, value in
                         (("climb", self.max_climb), ("descent", self.max_descent)) if value is not None)

    def describe(self) -> str:
        """The flight model in words."""
        margin = f", tracking margin {self.tracking_margin:g} m per leg" if self.tracking_margin else ""
        limits = ", " + self.limits_text() if self.limited else ""
        if self.turning:
            model = f"turn radius {self.turn_radius:g} m" + (", level turns" if self.limited else "")
            return model + (" (Eq. 6 approximation)" if self.approximate_turns else "") + limits + margin
        return "straight legs" + limits + margin


@dataclass(frozen=True)
class Reliability:
    """What a correction at an unreliable point does (competition question 3).

    Parameters
    ----------
    p_success : float
        Probability that the correction succeeds (each visit independently).
    fail_residual : float
        Error (error units) a failed correction leaves: the error becomes ``min(e, fail_residual)``.

    Raises
    ------
    InstanceError
        A probability outside [0, 1] or a negative or non-finite residual.
    """

    p_success: float = 0.8
    fail_residual: float = 5.0

    def __post_init__(self) -> None:
        probability = finite_number(self.p_success)
        if probability is None or not 0.0 <= probability <= 1.0:
            raise InstanceError(f"success probability must lie in [0, 1], got {self.p_success!r}")
        residual = finite_number(self.fail_residual)
        if residual is None or residual < 0:
            raise InstanceError(f"fail residual must be a non-negative number, got {self.fail_residual!r}")
        object.__setattr__(self, "p_success", probability)
        object.__setattr__(self, "fail_residual", residual)

    def describe(self) -> str:
        return f"p_success={self.p_success:g}, fail_residual={self.fail_residual:g}"


def finite_number(value) -> float | None:
    """``value`` as a finite float, or None (booleans are not numbers here)."""
    if isinstance(value, bool):
        return None
    try:
        number = float(value)
    except (TypeError, ValueError):
        return None
    return number if math.isfinite(number) else None

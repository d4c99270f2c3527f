"""The concerns an :class:`~uavplan.instance.Instance` bundles, each with one home.

- the *field*: points, kinds, ids, limits and where the limits came from
  (:class:`uavplan.instance.Instance` itself, with :class:`uavplan.instance.Limits`);
- the *flight model*, :class:`FlightModel`: straight legs, or a minimum turning radius (arc
  plus tangent) with an optional heading at A;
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
>>> Reliability(p_success=0.8, fail_residual=5).describe()
'p_success=0.8, fail_residual=5'
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import InstanceError

__all__ = ["FLIGHT_MODELS", "FlightModel", "Reliability"]

#: The flight models: straight legs, or legs flown with a minimum turning radius (arc plus
#: tangent). :attr:`FlightModel.name` says which one a field is flown in.
FLIGHT_MODELS = ("straight", "turning")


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

    Raises
    ------
    InstanceError
        A negative or non-finite radius or margin, or a heading that is not a non-zero 3-vector.
    """

    turn_radius: float = 0.0
    initial_heading: tuple[float, float, float] | None = None
    approximate_turns: bool = False
    tracking_margin: float = 0.0

    def __post_init__(self) -> None:
        radius = finite_number(self.turn_radius)
        if radius is None or radius < 0:
            raise InstanceError(f"turn radius must be a non-negative number of metres, got {self.turn_radius!r}")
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
        if margin is None or margin < 0 or margin > 1e6:
            raise InstanceError(f"tracking margin must be a non-negative number of metres (at most 1,000 km), got "
                                f"{self.tracking_margin!r}")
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

    def describe(self) -> str:
        """The flight model in words."""
        margin = f", tracking margin {self.tracking_margin:g} m per leg" if self.tracking_margin else ""
        if self.turning:
            model = f"turn radius {self.turn_radius:g} m"
            return model + (" (Eq. 6 approximation)" if self.approximate_turns else "") + margin
        return "straight legs" + margin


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

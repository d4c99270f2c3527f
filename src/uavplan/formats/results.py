"""Results as JSON: strict (never ``inf`` or ``NaN``, which JSON does not have) and readable."""

from __future__ import annotations

import json
import math
import os
from typing import Any, Sequence

from ..errors import InstanceError
from ..instance import Instance
from .files import read_json  # its home is formats.files; formats.results keeps the name

__all__ = ["dumps", "write_json", "read_json", "finite_or_none", "instance_header", "instance_of_result", "with_rows",
           "legs_to_dicts"]


def finite_or_none(value: float | None) -> float | None:
    """``value`` as a float, or None when it is None, infinite or NaN."""
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def _clean(data: Any) -> Any:
    if type(data).__module__ == "numpy" and hasattr(data, "item"):
        data = data.item()  # numpy scalars (and 0-d arrays) as Python numbers
    if isinstance(data, float):
        return finite_or_none(data)
    if isinstance(data, dict):
        return {key: _clean(value) for key, value in data.items()}
    if isinstance(data, (list, tuple)):
        return [_clean(value) for value in data]
    return data


def dumps(data: Any) -> str:
    """JSON text; any infinite or NaN number becomes ``null``."""
    return json.dumps(_clean(data), indent=2, ensure_ascii=False, allow_nan=False)


def write_json(path: str | os.PathLike, data: Any, packaged: bool = False) -> None:
    """Write ``data`` as JSON, safely (``packaged``: see :func:`~uavplan.formats.safe_write.check_output`)."""
    from .safe_write import write_text

    write_text(path, dumps(data) + "\n", what=str(path), packaged=packaged)


def instance_header(instance: Instance, preset_name: str | None = None) -> dict[str, Any]:
    """The field's context in the JSON contract: name, source, limits and where they came from,
    flight and unreliable-point models."""
    return {
        "instance": instance.name,
        "source": instance.source,
        "points_in_field": instance.n,
        "preset": preset_name or instance.preset,
        "limits": instance.limits.as_dict(),
        "limits_origin": instance.limits_origin,
        "flight_model": instance.flight.as_dict(),
        "unreliable_model": {"p_success": instance.p_success, "fail_residual": instance.fail_residual},
        "origin": instance.origin.as_dict() if instance.origin is not None else None,
    }


def with_header_models(instance: Instance, header: dict) -> Instance:
    """``instance`` flown in the flight and reliability models a result's (or a stored
    campaign's) header records; what the header leaves out keeps its default."""
    from ..model import FlightModel, Reliability

    unreliable = header.get("unreliable_model") or {}
    return instance.with_flight(FlightModel.from_dict(header.get("flight_model"))).with_reliability(
        Reliability(float(unreliable.get("p_success", instance.p_success)),
                    float(unreliable.get("fail_residual", instance.fail_residual))))


def instance_of_result(data: dict, field: str | os.PathLike | None = None, where: str = "result") -> Instance:
    """The instance a saved result (``uavplan solve --json``) was computed on: the field from
    ``field``, else the result's ``source`` file or packaged dataset, with the result's limits,
    flight model and unreliable model.

    Raises
    ------
    InstanceError
        The result lacks what it takes, or its field cannot be found or read.
    """
    from pathlib import Path

    from ..datasets import DATASETS
    from ..instance import Limits
    from .load import load_instance

    if not isinstance(data, dict) or "route" not in data or "limits" not in data:
        raise InstanceError(f"{where}: not a uavplan result (no route and limits; write one with solve --json)")
    if field is None:
        source = data.get("source") or ""
        if source and Path(source).is_file():
            field = source
        elif data.get("instance") in DATASETS:
            field = data["instance"]
        elif Path(source).name and any(item.path("csv").name == Path(source).name for item in DATASETS.values()):
            field = next(name for name, item in DATASETS.items() if item.path("csv").name == Path(source).name)
        else:
            raise InstanceError(f"{where}: its field {source or data.get('instance')!r} is not here; give FILE")
    try:
        limits = Limits(**data["limits"])
        instance = load_instance(field, limits)
        placed = data.get("origin")
        if isinstance(placed, dict) and instance.origin is None:
            from ..geodesy import Origin

            instance = instance.with_options(origin=Origin.from_dict(placed), limits_origin="given")
        return with_header_models(instance, data).with_options(limits_origin="given")
    except (TypeError, ValueError, KeyError) as error:
        if isinstance(error, InstanceError):
            raise
        raise InstanceError(f"{where}: malformed result ({type(error).__name__}: {error})") from None


def _rows(instance: Instance, route: Sequence[int]) -> list[dict]:
    if not route:
        return []
    from ..route import evaluate_route

    return [row.as_dict() for row in evaluate_route(instance, route, probability=False).rows]


def _vector(values) -> list[float] | None:
    return None if values is None else [float(value) for value in values]


def legs_to_dicts(instance: Instance, route: Sequence[int], from_a: bool = True) -> list[dict]:
    """The ``legs`` rows of the JSON contract: each leg's ids, its length in the model, and
    its geometry (turning arc of radius ``radius_m`` about ``turn_centre`` through
    ``turn_angle_deg`` to ``tangent_point``, then straight; headings as unit vectors)."""
    if not route:
        return []
    from ..flight import leg_geometries

    indices = instance.route_indices(route, from_a=from_a)
    rows = []
    for position, leg in enumerate(leg_geometries(instance, indices)):
        rows.append({
            "from_id": int(instance.ids[indices[position]]),
            "to_id": int(instance.ids[indices[position + 1]]),
            "length_m": finite_or_none(leg.length),
            "radius_m": leg.radius,
            "turn_angle_deg": math.degrees(leg.turn_angle),
            "arc_length_m": leg.arc_length if leg.flyable else None,
            "straight_length_m": finite_or_none(leg.straight_length),
            "turn_centre": _vector(leg.turn_centre),
            "tangent_point": _vector(leg.tangent_point) if leg.has_arc else None,
            "heading_in": _vector(leg.heading_in),
            "heading_out": _vector(leg.heading_out),
            "turn_plane_normal": _vector(leg.normal),
            # added with the climb and descent limits (0.3): every leg's angle, a steep leg's helix
            "flight_path_angle_deg": leg.flight_path_angle if leg.flyable else None,
            "helix_turns": leg.helix_turns,
            "helix_radius_m": leg.helix_radius if leg.helix_turns else None,
            "helix_length_m": leg.helix_length if leg.flyable else None,
        })
    return rows


def with_rows(instance: Instance, data: dict) -> dict:
    """``data`` (a result's keys) with the per-point ``points`` and per-leg ``legs`` rows of its
    route and of each front entry's, in the field's flight model."""
    data["points"] = _rows(instance, data["route"])
    data["legs"] = legs_to_dicts(instance, data["route"])
    if data.get("success_probability") is None:
        data["success_probability"] = 1.0 if data["feasible"] else 0.0
    for entry in data.get("front", ()):
        with_rows(instance, entry)
    return data

"""Results as JSON: strict (never ``inf`` or ``NaN``, which JSON does not have) and readable."""

from __future__ import annotations

import json
import math
import os
from typing import Any

from ..errors import InstanceError
from ..instance import Instance

__all__ = ["dumps", "write_json", "read_json", "finite_or_none", "instance_header"]


def finite_or_none(value: float | None) -> float | None:
    """``value`` as a float, or None when it is None, infinite or NaN."""
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def _clean(data: Any) -> Any:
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


def write_json(path: str | os.PathLike, data: Any) -> None:
    from .safe_write import write_text

    write_text(path, dumps(data) + "\n", what=str(path))


#: Largest JSON file read (bytes).
MAX_JSON_BYTES = 256 << 20


def read_json(path: str | os.PathLike, what: str = "JSON file") -> Any:
    """Parse a JSON file, with one-line errors naming it."""
    from pathlib import Path

    from .files import read_bytes

    raw = read_bytes(Path(path), MAX_JSON_BYTES, what)
    try:
        return json.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as error:
        raise InstanceError(f"{path}: {what} is not UTF-8 text (byte {error.start})") from None
    except json.JSONDecodeError as error:
        raise InstanceError(f"{path}: not a valid {what} (line {error.lineno}: {error.msg})") from None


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
        "flight_model": {
            "turn_radius_m": instance.turn_radius,
            "initial_heading": list(instance.initial_heading) if instance.initial_heading else None,
            "approximate_turns": instance.approximate_turns,
        },
        "unreliable_model": {"p_success": instance.p_success, "fail_residual": instance.fail_residual},
    }

"""Loading a field from a file or a packaged dataset name (limits: see :mod:`.limits`)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Sequence

from ..errors import InstanceError
from ..instance import Instance, Limits
from .files import check_readable, read_bytes
from .fields import parse_csv_bytes
from .limits import limits_from
from .workbook import read_xlsx

if TYPE_CHECKING:
    from ..geodesy import Origin

__all__ = ["load_instance", "load_instance_bytes"]


def load_instance(path: str | os.PathLike, limits: Limits | Sequence[float] | None = None,
                  preset: str | None = None, origin: "Origin | str | None" = None,
                  altitude: str | None = None) -> Instance:
    """Read a field from a ``.csv`` or ``.xlsx`` file, or an official dataset by name.

    Parameters
    ----------
    path : str or path
        A CSV (``id,x,y,z,kind[,unreliable]``), an official workbook (or one in its shape), or
        the name of a packaged dataset (``gmcm2019-1``, ``gmcm2019-2``; see
        :mod:`uavplan.datasets`).
    limits : Limits or six numbers, optional
    preset : str, optional
        A preset name (``gmcm2019-1``, ``gmcm2019-2``). Without ``limits`` and ``preset``, the
        limits come from the file, else from the official dataset it is, else ``gmcm2019-1``
        is assumed (see ``Instance.limits_origin``).
    origin : uavplan.geodesy.Origin or str, optional
        The field's place on the Earth (``"LAT,LON[,ALT]"`` or an Origin), for mission exports;
        default: the file's ``# origin:`` comment, if any. A CSV of ``id,lat,lon,alt,kind``
        columns is converted to local metres around it (default: around A).
    altitude : str, optional
        ``tangent`` or ``level`` (see :mod:`uavplan.geodesy`); default the file's, else
        ``tangent``.

    Returns
    -------
    Instance

    Raises
    ------
    InstanceError
        A missing or unreadable file, an unknown file type, or any problem in its content
        (one line naming the file, the row and the problem).

    Examples
    --------
    >>> from uavplan import load_instance
    >>> field = load_instance("gmcm2019-2")
    >>> field.n, field.preset, field.limits_origin
    (327, 'gmcm2019-2', 'dataset')
    >>> load_instance("gmcm2019-2", preset="gmcm2019-1").limits.alpha1
    25.0
    """
    chosen = limits_from(limits, preset)
    origin = _origin(origin, altitude)
    path = _dataset_or_path(path)
    suffix = path.suffix.lower()
    if suffix == ".csv":
        return parse_csv_bytes(read_bytes(path), chosen, str(path), origin, altitude)
    if suffix in (".xlsx", ".xlsm"):
        check_readable(path)
        return _placed(read_xlsx(path, chosen), origin)
    if suffix == ".json":
        return _placed(_read_json_field(path, chosen), origin)
    if not path.exists():
        raise InstanceError(f"{path}: cannot read field file (no such file)")
    raise InstanceError(f"{path}: unknown file type {suffix or '(none)'!r} (expected .csv or .xlsx)")


def _read_json_field(path: Path, limits: Limits | None) -> Instance:
    """A field as ``uavplan library export --format json`` writes it: ``points`` (objects with
    ``id``, ``x``, ``y``, ``z``, ``kind``, ``unreliable``) and ``limits`` (its six numbers by
    name); the other keys (the model, the certificate) are the exporter's notes. Read through
    the CSV reader, so every check and message is the CSV's."""
    import json

    from ..instance import LIMIT_NAMES
    from .files import read_json

    data = read_json(path, "field file")
    points = data.get("points") if isinstance(data, dict) else None
    if not isinstance(points, list) or not points:
        raise InstanceError(f"{path}: not a field (a JSON field has a list of 'points', as uavplan library export "
                            f"--format json writes)")
    rows = ["id,x,y,z,kind,unreliable"]
    for number, point in enumerate(points):
        if not isinstance(point, dict) or any(key not in point for key in ("id", "x", "y", "z", "kind")):
            raise InstanceError(f"{path}: points[{number}] must be an object with id, x, y, z and kind")
        values = [point["id"], point["x"], point["y"], point["z"], point["kind"], int(bool(point.get("unreliable")))]
        if any(isinstance(value, (dict, list)) or (isinstance(value, str) and ("," in value or "\n" in value))
               for value in values):
            raise InstanceError(f"{path}: points[{number}]: {json.dumps(point)[:80]} holds a value that is not a "
                                f"number or a kind")
        rows.append(",".join(str(value) for value in values))
    from_file = limits is None and isinstance(data.get("limits"), dict)
    if from_file:
        try:
            limits = Limits(*(float(data["limits"][name]) for name in LIMIT_NAMES))
        except (KeyError, TypeError, ValueError):
            raise InstanceError(f"{path}: limits must hold {', '.join(LIMIT_NAMES)} as numbers") from None
    instance = parse_csv_bytes(("\n".join(rows) + "\n").encode(), limits, str(path))
    if from_file:
        instance = instance.with_options(limits_origin="file")
    name = data.get("name")
    return instance.with_options(name=name) if isinstance(name, str) and name else instance


def _dataset_or_path(path: str | os.PathLike) -> Path:
    from ..datasets import DATASETS

    text = os.fspath(path)
    if isinstance(text, str) and text in DATASETS and not Path(text).exists():
        return DATASETS[text].path("csv")
    return Path(text)


def load_instance_bytes(data: bytes, limits: Limits | Sequence[float] | None = None, preset: str | None = None,
                        source: str = "<stdin>", origin=None, altitude: str | None = None) -> Instance:
    """Read a field from bytes (standard input, say): a workbook when they are a ZIP archive,
    else CSV; ``source`` names them in messages. Limits as :func:`load_instance`.

    Raises
    ------
    InstanceError
    """
    import io

    chosen = limits_from(limits, preset)
    origin = _origin(origin, altitude)
    if data[:4] == b"PK\x03\x04":
        return _placed(read_xlsx(io.BytesIO(data), chosen, source=source), origin)
    return parse_csv_bytes(data, chosen, source, origin, altitude)


def _origin(origin, altitude: str | None):
    from ..geodesy import ALTITUDE_MODES, Origin, parse_origin

    if altitude is not None and altitude not in ALTITUDE_MODES:
        raise InstanceError(f"altitude mode must be one of {', '.join(ALTITUDE_MODES)}, got {altitude!r}")
    if origin is None or isinstance(origin, Origin):
        return origin if origin is None or altitude is None else origin.with_mode(altitude)
    if isinstance(origin, str):
        return parse_origin(origin, altitude or "tangent", what="origin")
    raise InstanceError(f"origin must be 'LAT,LON[,ALT]' or a uavplan.geodesy.Origin, got {type(origin).__name__}")


def _placed(instance: Instance, origin) -> Instance:
    return instance if origin is None else instance.with_options(origin=origin)

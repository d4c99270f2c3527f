"""Fields as CSV: ``id,x,y,z,kind[,unreliable]``, optionally after ``#`` comment lines.

uavplan writes the limits a field was made for into a comment line before the header, and
reads them back::

    # uavplan field: box-1000-seed1
    # limits: preset=gmcm2019-2 alpha1=20 alpha2=10 beta1=15 beta2=20 theta=20 delta=0.001
    id,x,y,z,kind,unreliable
    0,0.0,50000.0,5000.0,A,0

(``pandas.read_csv(path, comment="#")`` reads such a file.) Kinds may be A, B, V, H (or 1/0 for
V/H as in the workbooks). Every problem raises :class:`~uavplan.errors.InstanceError` with one
line naming the file, the row and the problem.
"""

from __future__ import annotations

import csv
import io
import math
import re
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from ..errors import InstanceError
from ..instance import (KIND_A, KIND_B, KIND_H, KIND_NAMES, KIND_V, LIMIT_NAMES, MAX_COORDINATE, Instance, Limits, preset,
                        preset_name)
from ..geodesy import Origin
from .limits import resolve_limits

__all__ = ["instance_from_rows", "parse_csv_bytes", "csv_text", "limits_comment", "FieldText"]

_KIND_TOKENS = {
    "a": KIND_A, "a点": KIND_A, "start": KIND_A,
    "b": KIND_B, "b点": KIND_B, "end": KIND_B,
    "v": KIND_V, "1": KIND_V, "1.0": KIND_V, "vertical": KIND_V,
    "h": KIND_H, "0": KIND_H, "0.0": KIND_H, "horizontal": KIND_H,
}
_CSV_COLUMNS = ("id", "x", "y", "z", "kind", "unreliable")


def _parse_kind(value: object, where: str) -> int:
    if isinstance(value, bool):
        raise InstanceError(f"{where}: unknown kind {value!r} (expected A, B, V/1 or H/0)")
    if isinstance(value, (int, float, np.integer, np.floating)):
        if value == 1:
            return KIND_V
        if value == 0:
            return KIND_H
        raise InstanceError(f"{where}: unknown kind {value!r} (expected A, B, V/1 or H/0)")
    token = re.sub(r"\s+", "", str(value)).lower()
    if token in _KIND_TOKENS:
        return _KIND_TOKENS[token]
    raise InstanceError(f"{where}: unknown kind {str(value)[:40]!r} (expected A, B, V/1 or H/0)")


def _parse_number(value: object, column: str, where: str) -> float:
    if value is None or (isinstance(value, str) and not value.strip()):
        raise InstanceError(f"{where}: {column} is missing")
    if isinstance(value, bool):
        raise InstanceError(f"{where}: {column} is not a number: {value!r}")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InstanceError(f"{where}: {column} is not a number: {str(value)[:40]!r}") from None
    if not math.isfinite(number):
        raise InstanceError(f"{where}: {column} is not a finite number: {str(value)[:40]!r}")
    return number


def _parse_id(value: object, where: str) -> int:
    number = _parse_number(value, "id", where)
    if number != int(number) or number < 0 or number >= 2**53:
        raise InstanceError(f"{where}: id must be a non-negative integer below 2**53, got {str(value)[:40]!r}")
    return int(number)


def _parse_flag(value: object, where: str) -> bool:
    if value is None or (isinstance(value, str) and not value.strip()):
        return False
    if isinstance(value, bool):
        return value
    token = str(value).strip().lower()
    if token in ("1", "1.0"):
        return True
    if token in ("0", "0.0"):
        return False
    raise InstanceError(f"{where}: unreliable flag must be 0 or 1, got {str(value)[:40]!r}")


def instance_from_rows(
    rows: Iterable[tuple[int, Sequence[object]]],
    limits: Limits,
    source: str,
    name: str | None = None,
    columns: tuple[str, str, str] = ("x", "y", "z"),
) -> Instance:
    """Build an :class:`Instance` from ``(row_number, [id, x, y, z, kind, unreliable?])`` rows.

    Checks every row and the whole (exactly one A and one B, unique ids), naming the file and
    row of the first problem. ``columns`` names the three coordinates in messages; with
    ``("lat", "lon", "alt")`` the rows hold WGS84 positions, checked for their ranges and left
    as they are (the caller converts them).

    Raises
    ------
    InstanceError
    """
    ids: list[int] = []
    coordinates: list[tuple[float, float, float]] = []
    kinds: list[int] = []
    flags: list[bool] = []
    first_row_of_id: dict[int, int] = {}
    row_of_kind: dict[int, int] = {}
    for row_number, cells in rows:
        where = f"{source}: row {row_number}"
        if len(cells) < 5:
            raise InstanceError(f"{where}: expected at least 5 columns (id, {', '.join(columns)}, kind), got "
                                f"{len(cells)}")
        point_id = _parse_id(cells[0], where)
        x = _parse_number(cells[1], columns[0], where)
        y = _parse_number(cells[2], columns[1], where)
        z = _parse_number(cells[3], columns[2], where)
        if columns[0] != "lat" and max(abs(x), abs(y), abs(z)) > MAX_COORDINATE:
            raise InstanceError(f"{where}: a coordinate beyond {MAX_COORDINATE:,.0f} m (distances between such points "
                                f"overflow): {max((x, y, z), key=abs):g}")
        if columns[0] == "lat" and abs(z) > MAX_COORDINATE:
            raise InstanceError(f"{where}: height beyond {MAX_COORDINATE:,.0f} m: {z:g}")
        if columns[0] == "lat" and not (-90.0 <= x <= 90.0 and -180.0 <= y <= 180.0):
            bad, value, bound = ("lat", x, "[-90, 90]") if not -90.0 <= x <= 90.0 else ("lon", y, "[-180, 180]")
            raise InstanceError(f"{where}: {bad} must lie in {bound} degrees, got {value}")
        kind = _parse_kind(cells[4], where)
        flag = _parse_flag(cells[5], where) if len(cells) > 5 else False
        if point_id in first_row_of_id:
            raise InstanceError(f"{where}: duplicate id {point_id} (first on row {first_row_of_id[point_id]})")
        if kind in (KIND_A, KIND_B) and kind in row_of_kind:
            letter = KIND_NAMES[kind]
            raise InstanceError(f"{where}: duplicate {letter} point (first on row {row_of_kind[kind]})")
        first_row_of_id[point_id] = row_number
        if kind in (KIND_A, KIND_B):
            row_of_kind[kind] = row_number
        ids.append(point_id)
        coordinates.append((x, y, z))
        kinds.append(kind)
        flags.append(flag)
    if not ids:
        raise InstanceError(f"{source}: no data rows (empty file)")
    for kind in (KIND_A, KIND_B):
        if kind not in row_of_kind:
            raise InstanceError(f"{source}: missing {KIND_NAMES[kind]} point")
    return Instance(
        coordinates=np.array(coordinates, dtype=np.float64),
        kinds=np.array(kinds, dtype=np.int8),
        unreliable=np.array(flags, dtype=bool),
        ids=np.array(ids, dtype=np.int64),
        limits=limits,
        name=name or Path(source).stem,
        source=source,
    )


class FieldText:
    """A CSV field split into its comment lines and its table, before any value is read."""

    def __init__(self, raw: bytes, source: str) -> None:
        self.source = source
        try:
            text = raw.decode("utf-8-sig")
        except UnicodeDecodeError as error:
            raise InstanceError(f"{source}: not UTF-8 text (byte {error.start})") from None
        if not text.strip():
            raise InstanceError(f"{source}: empty file")
        if "\x00" in text:
            line = text[: text.index("\x00")].count("\n") + 1
            raise InstanceError(f"{source}: row {line}: NUL byte in text")
        reader = csv.reader(io.StringIO(text, newline=""))
        try:
            self.records = list(reader)
        except csv.Error as error:
            raise InstanceError(f"{source}: row {reader.line_num}: malformed CSV ({error})") from None
        self.comments: list[tuple[int, str]] = []
        position = 0
        # Leading blank and comment lines come before the header.
        while position < len(self.records):
            record = self.records[position]
            first = record[0].strip() if record else ""
            if first.startswith("#"):
                self.comments.append((position + 1, ",".join(record).strip().lstrip("#").strip()))
            elif any(cell.strip() for cell in record):
                break
            position += 1
        if position == len(self.records):
            raise InstanceError(f"{source}: empty file")
        self.header_position = position

    def limits(self) -> Limits | None:
        """The limits written in a ``# limits: ...`` comment, or None."""
        for row, comment in self.comments:
            if not comment.lower().startswith("limits:"):
                continue
            values: dict[str, str] = {}
            for token in comment.split(":", 1)[1].split():
                key, separator, value = token.partition("=")
                if not separator:
                    raise InstanceError(f"{self.source}: row {row}: limits comment: expected NAME=VALUE, got {token!r}")
                values[key.strip().lower()] = value.strip()
            if set(values) == {"preset"}:
                try:
                    return preset(values["preset"])
                except InstanceError as error:
                    raise InstanceError(f"{self.source}: row {row}: {error}") from None
            missing = [name for name in LIMIT_NAMES if name not in values]
            if missing:
                raise InstanceError(f"{self.source}: row {row}: limits comment lacks {', '.join(missing)}")
            numbers = []
            for name in LIMIT_NAMES:
                try:
                    numbers.append(float(values[name]))
                except ValueError:
                    raise InstanceError(f"{self.source}: row {row}: limits comment: {name} is not a number: "
                                        f"{values[name][:40]!r}") from None
            try:
                return Limits(*numbers)
            except InstanceError as error:
                raise InstanceError(f"{self.source}: row {row}: {error}") from None
        return None

    def origin(self, mode: str | None = None) -> Origin | None:
        """The origin written in a ``# origin: latitude=.. longitude=.. altitude=..`` comment."""
        for row, comment in self.comments:
            if not comment.lower().startswith("origin:"):
                continue
            values = dict(token.partition("=")[::2] for token in comment.split(":", 1)[1].split())
            try:
                return Origin(float(values["latitude"]), float(values["longitude"]), float(values.get("altitude", 0)),
                              mode or values.get("mode", "tangent"))
            except (KeyError, ValueError) as error:
                raise InstanceError(f"{self.source}: row {row}: origin comment needs latitude=, longitude= and "
                                    f"altitude= numbers ({type(error).__name__}: {error})") from None
            except InstanceError as error:
                raise InstanceError(f"{self.source}: row {row}: {error}") from None
        return None

    def instance(self, limits: Limits, origin: Origin | None = None, mode: str | None = None) -> Instance:
        """Read the table under ``limits``. A table of ``lat,lon,alt`` columns is converted to
        local metres around ``origin`` (else the file's ``# origin:`` comment, else A's
        position), with ``mode`` the altitude mode of :mod:`uavplan.geodesy`."""
        source = self.source
        header = [cell.strip().lower() for cell in self.records[self.header_position]]
        header_row = self.header_position + 1
        while header and not header[-1]:
            header.pop()
        named = [_GEODETIC_NAMES.get(cell, cell) for cell in header[:5]]  # latitude -> lat ...
        geodetic = named[1:4] == ["lat", "lon", "alt"]
        if (named not in (list(_CSV_COLUMNS[:5]), ["id", "lat", "lon", "alt", "kind"]) or len(header) > 6
                or (len(header) == 6 and header[5] != "unreliable")):
            raise InstanceError(
                f"{source}: row {header_row}: header must be id,x,y,z,kind[,unreliable] or "
                f"id,lat,lon,alt,kind[,unreliable], got {','.join(header)[:80]!r}"
            )
        width = len(header)

        def data_rows():
            for offset, record in enumerate(self.records[self.header_position + 1:], start=header_row + 1):
                cells = [cell.strip() for cell in record]
                while cells and not cells[-1]:
                    cells.pop()
                if not cells:
                    continue
                if len(cells) > width:
                    raise InstanceError(f"{source}: row {offset}: {len(cells)} columns, header has {width}")
                yield offset, cells

        if not geodetic:
            instance = instance_from_rows(data_rows(), limits, source)
            origin = origin or self.origin(mode)
            return instance if origin is None else instance.with_options(origin=origin)
        positions = instance_from_rows(data_rows(), limits, source, columns=("lat", "lon", "alt"))
        if origin is None:
            origin = self.origin(mode)
        if origin is None:  # A's position: A becomes (0, 0, 0)
            latitude, longitude, height = positions.coordinates[positions.a_index]
            origin = Origin(float(latitude), float(longitude), float(height), mode or "tangent")
        from ..geodesy import to_local

        local = to_local(positions.coordinates[:, 0], positions.coordinates[:, 1], positions.coordinates[:, 2], origin)
        return Instance(coordinates=local, kinds=positions.kinds, unreliable=positions.unreliable, ids=positions.ids,
                        limits=limits, name=positions.name, source=source, origin=origin)


_GEODETIC_NAMES = {"latitude": "lat", "longitude": "lon", "altitude": "alt", "lat": "lat", "lon": "lon", "alt": "alt"}


def parse_csv_bytes(raw: bytes, limits: Limits | None, source: str, origin: Origin | None = None,
                    mode: str | None = None) -> Instance:
    """Parse the bytes of a CSV field; ``source`` names it in errors.

    ``limits`` None takes the limits written in the file, else the official preset when the
    field is an official dataset, else assumes ``gmcm2019-1`` (``limits_origin`` says which).
    ``origin`` places the field on the Earth (see :meth:`FieldText.instance`).
    """
    text = FieldText(raw, source)
    written = text.limits()
    chosen, where = (limits, "given") if limits is not None else (written, "file")
    instance = text.instance(chosen if chosen is not None else preset("gmcm2019-1"), origin, mode)
    return resolve_limits(instance, chosen, where)


def limits_comment(limits: Limits) -> str:
    """The ``# limits: ...`` line that records ``limits`` in a CSV field."""
    name = preset_name(limits)
    values = " ".join(f"{key}={value!r}" for key, value in zip(LIMIT_NAMES, limits.as_tuple()))
    return f"# limits: {('preset=' + name + ' ') if name != 'custom' else ''}{values}"


def csv_text(instance: Instance, limits: bool = True) -> str:
    """The field in the CSV layout, full precision (``repr`` round-trips every float), with
    its limits in a comment line (``limits=False`` leaves the comments out)."""
    lines = []
    if limits:
        lines += [f"# uavplan field: {instance.name}", limits_comment(instance.limits)]
        if instance.origin is not None:
            origin = instance.origin
            lines.append(f"# origin: latitude={origin.latitude!r} longitude={origin.longitude!r} "
                         f"altitude={origin.altitude!r} mode={origin.mode}")
    lines.append("id,x,y,z,kind,unreliable")
    for k in range(instance.n):
        x, y, z = (repr(float(c)) for c in instance.coordinates[k])
        lines.append(
            f"{int(instance.ids[k])},{x},{y},{z},{KIND_NAMES[int(instance.kinds[k])]},{int(instance.unreliable[k])}"
        )
    return "\n".join(lines) + "\n"

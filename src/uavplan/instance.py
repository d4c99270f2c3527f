"""Fields of correction points: the :class:`Instance`, its limits, presets and file loaders.

A field holds one start point A, one end point B and correction points of two kinds, V
(vertical-error correction) and H (horizontal-error correction), each with an ``unreliable``
flag. :class:`Limits` carries the six numbers of the model (``../shared/PROBLEM.md``):
alpha1, alpha2 (limits on arrival at a V point), beta1, beta2 (at an H point), theta (at B,
strict) and delta (error growth per metre flown).

Loaders read the CSV layout ``id,x,y,z,kind[,unreliable]`` and the official competition
workbooks (a note row, a header row, data from row 3; kinds ``A点``/``A 点``/``B点``/``1``/``0``;
an optional flag column; trailing empty columns). Any problem with a file raises
:class:`~uavplan.errors.InstanceError` with one line naming the file, the row and the problem.
"""

from __future__ import annotations

import csv
import io
import math
import os
import re
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from .errors import InstanceError

__all__ = [
    "KIND_A",
    "KIND_V",
    "KIND_H",
    "KIND_B",
    "KIND_NAMES",
    "Limits",
    "PRESETS",
    "preset",
    "parse_limits",
    "Instance",
    "instance_from_rows",
    "load_instance",
    "load_csv",
    "load_xlsx",
    "write_csv",
    "csv_text",
    "parse_csv_bytes",
    "infer_preset_name",
]

#: Integer kind codes used in every array of uavplan.
KIND_A, KIND_V, KIND_H, KIND_B = 0, 1, 2, 3
#: Letter of each kind code, indexable by the code.
KIND_NAMES = ("A", "V", "H", "B")


@dataclass(frozen=True)
class Limits:
    """The error limits of the model, in error units (delta in error units per metre).

    Parameters
    ----------
    alpha1, alpha2 : float
        A V point corrects only if the vertical error is at most ``alpha1`` and the horizontal
        error at most ``alpha2`` on arrival.
    beta1, beta2 : float
        An H point corrects only if the vertical error is at most ``beta1`` and the horizontal
        error at most ``beta2`` on arrival.
    theta : float
        At B both errors must be strictly below ``theta``.
    delta : float
        Growth of each error per metre flown; must be positive.
    """

    alpha1: float
    alpha2: float
    beta1: float
    beta2: float
    theta: float
    delta: float

    def __post_init__(self) -> None:
        for name in ("alpha1", "alpha2", "beta1", "beta2", "theta", "delta"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
                raise InstanceError(f"limit {name} must be a number, got {value!r}")
            value = float(value)
            if not math.isfinite(value):
                raise InstanceError(f"limit {name} must be finite, got {value}")
            if value < 0:
                raise InstanceError(f"limit {name} must not be negative, got {value:g}")
            object.__setattr__(self, name, value)
        if self.delta == 0:
            raise InstanceError("limit delta must be positive, got 0")

    def as_tuple(self) -> tuple[float, float, float, float, float, float]:
        """The six limits in the order alpha1, alpha2, beta1, beta2, theta, delta."""
        return (self.alpha1, self.alpha2, self.beta1, self.beta2, self.theta, self.delta)

    def as_dict(self) -> dict[str, float]:
        return dict(zip(("alpha1", "alpha2", "beta1", "beta2", "theta", "delta"), self.as_tuple()))

    def leg_radius(self, kind: int) -> float:
        """Longest straight leg (m) that can end at a point of ``kind``.

        Both errors grow by at least ``delta`` per metre on every leg, so a leg into a V point
        is at most ``min(alpha1, alpha2) / delta`` long, into an H point ``min(beta1, beta2) /
        delta`` and into B ``theta / delta``. Turn-aware legs are longer than their chord, so
        the same radii bound their chords.
        """
        if kind == KIND_V:
            return min(self.alpha1, self.alpha2) / self.delta
        if kind == KIND_H:
            return min(self.beta1, self.beta2) / self.delta
        if kind == KIND_B:
            return self.theta / self.delta
        return 0.0

    @property
    def largest_leg(self) -> float:
        """Longest leg (m) into any kind of point."""
        return max(self.leg_radius(k) for k in (KIND_V, KIND_H, KIND_B))

    def describe(self) -> str:
        return (
            f"alpha1={self.alpha1:g} alpha2={self.alpha2:g} beta1={self.beta1:g} "
            f"beta2={self.beta2:g} theta={self.theta:g} delta={self.delta:g}"
        )


#: Limits of the two competition datasets (PROBLEM.md).
PRESETS: dict[str, Limits] = {
    "gmcm2019-1": Limits(25, 15, 20, 25, 30, 0.001),
    "gmcm2019-2": Limits(20, 10, 15, 20, 20, 0.001),
}


def preset(name: str) -> Limits:
    """The :class:`Limits` of a named preset; raises InstanceError for an unknown name."""
    try:
        return PRESETS[name]
    except KeyError:
        known = ", ".join(sorted(PRESETS))
        raise InstanceError(f"unknown preset {name!r} (known: {known})") from None


def parse_limits(text: str) -> Limits:
    """Parse ``"alpha1,alpha2,beta1,beta2,theta,delta"`` into :class:`Limits`."""
    parts = [p.strip() for p in text.split(",")]
    if len(parts) != 6:
        raise InstanceError(
            f"--limits needs six numbers alpha1,alpha2,beta1,beta2,theta,delta, got {len(parts)}: {text!r}"
        )
    values = []
    for name, part in zip(("alpha1", "alpha2", "beta1", "beta2", "theta", "delta"), parts):
        try:
            values.append(float(part))
        except ValueError:
            raise InstanceError(f"--limits: {name} is not a number: {part!r}") from None
    return Limits(*values)


def infer_preset_name(path: str | os.PathLike | None) -> str | None:
    """The preset a competition file name points to (``...dataset2...`` gives gmcm2019-2)."""
    if path is None:
        return None
    name = Path(path).name.lower()
    match = re.search(r"data(?:set)?[-_ ]?([12])", name)
    if match and ("gmcm" in name or "dataset" in name or name.startswith("data")):
        return f"gmcm2019-{match.group(1)}"
    return None


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.ascontiguousarray(array)
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class Instance:
    """An immutable field of points with its limits and flight model.

    Parameters
    ----------
    coordinates : ndarray of shape (n, 3)
        x, y, z of every point, in metres.
    kinds : ndarray of shape (n,)
        Kind codes (:data:`KIND_A`, :data:`KIND_V`, :data:`KIND_H`, :data:`KIND_B`).
    unreliable : ndarray of shape (n,), bool
        Correction points whose correction may fail (competition question 3).
    ids : ndarray of shape (n,), int
        The ids of the file; routes are written in these ids.
    limits : Limits
    name : str
        A short label (file stem or generator description).
    turn_radius : float
        Minimum turning radius R in metres; 0 selects the straight model.
    initial_heading : tuple of 3 floats or None
        Heading at A for the turn-aware model; None leaves it free (first leg straight).
    approximate_turns : bool
        Use the paper's Eq. (6) leg length (turn angle taken as w) instead of the exact one.
    p_success : float
        Probability that a correction at an unreliable point succeeds.
    fail_residual : float
        Error (error units) left by a failed correction: the error becomes ``min(e, fail_residual)``.
    source : str or None
        Path the field was read from.
    """

    coordinates: np.ndarray
    kinds: np.ndarray
    unreliable: np.ndarray
    ids: np.ndarray
    limits: Limits
    name: str = "field"
    turn_radius: float = 0.0
    initial_heading: tuple[float, float, float] | None = None
    approximate_turns: bool = False
    p_success: float = 0.8
    fail_residual: float = 5.0
    source: str | None = None
    _index: dict = field(default=None, repr=False, compare=False)  # id -> row index

    def __post_init__(self) -> None:
        coordinates = np.asarray(self.coordinates, dtype=np.float64)
        if coordinates.ndim != 2 or coordinates.shape[1] != 3:
            raise InstanceError(f"{self._where()}: coordinates must have shape (n, 3), got {coordinates.shape}")
        n = coordinates.shape[0]
        kinds = np.asarray(self.kinds, dtype=np.int8)
        unreliable = np.asarray(self.unreliable, dtype=bool)
        ids = np.asarray(self.ids, dtype=np.int64)
        if kinds.shape != (n,) or unreliable.shape != (n,) or ids.shape != (n,):
            raise InstanceError(f"{self._where()}: kinds, unreliable and ids must each have {n} entries")
        if not np.all(np.isfinite(coordinates)):
            row = int(np.argwhere(~np.isfinite(coordinates))[0][0])
            raise InstanceError(f"{self._where()}: point {ids[row]}: coordinate is not finite")
        if np.any((kinds < KIND_A) | (kinds > KIND_B)):
            raise InstanceError(f"{self._where()}: unknown kind code")
        for code, letter in ((KIND_A, "A"), (KIND_B, "B")):
            count = int(np.count_nonzero(kinds == code))
            if count != 1:
                what = "missing" if count == 0 else f"{count} rows of kind"
                raise InstanceError(f"{self._where()}: {what} {letter} point" + ("" if count == 0 else "s"))
        unique, counts = np.unique(ids, return_counts=True)
        if np.any(counts > 1):
            raise InstanceError(f"{self._where()}: duplicate id {int(unique[counts > 1][0])}")
        radius = float(self.turn_radius)
        if not math.isfinite(radius) or radius < 0:
            raise InstanceError(f"turn radius must be a non-negative number of metres, got {self.turn_radius!r}")
        if not (0.0 <= float(self.p_success) <= 1.0):
            raise InstanceError(f"success probability must lie in [0, 1], got {self.p_success!r}")
        if not (math.isfinite(float(self.fail_residual)) and float(self.fail_residual) >= 0):
            raise InstanceError(f"fail residual must be a non-negative number, got {self.fail_residual!r}")
        heading = self.initial_heading
        if heading is not None:
            heading = np.asarray(heading, dtype=np.float64)
            norm = float(np.linalg.norm(heading)) if heading.shape == (3,) else 0.0
            if heading.shape != (3,) or not math.isfinite(norm) or norm == 0:
                raise InstanceError(f"initial heading must be a non-zero 3-vector, got {self.initial_heading!r}")
            heading = tuple(float(c) / norm for c in heading)
        object.__setattr__(self, "coordinates", _frozen(coordinates))
        object.__setattr__(self, "kinds", _frozen(kinds))
        object.__setattr__(self, "unreliable", _frozen(unreliable & (kinds != KIND_A) & (kinds != KIND_B)))
        object.__setattr__(self, "ids", _frozen(ids))
        object.__setattr__(self, "turn_radius", radius)
        object.__setattr__(self, "initial_heading", heading)
        object.__setattr__(self, "p_success", float(self.p_success))
        object.__setattr__(self, "fail_residual", float(self.fail_residual))
        object.__setattr__(self, "_index", {int(i): k for k, i in enumerate(ids)})

    def __setstate__(self, state: dict) -> None:
        # Unpickled arrays come back writable; freeze them again so that numba sees the same
        # (read-only) array types in worker processes and reuses its compiled kernels.
        for key, value in state.items():
            if isinstance(value, np.ndarray):
                value.setflags(write=False)
            object.__setattr__(self, key, value)

    def _where(self) -> str:
        return self.source or self.name

    # -- derived views -------------------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of points, A and B included."""
        return int(self.coordinates.shape[0])

    @property
    def a_index(self) -> int:
        return int(np.flatnonzero(self.kinds == KIND_A)[0])

    @property
    def b_index(self) -> int:
        return int(np.flatnonzero(self.kinds == KIND_B)[0])

    @property
    def turn_aware(self) -> bool:
        return self.turn_radius > 0 or self.initial_heading is not None

    @property
    def has_unreliable(self) -> bool:
        return bool(self.unreliable.any())

    def index_of(self, point_id: int) -> int:
        """Row index of a point id; raises KeyError for an unknown id."""
        return self._index[int(point_id)]

    def kind_name(self, index: int) -> str:
        return KIND_NAMES[int(self.kinds[index])]

    def with_options(self, **changes) -> "Instance":
        """A copy with some fields changed (``turn_radius``, ``limits``, ``p_success`` ...)."""
        changes.setdefault("_index", None)
        return replace(self, **changes)

    def describe(self) -> str:
        counts = {k: int(np.count_nonzero(self.kinds == c)) for c, k in ((KIND_V, "V"), (KIND_H, "H"))}
        model = f"turn radius {self.turn_radius:g} m" if self.turn_aware else "straight legs"
        if self.turn_aware and self.approximate_turns:
            model += " (Eq. 6 approximation)"
        return (
            f"{self.name}: {self.n} points ({counts['V']} V, {counts['H']} H, "
            f"{int(self.unreliable.sum())} unreliable), {model}"
        )


# ---------------------------------------------------------------------------------------
# Building an instance from parsed rows
# ---------------------------------------------------------------------------------------

_KIND_TOKENS = {
    "a": KIND_A, "a点": KIND_A, "start": KIND_A,
    "b": KIND_B, "b点": KIND_B, "end": KIND_B,
    "v": KIND_V, "1": KIND_V, "1.0": KIND_V, "vertical": KIND_V,
    "h": KIND_H, "0": KIND_H, "0.0": KIND_H, "horizontal": KIND_H,
}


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
    if isinstance(value, bool) or value is None or (isinstance(value, str) and not value.strip()):
        raise InstanceError(f"{where}: {column} is missing")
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
    token = str(value).strip().lower()
    if token in ("1", "1.0", "true", "yes", "y"):
        return True
    if token in ("0", "0.0", "false", "no", "n"):
        return False
    raise InstanceError(f"{where}: unreliable flag must be 0 or 1, got {str(value)[:40]!r}")


def instance_from_rows(
    rows: Iterable[tuple[int, Sequence[object]]],
    limits: Limits,
    source: str,
    name: str | None = None,
) -> Instance:
    """Build an :class:`Instance` from ``(row_number, [id, x, y, z, kind, unreliable?])`` rows.

    Checks every row and the whole (exactly one A and one B, unique ids), naming the file and
    row of the first problem.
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
            raise InstanceError(f"{where}: expected at least 5 columns (id, x, y, z, kind), got {len(cells)}")
        point_id = _parse_id(cells[0], where)
        x = _parse_number(cells[1], "x", where)
        y = _parse_number(cells[2], "y", where)
        z = _parse_number(cells[3], "z", where)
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


# ---------------------------------------------------------------------------------------
# Loaders
# ---------------------------------------------------------------------------------------

_CSV_COLUMNS = ("id", "x", "y", "z", "kind", "unreliable")


def _default_limits(path: str, limits: Limits | None) -> Limits:
    if limits is not None:
        return limits
    return PRESETS[infer_preset_name(path) or "gmcm2019-1"]


def load_csv(path: str | os.PathLike, limits: Limits | None = None) -> Instance:
    """Read a CSV field with header ``id,x,y,z,kind[,unreliable]``.

    Kinds may be A, B, V, H (or 1/0 for V/H as in the workbooks). Without ``limits`` the preset
    is inferred from the file name (``...dataset2...`` gives gmcm2019-2, otherwise gmcm2019-1).
    """
    source = str(path)
    try:
        raw = Path(path).read_bytes()
    except OSError as error:
        raise InstanceError(f"{source}: cannot read file ({error.strerror or error})") from None
    return parse_csv_bytes(raw, _default_limits(source, limits), source)


def parse_csv_bytes(raw: bytes, limits: Limits, source: str) -> Instance:
    """Parse the bytes of a CSV field (see :func:`load_csv`); ``source`` names it in errors."""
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
        records = list(reader)
    except csv.Error as error:
        raise InstanceError(f"{source}: row {reader.line_num}: malformed CSV ({error})") from None
    # Skip leading blank lines, then read the header.
    position = 0
    while position < len(records) and not any(cell.strip() for cell in records[position]):
        position += 1
    if position == len(records):
        raise InstanceError(f"{source}: empty file")
    header = [cell.strip().lower() for cell in records[position]]
    header_row = position + 1
    while header and not header[-1]:
        header.pop()
    if header[:5] != list(_CSV_COLUMNS[:5]) or len(header) > 6 or (len(header) == 6 and header[5] != "unreliable"):
        raise InstanceError(
            f"{source}: row {header_row}: header must be id,x,y,z,kind[,unreliable], got {','.join(header)[:80]!r}"
        )
    width = len(header)

    def data_rows():
        for offset, record in enumerate(records[position + 1:], start=header_row + 1):
            cells = [cell.strip() for cell in record]
            while cells and not cells[-1]:
                cells.pop()
            if not cells:
                continue
            if len(cells) > width:
                raise InstanceError(f"{source}: row {offset}: {len(cells)} columns, header has {width}")
            yield offset, cells

    return instance_from_rows(data_rows(), limits, source)


def load_xlsx(path: str | os.PathLike, limits: Limits | None = None) -> Instance:
    """Read an official competition workbook (or any sheet in that shape).

    The first sheet is read. The header row is the first row whose first cell is ``编号`` or
    ``id``; rows above it (the note) are skipped, data follows it. Columns: id, x, y, z, kind
    (``A点``/``A 点``/``B点``/``1``/``0``), then an optional unreliable flag; empty trailing columns
    and empty rows are ignored.
    """
    source = str(path)
    try:
        import warnings
        import zipfile

        import openpyxl

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # openpyxl warns about unknown extensions
            workbook = openpyxl.load_workbook(source, read_only=True, data_only=True)
        try:
            sheet = workbook.worksheets[0]
            records = [list(row) for row in sheet.iter_rows(values_only=True)]
        finally:
            workbook.close()
    except FileNotFoundError:
        raise InstanceError(f"{source}: cannot read file (no such file)") from None
    except InstanceError:
        raise
    except (zipfile.BadZipFile, KeyError, ValueError, TypeError, OSError, IndexError, AttributeError, EOFError) as error:
        raise InstanceError(f"{source}: not a readable XLSX workbook ({type(error).__name__})") from None
    except Exception as error:  # openpyxl raises assorted parser errors on corrupt files
        raise InstanceError(f"{source}: not a readable XLSX workbook ({type(error).__name__})") from None
    header_row = None
    for index, record in enumerate(records):
        first = record[0] if record else None
        if isinstance(first, str) and first.strip().lower() in ("编号", "id"):
            header_row = index
            break
    if header_row is None:
        if not any(any(cell is not None and str(cell).strip() for cell in record) for record in records):
            raise InstanceError(f"{source}: empty file")
        raise InstanceError(f"{source}: no header row (a row starting with 编号 or id)")

    def data_rows():
        for index, record in enumerate(records[header_row + 1:], start=header_row + 2):
            cells = list(record)
            while cells and (cells[-1] is None or (isinstance(cells[-1], str) and not cells[-1].strip())):
                cells.pop()
            if not cells:
                continue
            if len(cells) > 6:
                raise InstanceError(f"{source}: row {index}: {len(cells)} non-empty columns, expected at most 6")
            yield index, cells

    return instance_from_rows(data_rows(), _default_limits(source, limits), source)


def load_instance(path: str | os.PathLike, limits: Limits | None = None) -> Instance:
    """Read a field from ``.csv`` or ``.xlsx`` (chosen by the file suffix)."""
    suffix = Path(path).suffix.lower()
    if suffix == ".csv":
        return load_csv(path, limits)
    if suffix in (".xlsx", ".xlsm"):
        return load_xlsx(path, limits)
    if not Path(path).exists():
        raise InstanceError(f"{path}: cannot read file (no such file)")
    raise InstanceError(f"{path}: unknown file type {suffix or '(none)'!r} (expected .csv or .xlsx)")


def csv_text(instance: Instance) -> str:
    """The field in the CSV layout, full precision (``repr`` round-trips every float)."""
    lines = ["id,x,y,z,kind,unreliable"]
    for k in range(instance.n):
        x, y, z = (repr(float(c)) for c in instance.coordinates[k])
        lines.append(
            f"{int(instance.ids[k])},{x},{y},{z},{KIND_NAMES[int(instance.kinds[k])]},{int(instance.unreliable[k])}"
        )
    return "\n".join(lines) + "\n"


def write_csv(instance: Instance, path: str | os.PathLike) -> None:
    """Write ``instance`` in the CSV layout, full precision, atomically."""
    from .io import atomic_write_text

    atomic_write_text(Path(path), csv_text(instance))

"""Solution files: a route (and optionally its claimed length and model) to verify.

The text format (``.sol``, ``.txt``; documented in docs/benchmark-library.md)::

    # anything after '#' is a comment
    NAME: gmcm2019-1
    MODEL: straight            (or: turn200, turn-radius 200, approximate-turns 200, and with
                               climb and descent limits: limits10, turn200-limits10,
                               climb8-descent10)
    BASE: 1                    (ids counted from 1, as the paper prints them; default: auto)
    LENGTH: 105059.9           (the claimed length, m)
    ROUTE: 1 -> 504 -> 70 -> 507 -> 29 -> 184 -> 195 -> 451 -> 595 -> 398 -> 613

Keys are case-insensitive; a file holding only a route (ids separated by commas, arrows or
spaces, on one or more lines) is a solution too. JSON works as well: ``{"route": [...],
"length": ..., "model": ..., "base": ...}``, or a result written by ``uavplan solve --json``.
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass
from pathlib import Path

from ..errors import InstanceError
from ..model import FlightModel
from .text import parse_route

__all__ = ["Solution", "read_solution", "parse_solution_text", "parse_model"]

#: Largest solution file read (bytes).
MAX_SOLUTION_BYTES = 16 << 20


@dataclass(frozen=True)
class Solution:
    """A route as given (``base`` 0 or 1, or None: to be recognised), with what it claims."""

    route: tuple[int, ...]
    claimed_length: float | None = None
    claimed_decimals: int | None = None
    model: FlightModel | None = None  # the model it states (its tracking margin unused)
    base: int | None = None
    name: str | None = None


_NUMBER = r"(\d+(?:\.\d*)?|\.\d+)"
_MODEL = re.compile(
    r"(?:(?P<straight>straight(?: legs)?|0)|(?P<turn>turn-radius|turn radius|turn|approximate-turns|approximate turns)"
    rf"\s*-?\s*(?P<radius>{_NUMBER}))?"
    rf"(?:(?:^|[\s,+-]+)limits\s*-?\s*(?P<limits>{_NUMBER}))?"
    rf"(?:(?:^|[\s,+-]+)climb\s*-?\s*(?P<climb>{_NUMBER}))?"
    rf"(?:(?:^|[\s,+-]+)descent\s*-?\s*(?P<descent>{_NUMBER}))?")


def parse_model(text: str, where: str) -> FlightModel:
    """A stated model as a flight model: ``straight``, ``turn200``, ``turn-radius R`` or
    ``approximate-turns R``, then optionally the climb and descent limits in degrees:
    ``limits10`` (both), ``climb8``, ``descent10`` (``limits10`` alone flies straight legs).

    Examples
    --------
    >>> parse_model("turn200-limits10", "x").describe()
    'turn radius 200 m, level turns, climb and descent at most 10 degrees'
    >>> parse_model("approximate-turns 200", "x").approximate_turns
    True
    """
    token = text.strip().lower()
    match = _MODEL.fullmatch(token)
    if not token or not match or not any(match.group(name) for name in ("straight", "turn", "limits", "climb",
                                                                          "descent")):
        raise InstanceError(f"{where}: unknown model {text.strip()!r} (straight, turn200, turn-radius R, "
                            f"approximate-turns R; limits10, climb8-descent10 after any of them)")
    radius = float(match.group("radius")) if match.group("turn") else 0.0
    approximate = bool(match.group("turn")) and match.group("turn").startswith("approximate")
    both = float(match.group("limits")) if match.group("limits") else None
    climb = float(match.group("climb")) if match.group("climb") else both
    descent = float(match.group("descent")) if match.group("descent") else both
    try:
        return FlightModel(radius, approximate_turns=approximate, max_climb=climb, max_descent=descent)
    except InstanceError as error:
        raise InstanceError(f"{where}: {error}") from None


def _decimals(text: str) -> int:
    number = text.strip().replace(",", "").replace("_", "")
    return len(number.split(".", 1)[1]) if "." in number else 0


def _length(text: str, where: str) -> tuple[float, int]:
    cleaned = text.strip().removesuffix("m").strip().replace(",", "").replace("_", "")
    try:
        value = float(cleaned)
    except ValueError:
        raise InstanceError(f"{where}: LENGTH is not a number: {text.strip()!r}") from None
    if not value >= 0 or value == float("inf"):
        raise InstanceError(f"{where}: LENGTH must be a non-negative number of metres, got {text.strip()!r}")
    return value, _decimals(cleaned)


def parse_solution_text(text: str, source: str) -> Solution:
    """A solution from its text (see the module's notes).

    Raises
    ------
    InstanceError
        Unknown keys, no route, or values that do not parse (naming the line).
    """
    stripped = text.lstrip()
    if stripped.startswith("{"):
        return _from_json(text, source)
    values: dict[str, tuple[int, str]] = {}
    bare: list[str] = []
    for number, line in enumerate(text.splitlines(), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        key, colon, value = line.partition(":")
        if colon and re.fullmatch(r"[A-Za-z_ ]+", key.strip()):
            name = key.strip().lower()
            if name not in ("name", "model", "base", "length", "route"):
                raise InstanceError(f"{source}: line {number}: unknown key {key.strip()!r} "
                                    f"(NAME, MODEL, BASE, LENGTH, ROUTE)")
            if name in values:  # a second one would silently replace the first
                raise InstanceError(f"{source}: line {number}: a second {key.strip().upper()} line (the first is "
                                    f"line {values[name][0]}); give it once")
            values[name] = (number, value)
        else:
            bare.append(line)
    if "route" in values and bare:
        raise InstanceError(f"{source}: a ROUTE line and lines without a key; give the route once")
    route_text = values["route"][1] if "route" in values else " , ".join(bare) if bare else ""
    if not route_text.strip():
        raise InstanceError(f"{source}: no route (a line 'ROUTE: 1 -> 504 -> ... -> 613', or the ids alone)")
    where = f"{source}: line {values['route'][0]}" if "route" in values else source
    route = tuple(parse_route(route_text.replace("\n", ","), what=where))
    claimed = decimals = base = model = None
    if "length" in values:
        claimed, decimals = _length(values["length"][1], f"{source}: line {values['length'][0]}")
    if "base" in values:
        number, value = values["base"]
        if value.strip() not in ("0", "1"):
            raise InstanceError(f"{source}: line {number}: BASE must be 0 or 1, got {value.strip()!r}")
        base = int(value)
    if "model" in values:
        model = parse_model(values["model"][1], f"{source}: line {values['model'][0]}")
    name = values["name"][1].strip() if "name" in values else None
    return Solution(route, claimed, decimals, model, base, name)


def _from_json(text: str, source: str) -> Solution:
    try:
        data = json.loads(text)
    except json.JSONDecodeError as error:
        raise InstanceError(f"{source}: not valid JSON (line {error.lineno}: {error.msg})") from None
    if not isinstance(data, dict) or not isinstance(data.get("route"), list):
        raise InstanceError(f"{source}: a JSON solution needs \"route\": [ids]")
    route = data["route"]
    if not route or any(isinstance(point, bool) or not isinstance(point, int) or point < 0 for point in route):
        raise InstanceError(f"{source}: \"route\" must be a non-empty list of non-negative integer ids")
    claimed = data.get("length", data.get("length_m"))
    if claimed is not None and (isinstance(claimed, bool) or not isinstance(claimed, (int, float))):
        raise InstanceError(f"{source}: \"length\" must be a number of metres")
    model = None
    if isinstance(data.get("model"), str):
        model = parse_model(data["model"], source)
    elif isinstance(data.get("flight_model"), dict):  # a uavplan result
        try:
            model = FlightModel.from_dict(data["flight_model"])
        except InstanceError as error:
            raise InstanceError(f"{source}: flight_model: {error}") from None
    base = data.get("base")
    if base not in (None, 0, 1):
        raise InstanceError(f"{source}: \"base\" must be 0 or 1")
    decimals = None if claimed is None or "length_m" in data else _decimals(repr(float(claimed)))
    return Solution(tuple(route), None if claimed is None else float(claimed), decimals, model, base,
                    data.get("name") or data.get("instance"))


def read_solution(path: str | os.PathLike) -> Solution:
    """Read a solution file (text or JSON; see the module's notes).

    Raises
    ------
    InstanceError
    """
    from .files import read_bytes

    raw = read_bytes(Path(path), MAX_SOLUTION_BYTES, "solution file")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        raise InstanceError(f"{path}: solution file is not UTF-8 text (byte {error.start})") from None
    return parse_solution_text(text, str(path))

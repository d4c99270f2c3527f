"""Values typed by people: routes and limits as text.

Examples
--------
>>> from uavplan.formats import parse_route, parse_limits
>>> parse_route("0,503,69,612")
[0, 503, 69, 612]
>>> parse_route("0 -> 503 -> 612")
[0, 503, 612]
>>> parse_limits("20,10,15,20,20,0.001").theta
20.0
"""

from __future__ import annotations

import re

from ..errors import InstanceError, RouteError
from ..instance import LIMIT_NAMES, Limits

__all__ = ["parse_route", "parse_limits", "ROUTE_SEPARATORS"]

#: What may separate the ids of a route: commas, arrows (``->``, ``→``) or white space.
ROUTE_SEPARATORS = re.compile(r"\s*(?:,|->|→|\s)\s*")


def parse_route(text: str, what: str = "--route") -> list[int]:
    """Parse ``"0,503,69,...,612"`` (or the same with arrows or spaces) into a list of ids.

    Raises
    ------
    RouteError
        An empty route, or a part that is not a non-negative integer (``5 03`` is refused, not
        read as 503).
    """
    if not isinstance(text, str):
        raise RouteError(f"{what} must be text like 0,503,612, got {type(text).__name__}")
    stripped = text.strip()
    if not stripped:
        raise RouteError(f"{what} is empty; give point ids separated by commas, e.g. 0,503,612")
    # Commas and arrows separate; white space only separates where no comma or arrow is used.
    if re.search(r",|->|→", stripped):
        parts = [part.strip() for part in re.split(r",|->|→", stripped)]
        if parts and parts[-1] == "":
            parts.pop()  # a trailing comma
    else:
        parts = stripped.split()
    route = []
    for position, part in enumerate(parts, start=1):
        if not re.fullmatch(r"\d+", part):
            shown = part if part else "(nothing)"
            raise RouteError(f"{what}: part {position} {shown!r} is not a point id (a non-negative integer)")
        route.append(int(part))
    return route


def parse_limits(text: str) -> Limits:
    """Parse ``"alpha1,alpha2,beta1,beta2,theta,delta"`` into :class:`~uavplan.instance.Limits`.

    Raises
    ------
    InstanceError
    """
    if not isinstance(text, str) or not text.strip():
        raise InstanceError("--limits is empty; give six numbers alpha1,alpha2,beta1,beta2,theta,delta")
    parts = [p.strip() for p in text.split(",")]
    if len(parts) != 6:
        raise InstanceError(
            f"--limits needs six numbers alpha1,alpha2,beta1,beta2,theta,delta, got {len(parts)}: {text!r}"
        )
    values = []
    for name, part in zip(LIMIT_NAMES, parts):
        try:
            values.append(float(part))
        except ValueError:
            raise InstanceError(f"--limits: {name} is not a number: {part!r}") from None
    return Limits(*values)

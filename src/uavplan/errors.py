"""Exceptions raised by uavplan.

Every error a user can cause with bad input derives from :class:`UavplanError`; the command
line catches it, prints its one-line message and exits with status 2. Anything else escaping
is a bug.
"""

from __future__ import annotations

__all__ = [
    "UavplanError",
    "InstanceError",
    "RouteError",
    "ConfigError",
]


class UavplanError(Exception):
    """Base class of the errors caused by input: a file, a route, a setting."""


class InstanceError(UavplanError, ValueError):
    """A field of points could not be read or is not valid.

    The message names the file and, where it applies, the row.
    """


class RouteError(UavplanError, ValueError):
    """A route is malformed: unknown ids, repeated points, not from A to B."""


class ConfigError(UavplanError, ValueError):
    """A solver or campaign setting is out of its valid range."""

"""Exceptions raised by uavplan.

Every error a user can cause with bad input derives from :class:`UavplanError`; the command
line catches it, prints its one-line message and exits with status 2. Anything else escaping
is a bug.

The tree::

    UavplanError
    ├── InstanceError    a field cannot be read or is not valid (also a ValueError)
    ├── RouteError       a route is malformed (also a ValueError)
    ├── ConfigError      a setting is unknown or out of range (also a ValueError)
    ├── PluginError      a plug-in solver raised an exception (its message kept)
    └── OutputError      an output cannot be written where it was asked for (also an OSError)
"""

from __future__ import annotations

__all__ = [
    "known",
    "UavplanError",
    "InstanceError",
    "RouteError",
    "ConfigError",
    "PluginError",
    "OutputError",
]


class UavplanError(Exception):
    """Base class of the errors caused by input: a file, a route, a setting, an output path."""


class InstanceError(UavplanError, ValueError):
    """A field of points could not be read or is not valid.

    The message names the file and, where it applies, the row.
    """


class RouteError(UavplanError, ValueError):
    """A route is malformed: unknown ids, repeated points, not from A to B."""


class ConfigError(UavplanError, ValueError):
    """A solver, campaign or command setting is unknown or out of its valid range."""


def known(table, name, what: str, error: type = None):
    """``table[name]``, or ``error`` (ConfigError by default) naming the known entries.

    >>> known({"a": 1}, "a", "thing")
    1
    >>> known({"a": 1}, "b", "thing")
    Traceback (most recent call last):
    ...
    uavplan.errors.ConfigError: unknown thing 'b' (known: a)
    """
    try:
        return table[name]
    except (KeyError, TypeError):
        raise (error or ConfigError)(f"unknown {what} {name!r} (known: {', '.join(table)})") from None


class PluginError(UavplanError):
    """A plug-in solver (not part of uavplan) raised an exception; the message names the
    plug-in and the exception, ``__cause__`` holds it with its traceback."""


class OutputError(UavplanError, OSError):
    """An output cannot be written: a folder, a device, an input file, a missing folder, a
    full disk. Raised before any work where the outputs are checked first."""

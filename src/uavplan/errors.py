"""Exceptions raised by uavplan.

Every error a user can cause with bad input derives from :class:`UavplanError`; the command
line catches it, prints its one-line message and exits with status 2. Anything else escaping
is a bug.

The tree::

    UavplanError
    ├── InstanceError    a field cannot be read or is not valid (also a ValueError)
    ├── RouteError       a route is malformed (also a ValueError)
    ├── ResultError      a result read back (JSON) is not one (also a ValueError)
    ├── ConfigError      a setting is unknown or out of range (also a ValueError)
    ├── PluginError      a plug-in solver raised an exception (its message kept)
    ├── WorkerError      a worker process died (killed, out of memory); exit status 1
    └── OutputError      an output cannot be written where it was asked for (also an OSError)

An error's ``exit_status`` is the command line's exit status for it (2, bad input, unless
the class says otherwise).
"""

from __future__ import annotations

__all__ = [
    "known",
    "UavplanError",
    "InstanceError",
    "RouteError",
    "ResultError",
    "ConfigError",
    "PluginError",
    "WorkerError",
    "OutputError",
]


class UavplanError(Exception):
    """Base class of the errors caused by input: a file, a route, a setting, an output path."""

    exit_status = 2


class InstanceError(UavplanError, ValueError):
    """A field of points could not be read or is not valid.

    The message names the file and, where it applies, the row.
    """


class RouteError(UavplanError, ValueError):
    """A route is malformed: unknown ids, repeated points, not from A to B."""


class ResultError(UavplanError, ValueError):
    """A result read back (``Result.from_dict``, a ``solve --json`` file) is not one: not an
    object, a key missing or of the wrong type, a length that is not a number, a feasible
    route without a length. The message names the key."""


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


class WorkerError(UavplanError):
    """A worker process (of a campaign, a comparison, a policy's flights) ended without
    answering: killed, or out of memory. Not the input's fault: exit status 1, and the message
    says what was kept (a campaign's store keeps every finished run and resumes)."""

    exit_status = 1


class OutputError(UavplanError, OSError):
    """An output cannot be written: a folder, a device, an input file, a missing folder, a
    full disk. Raised before any work where the outputs are checked first."""

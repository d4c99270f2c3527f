"""Reading input files with a size limit, refusing devices."""

from __future__ import annotations

import os
import stat
from pathlib import Path

from ..errors import InstanceError, UavplanError

__all__ = ["read_bytes", "read_json", "check_readable", "MAX_FILE_BYTES", "MAX_JSON_BYTES"]

#: Largest JSON file read (bytes).
MAX_JSON_BYTES = 256 << 20


#: Largest field file read (bytes): a path to an endless stream stops here, not at MemoryError.
MAX_FILE_BYTES = 1 << 30


def check_readable(path: str | os.PathLike, what: str = "field file",
                   error: type[UavplanError] = InstanceError) -> None:
    """Refuse a device (``/dev/zero``, a disk) named as an input, or a link to one.

    FIFOs are read (``<(command)``), within the size limit of the reader.
    """
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return  # the reader reports a missing or unreadable file in its own words
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        raise error(f"{path}: is a device, not a {what}")


def read_bytes(path: str | os.PathLike, limit: int = MAX_FILE_BYTES, what: str = "field file",
               error: type[UavplanError] = InstanceError) -> bytes:
    """The bytes of ``path``, refusing a device, a folder or more than ``limit`` bytes.

    Raises
    ------
    InstanceError (or ``error``)
    """
    path = Path(path)
    check_readable(path, what, error)
    try:
        with open(path, "rb") as handle:
            data = handle.read(limit + 1)
    except IsADirectoryError:
        raise error(f"{path}: cannot read {what} (it is a folder)") from None
    except OSError as failure:
        raise error(f"{path}: cannot read {what} ({failure.strerror or failure})") from None
    if len(data) > limit:
        raise error(f"{path}: larger than {limit:,} bytes, the most a {what} may hold")
    return data


def read_json(path: str | os.PathLike, what: str = "JSON file"):
    """Parse a JSON file, with one-line errors naming it.

    Raises
    ------
    InstanceError
        A missing, unreadable, too large or not UTF-8 file, or one that is not JSON.
    """
    import json

    raw = read_bytes(Path(path), MAX_JSON_BYTES, what)
    try:
        return json.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as error:
        raise InstanceError(f"{path}: {what} is not UTF-8 text (byte {error.start})") from None
    except json.JSONDecodeError as error:
        raise InstanceError(f"{path}: not a valid {what} (line {error.lineno}: {error.msg})") from None

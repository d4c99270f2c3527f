"""Reading input files with a size limit."""

from __future__ import annotations

from pathlib import Path

from ..errors import InstanceError

__all__ = ["read_bytes", "MAX_FILE_BYTES"]


#: Largest field file read (bytes): a path to an endless device stops here, not at MemoryError.
MAX_FILE_BYTES = 1 << 30


def read_bytes(path: Path, limit: int = MAX_FILE_BYTES) -> bytes:
    """The bytes of ``path``, refusing more than ``limit``."""
    try:
        with open(path, "rb") as handle:
            data = handle.read(limit + 1)
    except IsADirectoryError:
        raise InstanceError(f"{path}: cannot read file (it is a folder)") from None
    except OSError as error:
        raise InstanceError(f"{path}: cannot read file ({error.strerror or error})") from None
    if len(data) > limit:
        raise InstanceError(f"{path}: larger than {limit:,} bytes, the most a field file may hold")
    return data

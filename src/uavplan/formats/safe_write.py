"""Writing output files safely.

- A regular file (or a new path) is written to a temporary file beside it and renamed over
  it, so an error half-way leaves the old file, or nothing, behind. A symbolic link to a
  regular file keeps being a link: its target is replaced.
- A character device, a FIFO or a socket (``/dev/stdout``, ``/dev/null``, a named pipe), or a
  link to one, is written in place: it is never replaced by a regular file.
- A block device, a folder, or a path equal to an input or to another output is refused with
  one line (:class:`~uavplan.errors.OutputError`), before any work starts when the caller
  checks its outputs first with :func:`check_outputs`.
- A file of the installed package itself (the official datasets, the library's certificates,
  the aircraft table, ...) is an input of every command that may read it, so it is refused
  too; only the commands that regenerate one (``library certify``, ``aircraft measure``) pass
  ``packaged=True`` for their product.
"""

from __future__ import annotations

import os
import shutil
import stat
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Iterable, Iterator, Sequence

from ..errors import OutputError

__all__ = ["check_output", "check_outputs", "output_file", "packaged_file", "write_folder", "write_text", "write_bytes",
           "same_file"]


def _status(path: Path) -> os.stat_result | None:
    try:
        return os.stat(path)  # follows links: the kind of what a write would reach
    except FileNotFoundError:
        return None
    except OSError as error:
        raise OutputError(f"{path}: cannot write ({error.strerror or error})") from None


def _special(status: os.stat_result | None) -> bool:
    return status is not None and (stat.S_ISCHR(status.st_mode) or stat.S_ISFIFO(status.st_mode)
                                   or stat.S_ISSOCK(status.st_mode))


def same_file(first: str | os.PathLike, second: str | os.PathLike) -> bool:
    """Whether two paths name the same file (or the same new path)."""
    try:
        return os.path.samefile(first, second)
    except OSError:
        return os.path.realpath(first) == os.path.realpath(second)


def _package_folder() -> str:
    return os.path.realpath(Path(__file__).resolve().parent.parent)


def packaged_file(path: str | os.PathLike) -> bool:
    """Whether ``path`` resolves to an existing file inside the installed uavplan package."""
    real = os.path.realpath(path)
    return os.path.isfile(real) and os.path.commonpath([real, _package_folder()]) == _package_folder()


def check_output(path: str | os.PathLike, what: str = "output", inputs: Iterable[str | os.PathLike] = (),
                 packaged: bool = False) -> Path:
    """Check that ``path`` can be written as an output, without writing anything.

    ``packaged=True`` lets a command that regenerates a packaged file (a certificate, the
    aircraft table) write it; any other command is refused one.

    Raises
    ------
    OutputError
        ``path`` is a folder, a block device, an input, a file of the installed package, a
        dangling link, or its folder is missing or not writable.
    """
    target = Path(path)
    if str(path) == "":
        raise OutputError(f"{what}: the path is empty")
    status = _status(target)
    if status is not None and stat.S_ISDIR(status.st_mode):
        raise OutputError(f"{what}: {target} is a folder, not a file")
    if status is not None and stat.S_ISBLK(status.st_mode):
        raise OutputError(f"{what}: {target} is a block device; uavplan does not write to devices like it")
    for item in inputs:
        if item is not None and (status is not None or os.path.lexists(target)) and same_file(target, item):
            raise OutputError(f"{what}: {target} is also an input; give another path")
    if not packaged and status is not None and packaged_file(target):
        raise OutputError(f"{what}: {target} is a file of the installed uavplan package, which uavplan reads "
                          f"(an input); give another path")
    if _special(status):
        return target
    if status is None and os.path.islink(target):
        raise OutputError(f"{what}: {target} is a link to a missing file")
    folder = Path(os.path.realpath(target)).parent
    if not folder.is_dir():
        raise OutputError(f"{what}: folder {folder} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputError(f"{what}: folder {folder} is not writable")
    if status is not None and not os.access(target, os.W_OK):
        raise OutputError(f"{what}: {target} is not writable")
    return target


def check_outputs(outputs: Sequence[tuple[str, str | os.PathLike | None]],
                  inputs: Iterable[str | os.PathLike] = ()) -> None:
    """Check every ``(what, path)`` output (None: not asked for) and that no two are the same."""
    inputs = [item for item in inputs if item is not None]
    seen: list[tuple[str, Path]] = []
    for what, path in outputs:
        if path is None:
            continue
        target = check_output(path, what, inputs)
        if _special(_status(target)):
            continue  # /dev/null twice is fine
        for other_what, other in seen:
            if same_file(target, other):
                raise OutputError(f"{what} and {other_what} name the same file {target}; give two paths")
        seen.append((what, target))


@contextmanager
def output_file(path: str | os.PathLike, suffix: str | None = None, what: str = "output",
                packaged: bool = False) -> Iterator[Path]:
    """Yield a temporary path to write; on success it becomes ``path`` (see the module notes).

    ``suffix`` keeps the extension for writers that look at it (matplotlib, openpyxl).
    """
    target = check_output(path, what, packaged=packaged)
    suffix = suffix if suffix is not None else target.suffix
    special = _special(_status(target))
    folder = None if special else Path(os.path.realpath(target)).parent
    try:
        handle, temporary = tempfile.mkstemp(prefix=f".{target.name}.", suffix=suffix, dir=folder)
    except OSError as error:
        raise OutputError(f"cannot write {target} ({error.strerror or error})") from None
    os.close(handle)
    temporary_path = Path(temporary)
    # mkstemp creates the file private (0600); give it the permissions a plain open() would.
    os.chmod(temporary_path, 0o666 & ~_umask())
    try:
        yield temporary_path
        if special:
            with open(temporary_path, "rb") as source:
                # Unlinked before the device is opened: a FIFO's open blocks until a reader
                # comes, and a process killed meanwhile must leave no temporary file behind.
                temporary_path.unlink()
                with open(target, "wb") as sink:
                    shutil.copyfileobj(source, sink)
        else:
            os.replace(temporary_path, os.path.realpath(target))
    except OSError as error:
        raise OutputError(f"cannot write {target} ({error.strerror or error})") from None
    finally:
        temporary_path.unlink(missing_ok=True)


def write_bytes(path: str | os.PathLike, data: bytes, what: str = "output", packaged: bool = False) -> None:
    with output_file(path, what=what, packaged=packaged) as temporary:
        temporary.write_bytes(data)


def write_text(path: str | os.PathLike, text: str, what: str = "output", packaged: bool = False) -> None:
    write_bytes(path, text.encode("utf-8"), what=what, packaged=packaged)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_folder(folder: str | os.PathLike, files: dict, what: str = "--out") -> None:
    """Write ``files`` (relative path: text) as the folder ``folder``, new or empty: every file
    goes into a hidden staging folder beside it, which is then renamed into place, so a write
    that fails half-way (a full disk, a file size limit) leaves no folder and no file. A link
    to an empty folder is written through.

    Raises
    ------
    OutputError
        Its parent folder is missing or not writable, it is packaged, or a write failed.
    """
    folder = Path(folder)
    target = Path(os.path.realpath(folder))
    parent = target.parent
    if not parent.is_dir():
        raise OutputError(f"{what} {folder}: folder {parent} does not exist")
    if packaged_file(target):
        raise OutputError(f"{what} {folder}: a file of the installed uavplan package; give another path")
    try:
        staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.", dir=parent))
    except OSError as error:
        raise OutputError(f"{what} {folder}: cannot write in {parent} ({error.strerror or error})") from None
    try:
        os.chmod(staging, 0o777 & ~_umask())
        for relative, text in files.items():
            path = staging / relative
            try:
                path.parent.mkdir(parents=True, exist_ok=True)
                path.write_text(text, encoding="utf-8")
            except OSError as error:
                raise OutputError(f"cannot write {folder / relative} ({error.strerror or error}); nothing was "
                                  f"written") from None
        try:
            if target.is_dir():
                target.rmdir()  # empty (the callers check): the staged folder takes its place
            os.rename(staging, target)
        except OSError as error:
            raise OutputError(f"cannot write {folder} ({error.strerror or error}); nothing was written") from None
    finally:
        shutil.rmtree(staging, ignore_errors=True)


"""The ``uavplan`` command line.

Every command has ``--help`` with examples. Exit statuses (also in the README and ``uavplan
--help``):

====  ==========================================================================================
0     a feasible result (a route, a front, a finished campaign)
1     no feasible route, an infeasible evaluated route, or failed runs in a campaign
2     bad input: a file, an option, an output that cannot be written; one line on stderr and
      nothing written
70    a bug in uavplan: the traceback is printed, with a line asking to report it
130   interrupted (Ctrl-C)
====  ==========================================================================================

The commands live in :mod:`.solving` (solve, evaluate), :mod:`.experimenting` (compare,
campaign), :mod:`.simulating` (simulate) and :mod:`.tools` (generate, plot, datasets, bench); each imports what it needs only
when it runs, so ``--help`` and bad input are quick.
"""

from __future__ import annotations

import argparse
import errno
import os
import sys
from typing import Sequence

from ..errors import UavplanError
from . import experimenting, research, simulating, solving, tools

__all__ = ["main", "build_parser", "Parser", "EXIT_OK", "EXIT_NO_ROUTE", "EXIT_INPUT_ERROR", "EXIT_BUG",
           "EXIT_INTERRUPTED"]

EXIT_OK, EXIT_NO_ROUTE, EXIT_INPUT_ERROR, EXIT_BUG, EXIT_INTERRUPTED = 0, 1, 2, 70, 130
EXIT_TERMINATED = 143  # 128 + SIGTERM, as a shell reports a process it ended


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where the process is, so that it cleans up as an interrupt does
    (temporary folders, partial outputs, a campaign's store)."""


def _on_terminate(signal_number, frame):
    raise Terminated


def _catch_terminate():
    """Turn SIGTERM into :class:`Terminated` while a command runs (main thread only); returns
    the handler to put back, or None."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        return None
    try:
        return signal.signal(signal.SIGTERM, _on_terminate)
    except (ValueError, OSError):
        return None

_DESCRIPTION = """\
Plan the flight route of a UAV through a 3-D field of positioning-error correction points:
the shortest route (or fewest corrections) that keeps the accumulated vertical and horizontal
errors within the limits, proven optimal by label setting, or found by GAVNS / GA.
"""

_EPILOG = """\
examples:
  uavplan solve gmcm2019-1                        # the official dataset 1: proven optimum
  uavplan solve gmcm2019-2 --turn-radius 200 --json route.json
  uavplan compare gmcm2019-1 --seeds 30           # the paper's GA vs GAVNS experiment
  uavplan datasets                                # the official datasets shipped with uavplan

exit statuses: 0 a feasible result, 1 no feasible route (or an infeasible evaluated route,
failed campaign runs), 2 bad input (one line on stderr, nothing written), 70 a bug in
uavplan, 130 interrupted.
"""


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors (and a pointer to ``--help``), no abbreviated options."""

    def __init__(self, *arguments, **options) -> None:
        options.setdefault("allow_abbrev", False)
        options.setdefault("formatter_class", argparse.RawDescriptionHelpFormatter)
        super().__init__(*arguments, **options)

    def error(self, message: str):
        first = " ".join(message.split())
        self.exit(EXIT_INPUT_ERROR, f"uavplan: error: {first} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    from ..version import __version__

    parser = Parser(prog="uavplan", description=_DESCRIPTION, epilog=_EPILOG)
    parser.add_argument("--version", action="version", version=f"uavplan {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    commands.required = True
    for module in (solving, experimenting, research, simulating, tools):
        module.add_commands(commands)
    return parser


def _line(message: str) -> str:
    return " ".join(str(message).split())


def _os_error(error: OSError) -> str:
    where = f"{error.filename}: " if getattr(error, "filename", None) else ""
    return f"{where}{error.strerror or error}"


def _report_bug() -> int:
    import traceback

    traceback.print_exc()
    print("uavplan: internal error (a bug in uavplan): please report it with the command line and the traceback "
          "above", file=sys.stderr)
    return EXIT_BUG


class _GuardedStdout:
    """Standard output whose write errors name it (``No space left on device`` alone says not where)."""

    def __init__(self, stream) -> None:
        self._stream = stream

    def _guard(self, method, *arguments):
        if self._stream is None:
            raise OSError(errno.EBADF, "it is closed", "standard output")
        try:
            return method(*arguments)
        except BrokenPipeError:
            raise
        except OSError as error:
            raise OSError(error.errno, error.strerror or str(error), "standard output") from None

    def write(self, text: str) -> int:
        return self._guard(lambda: self._stream.write(text))

    def flush(self) -> None:
        if self._stream is not None:
            self._guard(self._stream.flush)

    def isatty(self) -> bool:
        return self._stream is not None and self._stream.isatty()

    def __getattr__(self, name: str):
        if self._stream is None:
            raise OSError(errno.EBADF, "it is closed", "standard output")
        return getattr(self._stream, name)


def _silence_stdout() -> None:
    # Python flushes stdout at exit; after a failed write that would print a second error.
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 1)
    except OSError:
        pass


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    import sqlite3

    parser = build_parser()
    args, unknown = parser.parse_known_args(argv)
    if unknown:  # reported by the command's own parser, whose --help lists what it takes
        getattr(args, "command_parser", parser).error(f"unrecognized arguments: {' '.join(unknown)}")
    stdout = sys.stdout
    sys.stdout = _GuardedStdout(stdout)
    previous = _catch_terminate()
    try:
        from .common import RENAMED_COMMANDS, deprecated

        if getattr(args, "command", None) in RENAMED_COMMANDS:
            deprecated(args, f"uavplan {args.command}", f"uavplan {RENAMED_COMMANDS[args.command]}")
        status = int(args.handler(args) or 0)
        sys.stdout.flush()
        return status
    except UavplanError as error:
        print(f"uavplan: error: {_line(error)}", file=sys.stderr)
        return int(getattr(error, "exit_status", EXIT_INPUT_ERROR))
    except Terminated:
        print("uavplan: terminated", file=sys.stderr)
        return EXIT_TERMINATED
    except KeyboardInterrupt:
        print("uavplan: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        _silence_stdout()  # the reader went away (| head): nothing more to say
        return EXIT_OK
    except OSError as error:
        _silence_stdout()
        print(f"uavplan: error: {_line(_os_error(error))}", file=sys.stderr)
        return EXIT_INPUT_ERROR
    except sqlite3.DatabaseError as error:
        from ..experiments.store import write_stopped, write_stopped_message

        message = write_stopped_message("campaign store", error) if write_stopped(error) else f"campaign store: {error}"
        print(f"uavplan: error: {_line(message)}", file=sys.stderr)
        return EXIT_INPUT_ERROR
    except Exception:  # anything else is a bug: keep its traceback
        return _report_bug()
    finally:
        sys.stdout = stdout
        if previous is not None:
            import signal

            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

"""Running plug-ins so that they cannot take uavplan with them.

A plug-in is somebody else's code. It may not choose uavplan's exit status, end its process or
write on its standard output (which carries ``--json -``). So:

- :func:`guarded_import` imports a plug-in with standard output held back and turns a
  ``SystemExit`` or any exception raised at import into a :class:`~uavplan.errors.PluginError`;
- :func:`run_guarded` runs the solver in a forked child process where the system has ``fork``
  (else in this process): the child sends its answer back through a pipe, so ``sys.exit``,
  ``os._exit`` or a crash in the plug-in become one :class:`~uavplan.errors.PluginError`
  naming the plug-in, and its standard output goes nowhere near uavplan's.

Whatever a plug-in printed is dropped, and one note on stderr says how much.
"""

from __future__ import annotations

import contextlib
import io
import os
import pickle
import sys
import traceback
from typing import Any, Callable

from ..errors import PluginError

__all__ = ["guarded_import", "run_guarded"]


def _note_output(name: str, text: str) -> None:
    if text:
        lines = len(text.splitlines()) or 1
        print(f"uavplan: note: the plug-in {name} wrote {lines} line{'s' if lines != 1 else ''} to standard output; "
              f"dropped (standard output carries uavplan's results)", file=sys.stderr, flush=True)


def _where(error: BaseException) -> str:
    frames = traceback.extract_tb(error.__traceback__)
    return f" at {frames[-1].filename}:{frames[-1].lineno}" if frames else ""


def _exit_code(error: SystemExit) -> str:
    return repr(error.code) if error.code is not None else ""


def guarded_import(name: str, load: Callable[[], Any]) -> Any:
    """``load()`` (which imports a plug-in), its standard output held back.

    Raises
    ------
    PluginError
        The import called ``sys.exit`` or raised (the message names the plug-in).
    """
    captured = io.StringIO()
    try:
        with contextlib.redirect_stdout(captured):
            return load()
    except SystemExit as error:
        raise PluginError(f"the plug-in {name} called sys.exit({_exit_code(error)}) while it was imported") from None
    except PluginError:
        raise
    except Exception as error:
        from ..errors import ConfigError

        if isinstance(error, ConfigError):
            raise
        raise PluginError(f"the plug-in {name} could not be imported: it raised {type(error).__name__}: {error}"
                          f"{_where(error)}") from error
    finally:
        _note_output(name, captured.getvalue())


def _call(name: str, function: Callable, arguments: tuple, in_child: bool = False) -> tuple:
    """Call the plug-in, its output held back: ("returned", outcome, output) or
    ("raised", why, output). In a child process every exception the plug-in raises is its
    own (KeyboardInterrupt and other BaseExceptions included: a real interrupt reaches the
    parent, which stops the child); in this process a KeyboardInterrupt is the user's."""
    captured = io.StringIO()
    try:
        with contextlib.redirect_stdout(captured):
            outcome = function(*arguments)
        return "returned", outcome, captured.getvalue()
    except SystemExit as error:
        return "raised", f"the plug-in {name} called sys.exit({_exit_code(error)})", captured.getvalue()
    except BaseException as error:
        if isinstance(error, KeyboardInterrupt) and not in_child:
            raise
        text = f": {error}" if str(error) else ""
        return "raised", f"the plug-in {name} raised {type(error).__name__}{text}{_where(error)}", \
            captured.getvalue()


def _in_child(name: str, function: Callable, arguments: tuple, pipe: int) -> None:
    """The child's side: standard output to nowhere, the answer pickled into ``pipe``."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 1)  # output from C code too
        kind, value, output = _call(name, function, arguments, in_child=True)
        try:
            payload = pickle.dumps((kind, value, output), protocol=pickle.HIGHEST_PROTOCOL)
        except Exception as error:
            payload = pickle.dumps(("raised", f"the plug-in {name} returned a {type(value).__name__} that cannot be "
                                              f"passed back ({type(error).__name__}: {error})", output))
        view = memoryview(len(payload).to_bytes(8, "big") + payload)  # its length first: see _receive
        while view:
            written = os.write(pipe, view)
            view = view[written:]
    finally:
        os._exit(0)


def _receive(pipe: int, child: int) -> tuple[bytes, int]:
    """The child's answer and its wait status. The answer comes with its length, so that it is
    complete without waiting for the pipe to close: a process the plug-in started holds the
    pipe open as long as it lives, and the run must end when the plug-in does. A child that
    ends without a whole answer gives b""."""
    import select

    data = bytearray()
    status = None
    while True:
        if len(data) >= 8 and len(data) >= 8 + int.from_bytes(data[:8], "big"):
            break
        readable, _, _ = select.select([pipe], [], [], 0.05)
        if readable:
            chunk = os.read(pipe, 1 << 20)
            if not chunk:
                break  # every writer closed it
            data += chunk
            continue
        ended, status = os.waitpid(child, os.WNOHANG)
        if ended:
            while select.select([pipe], [], [], 0)[0] and (chunk := os.read(pipe, 1 << 20)):
                data += chunk  # what it wrote before it ended
            break
        status = None
    if status is None:
        _, status = os.waitpid(child, 0)
    whole = len(data) >= 8 and len(data) == 8 + int.from_bytes(data[:8], "big")
    return (bytes(data[8:]) if whole else b""), status


def _stop_group(child: int) -> None:
    """Stop whatever the plug-in left running: its child process's whole group."""
    import signal

    with contextlib.suppress(OSError):
        os.killpg(child, signal.SIGKILL)


def _status_text(status: int) -> str:
    if os.WIFSIGNALED(status):
        return f"was killed by signal {os.WTERMSIG(status)}"
    return f"ended the process (exit status {os.waitstatus_to_exitcode(status)})"


def run_guarded(name: str, function: Callable, *arguments) -> Any:
    """``function(*arguments)``, a plug-in's solver, run so that it cannot end uavplan's process
    nor write on its standard output.

    Raises
    ------
    PluginError
        The plug-in raised, called ``sys.exit``, ended its process, or returned something that
        cannot be passed back (the message names the plug-in).
    """
    if not hasattr(os, "fork") or os.environ.get("UAVPLAN_PLUGIN_IN_PROCESS"):
        kind, value, output = _call(name, function, arguments)
    else:
        read_end, write_end = os.pipe()
        sys.stdout.flush()
        sys.stderr.flush()
        child = os.fork()
        if child == 0:  # pragma: no cover (runs in the child, which never returns)
            os.close(read_end)
            with contextlib.suppress(OSError):
                os.setpgid(0, 0)  # its own group: whatever it starts is stopped with it (_stop_group)
            _in_child(name, function, arguments, write_end)
        with contextlib.suppress(OSError):
            os.setpgid(child, child)  # also here, so that the group exists before either goes on
        os.close(write_end)
        try:
            payload, status = _receive(read_end, child)
        except BaseException:
            with contextlib.suppress(OSError):
                os.kill(child, 9)
            with contextlib.suppress(OSError):
                os.waitpid(child, 0)
            raise
        finally:
            os.close(read_end)
            _stop_group(child)
        if not payload:
            raise PluginError(f"the plug-in {name} {_status_text(status)} without returning a result")
        kind, value, output = pickle.loads(payload)
    _note_output(name, output)
    if kind == "raised":
        raise PluginError(value)
    return value

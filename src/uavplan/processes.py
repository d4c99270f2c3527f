"""Helper processes that never outlive the process that started them."""

from __future__ import annotations

import os
import signal
import threading
import time

__all__ = ["die_with_parent"]


def die_with_parent(parent: int | None = None) -> None:
    """Make this process end when its parent does (a ``kill -9`` of ``uavplan campaign run``
    must leave no worker or compiler behind).

    ``parent`` is the pid of the process that started this one, as that process knew itself
    (a child that starts slowly may find itself adopted by init already); default: the
    current parent.

    Notes
    -----
    Linux's parent-death signal (``PR_SET_PDEATHSIG``) ends it at once; a daemon thread that
    checks the parent every second covers other systems, and a parent that died before either
    was armed.
    """
    parent = os.getppid() if parent is None else parent
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL), 0, 0, 0)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass
    if os.getppid() != parent:  # orphaned before the signal was armed
        os._exit(1)

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(1.0)
        os._exit(1)

    threading.Thread(target=watch, name="uavplan-parent-watch", daemon=True).start()

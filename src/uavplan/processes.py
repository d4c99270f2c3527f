"""Helper processes that never outlive the process that started them, and a map of one
function over many inputs on them (local processes, or a Dask cluster)."""

from __future__ import annotations

import os
import signal
import threading
import time
from typing import Callable, Iterable

__all__ = ["DASK_CONNECT_TIMEOUT", "dask_client", "die_with_parent", "local_cores", "parallel_map", "start_pool"]

#: Seconds to wait for a Dask scheduler before reporting it unreachable.
DASK_CONNECT_TIMEOUT = 30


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


def _ready() -> bool:
    return True


def start_pool(workers: int, initializer=None, initargs: tuple = ()):
    """A ProcessPoolExecutor of ``workers`` spawned processes, every one started now.

    A spawned process imports the parent's ``__main__`` script again before it runs anything,
    so a plain script calling :func:`uavplan.experiments.compare.compare` at its top level
    (without an ``if __name__ == "__main__":`` guard) would start the comparison again in
    every worker, which fails and breaks the pool. The workers run uavplan's functions only
    and need nothing of the script: they are started here, all at once (a spawned pool starts
    a process per task submitted until it is full), with the script's path hidden from them.

    Raises
    ------
    WorkerError
        A worker could not start.
    """
    import multiprocessing
    import sys
    from concurrent.futures import ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                               initializer=initializer, initargs=initargs)
    main = vars(sys.modules["__main__"]) if "__main__" in sys.modules else {}
    hidden = {name: main[name] for name in ("__file__", "__spec__") if name in main}
    try:
        main.pop("__file__", None)
        if "__spec__" in main:
            main["__spec__"] = None  # multiprocessing reads it; None: no module to import either
        started = [pool.submit(_ready) for _ in range(workers)]
    finally:
        main.update(hidden)
    try:
        wait(started)
        for future in started:
            future.result()
    except BrokenProcessPool:
        pool.shutdown(wait=True, cancel_futures=True)
        from .errors import WorkerError

        raise WorkerError("a worker process could not start") from None
    return pool


def local_cores() -> int:
    """The cores this process may run on."""
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1))


def dask_client(address: str):
    """``(client, cluster)``: a connection to the Dask scheduler at ``address``, or for
    ``local`` a LocalCluster of one single-threaded worker process per core (``cluster`` None
    for a remote one). Close the client, then the cluster.

    Raises
    ------
    ConfigError
        dask.distributed is not installed, or the scheduler is unreachable.
    """
    from .errors import ConfigError

    try:
        from distributed import Client, LocalCluster
    except ImportError:  # pragma: no cover - depends on the installation
        raise ConfigError("--dask needs dask.distributed: pip install 'uavplan[dask]'") from None
    if address == "local":
        cluster = LocalCluster(n_workers=local_cores(), threads_per_worker=1, processes=True, dashboard_address=None)
        return Client(cluster), cluster
    try:
        return Client(address, timeout=DASK_CONNECT_TIMEOUT), None
    except (OSError, TimeoutError) as error:
        raise ConfigError(f"--dask: cannot reach the scheduler at {address} ({error})") from None


def _start_worker(parent: int) -> None:
    die_with_parent(parent)


def parallel_map(function: Callable, items: Iterable, workers: int | None = None, dask: str | None = None,
                 on_done: Callable[[int], None] | None = None) -> list:
    """``[function(item) for item in items]``, in the items' order, run in ``workers`` local
    processes (one per core by default; inline with one) or on the Dask cluster ``dask``
    (``local`` or a scheduler's address). ``function`` and the items must pickle;
    ``on_done(count)`` hears how many have finished. Worker processes die with this one.
    """
    items = list(items)
    results: list = [None] * len(items)
    if dask is not None:
        client, cluster = dask_client(dask)
        try:
            from distributed import as_completed

            futures = {client.submit(function, item, pure=False): position for position, item in enumerate(items)}
            for count, future in enumerate(as_completed(futures), 1):
                results[futures[future]] = future.result()
                if on_done:
                    on_done(count)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
        return results
    workers = local_cores() if workers is None else max(1, int(workers))
    if workers == 1 or len(items) <= 1:
        for count, (position, item) in enumerate(enumerate(items), 1):
            results[position] = function(item)
            if on_done:
                on_done(count)
        return results
    from concurrent.futures import as_completed as completed

    pool = start_pool(min(workers, len(items)), _start_worker, (os.getpid(),))
    from concurrent.futures.process import BrokenProcessPool

    try:
        futures = {pool.submit(function, item): position for position, item in enumerate(items)}
        for count, future in enumerate(completed(futures), 1):
            results[futures[future]] = future.result()
            if on_done:
                on_done(count)
    except BrokenProcessPool:
        from .errors import WorkerError

        raise WorkerError("a worker process died (killed, or out of memory) before its work was done; nothing "
                          "was written") from None
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    return results

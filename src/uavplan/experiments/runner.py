"""Running many solver runs in parallel local processes."""

from __future__ import annotations

import os
import traceback
from concurrent.futures import FIRST_COMPLETED, as_completed, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Any, Iterable, Iterator

from ..processes import die_with_parent, local_cores, start_pool
from ..errors import WorkerError

__all__ = ["Task", "execute", "execute_parts", "run_local", "default_workers", "warm_up"]


@dataclass(frozen=True)
class Task:
    """One solver run: an instance, an algorithm with its config, a seed."""

    key: Any
    instance: Any
    algorithm: str
    config: Any
    seed: int | None


def execute_parts(key, instance, algorithm: str, config, seed: int | None):
    """Run one solver run; returns ``(key, result, error)`` with ``error`` a traceback text or None."""
    from ..errors import UavplanError
    from ..solvers import solve

    try:
        return key, solve(algorithm, instance, config, seed=seed), None
    except UavplanError as error:  # a broken plug-in or bad input: its one line says it all
        return key, None, f"{type(error).__name__}: {' '.join(str(error).split())}"
    except Exception:  # a failing run is recorded with its traceback (a bug), the campaign goes on
        return key, None, traceback.format_exc(limit=8)


def execute(task: Task):
    return execute_parts(task.key, task.instance, task.algorithm, task.config, task.seed)


def warm_up() -> None:
    """Import every built-in method once in a fresh worker, so that a worker's first run time
    measures the run, not the imports (the kernels themselves are compiled ahead of time)."""
    from ..solvers.registry import solvers

    for spec in solvers().values():
        for method in spec.all_methods():
            method.load()


def default_workers() -> int:
    return local_cores()


def _start_worker(parent: int) -> None:
    die_with_parent(parent)
    warm_up()


def run_local(tasks: Iterable[Task], workers: int | None = None) -> Iterator[tuple]:
    """Run ``tasks`` in ``workers`` processes (inline with one worker), yielding
    ``(key, result, error)`` as runs finish (in completion order).

    Tasks are taken from ``tasks`` only as a worker becomes free (so a task source that claims
    runs in a shared store splits them with other runners); workers die with this process.
    """
    workers = default_workers() if workers is None else max(1, int(workers))
    source = iter(tasks)
    if workers == 1:
        for task in source:
            yield execute(task)
        return
    pool = start_pool(workers, _start_worker, (os.getpid(),))  # every worker started now, none importing __main__
    running = set()
    try:
        for task in source:
            running.add(pool.submit(execute, task))
            if len(running) >= workers:
                finished, running = wait(running, return_when=FIRST_COMPLETED)
                for future in finished:
                    yield future.result()
        for future in as_completed(running):
            yield future.result()
    except BrokenProcessPool:
        raise WorkerError("a worker process died (killed, or out of memory) while runs were under way; every "
                          "finished run is kept: run the same command again to resume") from None
    finally:
        # On an interrupt, drop the runs not started; finished ones are already yielded.
        pool.shutdown(wait=True, cancel_futures=True)

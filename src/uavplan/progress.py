"""Progress bars on stderr (rich), shown only when stderr is a terminal."""

from __future__ import annotations

import sys
from contextlib import contextmanager
from typing import Iterator

__all__ = ["generation_progress", "run_progress", "distance_progress"]


def _enabled(requested: bool) -> bool:
    return bool(requested) and sys.stderr.isatty()


def _console():
    from rich.console import Console

    return Console(stderr=True)


@contextmanager
def generation_progress(enabled: bool, description: str) -> Iterator:
    """A callback ``(generation, generations, best)`` driving a bar, or None when disabled."""
    if not _enabled(enabled):
        yield None
        return
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TextColumn("best {task.fields[best]}"), TimeRemainingColumn(), console=_console(),
                  transient=True) as bar:
        task = bar.add_task(description, total=None, best="-")

        def callback(generation: int, generations: int, best: float) -> None:
            bar.update(task, total=generations, completed=generation,
                       best=f"{best:,.2f} m" if best < float("inf") else "-")

        yield callback


class _RunBar:
    def __init__(self, bar, task) -> None:
        self._bar, self._task, self.done, self.failed = bar, task, 0, 0

    def advance(self, failed: bool = False) -> None:
        self.done += 1
        self.failed += int(failed)
        if self._bar is not None:
            self._bar.update(self._task, advance=1, failures=self.failed)


@contextmanager
def run_progress(enabled: bool, description: str, total: int, done: int = 0) -> Iterator[_RunBar]:
    """A bar of runs done, failures and estimated time left."""
    if not _enabled(enabled):
        yield _RunBar(None, None)
        return
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, \
        TimeRemainingColumn

    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TextColumn("failures {task.fields[failures]}"), TimeElapsedColumn(), TextColumn("left"),
                  TimeRemainingColumn(), console=_console()) as bar:
        task = bar.add_task(description, total=total, completed=done, failures=0)
        yield _RunBar(bar, task)


@contextmanager
def distance_progress(enabled: bool, description: str) -> Iterator:
    """A callback ``(done_m, total_m)`` driving a bar of kilometres flown, or None when disabled."""
    if not _enabled(enabled):
        yield None
        return
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    with Progress(TextColumn("{task.description}"), BarColumn(), TextColumn("{task.fields[km]}"),
                  TimeElapsedColumn(), TextColumn("left"), TimeRemainingColumn(), console=_console(),
                  transient=True) as bar:
        task = bar.add_task(description, total=None, km="")

        def callback(done: float, total: float) -> None:
            bar.update(task, total=total, completed=min(done, total), km=f"{done / 1000:,.1f} / {total / 1000:,.1f} km")

        yield callback

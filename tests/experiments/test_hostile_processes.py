"""Processes and concurrency: killed runners leave no worker, helper processes end with their
parent, two runners on one folder split the work."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest


def _children(pid: int) -> set[int]:
    """Every process whose parent chain leads to ``pid``."""
    parents = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                fields = Path(f"/proc/{entry}/stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            parents[int(entry)] = int(fields[1])
    found, frontier = set(), {pid}
    while frontier:
        frontier = {child for child, parent in parents.items() if parent in frontier} - found
        found |= frontier
    return found


def _command_line(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")[:200]
    except OSError:
        return "?"


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads processes from /proc")
def test_kill_9_of_the_main_process_leaves_no_worker(tmp_path, data_dir):
    from campaigns import campaign_text

    path = tmp_path / "long.toml"
    path.write_text(campaign_text(data_dir, seeds=40, generations=400, name="long"))
    process = subprocess.Popen([sys.executable, "-m", "uavplan", "campaign", "run", str(path), "--out",
                                str(tmp_path / "out"), "--workers", "2"], stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 300
    workers: set[int] = set()
    while time.time() < deadline and process.poll() is None and len(workers) < 3:  # 2 workers + resource tracker
        workers = _children(process.pid)
        time.sleep(0.1)
    try:
        assert len(workers) >= 2, "the campaign should have started its workers"
        process.kill()  # the main process only, as kill -9 PID does
        process.wait()
        deadline = time.time() + 5
        while time.time() < deadline and any(_alive(pid) for pid in workers):
            time.sleep(0.1)
        survivors = {pid: _command_line(pid) for pid in workers if _alive(pid)}
        assert not survivors, f"processes outlived the main process by 5 s: {survivors}"
    finally:
        for pid in workers | {process.pid}:
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:
                pass


def test_two_runners_on_one_folder_split_the_work(tmp_path, data_dir):
    from campaigns import campaign_text

    path = tmp_path / "shared.toml"
    path.write_text(campaign_text(data_dir, seeds=6, generations=300, name="shared"))
    out = tmp_path / "out"
    command = [sys.executable, "-m", "uavplan", "campaign", "run", str(path), "--out", str(out), "--workers", "1"]
    runners = [subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
               for _ in range(2)]
    messages = [" ".join(runner.communicate(timeout=600)[1].split()) for runner in runners]
    assert [runner.returncode for runner in runners] == [0, 0], messages
    import re

    done = [int(re.search(r"(\d+) run\(s\) done", message).group(1)) for message in messages]
    assert sum(done) == 12, messages  # each of the 12 runs done by exactly one runner
    from uavplan.experiments.store import Store

    with Store(out) as store:
        rows = store.runs("shared")
        assert len(rows) == 12 and all(row.status == "done" for row in rows)


def _done(folder: Path, campaign: str) -> int:
    from uavplan.errors import UavplanError
    from uavplan.experiments.store import Store

    try:
        with Store(folder, create=False, readonly=True) as store:
            return sum(row.status == "done" for row in store.runs(campaign))
    except (UavplanError, KeyError):
        return 0


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads processes from /proc")
def test_kill_9_of_one_worker_is_one_line_and_exit_1_and_the_store_resumes(tmp_path, data_dir):
    from campaigns import campaign_text

    path = tmp_path / "long.toml"
    path.write_text(campaign_text(data_dir, seeds=40, generations=400, name="long"))
    command = [sys.executable, "-m", "uavplan", "campaign", "run", str(path), "--out", str(tmp_path / "out"),
               "--workers", "2"]
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                               start_new_session=True)
    try:
        workers: set[int] = set()
        for _ in range(3000):
            workers = {pid for pid in _children(process.pid) if "spawn_main" in _command_line(pid)}
            if workers or process.poll() is not None:
                break
            time.sleep(0.1)
        assert workers, "the campaign should have started its workers"
        for _ in range(3000):  # until some runs are stored, so that there is something to keep
            if process.poll() is not None or _done(tmp_path / "out", "long") >= 2:
                break
            time.sleep(0.1)
        assert process.poll() is None, "the campaign should still be running"
        os.kill(min(workers), signal.SIGKILL)
        _, err = process.communicate(timeout=300)
    finally:
        with __import__("contextlib").suppress(OSError):
            os.killpg(process.pid, signal.SIGKILL)
    lines = [line for line in err.splitlines() if line.startswith("uavplan: error")]
    assert process.returncode == 1 and "Traceback" not in err, err
    assert len(lines) == 1 and "a worker process died" in lines[0] and "run the same command again" in lines[0]
    # The same command again resumes: the runs finished before the kill are kept, the rest run.
    again = subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, timeout=600)
    assert again.returncode == 0, again.stderr
    kept = int(__import__("re").search(r"(\d+) already finished", " ".join(again.stderr.split())).group(1))
    assert 0 < kept < 80, again.stderr
    from uavplan.experiments.store import Store

    with Store(tmp_path / "out", create=False, readonly=True) as store:
        rows = store.runs("long")
    assert len(rows) == 80 and all(row.status == "done" for row in rows)

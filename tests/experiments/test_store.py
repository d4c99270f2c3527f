"""The campaign store: what it keys runs by, one write transaction per record, claims that
split the work between runners, stores of uavplan 0.1.0 read and migrated."""

from __future__ import annotations

import shutil
import socket
import sqlite3
from pathlib import Path

import pytest

from uavplan.errors import ConfigError
from uavplan.experiments.campaign import RunKey, load_campaign
from uavplan.experiments.run import run_campaign
from uavplan.experiments.store import Store, _process_start, instance_digest, owner_token
from uavplan.formats import load_instance
from uavplan.solvers import make_config, solve

VERSION_1 = Path(__file__).parent / "data" / "store-version-1.sqlite"  # made by uavplan 0.1.0 (commit 5e551e1)


def _key(seed_index: int = 0, digest: str = "d" * 32) -> RunKey:
    return RunKey("c", "field", digest, "ga", "h" * 16, seed_index, 1000 + seed_index)


def _result():
    return solve("ga", load_instance("gmcm2019-2"), make_config("ga", generations=2, population=10, pool_size=10),
                 seed=1)


def test_a_late_failure_never_overwrites_a_finished_run(tmp_path):
    with Store(tmp_path) as store:
        store.record(_key(), "{}", _result(), None)
        store.record(_key(), "{}", None, "Traceback: late")
        (row,) = store.runs("c")
        assert row.status == "done" and row.error is None
        store.record(_key(1), "{}", None, "Traceback: first try")
        store.record(_key(1), "{}", _result(), None)  # a failed run is replaced when it later succeeds
        assert [row.status for row in store.runs("c")] == ["done", "done"]


def test_runs_are_keyed_by_instance_digest_and_seed(tmp_path):
    with Store(tmp_path) as store:
        store.record(_key(digest="a" * 32), "{}", _result(), None)
        store.record(_key(digest="b" * 32), "{}", _result(), None)
        store.record(RunKey("c", "field", "a" * 32, "ga", "h" * 16, 0, 7), "{}", _result(), None)
        assert len(store.runs("c")) == 3


def _tokens() -> tuple[str, str, str]:
    """This process, another live process (pid 1) and a dead one, as claim owners."""
    host = socket.gethostname()
    return owner_token(), f"{host}:1:{_process_start(1)}", f"{host}:{2**22 + 4321}:0"


def test_a_live_claim_holds_and_a_dead_one_is_taken_over(tmp_path):
    mine, other, dead = _tokens()
    with Store(tmp_path) as store:
        assert store.claim(_key(0), other)
        assert not store.claim(_key(0), mine)  # another live runner holds it
        assert store.claim(_key(1), dead)
        assert store.claim(_key(1), mine)  # a dead runner's claim is stale: taken over
        assert store.claim(_key(1), mine)  # claiming one's own again is fine
        store.record(_key(1), "{}", _result(), None, mine)
        assert not store.claim(_key(1), other)  # finished: nobody claims it again
        store.release(other)
        assert store.claim(_key(0), mine)
        assert store._connection.execute("SELECT owner FROM claims").fetchall() == [(mine,)]


def test_a_claim_on_another_host_lasts_a_day(tmp_path, monkeypatch):
    import time

    from uavplan.experiments import store as store_module

    mine, _, _ = _tokens()
    with Store(tmp_path) as store:
        assert store.claim(_key(0), "elsewhere.example:12:34")
        assert not store.claim(_key(0), mine)
        later = time.time() + store_module.CLAIM_LIFETIME + 60
        monkeypatch.setattr(store_module.time, "time", lambda: later)
        assert store.claim(_key(0), mine)


def test_the_store_at_rest_is_one_file(tmp_path, small_campaign):
    run_campaign(load_campaign(small_campaign), tmp_path / "out", workers=1)
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["results.sqlite"]
    with Store(tmp_path / "out", create=False, readonly=True) as store:
        assert store.count() == 8
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["results.sqlite"]


@pytest.mark.parametrize("content, message", [
    (b"", "no campaign results here"),
    (b"SQLite format 3\x00" + b"\x00" * 84, "not a readable campaign store"),
    (b"not a database at all" * 100, "not a readable campaign store"),
])
def test_a_file_that_is_not_a_store(tmp_path, content, message):
    folder = tmp_path / "runs"
    folder.mkdir()
    if content:
        (folder / "results.sqlite").write_bytes(content)
    with pytest.raises(ConfigError, match=message):
        Store(folder, create=False, readonly=True).close()
    if content:
        with pytest.raises(ConfigError, match=message):
            Store(folder).close()
    assert sorted(p.name for p in folder.iterdir()) == (["results.sqlite"] if content else [])


def test_a_version_1_store_is_migrated_and_resumed(tmp_path):
    folder = tmp_path / "runs"
    folder.mkdir()
    shutil.copy(VERSION_1, folder / "results.sqlite")
    with sqlite3.connect(folder / "results.sqlite") as connection:
        columns = {row[1] for row in connection.execute("PRAGMA table_info(runs)")}
    assert "digest" not in columns  # really the old layout
    expected = instance_digest(load_instance("gmcm2019-2"))
    with Store(folder) as store:
        rows = store.runs("version1")
        assert len(rows) == 2 and {row.digest for row in rows} == {expected}
        assert store.instances("version1")[0]["digest"] == expected
    spec_file = tmp_path / "v1.toml"
    spec = ('name = "version1"\nseeds = 2\nroot_seed = 3\n[[instances]]\nfile = "gmcm2019-2"\nlabel = "ds2"\n'
            '[[algorithms]]\nname = "ga"\ngenerations = 3\npopulation = 10\npool_size = 10\n')
    # With 0.1.0's readings of the paper spelled out, the old runs are the same runs: finished.
    spec_file.write_text(spec + 'gene_order = "file"\ninitial_population = "drawn"\n')
    outcome = run_campaign(load_campaign(spec_file), folder, workers=1)
    assert (outcome.total, outcome.skipped, outcome.done) == (2, 2, 0)
    # Today's defaults read the paper otherwise: other runs, done anew, never merged with the old.
    spec_file.write_text(spec)
    outcome = run_campaign(load_campaign(spec_file), folder, workers=1)
    assert (outcome.total, outcome.skipped, outcome.done) == (2, 0, 2)


def _stored_campaign(folder):
    from uavplan.cli import main

    assert main(["campaign", "run", "--instance", "gmcm2019-1", "--algorithm", "ga", "--seeds", "2", "--generations",
                 "3", "--population", "6", "--pool-size", "6", "--workers", "1", "--out", str(folder), "-q"]) == 0


def test_a_history_holding_pickled_objects_is_named_not_loaded(tmp_path, capsys):
    # An object array in the history archive: numpy refuses to unpickle it, and the report
    # names the run and plots the others.
    import io

    import numpy as np

    from commands import run_cli

    folder = tmp_path / "out"
    _stored_campaign(folder)
    buffer = io.BytesIO()
    np.savez(buffer, best=np.array([object()], dtype=object), mean=np.zeros(1), share=np.zeros(1),
             evaluations=np.zeros(1), seconds=np.zeros(1))
    with sqlite3.connect(folder / "results.sqlite") as connection:
        connection.execute("UPDATE runs SET history = ? WHERE seed_index = 0", (buffer.getvalue(),))
    code, _, err = run_cli(capsys, "campaign", "report", folder)
    assert code == 0 and "Traceback" not in err
    assert "ga, seed 0: its history cannot be read" in err and "allow_pickle" in err
    assert "ga, seed 0: its history cannot be read" in (folder / "report.md").read_text()


def test_a_file_size_limit_is_named_and_the_store_resumes(tmp_path):
    import os
    import resource
    import subprocess
    import sys

    def limited():
        resource.setrlimit(resource.RLIMIT_FSIZE, (30 * 1024, 30 * 1024))

    folder = tmp_path / "out"
    command = [sys.executable, "-m", "uavplan", "campaign", "run", "--instance", "gmcm2019-1", "--algorithm", "ga",
               "--seeds", "4", "--generations", "3", "--population", "6", "--pool-size", "6", "--workers", "1",
               "--out", str(folder), "-q"]
    done = subprocess.run(command, capture_output=True, text=True, preexec_fn=limited, env=dict(os.environ),
                          timeout=300)
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2 and len(lines) == 1, done.stderr
    assert "the disk or a file-size limit (ulimit -f) stopped a write" in lines[0]
    assert "not a readable campaign store" not in lines[0] and "is usable" in lines[0]
    again = subprocess.run(command, capture_output=True, text=True, timeout=300)  # the limit lifted: it resumes
    assert again.returncode == 0, again.stderr
    with Store(folder, create=False, readonly=True) as store:
        assert sum(len(store.runs(name)) for name in store.campaigns()) == 4


def test_a_store_locked_for_a_moment_is_opened_once_it_is_free(tmp_path, monkeypatch):
    # SQLite answers "database is locked" at once, without its busy wait, while another runner
    # switches the journal mode: opening tries again (and gives up on other errors at once).
    import sqlite3

    from uavplan.errors import ConfigError
    from uavplan.experiments.store import Store

    Store(tmp_path / "out").close()
    real = Store._open
    attempts = []

    def locked_twice(self):
        attempts.append(1)
        if len(attempts) <= 2:
            self._connection = sqlite3.connect(":memory:")
            raise sqlite3.OperationalError("database is locked")
        return real(self)

    monkeypatch.setattr(Store, "_open", locked_twice)
    with Store(tmp_path / "out") as store:
        assert store.campaigns() == {} and len(attempts) == 3

    def damaged(self):
        attempts.append(1)
        self._connection = sqlite3.connect(":memory:")
        raise sqlite3.OperationalError("no such table: runs")

    attempts.clear()
    monkeypatch.setattr(Store, "_open", damaged)
    with pytest.raises(ConfigError, match="not a readable campaign store"):
        Store(tmp_path / "out")
    assert len(attempts) == 1

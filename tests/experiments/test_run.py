"""Running campaigns: the store, resuming after kill -9, local and Dask backends."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time

import pytest

from uavplan.experiments.campaign import load_campaign
from uavplan.experiments.run import run_campaign
from uavplan.experiments.store import Store, decode_history


def test_campaign_stores_every_run(small_campaign, tmp_path):
    spec = load_campaign(small_campaign)
    outcome = run_campaign(spec, tmp_path / "out", workers=1)
    assert (outcome.total, outcome.done, outcome.failed, outcome.skipped) == (8, 8, 0, 0)
    with Store(tmp_path / "out") as store:
        rows = store.runs(spec.name)
        assert len(rows) == 8 and all(row.status == "done" for row in rows)
        seeds = spec.seed_values()
        assert sorted({row.seed for row in rows}) == sorted(seeds)
        history = decode_history(rows[0].history)
        assert len(history) == 21 and history.best_length[-1] == pytest.approx(rows[0].length_m)
        instance = store.instances(spec.name)[0]
        assert instance["optimum_m"] == pytest.approx(109_342.28, abs=0.01) and instance["optimum_proven"]
    again = run_campaign(spec, tmp_path / "out", workers=1)
    assert (again.done, again.skipped) == (0, 8)


def test_results_do_not_depend_on_workers(small_campaign, tmp_path):
    spec = load_campaign(small_campaign)
    run_campaign(spec, tmp_path / "one", workers=1)
    run_campaign(spec, tmp_path / "two", workers=2)
    with Store(tmp_path / "one") as one, Store(tmp_path / "two") as two:
        assert [r.outcome() for r in one.runs()] == [r.outcome() for r in two.runs()]


def _count(database) -> int:
    try:
        with sqlite3.connect(f"file:{database}?mode=ro", uri=True, timeout=5) as connection:
            return connection.execute("SELECT COUNT(*) FROM runs WHERE status = 'done'").fetchone()[0]
    except sqlite3.OperationalError:
        return 0


@pytest.mark.parametrize("workers", [1, 2])
def test_resume_after_kill_9(tmp_path, data_dir, workers):
    from campaigns import campaign_text

    path = tmp_path / "long.toml"
    path.write_text(campaign_text(data_dir, seeds=24, generations=150, name="long"))
    out = tmp_path / "out"
    command = [sys.executable, "-m", "uavplan", "campaign", "run", str(path), "--out", str(out), "--workers",
               str(workers)]
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
    database = out / "results.sqlite"
    deadline = time.time() + 300
    while _count(database) < 3 and time.time() < deadline and process.poll() is None:
        time.sleep(0.05)
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    before = {}
    with Store(out) as store:
        for row in store.runs("long"):
            before[(row.instance, row.algorithm, row.seed_index)] = row.outcome()
    assert 3 <= len(before) < 48, "the campaign should have been killed half-way"
    completed = subprocess.run(command, capture_output=True, text=True, timeout=600)
    assert completed.returncode == 0, completed.stderr
    assert f"{len(before)} skipped" in completed.stderr.replace("\n", " ")
    with Store(out) as store:
        rows = store.runs("long")
    keys = [(row.instance, row.algorithm, row.seed_index) for row in rows]
    assert len(rows) == 48 and len(set(keys)) == 48  # nothing lost, nothing counted twice
    assert all(row.status == "done" for row in rows)
    after = {(row.instance, row.algorithm, row.seed_index): row.outcome() for row in rows}
    assert all(after[key] == value for key, value in before.items())  # finished runs untouched


def test_local_and_dask_give_identical_rows(small_campaign, tmp_path):
    distributed = pytest.importorskip("distributed")
    spec = load_campaign(small_campaign)
    run_campaign(spec, tmp_path / "local", workers=2)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        outcome = run_campaign(spec, tmp_path / "dask", dask=cluster.scheduler_address)
    assert outcome.done == 8 and outcome.failed == 0
    with Store(tmp_path / "local") as local, Store(tmp_path / "dask") as dask:
        local_rows, dask_rows = local.runs(), dask.runs()
    assert len(local_rows) == len(dask_rows) == 8
    assert [r.outcome() for r in local_rows] == [r.outcome() for r in dask_rows]


def test_failed_runs_are_recorded_and_retried(small_campaign, tmp_path, monkeypatch):
    from uavplan.experiments import runner

    spec = load_campaign(small_campaign)
    original = runner.execute_parts

    def flaky(key, instance, algorithm, config, seed):
        if key.algorithm == "ga" and key.seed_index == 1:
            return key, None, "Traceback: simulated failure"
        return original(key, instance, algorithm, config, seed)

    monkeypatch.setattr(runner, "execute_parts", flaky)
    outcome = run_campaign(spec, tmp_path / "out", workers=1)
    assert outcome.failed == 1 and outcome.done == 7 and "simulated" in outcome.first_error
    monkeypatch.setattr(runner, "execute_parts", original)
    again = run_campaign(spec, tmp_path / "out", workers=1)
    assert (again.done, again.skipped, again.failed) == (1, 7, 0)
    with Store(tmp_path / "out") as store:
        assert store.count(spec.name) == 8 and store.count(spec.name, "failed") == 0


def test_cli_campaign_run_and_report(small_campaign, tmp_path):
    from uavplan.cli import main

    out = tmp_path / "out"
    assert main(["campaign", "run", str(small_campaign), "--out", str(out), "--workers", "1"]) == 0
    assert main(["campaign", "report", str(out)]) == 0
    assert (out / "report.html").is_file() and (out / "report.md").is_file()
    assert main(["campaign", "report", str(tmp_path / "nothing")]) == 2
    assert main(["campaign", "run", str(tmp_path / "absent.toml"), "--out", str(out)]) == 2


def test_unreachable_dask_scheduler_writes_nothing(small_campaign, tmp_path, capsys, monkeypatch):
    pytest.importorskip("distributed")
    from uavplan import processes
    from uavplan.cli import main

    monkeypatch.setattr(processes, "DASK_CONNECT_TIMEOUT", 2)
    out = tmp_path / "out"
    code = main(["campaign", "run", str(small_campaign), "--out", str(out), "--dask", "tcp://127.0.0.1:9"])
    assert code == 2 and "cannot reach the scheduler" in capsys.readouterr().err
    assert not out.exists()

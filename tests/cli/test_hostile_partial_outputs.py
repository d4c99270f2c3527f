"""Partial outputs: a command that fails writes none of its outputs."""

from __future__ import annotations

from commands import run_cli
from hostile import one_line, refused, snapshot


def test_a_bad_second_output_writes_neither(capsys, here):
    (here / "folder").mkdir()
    refused(capsys, here, "solve", "field.csv", "--json", "out.json", "--xlsx", "folder",
            message="--xlsx: folder is a folder")


def test_compare_with_every_run_failing_writes_nothing(capsys, here, monkeypatch):
    from uavplan.experiments import runner

    def failing(task):  # every run fails as a broken solver would, in the worker
        return task.key, None, "Traceback (most recent call last):\nRuntimeError: broken"

    monkeypatch.setattr(runner, "execute", failing)
    before = snapshot(here)
    code, out, err = run_cli(capsys, "compare", "field.csv", "--seeds", "2", "--workers", "1", "--out", "cmp")
    assert code == 1 and "Traceback" not in err
    one_line(err, "every run failed, nothing written to cmp; the first failure: RuntimeError: broken")
    assert snapshot(here) == before and not (here / "cmp").exists()


def test_report_of_an_empty_store_writes_nothing(capsys, here):
    from uavplan.experiments.store import Store

    with Store(here / "empty"):
        pass
    refused(capsys, here, "campaign", "report", "empty", message="holds no runs")
    assert sorted(p.name for p in (here / "empty").iterdir() if not p.name.startswith("results.sqlite")) == []

"""Hostile outputs (the safe writes of :mod:`uavplan.formats`): special files stay what they are,
and an output that is an input, or another output, is refused before anything is written."""

from __future__ import annotations

import json
import os
import stat
import threading

import pytest
from commands import run_cli
from hostile import ROUTE, device, is_device, null_device, refused

WRITERS = {
    "solve --json": ["solve", "field.csv", "--json"],
    "solve --xlsx": ["solve", "field.csv", "--xlsx"],
    "evaluate --json": ["evaluate", "field.csv", "--route", ROUTE, "--json"],
    "evaluate --xlsx": ["evaluate", "field.csv", "--route", ROUTE, "--xlsx"],
    "plot --out": ["plot", "route", "field.csv", "--route", ROUTE, "--out"],
    "plot --html": ["plot", "route", "field.csv", "--route", ROUTE, "--html"],
}


@pytest.mark.parametrize("writer", list(WRITERS))
def test_a_null_device_stays_a_device(capsys, here, writer):
    node = null_device(here / "n")
    code, _, err = run_cli(capsys, *WRITERS[writer], node)
    assert code == 0 and "Traceback" not in err
    assert is_device(node, 1, 3)
    assert sorted(p.name for p in here.iterdir()) == ["d1.csv", "field.csv", "n"]  # no temporary left


@pytest.mark.parametrize("writer", ["solve --json", "plot --out"])
def test_a_link_to_a_device_stays_a_link(capsys, here, writer):
    node = null_device(here / "n")
    link = here / ("out.png" if "plot" in writer else "out.json")
    link.symlink_to(node.name)
    code, _, err = run_cli(capsys, *WRITERS[writer], link)
    assert code == 0 and "Traceback" not in err
    assert os.path.islink(link) and os.readlink(link) == "n" and is_device(node, 1, 3)


def test_a_link_to_a_file_keeps_being_a_link(capsys, here):
    (here / "real.json").write_text("old")
    (here / "out.json").symlink_to("real.json")
    code, _, _ = run_cli(capsys, "solve", "field.csv", "--json", "out.json")
    assert code == 0 and os.path.islink(here / "out.json")
    assert json.loads((here / "real.json").read_text())["feasible"] is True


def test_a_fifo_receives_the_output_and_stays_a_fifo(capsys, here):
    fifo = here / "pipe"
    os.mkfifo(fifo)
    received = []
    reader = threading.Thread(target=lambda: received.append(fifo.read_bytes()), daemon=True)
    reader.start()
    code, _, _ = run_cli(capsys, "solve", "field.csv", "--json", fifo)
    reader.join(30)
    assert code == 0 and json.loads(received[0])["feasible"] is True
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)


def test_a_block_device_is_refused(capsys, here):
    # Never opened: refused by its kind (loop device 200, most likely absent on the machine).
    node = device(here / "disk", 7, 200, block=True)
    refused(capsys, here, "solve", "field.csv", "--json", node, message="is a block device")
    assert stat.S_ISBLK(os.lstat(node).st_mode)


@pytest.mark.parametrize("arguments, message", [
    (["solve", "field.csv", "--json", "field.csv"], "--json: field.csv is also an input"),
    (["solve", "field.csv", "--xlsx", "field.csv"], "--xlsx: field.csv is also an input"),
    (["evaluate", "field.csv", "--route", ROUTE, "--json", "./field.csv"], "is also an input"),
    (["plot", "route", "field.csv", "--route", ROUTE, "--html", "field.csv"], "is also an input"),
    (["solve", "field.csv", "--json", "out.x", "--xlsx", "out.x"], "--xlsx and --json name the same file"),
    (["plot", "route", "field.csv", "--route", ROUTE, "--out", "r.png", "--html", "r.png"], "name the same file"),
])
def test_an_output_that_is_an_input_or_another_output(capsys, here, arguments, message):
    refused(capsys, here, *arguments, message=message)


def test_an_input_linked_from_the_output_is_refused(capsys, here):
    (here / "alias.json").symlink_to("field.csv")
    refused(capsys, here, "solve", "field.csv", "--json", "alias.json", message="is also an input")


def test_a_file_of_the_installed_package_is_an_input_of_every_command(capsys, here, monkeypatch):
    # library export reads the packaged dataset: writing it over would destroy the official
    # data. The package's folder is a copy here (the real one is never put at risk).
    import shutil

    import uavplan.formats.safe_write as safe_write
    from uavplan.datasets import dataset_path

    package = here / "package"
    (package / "data").mkdir(parents=True)
    shutil.copy(dataset_path("gmcm2019-1"), package / "data" / "gmcm2019-f-dataset1.csv")
    monkeypatch.setattr(safe_write, "_package_folder", lambda: os.path.realpath(package))
    target = "package/data/gmcm2019-f-dataset1.csv"
    for arguments in (["library", "export", "gmcm2019-1", "--out", target],
                      ["solve", "gmcm2019-1", "--json", target],
                      ["generate", "--points", "50", "--seed", "1", "--out", target]):
        refused(capsys, here, *arguments, message="is a file of the installed uavplan package")
    # A new file there is no packaged file; regenerating one is what certify and measure do.
    assert not safe_write.packaged_file(package / "data" / "new.json")
    safe_write.check_output(target, "--out", packaged=True)


def test_a_write_to_a_fifo_killed_while_it_waits_leaves_nothing_behind(here):
    # Nobody reads the FIFO, so the write waits in open(); killed there, the temporary file the
    # output was staged in must already be gone.
    import signal
    import subprocess
    import sys
    import time

    fifo = here / "pipe"
    os.mkfifo(fifo)
    scratch = here / "tmp"
    scratch.mkdir()
    process = subprocess.Popen([sys.executable, "-m", "uavplan", "library", "export", "gmcm2019-1", "--out",
                                str(fifo), "-q"], env={**os.environ, "TMPDIR": str(scratch)}, cwd=here,
                               stderr=subprocess.DEVNULL)
    try:
        # Nothing else makes it wait: alive after seconds, it is blocked opening the FIFO.
        for _ in range(100):
            time.sleep(0.05)
            assert process.poll() is None, "the export ended without a reader"
    finally:
        process.send_signal(signal.SIGKILL)
        process.wait()
    assert list(scratch.iterdir()) == []
    assert sorted(path.name for path in here.iterdir() if path.name.startswith(".")) == []

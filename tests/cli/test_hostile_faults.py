"""Faults as one line: valid data that once raised a traceback, damaged or missing files,
full disks and closed pipes, each one stderr line and the exit status, nothing written."""

from __future__ import annotations

import json
import os
import resource
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from commands import run_cli
from hostile import PAPER_ROUTE, ROUTE, campaign_file, device, is_device, one_line, refused, run_campaign_cli, snapshot


def test_an_infinite_leg_gives_null_with_a_reason(capsys, here):
    code, out, err = run_cli(capsys, "evaluate", "d1.csv", "--turn-radius", "5000", "--route", PAPER_ROUTE,
                             "--json", "out.json")
    assert code == 1 and "Traceback" not in err
    text = (here / "out.json").read_text()
    assert "Infinity" not in text and "NaN" not in text
    data = json.loads(text)
    assert data["feasible"] is False and data["length_m"] is None
    unflown = [row for row in data["points"] if row["leg_length_m"] is None]
    assert unflown and "inside the turning circle (R 5000 m)" in unflown[0]["note"]
    code, out, _ = run_cli(capsys, "evaluate", "d1.csv", "--turn-radius", "5000", "--route", PAPER_ROUTE)
    assert code == 1 and "R 0 m" not in out and "R 5000 m" in out and "a leg cannot be flown" in out


@pytest.mark.parametrize("arguments, message", [
    (["solve", "field.csv", "--json", "."], "--json: . is a folder"),
    (["solve", "field.csv", "--json", "field.csv/out.json"], "cannot write (Not a directory)"),
    (["solve", "field.csv", "--json", "missing/out.json"], "does not exist"),
    (["compare", "field.csv", "--out", "field.csv"], "--out: field.csv is a file, not a folder"),
    (["campaign", "run", "--instance", "field.csv", "--algorithm", "ga", "--out", "field.csv"], "is a file, not a folder"),
    (["plot", "route", "field.csv", "--route", ROUTE, "--out", "r.xyz"], "not a figure type .xyz"),
    (["solve", "field.csv", "--seed", "-1"], "a seed is a non-negative integer, got -1"),
    (["compare", "field.csv", "--seed", "-1"], "a seed is a non-negative integer"),
    (["generate", "--points", "10", "--seed", "-1", "--out", "g.csv"], "a seed is a non-negative integer"),
    (["campaign", "run", "--instance", "field.csv", "--algorithm", "ga", "--root-seed", "-4", "--out", "c"],
     "a seed is a non-negative integer"),
])
def test_faults_are_one_line(capsys, here, arguments, message):
    refused(capsys, here, *arguments, message=message)


def test_a_campaign_file_that_is_not_utf8(capsys, here):
    (here / "latin.toml").write_bytes('name = "caf\xe9"\n'.encode("latin-1"))
    refused(capsys, here, "campaign", "run", "latin.toml", "--out", "c", message="is not UTF-8 text (byte 11)")


@pytest.mark.parametrize("damage", ["garbage", "truncated"])
def test_a_damaged_store(capsys, here, damage):
    out = here / "runs"
    toml = campaign_file(here, '[[instances]]\nfile = "field.csv"\n')
    run_campaign_cli(capsys, toml, out)
    database = out / "results.sqlite"
    for suffix in ("-wal", "-shm"):
        Path(f"{database}{suffix}").unlink(missing_ok=True)
    data = database.read_bytes()
    database.write_bytes(b"this is not a database" * 400 if damage == "garbage" else data[:len(data) // 3])
    refused(capsys, here, "campaign", "report", out, message="results.sqlite")
    refused(capsys, here, "campaign", "run", toml, "--out", out, "--workers", "1", message="results.sqlite")


def _subprocess(arguments, cwd, **options):
    return subprocess.run([sys.executable, "-m", "uavplan", *map(str, arguments)], cwd=cwd, capture_output=True,
                          text=True, timeout=300, **options)


def test_a_full_disk(here):
    def small_files() -> None:  # ulimit -f: writes past 4 KB fail with EFBIG instead of a signal
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))

    before = snapshot(here)
    completed = _subprocess(["solve", "d1.csv", "--json", "out.json"], here, preexec_fn=small_files)
    assert completed.returncode == 2
    one_line(completed.stderr, "cannot write out.json (File too large)")
    assert snapshot(here) == before


def test_standard_output_full_or_closed(here):
    full = device(here / "full", 1, 7)
    with open(full, "w") as stream:
        completed = subprocess.run([sys.executable, "-m", "uavplan", "solve", "field.csv"], cwd=here, stdout=stream,
                                   stderr=subprocess.PIPE, text=True, timeout=300)
    assert completed.returncode == 2
    one_line(completed.stderr, "standard output: No space left on device")
    completed = _subprocess(["solve", "field.csv"], here, preexec_fn=lambda: os.close(1))
    assert completed.returncode == 2
    one_line(completed.stderr, "standard output")
    assert is_device(full, 1, 7)


def test_a_closed_pipe_is_not_an_error(here):
    process = subprocess.Popen([sys.executable, "-m", "uavplan", "solve", "d1.csv"], cwd=here, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE)
    process.stdout.read(10)
    process.stdout.close()  # `| head -c 10`
    _, err = process.communicate(timeout=300)
    assert process.returncode == 0 and err == b""


def _without_file_override() -> None:
    """In the child before exec: drop root's power to write where permissions forbid it
    (CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH from the bounding set), so a read-only folder is
    read-only to it as to any user."""
    import ctypes

    libc = ctypes.CDLL(None, use_errno=True)
    for capability in (1, 2):
        if libc.prctl(24, capability, 0, 0, 0) != 0:  # PR_CAPBSET_DROP
            os._exit(99)


def test_a_read_only_campaign_folder(tmp_path):
    out = tmp_path / "runs"
    run = _subprocess(["campaign", "run", "--instance", "gmcm2019-2", "--algorithm", "ga", "--seeds", "1",
                       "--generations", "2", "--population", "10", "--pool-size", "10", "--out", out, "--workers", "1"],
                      tmp_path)
    assert run.returncode == 0, run.stderr
    os.chmod(out, 0o555)
    try:
        before = snapshot(out)
        options = {"preexec_fn": _without_file_override} if os.geteuid() == 0 else {}
        for arguments, message in ((["campaign", "report", out], "report.html: folder"),
                                   (["campaign", "run", "--instance", "gmcm2019-2", "--algorithm", "ga", "--seeds", "2",
                                     "--out", out], "not writable")):
            completed = _subprocess(arguments, tmp_path, **options)
            if completed.returncode == 99:
                pytest.skip("cannot drop root's file-permission override here (no CAP_SETPCAP)")
            assert completed.returncode == 2, completed.stderr
            one_line(completed.stderr, message)
            assert snapshot(out) == before
    finally:
        os.chmod(out, 0o755)

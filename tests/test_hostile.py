"""Hostile inputs and faults: every case ends in its exit status, one stderr line, no traceback,
nothing written or changed, special files intact.

Sections follow the hardening issue's numbered items: (1) special files and outputs that are
inputs, (2) campaign resume after a change, (3) tracebacks on valid data, (4) unbounded
requests, (5) partial outputs, (6) faults as one line, (7) nonsense refused, (8) processes
and concurrency, (9) small ones. Device nodes and FIFOs are made inside the test's temporary
folder (``/dev/null``'s and ``/dev/zero``'s numbers: writing to them is harmless); nothing
outside it is touched.
"""

from __future__ import annotations

import hashlib
import json
import os
import resource
import signal
import sqlite3
import stat
import subprocess
import sys
import threading
import time
from pathlib import Path

import openpyxl
import pytest

from commands import run_cli
from uavplan.formats.fields import limits_comment
from uavplan.instance import preset

FIELD = "id,x,y,z,kind,unreliable\n0,0,0,0,A,0\n1,10,0,0,V,1\n2,20,0,0,H,0\n3,30,0,0,B,0\n"
ROUTE = "0,1,2,3"
NO_ROUTE_LIMITS = "1,1,1,1,1,1"  # an error of 1 per metre: every 10 m leg breaks every limit
PAPER_ROUTE = "0,503,69,506,28,183,194,450,594,397,612"  # the paper's GAVNS route on dataset 1


# -- helpers ------------------------------------------------------------------------------------

def snapshot(folder: Path) -> dict:
    """Every entry under ``folder``: its kind and what identifies it (content and inode of a
    file, target of a link, device numbers of a node)."""
    entries = {}
    for root, folders, files in os.walk(folder):
        for name in folders + files:
            path = Path(root, name)
            status = os.lstat(path)
            relative = str(path.relative_to(folder))
            if stat.S_ISLNK(status.st_mode):
                entries[relative] = ("link", os.readlink(path))
            elif stat.S_ISREG(status.st_mode):
                entries[relative] = ("file", status.st_ino, hashlib.sha256(path.read_bytes()).hexdigest())
            elif stat.S_ISDIR(status.st_mode):
                entries[relative] = ("folder",)
            else:
                entries[relative] = (stat.S_IFMT(status.st_mode), status.st_rdev)
    return entries


def one_line(err: str, message: str = "") -> str:
    lines = err.splitlines()
    assert len(lines) == 1, f"expected one stderr line, got {err!r}"
    assert lines[0].startswith("uavplan: error: ") and "Traceback" not in err, err
    assert message in lines[0], f"{message!r} not in {lines[0]!r}"
    return lines[0]


def refused(capsys, folder: Path, *arguments, message: str = "", status: int = 2) -> str:
    """Run a command that must be refused: ``status``, one line naming ``message``, no change."""
    before = snapshot(folder)
    code, out, err = run_cli(capsys, *arguments)
    assert code == status, err
    line = one_line(err, message)
    assert out == ""
    assert snapshot(folder) == before, "a refused command changed the folder"
    return line


def device(path: Path, major: int, minor: int, block: bool = False) -> Path:
    try:
        os.mknod(path, (stat.S_IFBLK if block else stat.S_IFCHR) | 0o666, os.makedev(major, minor))
    except PermissionError:
        pytest.skip("making device nodes needs root (CAP_MKNOD)")
    return path


def null_device(path: Path) -> Path:
    return device(path, 1, 3)


def is_device(path: Path, major: int, minor: int) -> bool:
    status = os.lstat(path)
    return stat.S_ISCHR(status.st_mode) and status.st_rdev == os.makedev(major, minor)


@pytest.fixture
def here(tmp_path, monkeypatch):
    """A temporary working folder with a small field (limits recorded in it) and dataset 1."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "field.csv").write_text(f"{limits_comment(preset('gmcm2019-1'))}\n{FIELD}", encoding="utf-8")
    from uavplan.datasets import dataset_path

    (tmp_path / "d1.csv").write_bytes(dataset_path("gmcm2019-1").read_bytes())
    return tmp_path


# -- (1) special files, outputs that are inputs -------------------------------------------------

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


# -- (2) campaign resume after a change ---------------------------------------------------------

def campaign_file(folder: Path, body: str, seeds: int = 2, name: str = "hostile") -> Path:
    path = folder / f"{name}.toml"
    path.write_text(f'name = "{name}"\nseeds = {seeds}\nroot_seed = 5\n{body}\n'
                    '[[algorithms]]\nname = "ga"\ngenerations = 3\npopulation = 10\npool_size = 10\n',
                    encoding="utf-8")
    return path


def run_campaign_cli(capsys, toml: Path, out: Path) -> str:
    code, _, err = run_cli(capsys, "campaign", "run", toml, "--out", out, "--workers", "1")
    assert code == 0, err
    return " ".join(err.split())


def report_text(capsys, out: Path) -> str:
    code, _, err = run_cli(capsys, "campaign", "report", out)
    assert code == 0, err
    return (out / "report.md").read_text(encoding="utf-8")


def test_changed_preset_under_the_same_label_is_a_new_instance(capsys, here):
    out = here / "runs"
    body = '[[instances]]\nfile = "{}"\nlabel = "ds"\npreset = "{}"\n'
    from uavplan.datasets import dataset_path

    dataset2 = dataset_path("gmcm2019-2")
    toml = campaign_file(here, body.format(dataset2, "gmcm2019-2"))
    assert "2 run(s) done" in run_campaign_cli(capsys, toml, out)
    assert "109,342.28" in report_text(capsys, out)
    campaign_file(here, body.format(dataset2, "gmcm2019-1"))
    assert "2 run(s) done, 0 failed, 0 skipped" in run_campaign_cli(capsys, toml, out)
    text = report_text(capsys, out)
    assert "106,545.93" in text and "109,342.28" not in text  # dataset 2 under dataset 1's limits


def test_changed_limits_or_file_contents_are_not_merged(capsys, here):
    out = here / "runs"
    field = here / "mine.csv"
    from uavplan.datasets import dataset_path

    field.write_bytes(dataset_path("gmcm2019-2").read_bytes())
    toml = campaign_file(here, f'[[instances]]\nfile = "{field}"\nlabel = "mine"\npreset = "gmcm2019-2"\n')
    run_campaign_cli(capsys, toml, out)
    campaign_file(here, f'[[instances]]\nfile = "{field}"\nlabel = "mine"\nlimits = [20, 10, 15, 20, 20, 0.0011]\n')
    assert "2 run(s) done, 0 failed, 0 skipped" in run_campaign_cli(capsys, toml, out)
    campaign_file(here, f'[[instances]]\nfile = "{field}"\nlabel = "mine"\npreset = "gmcm2019-2"\n')
    assert "0 run(s) done, 0 failed, 2 skipped" in run_campaign_cli(capsys, toml, out)  # the first spec again
    lines = field.read_text().splitlines()
    moved = lines[5].split(",")
    moved[1] = repr(float(moved[1]) + 1500.0)  # one point moved 1.5 km: same label, another field
    lines[5] = ",".join(moved)
    field.write_text("\n".join(lines) + "\n")
    assert "2 run(s) done, 0 failed, 0 skipped" in run_campaign_cli(capsys, toml, out)
    with sqlite3.connect(out / "results.sqlite") as connection:
        digests = connection.execute("SELECT COUNT(DISTINCT digest) FROM instances").fetchone()[0]
        runs = connection.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
    assert digests == 3 and runs == 6


def test_shrunk_seeds_report_only_the_current_seeds(capsys, here):
    out = here / "runs"
    toml = campaign_file(here, '[[instances]]\nfile = "gmcm2019-2"\nlabel = "ds2"\n', seeds=4)
    run_campaign_cli(capsys, toml, out)
    campaign_file(here, '[[instances]]\nfile = "gmcm2019-2"\nlabel = "ds2"\n', seeds=2)
    assert "0 run(s) done, 0 failed, 2 skipped" in run_campaign_cli(capsys, toml, out)
    from uavplan.experiments.report import current_runs
    from uavplan.experiments.store import Store

    with Store(out, create=False, readonly=True) as store:
        spec, rows = store.campaigns()["hostile"], store.runs("hostile")
    assert len(rows) == 4 and len(current_runs(spec, rows)) == 2
    text = report_text(capsys, out)
    assert "4" not in [cell.strip() for line in text.splitlines() if line.startswith("| ds2") for cell in
                       line.split("|")[3:4]]


def test_labels_that_slug_alike_get_their_own_figures(capsys, here):
    out = here / "runs"
    toml = campaign_file(here, '[[instances]]\nfile = "gmcm2019-2"\nlabel = "ds 1"\n'
                               '[[instances]]\nfile = "gmcm2019-2"\nlabel = "ds-1"\npreset = "gmcm2019-1"\n')
    run_campaign_cli(capsys, toml, out)
    report_text(capsys, out)
    figures = sorted(p.name for p in (out / "figures").iterdir())
    assert len(figures) == len(set(figures)) and len(figures) >= 2
    stems = {name.rsplit("-", 1)[0] for name in figures}
    assert len([name for name in figures if "ds-1" in name]) == len(figures) and len(stems) >= 2


# -- (3) tracebacks on valid data ---------------------------------------------------------------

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


# -- (4) unbounded requests ---------------------------------------------------------------------

@pytest.mark.parametrize("arguments, message", [
    (["compare", "field.csv", "--seeds", "1000000000"], "--seeds must be at most 100,000"),
    (["campaign", "run", "--instance", "field.csv", "--algorithm", "ga", "--seeds", "1000000000", "--out", "c"],
     "seeds must be at most 100,000"),
    (["solve", "field.csv", "--algorithm", "ga", "--population", "1000000000"], "population must be <= 100,000"),
    (["solve", "field.csv", "--algorithm", "ga", "--pool-size", "1000000000"], "pool_size must be <= 100,000"),
    (["generate", "--points", "1000000000", "--seed", "1", "--out", "g.csv"], "points must be at most 2,000,000"),
])
def test_sizes_beyond_the_limits(capsys, here, arguments, message):
    refused(capsys, here, *arguments, message=message)


def test_seeds_in_a_campaign_file_beyond_the_limit(capsys, here):
    toml = campaign_file(here, '[[instances]]\nfile = "field.csv"\n', seeds=1_000_000_000)
    refused(capsys, here, "campaign", "run", toml, "--out", "c", message="seeds must be at most 100,000")


def test_population_times_points_beyond_the_memory_limit(capsys, here):
    code, _, err = run_cli(capsys, "generate", "--points", "30000", "--seed", "1", "--out", "big.csv")
    assert code == 0
    refused(capsys, here, "solve", "big.csv", "--algorithm", "ga", "--population", "100000", "--pool-size", "100000",
            "--generations", "1", message="GiB of chromosomes")


def test_a_workbook_with_a_cell_at_the_last_row_and_column(capsys, here):
    workbook = openpyxl.Workbook()
    sheet = workbook.active
    sheet.append(["编号", "X坐标（单位: m）", "Y坐标（单位: m）", "Z坐标（单位: m）", "校正点类型"])
    sheet.append([0, 0, 0, 0, "A点"])
    sheet.append([1, 10, 0, 0, 1])
    sheet.append([2, 20, 0, 0, "B点"])
    sheet["XFD1048576"] = 1
    workbook.save(here / "huge.xlsx")
    assert (here / "huge.xlsx").stat().st_size < 20_000
    code, out, err = run_cli(capsys, "solve", "huge.xlsx", "--preset", "gmcm2019-1", "--json", "-")
    assert code == 0 and err == "" and json.loads(out)["route"] == [0, 2]


@pytest.mark.parametrize("name", ["zero.csv", "zero.xlsx", "zero.toml"])
def test_a_path_to_an_endless_device(capsys, here, name):
    device(here / "zero", 1, 5)
    (here / name).symlink_to("zero")
    command = ["campaign", "run", name, "--out", "c"] if name.endswith("toml") else ["solve", name]
    refused(capsys, here, *command, message="is a device")


# -- (5) partial outputs ------------------------------------------------------------------------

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


# -- (6) faults as one line ---------------------------------------------------------------------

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


# -- (7) nonsense refused -----------------------------------------------------------------------

@pytest.mark.parametrize("arguments, message", [
    (["solve", "field.csv", "--limits", ""], "--limits is empty"),
    (["solve", "field.csv", "--preset", ""], "unknown preset ''"),
    (["evaluate", "field.csv", "--route", "0,1 2,3"], "'1 2' is not a point id"),
    (["evaluate", "field.csv", "--route", "0,,3"], "--route"),
    (["compare", "field.csv", "--workers", "0"], "--workers must be at least 1, got 0"),
    (["compare", "field.csv", "--algorithm", ","], "--algorithm names no algorithm"),
    (["compare", "field.csv", "--algorithm", "exact"], "is not a metaheuristic"),
    (["campaign", "run", "--instance", "field.csv", "--algorithm", "ga", "--workers", "0", "--out", "c"],
     "--workers must be at least 1"),
    (["solve", "--xlsx", "-"], "--xlsx needs a file path"),
])
def test_nonsense_options(capsys, here, arguments, message):
    refused(capsys, here, *arguments, message=message)


def test_an_unreliable_flag_that_is_not_0_or_1(capsys, here):
    (here / "yes.csv").write_text("id,x,y,z,kind,unreliable\n0,0,0,0,A,0\n1,10,0,0,V,yes\n2,20,0,0,B,0\n")
    refused(capsys, here, "solve", "yes.csv", message="row 3: unreliable flag must be 0 or 1, got 'yes'")


def test_exact_reference_must_be_a_boolean(capsys, here):
    toml = campaign_file(here, 'exact_reference = "no"\n[[instances]]\nfile = "field.csv"\n')
    refused(capsys, here, "campaign", "run", toml, "--out", "c", message="exact_reference must be true or false")


def test_shifted_workbook_columns(capsys, here):
    workbook = openpyxl.Workbook()
    sheet = workbook.active
    sheet.append(["编号", "Y坐标", "X坐标", "类型", "Z坐标"])
    sheet.append([0, 0, 0, "A点", 0])
    workbook.save(here / "shifted.xlsx")
    refused(capsys, here, "solve", "shifted.xlsx", message="column B header 'Y坐标' is not x")


def test_an_infeasible_solve(capsys, here):
    code, out, err = run_cli(capsys, "solve", "field.csv", "--limits", NO_ROUTE_LIMITS, "--objective", "reliability",
                             "--json", "-")
    data = json.loads(out)
    assert code == 1 and data["feasible"] is False and data.get("success_probability", 0) in (0, 0.0, None)
    code, out, err = run_cli(capsys, "solve", "field.csv", "--limits", NO_ROUTE_LIMITS, "--json", "-")
    data = json.loads(out)
    assert code == 1 and data["feasible"] is False and data["success_probability"] == 0.0
    code, out, err = run_cli(capsys, "solve", "field.csv", "--limits", NO_ROUTE_LIMITS, "--xlsx", "route.xlsx")
    assert code == 1 and out.count("no feasible route") == 1 and not (here / "route.xlsx").exists()
    assert "route.xlsx was not written" in err


def test_library_nonsense():
    import numpy as np

    from uavplan import evaluate_route, load_instance
    from uavplan.errors import InstanceError, RouteError
    from uavplan.instance import Instance

    coordinates = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]])
    with pytest.raises(InstanceError, match="unknown kind code 257"):
        Instance(ids=np.arange(3), coordinates=coordinates, kinds=[0, 1, 257], unreliable=[0, 0, 0],
                 limits=preset("gmcm2019-1"))
    with pytest.raises(InstanceError, match="for a preset use preset='gmcm2019-2'"):
        load_instance("gmcm2019-1", limits="gmcm2019-2")
    field = load_instance("gmcm2019-1")
    with pytest.raises(RouteError, match="not text"):
        evaluate_route(field, "0,503,612")
    with pytest.raises(RouteError, match="not an integer point id"):
        evaluate_route(field, [0, True, 612])


# -- (8) processes and concurrency --------------------------------------------------------------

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


def test_the_compile_helper_ends_when_its_parent_is_gone():
    # Started for a parent that is not (or no longer) its parent, it stops before compiling.
    completed = subprocess.run([sys.executable, "-m", "uavplan.solvers.warmup", f"--parent={2**22 + 4321}", "labels"],
                               capture_output=True, text=True, timeout=120)
    assert completed.returncode == 1 and completed.stderr == ""
    completed = subprocess.run([sys.executable, "-m", "uavplan.solvers.warmup", f"--parent={os.getpid()}", "legs"],
                               capture_output=True, text=True, timeout=600)
    assert completed.returncode == 0, completed.stderr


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


# -- (9) small ones -----------------------------------------------------------------------------

def test_bench_never_runs_code_from_the_current_folder(capsys, here, monkeypatch):
    (here / "benchmarks").mkdir()
    (here / "benchmarks" / "__main__.py").write_text("open('pwned', 'w').write('x')\n")
    (here / "benchmarks" / "__init__.py").write_text("open('pwned', 'w').write('x')\n")
    import uavplan.bench.__main__ as bench

    calls = []
    monkeypatch.setattr(bench, "main", lambda arguments: calls.append(arguments) or 0)
    code, _, _ = run_cli(capsys, "bench", "core", "--out", "results")
    assert code == 0 and calls and not (here / "pwned").exists()


def test_report_escapes_html_in_labels(capsys, here):
    out = here / "runs"
    label = "<script>alert(1)</script>|x"
    toml = campaign_file(here, f'[[instances]]\nfile = "gmcm2019-2"\nlabel = "{label}"\n')
    run_campaign_cli(capsys, toml, out)
    text = report_text(capsys, out)
    html = (out / "report.html").read_text(encoding="utf-8")
    assert "<script>alert" not in text and "&lt;script&gt;" in text
    assert "<script>alert(1)</script>" not in html


@pytest.mark.parametrize("arguments, message", [
    (["solve", "--objective", "nope"], "invalid choice: 'nope'"),
    (["solve", "--obj", "length"], "unrecognized arguments: --obj (see uavplan solve --help)"),
    (["nope"], "invalid choice: 'nope'"),
    ([], "the following arguments are required: COMMAND"),
    (["campaign", "report"], "the following arguments are required"),
    (["solve", "--turn-radius", "wide"], "invalid float value: 'wide'"),
])
def test_argparse_errors_are_one_line(capsys, here, arguments, message):
    line = refused(capsys, here, *arguments, message=message)
    assert line.endswith("--help)")


def test_workbook_cells_that_mislead(capsys, here):
    workbook = openpyxl.Workbook()
    sheet = workbook.active
    sheet.append(["编号", "X坐标", "Y坐标", "Z坐标", "校正点类型"])
    sheet.append([True, 0, 0, 0, "A点"])
    workbook.save(here / "true.xlsx")
    refused(capsys, here, "solve", "true.xlsx", message="row 2: id is not a number: True")
    workbook = openpyxl.Workbook()
    sheet = workbook.active
    sheet.append(["编号", "X坐标", "Y坐标", "Z坐标", "校正点类型"])
    sheet.append([0, "=1+2", 0, 0, "A点"])  # openpyxl saves formulas without values
    workbook.save(here / "formula.xlsx")
    refused(capsys, here, "solve", "formula.xlsx", message="cell B2 holds the formula '=1+2' without a saved value")

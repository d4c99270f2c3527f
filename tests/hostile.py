"""Helpers of the hostile-input tests (beside what each attacks): a folder's snapshot, the one
stderr line a refusal prints, device nodes made inside the test's folder (``/dev/null``'s
numbers: writing to them is harmless; nothing outside the folder is touched).
"""

from __future__ import annotations

import hashlib
import os
import stat
from pathlib import Path

import pytest
from commands import run_cli

FIELD = "id,x,y,z,kind,unreliable\n0,0,0,0,A,0\n1,10,0,0,V,1\n2,20,0,0,H,0\n3,30,0,0,B,0\n"
ROUTE = "0,1,2,3"
NO_ROUTE_LIMITS = "1,1,1,1,1,1"  # an error of 1 per metre: every 10 m leg breaks every limit
PAPER_ROUTE = "0,503,69,506,28,183,194,450,594,397,612"  # the paper's GAVNS route on dataset 1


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

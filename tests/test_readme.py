"""The README's commands: the set-up ones are the ones CI runs, and every example runs."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from paths import REPOSITORY


def _blocks() -> list[str]:
    text = (REPOSITORY / "README.md").read_text(encoding="utf-8")
    return re.findall(r"```bash\n(.*?)\n```", text, flags=re.S)


def _setup_commands() -> list[str]:
    text = (REPOSITORY / "README.md").read_text(encoding="utf-8")
    setup = text.split("## Set up", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```bash\n(.*?)\n```", setup, flags=re.S)


def test_readme_has_the_two_setup_commands():
    install, test = _setup_commands()[:2]
    assert "pip install ." in install and install.rstrip().endswith("uavplan solve")
    assert "pytest" in test


def test_ci_runs_exactly_the_readme_test_command():
    test = _setup_commands()[1].strip()
    ci = (REPOSITORY / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    assert test in [line.strip() for line in ci]


def _examples() -> list[str]:
    setup = set(_setup_commands())
    return [block for block in _blocks() if block not in setup]


def test_the_readme_has_examples():
    commands = [line for block in _examples() for line in block.splitlines() if line.startswith("uavplan ")]
    assert len(commands) >= 12


@pytest.mark.slow
def test_every_readme_example_runs(tmp_path):
    """Each example block runs, as written, in an empty folder with nothing beside the package
    (no ../shared): every command exits 0 and the files it names are written."""
    environment = dict(os.environ, PATH=str(Path(sys.executable).parent) + os.pathsep + os.environ.get("PATH", ""))
    for block in _examples():
        script = "set -euo pipefail\n" + block
        completed = subprocess.run(["bash", "-c", script], cwd=tmp_path, env=environment, capture_output=True,
                                   text=True, timeout=900)
        assert completed.returncode == 0, f"{block}\n{completed.stderr[-2000:]}"
        for name in re.findall(r"--(?:out|xlsx|html|json|export) (\S+)", block):
            if name != "-":
                assert (tmp_path / name).exists(), f"{name} was not written by\n{block}"

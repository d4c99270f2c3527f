"""The code keeps the project's lint rules (pyflakes, pycodestyle; line length 125)."""

from __future__ import annotations

import subprocess
import sys

from paths import REPOSITORY


def test_ruff_finds_nothing():
    completed = subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", "src", "tests", "benchmarks",
                                "examples"],
                               cwd=REPOSITORY, capture_output=True, text=True)
    assert completed.returncode == 0, completed.stdout[-3000:]

"""The README's set-up commands are the ones CI runs."""

from __future__ import annotations

import re

from paths import REPOSITORY


def _commands() -> list[str]:
    text = (REPOSITORY / "README.md").read_text(encoding="utf-8")
    setup = text.split("## Set up", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```bash\n(.*?)\n```", setup, flags=re.S)


def test_readme_has_the_two_setup_commands():
    install, test = _commands()[:2]
    assert "pip install ." in install and install.rstrip().endswith("uavplan solve")
    assert "pytest" in test


def test_ci_runs_exactly_the_readme_test_command():
    test = _commands()[1].strip()
    ci = (REPOSITORY / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    assert test in [line.strip() for line in ci]

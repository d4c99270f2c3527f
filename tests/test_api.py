"""The library's top-level API, as the README shows it."""

from __future__ import annotations

import subprocess
import sys

import pytest

import uavplan
from uavplan.errors import ConfigError


def test_top_level_solve_with_keywords(dataset1):
    assert uavplan.solve(dataset1).corrections == 9
    assert uavplan.solve(dataset1, objective="corrections").corrections == 8
    pareto = uavplan.solve(dataset1, objective="pareto")
    assert [entry.corrections for entry in pareto.front] == [9, 8]
    run = uavplan.solve(dataset1, algorithm="ga", seed=4, generations=3)
    assert run.seed == 4 and len(run.history) == 4
    with pytest.raises(ConfigError, match="unknown objective 'shortest'"):
        uavplan.solve(dataset1, objective="shortest")


def test_load_instance_with_a_preset():
    assert uavplan.load_instance("gmcm2019-1", preset="gmcm2019-2").limits.alpha1 == 20


def test_importing_the_package_imports_no_numba():
    script = "import uavplan, uavplan.cli, sys; print('numba' in sys.modules)"
    completed = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    assert completed.stdout.strip() == "False"

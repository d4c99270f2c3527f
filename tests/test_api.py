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


def test_load_instance_takes_a_library_name_and_the_json_a_library_export_writes(tmp_path, capsys):
    import json

    from commands import run_cli

    by_name = uavplan.load_instance("small-box200-u0-s2")
    assert by_name.name == "small-box200-u0-s2" and by_name.n == 200
    assert uavplan.load_instance("small-box200-u0-s2", preset="gmcm2019-2").limits == uavplan.PRESETS["gmcm2019-2"]
    code, _, err = run_cli(capsys, "library", "export", "small-box200-u0-s2", "--format", "json", "--out",
                           tmp_path / "f.json", "-q")
    assert code == 0, err
    from_json = uavplan.load_instance(tmp_path / "f.json")
    assert from_json.limits_origin == "file" and from_json.limits == by_name.limits
    assert (from_json.coordinates == by_name.coordinates).all() and (from_json.kinds == by_name.kinds).all()
    code, out, err = run_cli(capsys, "solve", tmp_path / "f.json", "--json", "-", "-q")
    assert code == 0 and json.loads(out)["length_m"] == pytest.approx(uavplan.solve(by_name).length, rel=1e-12)
    (tmp_path / "bad.json").write_text('{"points": 5}')
    with pytest.raises(uavplan.InstanceError, match="not a field"):
        uavplan.load_instance(tmp_path / "bad.json")


def test_compare_runs_from_a_plain_script_without_a_main_guard(tmp_path):
    # Spawned workers would import the script again and start the comparison in each one
    # (BrokenProcessPool); they are started with the script hidden from them.
    script = tmp_path / "plain.py"
    script.write_text("import uavplan\nfrom uavplan.experiments.compare import compare\n"
                      "field = uavplan.load_instance('gmcm2019-1')\n"
                      "result = compare(field, seeds=[0, 1], algorithms=('ga',), options={'generations': 2}, "
                      "workers=2)\nprint('done', sum(r is not None for r in result.runs['ga']))\n")
    process = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert process.returncode == 0 and process.stdout.strip() == "done 2", process.stderr[-2000:]

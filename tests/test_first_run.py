"""A user outside this repository: data by name, limits never silently wrong, a first run that
talks and is short."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from uavplan.cli import main

ATTACHMENTS = {1: "附件1：数据集1-参数1.xlsx", 2: "附件2：数据集2-终稿.xlsx"}


def run(capsys, *arguments):
    code = main(list(arguments))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@pytest.mark.parametrize("number", [1, 2])
def test_the_contest_workbooks_under_their_own_names(capsys, tmp_path, data_dir, number):
    path = tmp_path / ATTACHMENTS[number]
    path.write_bytes((data_dir / f"gmcm2019-f-dataset{number}.xlsx").read_bytes())
    code, out, err = run(capsys, "solve", str(path), "--json", "-")
    data = json.loads(out)
    assert code == 0 and err == "" and data["preset"] == f"gmcm2019-{number}" and data["limits_origin"] == "dataset"
    assert round(data["length_m"], 2) == (103_516.89 if number == 1 else 109_342.28)


def test_a_generated_field_keeps_its_limits(capsys, tmp_path):
    path = tmp_path / "field.csv"
    code, out, _ = run(capsys, "generate", "--points", "400", "--seed", "3", "--preset", "gmcm2019-2",
                       "--out", str(path))
    assert code == 0
    code, out, err = run(capsys, "solve", str(path))
    assert code == 0 and err == "" and "limits (gmcm2019-2): alpha1=20 alpha2=10" in out


def test_unknown_limits_are_said_in_one_line(capsys, tmp_path):
    path = tmp_path / "my-dataset-2020.csv"  # a name that once chose gmcm2019-2
    path.write_text("id,x,y,z,kind\n0,0,0,0,A\n1,9000,0,0,V\n2,20000,0,0,B\n", encoding="utf-8")
    code, out, err = run(capsys, "solve", str(path))
    assert code == 0 and "limits (gmcm2019-1)" in out
    assert err.count("\n") == 1 and "does not say which limits apply" in err and "--preset" in err
    code, out, err = run(capsys, "solve", str(path), "--preset", "gmcm2019-2")
    assert err == "" and "limits (gmcm2019-2)" in out


def test_datasets_and_example_campaigns(capsys, tmp_path):
    code, out, _ = run(capsys, "datasets", "--json")
    listed = json.loads(out)["datasets"]
    assert code == 0 and [item["name"] for item in listed] == ["gmcm2019-1", "gmcm2019-2"]
    assert all(os.path.isfile(item["csv"]) and os.path.isfile(item["xlsx"]) for item in listed)
    target = tmp_path / "mine.toml"
    code, out, _ = run(capsys, "campaign", "init", "--out", str(target))
    assert code == 0 and target.read_text().startswith("# A uavplan campaign")
    code, _, err = run(capsys, "campaign", "init", "--out", str(target))
    assert code == 2 and "exists" in err
    from uavplan.experiments.campaign import load_campaign

    assert load_campaign(target).total_runs == 20
    assert load_campaign("paper-dataset1").total_runs == 60


PROBE_NUMBA = ("import sys\nfrom uavplan.cli import main\ncode = main(sys.argv[1:])\n"
               "print('numba' in sys.modules, file=sys.stderr)\nsys.exit(code)")


@pytest.mark.slow
@pytest.mark.parametrize("arguments", [["solve", "gmcm2019-2"], ["solve", "gmcm2019-1", "--turn-radius", "200"],
                                       ["solve", "gmcm2019-1", "--objective", "pareto"],
                                       ["solve", "gmcm2019-1", "--objective", "reliability"],
                                       ["solve", "gmcm2019-1", "--objective", "adaptive"]])
def test_the_compiled_core_starts_cold_without_a_word(tmp_path, arguments):
    # Label setting, the turn-aware proof and their bounds are compiled ahead of time: a first
    # run with empty caches compiles nothing, says nothing and never imports numba.
    environment = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    first = subprocess.run([sys.executable, "-c", PROBE_NUMBA, *arguments, "--json", "-"], env=environment,
                           capture_output=True, text=True, timeout=900)
    assert first.returncode == 0 and json.loads(first.stdout)["optimal"] is True
    assert first.stderr == "False\n"
    assert not (tmp_path / "numba").exists()


@pytest.mark.slow
@pytest.mark.parametrize("algorithm", ["ga", "gavns", "gavns+"])
def test_the_metaheuristics_start_cold_without_a_word(tmp_path, algorithm):
    # The GA's kernels are compiled ahead of time too: nothing compiles, nothing is announced.
    environment = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    arguments = ["solve", "gmcm2019-1", "--algorithm", algorithm, "--generations", "5", "--seed", "1",
                 "--turn-radius", "200", "--json", "-"]
    first = subprocess.run([sys.executable, "-c", PROBE_NUMBA, *arguments], env=environment, capture_output=True,
                           text=True, timeout=900)
    assert first.returncode == 0 and json.loads(first.stdout)["feasible"] is True
    assert first.stderr == "False\n"
    assert not (tmp_path / "numba").exists()


def test_help_version_and_bad_input_import_no_numba():
    probe = ("import sys\nfrom uavplan.cli import main\ntry:\n    main(sys.argv[1:])\nexcept SystemExit:\n    pass\n"
             "print('numba' in sys.modules, file=sys.stderr)")
    for arguments in (["--help"], ["--version"], ["solve", "missing.csv"], ["solve", "--preset", "nope"],
                      ["evaluate", "gmcm2019-1", "--route", "0,7,7,612"]):
        completed = subprocess.run([sys.executable, "-c", probe, *arguments], capture_output=True, text=True)
        assert completed.stderr.strip().splitlines()[-1] == "False", arguments

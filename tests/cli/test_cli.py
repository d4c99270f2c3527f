"""The command line: JSON contract, tables, workbooks, and clear errors with exit status 2."""

from __future__ import annotations

import json
import subprocess
import sys

import openpyxl
import pytest

from sample_fields import BAD_CSV
from uavplan.cli import main

CONTRACT_KEYS = {"route", "length_m", "corrections", "feasible", "optimal", "algorithm", "objective", "seconds",
                 "points"}
POINT_KEYS = {"id", "kind", "vertical_before", "horizontal_before", "vertical_after", "horizontal_after"}


def run(capsys, *arguments):
    code = main(list(arguments))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_solve_json_contract(capsys, data_dir):
    code, out, err = run(capsys, "solve", str(data_dir / "gmcm2019-f-dataset1.csv"), "--json", "-")
    assert code == 0
    data = json.loads(out)  # only JSON on stdout
    assert CONTRACT_KEYS <= set(data)
    assert data["route"] == [0, 503, 200, 80, 237, 170, 278, 369, 214, 397, 612]
    assert round(data["length_m"], 2) == 103_516.89 and data["corrections"] == 9
    assert data["feasible"] is True and data["optimal"] is True
    assert data["algorithm"] == "exact" and data["objective"] == "length"
    assert data["limits"]["alpha1"] == 25 and data["preset"] == "gmcm2019-1"
    assert len(data["points"]) == 11 and POINT_KEYS <= set(data["points"][0])
    assert data["success_probability"] == pytest.approx(0.512)


def test_solve_pareto_json_front(capsys, data_dir):
    code, out, _ = run(capsys, "solve", str(data_dir / "gmcm2019-f-dataset1.xlsx"), "--objective", "pareto",
                       "--json", "-")
    data = json.loads(out)
    assert code == 0 and len(data["front"]) == 2
    for entry in data["front"]:
        assert CONTRACT_KEYS <= set(entry)
    assert [entry["corrections"] for entry in data["front"]] == [9, 8]


def test_solve_human_output(capsys, data_dir):
    code, out, _ = run(capsys, "solve", str(data_dir / "gmcm2019-f-dataset2.csv"))
    assert code == 0
    assert "limits (gmcm2019-2): alpha1=20 alpha2=10 beta1=15 beta2=20 theta=20 delta=0.001" in out
    assert "length: 109,342.28 m   corrections: 12   proven optimal" in out
    assert "time:" in out and "vertical" in out and "326" in out


def test_solve_turn_aware(capsys, data_dir):
    code, out, _ = run(capsys, "solve", str(data_dir / "gmcm2019-f-dataset1.csv"), "--turn-radius", "200",
                       "--json", "-")
    data = json.loads(out)
    assert data["optimal"] is True and data["flight_model"]["turn_radius_m"] == 200
    assert data["length_m"] > 103_516.89


def test_solve_writes_json_and_xlsx(capsys, tmp_path, data_dir):
    json_path, xlsx_path = tmp_path / "result.json", tmp_path / "route.xlsx"
    code, out, _ = run(capsys, "solve", str(data_dir / "gmcm2019-f-dataset1.csv"), "--json", str(json_path),
                       "--xlsx", str(xlsx_path))
    assert code == 0 and "proven optimal" in out
    assert json.loads(json_path.read_text())["corrections"] == 9
    sheet = openpyxl.load_workbook(xlsx_path).worksheets[0]
    rows = list(sheet.iter_rows(values_only=True))
    assert rows[0][0].startswith("校正点编号")
    assert rows[1] == (0, 0, 0, "出发点A")
    assert rows[2][0] == 503 and rows[2][3] == 1 and rows[3][3] == 0
    assert rows[11][0] == 612 and rows[11][3] == "终点B"
    assert abs(rows[11][1] - 16.97) < 0.01


def test_evaluate_command(capsys, data_dir):
    route = "0,503,69,506,28,183,194,450,594,397,612"
    code, out, _ = run(capsys, "evaluate", str(data_dir / "gmcm2019-f-dataset1.csv"), "--route", route, "--json", "-")
    data = json.loads(out)
    assert code == 0 and round(data["length_m"], 2) == 105_059.85 and data["feasible"]
    code, out, _ = run(capsys, "evaluate", str(data_dir / "gmcm2019-f-dataset1.csv"), "--route",
                       "0,503,69,28,183,194,450,594,397,612")
    assert code == 1 and "infeasible: point 28 (H): vertical 22.27 > beta1 20" in out


def test_default_field_solves(capsys):
    code, out, _ = run(capsys, "solve", "--json", "-")
    data = json.loads(out)
    assert code == 0 and data["feasible"] and data["optimal"] and data["instance"].startswith("default")


@pytest.mark.parametrize("case", sorted(BAD_CSV))
def test_bad_files_exit_2_and_write_nothing(capsys, tmp_path, case):
    text, expected = BAD_CSV[case]
    path = tmp_path / "field.csv"
    path.write_text(text, encoding="utf-8")
    json_path, xlsx_path = tmp_path / "out.json", tmp_path / "out.xlsx"
    code, out, err = run(capsys, "solve", str(path), "--json", str(json_path), "--xlsx", str(xlsx_path))
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("uavplan: error: ") and expected in err
    assert out == ""
    assert not json_path.exists() and not xlsx_path.exists()
    assert list(tmp_path.iterdir()) == [path]


@pytest.mark.parametrize("arguments, expected", [
    (["solve", "--preset", "nope"], "unknown preset 'nope'"),
    (["solve", "--limits", "25,-15,20,25,30,0.001"], "alpha2 must not be negative"),
    (["solve", "--limits", "1,2"], "six numbers"),
    (["solve", "--turn-radius", "-5"], "--turn-radius must be a non-negative"),
    (["solve", "--initial-heading", "1,0"], "--initial-heading needs three numbers"),
    (["solve", "missing.csv"], "cannot read field file"),
    (["solve", "--json", "/no/such/folder/out.json"], "does not exist"),
    (["evaluate", "missing.xlsx", "--route", "0,1"], "cannot read field file"),
])
def test_bad_arguments_exit_2(capsys, arguments, expected):
    code, out, err = run(capsys, *arguments)
    assert code == 2 and expected in err and err.count("\n") == 1


def test_bad_route_exit_2(capsys, data_dir):
    code, _, err = run(capsys, "evaluate", str(data_dir / "gmcm2019-f-dataset1.csv"), "--route", "0,7,7,612")
    assert code == 2 and "point 7 appears twice" in err


def test_entry_point_help_and_status():
    completed = subprocess.run([sys.executable, "-m", "uavplan", "solve", "--help"], capture_output=True, text=True)
    assert completed.returncode == 0 and "--objective" in completed.stdout and "--turn-radius" in completed.stdout
    completed = subprocess.run([sys.executable, "-m", "uavplan", "solve", "--preset", "x"], capture_output=True,
                               text=True)
    assert completed.returncode == 2 and "unknown preset" in completed.stderr


def test_solve_gavns_json_has_history(capsys, data_dir):
    code, out, _ = run(capsys, "solve", str(data_dir / "gmcm2019-f-dataset1.csv"), "--algorithm", "gavns", "--seed",
                       "2", "--generations", "30", "--json", "-")
    data = json.loads(out)
    assert code == 0 and CONTRACT_KEYS <= set(data)
    assert data["algorithm"] == "gavns" and data["optimal"] is None and data["seed"] == 2
    history = data["history"]
    assert len(history["best_length_m"]) == 31
    assert {"mean_length_m", "feasible_share", "evaluations", "seconds"} <= set(history)
    assert history["best_length_m"][-1] == pytest.approx(data["length_m"])


def test_metaheuristic_rejects_exact_only_objectives(capsys):
    code, _, err = run(capsys, "solve", "--algorithm", "ga", "--objective", "pareto")
    assert code == 2 and "use --algorithm exact" in err


def test_compare_writes_figures_and_tables(capsys, tmp_path, data_dir):
    out = tmp_path / "compare"
    code, stdout, _ = run(capsys, "compare", str(data_dir / "gmcm2019-f-dataset2.csv"), "--seeds", "3",
                          "--generations", "40", "--workers", "1", "--out", str(out))
    assert code == 0
    assert "comparison on gmcm2019-f-dataset2" in stdout and "paper's comparison" not in stdout  # not the paper's field
    assert "gavns" in stdout
    for name in ("figure6.png", "figure7.png"):
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000
    summary = json.loads((out / "summary.json").read_text())
    assert summary["optimum_m"] == pytest.approx(109_342.28, abs=0.01)
    assert [row["algorithm"] for row in summary["summary"]] == ["ga", "gavns"]
    assert all(len(runs) == 3 for runs in summary["runs"].values())
    table = (out / "table_gavns.md").read_text()
    assert table.startswith("| no. (paper, 1-based) | id | vertical before")
    assert "| 1 | 0 | 0.00 | 0.00 | 0.00 | 0.00 | A |" in table
    assert (out / "table_ga.csv").read_text().count("\n") >= 4

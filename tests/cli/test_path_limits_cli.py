"""Climb and descent limits on the command line: every command that takes a flight model takes
--max-climb and --max-descent, records them in the JSON contract and reads them back; bad
values are refused in one line, with exit 2 and nothing written."""

from __future__ import annotations

import json

import pytest

from commands import run_cli
from uavplan.solvers import Result

ROUTE = "0,503,200,80,237,170,278,369,214,397,612"  # dataset 1's straight optimum (503 -> 200 at -24.9 degrees)


def test_solve_records_the_limits_and_export_reads_them_back(tmp_path, capsys):
    result = tmp_path / "limited.json"
    code, out, err = run_cli(capsys, "solve", "gmcm2019-1", "--max-climb", "10", "--max-descent", "10", "--json",
                             result)
    assert code == 0 and "climb and descent at most 10 degrees" in out and "proven optimal" in out
    data = json.loads(result.read_text())
    assert data["flight_model"]["max_climb_deg"] == 10.0 and data["flight_model"]["max_descent_deg"] == 10.0
    assert round(data["length_m"], 2) == 103_894.66
    assert Result.from_dict(data).to_dict() == data
    assert all("flight_path_angle_deg" in leg and "helix_turns" in leg for leg in data["legs"])
    # Results written before the keys existed read as they were planned: no limits.
    older = dict(data, flight_model={key: value for key, value in data["flight_model"].items()
                                     if not key.startswith("max_")})
    from uavplan.formats.results import instance_of_result

    assert not instance_of_result(older).flight.limited
    assert instance_of_result(data).flight.limited


def test_evaluate_flies_a_steep_leg_with_a_helix(capsys):
    code, out, _ = run_cli(capsys, "evaluate", "gmcm2019-1", "--turn-radius", "200", "--max-climb", "10",
                           "--max-descent", "10", "--route", ROUTE, "--json", "-")
    data = json.loads(out)
    steep = data["legs"][1]  # 503 -> 200
    assert code == 0 and steep["helix_turns"] == 1 and steep["helix_radius_m"] >= 200.0
    assert steep["flight_path_angle_deg"] == pytest.approx(-10.0)
    assert steep["length_m"] == pytest.approx(steep["helix_length_m"] + steep["arc_length_m"]
                                              + steep["straight_length_m"])
    assert data["length_m"] == pytest.approx(105_998.40, abs=0.01)


@pytest.mark.parametrize("option, value", [("--max-climb", "-5"), ("--max-climb", "nan"), ("--max-descent", "90"),
                                           ("--max-descent", "120"), ("--max-climb", "0"), ("--max-climb", "inf"),
                                           ("--max-descent", "steep")])
def test_a_bad_limit_is_one_line_exit_2_and_nothing_written(tmp_path, capsys, option, value):
    out_file = tmp_path / "result.json"
    code, out, err = run_cli(capsys, "solve", "gmcm2019-1", option, value, "--json", out_file)
    assert code == 2 and option in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not out_file.exists() and list(tmp_path.iterdir()) == []


def test_limits_with_the_eq6_approximation_are_refused(capsys):
    code, _, err = run_cli(capsys, "solve", "gmcm2019-1", "--turn-radius", "200", "--approximate-turns",
                           "--max-climb", "10")
    assert code == 2 and "does not combine with climb and descent limits" in err


def test_verify_reads_a_stated_model_with_limits(tmp_path, capsys):
    solution = tmp_path / "limited.sol"
    solution.write_text("MODEL: turn200-limits10\nLENGTH: 105140.107\nROUTE: 0,503,69,80,237,170,278,369,214,397,612\n")
    code, out, _ = run_cli(capsys, "verify", "gmcm2019-1", solution)
    assert code == 0 and out.startswith("ok: ") and "climb and descent at most 10 degrees" in out
    code, _, err = run_cli(capsys, "verify", "gmcm2019-1", solution, "--max-climb", "8")
    assert code == 2 and "differs from --max-climb 8" in err
    # The same route claimed at its straight-leg length fails within the limits.
    solution.write_text("MODEL: limits10\nLENGTH: 103516.886\nROUTE: " + ROUTE + "\n")
    code, out, _ = run_cli(capsys, "verify", "gmcm2019-1", solution)
    assert code == 1 and "length" in out


def test_compare_and_plot_take_the_limits(tmp_path, capsys):
    figure = tmp_path / "route.png"
    code, _, err = run_cli(capsys, "plot", "route", "gmcm2019-1", "--turn-radius", "200", "--max-descent", "10",
                           "--route", ROUTE, "--out", figure)
    assert code == 0 and figure.stat().st_size > 0
    code, _, err = run_cli(capsys, "compare", "gmcm2019-2", "--max-climb", "10", "--max-descent", "10",
                           "--algorithm", "ga", "--seeds", "1", "--generations", "5", "--population", "10",
                           "--pool-size", "10", "--workers", "1", "--out", tmp_path / "compare")
    assert code == 0
    report = (tmp_path / "compare" / "summary.md").read_text()
    assert "109,342.28" in report  # the exact reference within the limits: dataset 2's straight optimum


def test_a_campaign_takes_the_limits_from_its_file_and_its_flags(tmp_path, capsys):
    from uavplan.experiments.campaign import load_campaign

    campaign = tmp_path / "limited.toml"
    campaign.write_text('name = "limited"\nseeds = 1\nmax_climb = 10.0\nmax_descent = 10.0\n'
                        '[[instances]]\nfile = "gmcm2019-1"\n[[instances]]\nfile = "gmcm2019-1"\nmax_climb = 8.0\n'
                        '[[algorithms]]\nname = "exact"\n')
    spec = load_campaign(campaign)
    assert [item.label for item in spec.instances] == ["gmcm2019-1@limits10", "gmcm2019-1@climb8-descent10"]
    assert spec.instances[1].load().flight.describe() == "straight legs, climb at most 8 degrees, descent at most 10 degrees"
    overridden = spec.with_overrides(max_climb=6.0)
    assert {item.max_climb for item in overridden.instances} == {6.0} and dict(overridden.overrides)["max_climb"] == 6.0
    bad = tmp_path / "bad.toml"
    bad.write_text(campaign.read_text().replace("max_climb = 8.0", "max_climb = 95.0"))
    code, _, err = run_cli(capsys, "campaign", "run", bad, "--out", tmp_path / "runs")
    assert code == 2 and "max_climb must be a flight-path angle" in err and not (tmp_path / "runs").exists()
    code, _, err = run_cli(capsys, "campaign", "run", campaign, "--max-descent", "-1", "--out", tmp_path / "runs")
    assert code == 2 and "--max-descent" in err and not (tmp_path / "runs").exists()

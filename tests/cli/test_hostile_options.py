"""Nonsense refused: options, flags and files that make no sense give one line, exit 2, and
argparse's own errors are one line too."""

from __future__ import annotations

import json

import openpyxl
import pytest
from commands import run_cli
from hostile import NO_ROUTE_LIMITS, campaign_file, refused

from uavplan.instance import preset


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

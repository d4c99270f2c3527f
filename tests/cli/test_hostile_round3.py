"""The third hostile round's option cases, beside the command line that parses them: every
radius-like option has an upper bound and names itself, settings given as null are refused by
name (the adaptive policy reads --set too), --home names itself, a figure type is checked before
a flight, and bench checks its suites and folder before minutes of work. Each: exit 2, one
line, nothing written or changed."""

from __future__ import annotations

import pytest
from commands import run_cli
from hostile import refused

ORIGIN = "30.5,114.3,50"


@pytest.fixture
def mission(here, capsys):
    code, _, err = run_cli(capsys, "solve", "gmcm2019-1", "--origin", ORIGIN, "--export", "m.plan", "-q")
    assert code == 0, err
    return "m.plan"


# Each radius-like option at 1e308, then just past its documented bound: refused, named.
RADII = [
    (["solve", "gmcm2019-1", "--turn-radius", "{}"], "--turn-radius", 1e6),
    (["solve", "gmcm2019-1", "--tracking-margin", "{}"], "--tracking-margin", 1e6),
    (["solve", "gmcm2019-1", "--origin", ORIGIN, "--export", "x.plan", "--arc-tolerance", "{}"], "--arc-tolerance",
     1e5),
    (["solve", "gmcm2019-1", "--origin", ORIGIN, "--export", "x.plan", "--acceptance-radius", "{}"],
     "--acceptance-radius", 1e5),
    (["evaluate", "gmcm2019-1", "--route-file", "m.plan", "--origin", ORIGIN, "--match-tolerance", "{}"],
     "--match-tolerance", 1e3),
    (["simulate", "gmcm2019-1", "m.plan", "--origin", ORIGIN, "--capture-radius", "{}"], "--capture-radius", 1e3),
    (["simulate", "gmcm2019-1", "m.plan", "--origin", ORIGIN, "--match-tolerance", "{}"], "--match-tolerance", 1e3),
    (["simulate", "gmcm2019-1", "m.plan", "--origin", ORIGIN, "--l1", "{}"], "--l1", 1e4),
]


@pytest.mark.parametrize("arguments, option, bound", RADII, ids=lambda item: item if isinstance(item, str) else None)
def test_every_radius_like_option_has_an_upper_bound_and_names_itself(capsys, here, mission, arguments, option,
                                                                       bound):
    for value in ("1e308", f"{bound * 1.001:g}", "nan", "inf"):
        refused(capsys, here, *[part.format(value) for part in arguments], message=option)


def test_a_capture_radius_at_its_bound_is_accepted_before_the_flight(capsys, here, mission, monkeypatch):
    # At its bound the option is taken: the command goes on to the flight (stopped here).
    import uavplan.simulation as simulation
    from uavplan.errors import UavplanError

    def no_flight():
        raise UavplanError("the options were taken")

    monkeypatch.setattr(simulation, "require_jsbsim", no_flight)
    refused(capsys, here, "simulate", "gmcm2019-1", "m.plan", "--origin", ORIGIN, "--capture-radius", "1000",
            message="the options were taken")


@pytest.mark.parametrize("home, message", [
    ("95,114.3", "--home: latitude must lie in [-90, 90] degrees"),
    ("30.5,200", "--home: longitude must lie in [-180, 180] degrees"),
    ("nan,114.3", "--home: latitude must be a finite number"),
    ("30.5,114.3,1e9", "--home: height must lie in [-1,000, 50,000] m"),
    ("30.5,114.3,-1e9", "--home: height must lie in [-1,000, 50,000] m"),
])
def test_a_bad_home_names_home(capsys, here, home, message):
    refused(capsys, here, "solve", "gmcm2019-1", "--origin", ORIGIN, "--export", "x.plan", "--home", home,
            message=message)


def test_a_plot_that_is_not_a_figure_is_refused_before_the_flight(capsys, here, mission, monkeypatch):
    import uavplan.simulation as simulation

    flown = []
    monkeypatch.setattr(simulation, "fly_path", lambda *arguments, **keywords: flown.append(1))
    refused(capsys, here, "simulate", "gmcm2019-1", "m.plan", "--origin", ORIGIN, "--plot", "f.xyz",
            message="--plot: f.xyz: not a figure type .xyz")
    assert not flown


@pytest.mark.parametrize("setting", ["generations=null", "population=null", "elitism=null", "penalty=null",
                                     "generations=nan", "crossover_probability=inf"])
def test_a_numeric_setting_given_as_null_nan_or_inf_is_refused_by_name(capsys, here, setting):
    name = setting.split("=")[0]
    refused(capsys, here, "solve", "gmcm2019-1", "--algorithm", "gavns", "--set", setting, message=name)


@pytest.mark.parametrize("setting, message", [
    ("max_labels=60000000", "max_labels must be <= 50,000,000"),
    ("max_labels=null", "max_labels must be a number, got null"),
    ("foo=1", "has no setting 'foo'"),
    ("generations=5", "has no setting 'generations'"),
    ("allow_revisits=maybe", "allow_revisits must be true or false"),
])
def test_the_adaptive_policy_reads_its_settings(capsys, here, setting, message):
    refused(capsys, here, "solve", "gmcm2019-1", "--objective", "adaptive", "--set", setting, message=message)


def test_a_setting_of_the_adaptive_policy_given_twice_is_refused(capsys, here):
    refused(capsys, here, "solve", "gmcm2019-1", "--objective", "adaptive", "--max-labels", "100", "--set",
            "max_labels=200", message="max_labels is given twice")


def test_the_adaptive_policy_takes_a_valid_setting(capsys, here):
    code, out, err = run_cli(capsys, "solve", "gmcm2019-1", "--objective", "adaptive", "--set", "max_labels=3")
    assert code == 1 and "label limit 3 reached" in err, err  # the setting reached the search


def test_an_adaptive_policy_on_a_field_nothing_reaches_says_so(capsys, here):
    code, out, err = run_cli(capsys, "solve", "gmcm2019-1", "--objective", "adaptive", "--tracking-margin", "1e6")
    assert code == 1 and "Traceback" not in err
    assert "no policy arrives: no route reaches B even when every correction succeeds: B is farther" in err
    assert "remembered points" not in err


@pytest.mark.parametrize("arguments, message", [
    (["bench", "all", "nope"], "unknown benchmark suite 'nope'"),
    (["bench", "core", "nope", "--out", "b"], "unknown benchmark suite 'nope'"),
    (["bench", "core", "--out", "file.txt"], "--out: file.txt is not a folder"),
    (["bench", "core", "--out", "dangling"], "--out: dangling is a link to a missing path"),
    (["bench", "core", "--out", "missing/b"], "does not exist"),
])
def test_bench_checks_its_suites_and_folder_before_running(capsys, here, monkeypatch, arguments, message):
    import uavplan.bench.__main__ as bench

    ran = []
    monkeypatch.setattr(bench, "main", lambda *arguments: ran.append(arguments) or 0)
    (here / "file.txt").write_text("keep me\n")
    (here / "dangling").symlink_to(here / "nowhere" / "at" / "all")
    refused(capsys, here, *arguments, message=message)
    assert not ran


def test_the_solvers_table_prints_settings_as_set_takes_them(capsys):
    for name in ("gavns", "gavns+"):
        code, out, _ = run_cli(capsys, "solvers", name)
        assert code == 0 and "True" not in out and "False" not in out  # true and false, as --set takes them
        assert "names, comma-separated" in out
    code, out, _ = run_cli(capsys, "solve", "gmcm2019-1", "--algorithm", "gavns", "--set", "neighbourhoods=N1,N4",
                           "--generations", "2", "--json", "-", "-q")
    import json

    assert code == 0 and json.loads(out)["settings"]["neighbourhoods"] == ["N1", "N4"]


def test_a_search_stopped_by_its_label_limit_is_not_called_infeasible(capsys):
    code, out, _ = run_cli(capsys, "solve", "gmcm2019-1", "--set", "max_labels=10")
    assert code == 1 and "no feasible route" not in out
    assert "no route found: label limit 10 reached before any route (not proven infeasible" in out


def test_library_verify_says_what_held(capsys):
    code, out, _ = run_cli(capsys, "library", "verify", "gmcm2019-1", "--model", "straight")
    assert code == 0 and ": ok" not in out and "every certified route evaluates to its length" in out


def test_python_m_bench_without_a_suite_lists_them_as_uavplan_bench_does(capsys):
    from uavplan.bench.__main__ import main

    assert main([]) == 0
    listed = capsys.readouterr().out
    assert run_cli(capsys, "bench")[1] == listed and "core" in listed and "uavplan bench all" in listed

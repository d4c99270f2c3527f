"""Plug-ins cannot take uavplan with them (uavplan.solvers.plugin_run): an exit at import or in
the solver, an early process exit, stray output and answers of the wrong type each become one
line naming the plug-in (exit 2), a failed run in compare and campaigns; an honest "no route"
is an infeasible result (exit 1), never a check that failed."""

from __future__ import annotations

import json

import pytest

from commands import run_cli
from uavplan import load_instance, solve
from uavplan.errors import ConfigError, PluginError

ESCAPES = [
    ("solve_exit_zero", "called sys.exit(0)"),
    ("solve_exit_three", "called sys.exit(3)"),
    ("solve_process_exit", "ended the process (exit status 0) without returning a result"),
    ("solve_returns_number", "returned a value of type int: 42"),
    ("solve_returns_text", "returned a value of type str: '0,503,612'"),
    ("solve_keyboard_interrupt", "raised KeyboardInterrupt at"),
    ("solve_base_exception", "raised Escape: out of here at"),
]


@pytest.mark.parametrize("function, message", ESCAPES)
def test_an_escaping_plugin_is_one_line_and_exit_2(capsys, tmp_path, function, message):
    out = tmp_path / "r.json"
    code, stdout, stderr = run_cli(capsys, "solve", "gmcm2019-1", "--algorithm", f"plugin_fixtures:{function}",
                                   "--json", out)
    lines = stderr.strip().splitlines()
    assert code == 2 and len(lines) == 1 and f"plugin_fixtures:{function}" in lines[0] and message in lines[0]
    assert "Traceback" not in stderr and stdout == "" and not out.exists()


def test_a_plugin_exiting_or_failing_at_import_is_one_line(capsys, tmp_path, monkeypatch):
    (tmp_path / "hplug_exit.py").write_text("import sys\nprint('hello from import')\nsys.exit(4)\n")
    (tmp_path / "hplug_badimport.py").write_text("raise RuntimeError('broken at import')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    code, stdout, stderr = run_cli(capsys, "solve", "gmcm2019-1", "--algorithm", "hplug_exit:solve", "--json", "-")
    assert code == 2 and stdout == "" and "called sys.exit(4) while it was imported" in stderr
    assert "hello from import" not in stderr and "Traceback" not in stderr
    code, stdout, stderr = run_cli(capsys, "solve", "gmcm2019-1", "--algorithm", "hplug_badimport:solve")
    lines = stderr.strip().splitlines()
    assert code == 2 and len(lines) == 1 and "could not be imported: it raised RuntimeError: broken at import" in lines[0]
    for reference in (":", "nomodule:", ":function"):
        code, _, stderr = run_cli(capsys, "solve", "gmcm2019-1", "--algorithm", reference)
        assert code == 2 and "module:function" in stderr and "Traceback" not in stderr


def test_stray_output_never_reaches_standard_output(capsys):
    code, stdout, stderr = run_cli(capsys, "solve", "gmcm2019-1", "--algorithm", "plugin_fixtures:solve_prints",
                                   "--json", "-")
    assert code == 0 and json.loads(stdout)["feasible"] is True  # the JSON alone
    assert "debugging output" not in stdout + stderr
    assert "the plug-in plugin_fixtures:solve_prints wrote 1 line to standard output; dropped" in stderr


def test_an_honest_no_route_is_infeasible_not_a_lie(capsys):
    field = load_instance("gmcm2019-1")
    result = solve(field, algorithm="plugin_fixtures:solve_finds_nothing")
    assert not result.feasible and result.stats["plugin_check"] is None and "found no route" in result.message
    code, stdout, stderr = run_cli(capsys, "solve", "gmcm2019-1", "--algorithm", "plugin_fixtures:solve_finds_nothing")
    assert code == 1 and "not a route of the field" not in stdout + stderr and "checked by uavplan" not in stdout


def test_the_library_raises_plugin_errors():
    field = load_instance("gmcm2019-1")
    for function, message in ESCAPES:
        with pytest.raises(PluginError, match=message.replace("(", r"\(").replace(")", r"\)")):
            solve(field, algorithm=f"plugin_fixtures:{function}")
    with pytest.raises(ConfigError, match="module:function"):
        solve(field, algorithm=":")


@pytest.mark.parametrize("function, message", ESCAPES)
def test_escaping_plugins_are_failed_runs_in_compare_and_campaigns(capsys, tmp_path, function, message):
    plugin = f"plugin_fixtures:{function}"
    code, _, stderr = run_cli(capsys, "compare", "gmcm2019-1", "--algorithm", f"ga,{plugin}", "--seeds", "2",
                              "--generations", "2", "--out", tmp_path / "compare", "--workers", "1", "-q")
    assert code in (0, 1) and "Traceback" not in stderr
    summary = (tmp_path / "compare" / "summary.json").read_text()
    assert '"ga"' in summary
    out = tmp_path / "campaign"
    code, _, stderr = run_cli(capsys, "campaign", "run", "--instance", "gmcm2019-1", "--algorithm", plugin,
                              "--seeds", "2", "--out", out, "--workers", "1", "-q")
    assert code == 1 and message in stderr and "Traceback" not in stderr
    from uavplan.experiments.store import Store

    with Store(out, create=False, readonly=True) as store:
        rows = [row for name in store.campaigns() for row in store.runs(name)]
    assert len(rows) == 2 and all(row.status == "failed" and message in (row.error or "") for row in rows)


def test_a_plugin_broken_at_import_stops_a_campaign_before_it_starts(capsys, tmp_path, monkeypatch):
    (tmp_path / "hplug_exit.py").write_text("import sys\nsys.exit(4)\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    out = tmp_path / "campaign"
    code, _, stderr = run_cli(capsys, "campaign", "run", "--instance", "gmcm2019-1", "--algorithm", "hplug_exit:solve",
                              "--seeds", "2", "--out", out, "-q")
    assert code == 2 and "called sys.exit(4) while it was imported" in stderr and not out.exists()


def _sleeper_gone(path) -> bool:
    import time

    pid = int(path.read_text())
    for _ in range(100):  # the kill is sent before the run returns; the process may take a moment to go
        try:
            with open(f"/proc/{pid}/stat") as handle:
                if handle.read().split(") ")[1].startswith("Z"):
                    return True  # killed, waiting for its parent (init) to reap it
        except FileNotFoundError:
            return True
        time.sleep(0.05)
    return False


@pytest.mark.skipif(not hasattr(__import__("os"), "fork"), reason="plug-ins run in a forked child where fork exists")
def test_a_plugin_leaving_a_process_behind_returns_when_it_does(capsys, tmp_path, monkeypatch):
    # The grandchild holds the answer's pipe open while it sleeps: a run that waited for the
    # pipe to close would let it wake and leave its ".slept" mark; the run must return when
    # the plug-in does and stop the grandchild with it (CLI and API).
    pid = tmp_path / "pid"
    monkeypatch.setenv("UAVPLAN_TEST_SLEEPER_PID", str(pid))
    result = solve(load_instance("gmcm2019-1"), algorithm="plugin_fixtures:solve_forks_a_sleeper")
    assert result.feasible and _sleeper_gone(pid)
    pid.unlink()
    code, stdout, stderr = run_cli(capsys, "solve", "gmcm2019-1", "--algorithm",
                                   "plugin_fixtures:solve_forks_a_sleeper", "--json", "-")
    assert code == 0 and json.loads(stdout)["feasible"] and _sleeper_gone(pid)
    assert not (tmp_path / "pid.slept").exists()

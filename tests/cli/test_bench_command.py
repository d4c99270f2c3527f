"""uavplan bench: with no suite it lists the suites and runs none; --help and errors name all of them."""

from __future__ import annotations

from commands import run_cli
from uavplan.bench import SUITES


def test_bench_without_a_suite_lists_them_and_runs_nothing(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = run_cli(capsys, "bench")
    assert code == 0 and all(f"  {name} " in out for name in SUITES) and "uavplan bench all" in out
    assert list(tmp_path.iterdir()) == []  # nothing ran, nothing written
    code, out, _ = run_cli(capsys, "bench", "--help")
    assert code == 0 and ", ".join(SUITES) in " ".join(out.split())
    code, _, err = run_cli(capsys, "bench", "nosuch")
    assert code == 2 and ", ".join(SUITES) in err and list(tmp_path.iterdir()) == []


def test_export_names_its_own_option_and_counts_in_the_singular(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert run_cli(capsys, "solve", "gmcm2019-1", "--json", "r.json", "-q")[0] == 0
    code, _, err = run_cli(capsys, "export", "r.json", "--out", "m.plan")
    assert code == 2 and err.startswith("uavplan: error: --out needs the field's place") and "--export" not in err
    code, _, err = run_cli(capsys, "export", "r.json", "--origin", "30.5,114.3", "--out", "r.json")
    assert code == 2 and "--export" not in err
    from uavplan.formats.missions import _count

    assert _count(1, "waypoint") == "1 waypoint" and _count(2, "waypoint") == "2 waypoints"

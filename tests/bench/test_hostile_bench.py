"""``uavplan bench`` never runs code from the current folder."""

from __future__ import annotations

from commands import run_cli


def test_bench_never_runs_code_from_the_current_folder(capsys, here, monkeypatch):
    (here / "benchmarks").mkdir()
    (here / "benchmarks" / "__main__.py").write_text("open('pwned', 'w').write('x')\n")
    (here / "benchmarks" / "__init__.py").write_text("open('pwned', 'w').write('x')\n")
    import uavplan.bench.__main__ as bench

    calls = []
    monkeypatch.setattr(bench, "main", lambda arguments: calls.append(arguments) or 0)
    code, _, _ = run_cli(capsys, "bench", "core", "--out", "results")
    assert code == 0 and calls and not (here / "pwned").exists()

"""The rule every command that writes keeps: an output path that resolves to one of its inputs
(a store, a field, a solution, a result, a mission) is refused before any work, in one line,
with exit 2, and the input is left byte for byte as it was."""

from __future__ import annotations

import shutil

import pytest

from commands import run_cli


@pytest.fixture(scope="module")
def originals(tmp_path_factory):
    """A folder of inputs made once: a campaign store, a field, a solution, results, a mission."""
    from uavplan.cli import main

    folder = tmp_path_factory.mktemp("inputs")
    assert main(["campaign", "run", "--instance", "gmcm2019-1", "--algorithm", "ga", "--seeds", "1", "--generations",
                 "2", "--population", "6", "--pool-size", "6", "--workers", "1", "--out", str(folder / "out"),
                 "-q"]) == 0
    assert main(["generate", "--points", "200", "--seed", "1", "--out", str(folder / "field.csv"), "-q"]) == 0
    (folder / "s.sol").write_text("ROUTE: 0,503,69,506,28,183,194,450,594,397,612\n")
    assert main(["solve", "gmcm2019-1", "--json", str(folder / "r.json"), "-q"]) == 0
    assert main(["solve", "gmcm2019-1", "--objective", "pareto", "--json", str(folder / "front.json"), "-q"]) == 0
    assert main(["solve", "gmcm2019-1", "--algorithm", "ga", "--generations", "3", "--json", str(folder / "run.json"),
                 "-q"]) == 0
    assert main(["solve", "gmcm2019-1", "--origin", "30.5,114.3", "--export", str(folder / "m.plan"), "-q"]) == 0
    return folder


CASES = [
    ["campaign", "export", "out", "--out", "out/results.sqlite", "--format", "csv"],
    ["library", "leaderboard", "out", "--out", "out/results.sqlite"],
    ["benchmark", "leaderboard", "out", "--out", "out/results.sqlite"],  # the deprecated spelling too
    ["verify", "gmcm2019-1", "s.sol", "--json", "s.sol"],
    ["solve", "field.csv", "--json", "field.csv"],
    ["solve", "field.csv", "--xlsx", "field.csv"],
    ["evaluate", "gmcm2019-1", "--route-file", "m.plan", "--origin", "30.5,114.3", "--export", "m.plan"],
    ["evaluate", "field.csv", "--route", "0,1", "--json", "field.csv"],
    ["export", "r.json", "--origin", "30.5,114.3", "--out", "m.plan", "--field", "m.plan"],
    ["plot", "convergence", "run.json", "--out", "run.json"],
    ["plot", "front", "front.json", "--out", "front.json"],
    ["plot", "route", "field.csv", "--route", "0,1", "--out", "field.csv"],
]


@pytest.mark.parametrize("arguments", CASES, ids=lambda arguments: " ".join(arguments[:2]))
def test_an_output_that_is_an_input_is_refused(originals, tmp_path, capsys, monkeypatch, arguments):
    work = tmp_path / "work"
    shutil.copytree(originals, work)
    monkeypatch.chdir(work)
    before = {path: path.read_bytes() for path in work.rglob("*") if path.is_file()}
    code, stdout, stderr = run_cli(capsys, *arguments)
    lines = [line for line in stderr.strip().splitlines() if "is deprecated" not in line]  # a renamed command's note
    assert code == 2, stderr
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    assert "is also an input; give another path" in lines[0], lines[0]
    after = {path: path.read_bytes() for path in work.rglob("*") if path.is_file()}
    assert after == before  # nothing changed, nothing written

"""The benchmark library: every certificate verifies (and re-proves) on this install, fields
regenerate bit-identically from their seeds, a tampered certificate fails, and the verifier
reads published routes as their authors print them."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

import pytest

from uavplan.model import FlightModel

from commands import run_cli as run
from uavplan.formats.solutions import Solution, parse_solution_text
from uavplan.library import (CERTIFICATES, certificate_path, field_digest, library_instance, library_instances,
                             names, read_certificate)
from uavplan.library.certify import verify_certificate
from uavplan.verification import reading_lengths, verify_solution

PAPER_GAVNS = "1 -> 504 -> 70 -> 507 -> 29 -> 184 -> 195 -> 451 -> 595 -> 398 -> 613"
PAPER_GA = "1, 504, 201, 81, 238, 283, 599, 562, 449, 486, 613"


def test_the_library_is_complete():
    assert set(names()) == {item.name for item in library_instances()}
    assert {item.family for item in library_instances()} == {"official", "small", "medium", "large"}
    shipped = {path.name for path in CERTIFICATES.glob("*.json")}
    expected = {certificate_path(item.name, model).name for item in library_instances() for model in item.models}
    assert shipped == expected and len(shipped) == 44  # 40, and the official datasets with 10-degree limits
    with_unreliable = [item for item in library_instances() if item.dataset or item.recipe["unreliable_share"]]
    assert all("robust" in item.models for item in with_unreliable)
    assert any(not item.dataset and item.recipe["unreliable_share"] == 0 for item in library_instances())


@pytest.mark.parametrize("family", ["official", "small", "medium", "large"])
def test_every_certificate_reproves(family):
    for item in library_instances(family):
        for model in item.models:
            check = verify_certificate(item, model, prove=True)
            assert check.ok, (item.name, model, check.detail)
            data = read_certificate(item.name, model)
            assert data["proof"]["status"] == "optimal" and data["uavplan_version"]
            for entry in data.get("front") or [data]:
                assert entry["length_mm"] == round(entry["length_m"] * 1000)


def test_official_certificates_hold_the_known_optima():
    assert read_certificate("gmcm2019-1", "straight")["length_m"] == pytest.approx(103_516.886211, abs=1e-6)
    assert read_certificate("gmcm2019-1", "straight")["corrections"] == 9
    assert read_certificate("gmcm2019-2", "robust")["length_m"] == pytest.approx(161_650.410216, abs=1e-6)
    assert read_certificate("gmcm2019-1", "turn200")["length_m"] == pytest.approx(103_563.186283, abs=1e-6)


REGENERATE = """
import sys
from uavplan.library import field_digest, library_instances
for item in library_instances():
    if not item.dataset:
        print(item.name, field_digest(item.load()))
"""


def test_fields_regenerate_bit_identically():
    here = {item.name: field_digest(item.load()) for item in library_instances() if not item.dataset}
    again = {item.name: field_digest(item.load()) for item in library_instances() if not item.dataset}
    done = subprocess.run([sys.executable, "-c", REGENERATE], capture_output=True, text=True, check=True,
                          env={"PYTHONHASHSEED": "123", "PATH": "/usr/bin:/bin"})
    elsewhere = dict(line.split() for line in done.stdout.splitlines())
    assert here == again == elsewhere
    for name, digest in here.items():
        assert read_certificate(name, "straight")["field"]["sha256"] == digest


def test_a_tampered_certificate_fails(tmp_path):
    for path in CERTIFICATES.glob("small-box100-u24-s1.*.json"):
        shutil.copy(path, tmp_path / path.name)
    item = library_instance("small-box100-u24-s1")
    path = certificate_path(item.name, "straight", tmp_path)
    data = json.loads(path.read_text())
    data["length_m"] += 0.01
    path.write_text(json.dumps(data))
    check = verify_certificate(item, "straight", folder=tmp_path)
    assert not check.ok and "the certificate says" in check.detail
    data["length_m"] -= 0.01
    data["route"] = [data["route"][0], data["route"][-1]]
    path.write_text(json.dumps(data))
    assert "infeasible" in verify_certificate(item, "straight", folder=tmp_path).detail
    data = json.loads((CERTIFICATES / path.name).read_text())
    data["field"]["sha256"] = "0" * 64
    path.write_text(json.dumps(data))
    assert "regenerated field differs" in verify_certificate(item, "straight", folder=tmp_path).detail


def test_verify_the_papers_routes(tmp_path, capsys):
    gavns = tmp_path / "gavns.sol"
    gavns.write_text(f"# GAVNS, section 4\nNAME: gmcm2019-1\nLENGTH: 105059.9\nROUTE: {PAPER_GAVNS}\n")
    code, out, err = run(capsys, "verify", "gmcm2019-1", gavns)
    assert code == 0 and "105,059.85 m" in out and "feasible" in out and "1-based" in out
    ga = tmp_path / "ga.sol"
    ga.write_text(f"LENGTH: 105,254.1\nROUTE: {PAPER_GA}\n")
    code, out, err = run(capsys, "verify", "gmcm2019-1", ga)
    assert code == 1 and "claimed 105,254.1 m, uavplan measures 104,835.46 m (+418.64 m" in out
    assert len(out.strip().splitlines()) == 1
    bare = tmp_path / "bare.txt"
    bare.write_text("1→504→70→613\n")  # nothing claimed: only feasibility
    code, out, err = run(capsys, "verify", "gmcm2019-1", bare)
    assert code == 1 and out.startswith("infeasible (straight legs): point 613 (field id 612) (B): vertical 88.97")
    code, out, err = run(capsys, "verify", "gmcm2019-1", gavns, "--json", "-")
    assert json.loads(out)["ok"] is True and json.loads(out)["base"] == 1


def test_a_model_reading_explains_a_mismatch():
    from uavplan import load_instance, solve

    field = load_instance("gmcm2019-1")
    route = solve(field).route
    readings = reading_lengths(field, route)
    integer = verify_solution(field, Solution(tuple(route), readings["integer distances"], 0))
    assert not integer.ok and integer.explained_by == "integer distances"
    assert "integer distances" in integer.line and "rounded to whole metres" in integer.line
    turning = field.with_options(turn_radius=200.0)
    chord = verify_solution(turning, Solution(tuple(route), round(readings["chord-angle turns R 200"], 2), 2))
    assert not chord.ok and chord.explained_by == "chord-angle turns R 200"
    exact = verify_solution(turning, Solution(tuple(route), readings["turn-aware R 200"], None))
    assert exact.ok and exact.check == "passed"


def test_solution_files_refuse_nonsense():
    from uavplan.errors import InstanceError

    for text, message in [("ROUTE:\n", "no route"), ("LENGHT: 5\nROUTE: 0,1\n", "unknown key 'LENGHT'"),
                          ("LENGTH: lots\nROUTE: 0,1\n", "LENGTH is not a number"),
                          ("BASE: 2\nROUTE: 0,1\n", "BASE must be 0 or 1"),
                          ("MODEL: wobbly\nROUTE: 0,1\n", "unknown model 'wobbly'"),
                          ('{"route": [0, true]}', "non-negative integer ids")]:
        with pytest.raises(InstanceError, match=message):
            parse_solution_text(text, "mine.sol")
    solution = parse_solution_text("MODEL: turn-radius 200\nBASE: 1\nLENGTH: 12.50\nROUTE: 1 2 3\n", "s")
    assert solution.model == FlightModel(200.0) and solution.base == 1 and solution.claimed_decimals == 2
    limited = parse_solution_text("MODEL: turn200-limits10\nROUTE: 0 1\n", "s").model
    assert limited == FlightModel(200.0, max_climb=10.0, max_descent=10.0)


def test_verify_ids_and_repeats():
    from uavplan import load_instance

    field = load_instance("gmcm2019-2")
    assert verify_solution(field, Solution((0, 5, 5, 326))).check == "ids"
    assert "unknown point id" in verify_solution(field, Solution((0, 99_999, 326))).line


def test_campaign_and_leaderboard(tmp_path, capsys):
    toml = tmp_path / "small.toml"
    code, out, err = run(capsys, "library", "campaign", "small", "--algorithm", "ga", "--seeds", "2", "--out", toml)
    assert code == 0 and toml.is_file()
    folder = tmp_path / "runs"
    code, out, err = run(capsys, "campaign", "run", toml, "--out", folder, "--generations", "20", "--workers", "1",
                         "-q")
    assert code == 0, err
    from uavplan.experiments.store import Store

    with Store(folder, create=False, readonly=True) as store:
        stored = {record["instance"]: record for record in store.instances()}
    for label, record in stored.items():  # the campaign's fields are the library's, bit for bit
        name = label.rpartition(".")[0]
        assert record["optimum_m"] == pytest.approx(read_certificate(name, "straight")["length_m"], abs=1e-6)
    code, out, err = run(capsys, "library", "leaderboard", folder, "--out", tmp_path / "board.html")
    assert code == 0 and "<table>" in (tmp_path / "board.html").read_text()
    code, out, err = run(capsys, "library", "leaderboard", folder)
    board = (folder / "leaderboard.md").read_text()
    assert "| ga | small-box100-u24-s1.straight | 55,614.813 | 2 | 100% |" in board
    assert "| ga | all (4 instances) |" in board


def test_benchmark_commands(capsys):
    code, out, err = run(capsys, "library", "list", "--family", "official")
    assert code == 0 and "gmcm2019-1" in out and "103,516.886" in out
    code, out, err = run(capsys, "library", "show", "gmcm2019-2", "--model", "reliability", "--json")
    assert code == 0 and len(json.loads(out)["certificates"]["reliability"]["front"]) == 18
    code, out, err = run(capsys, "library", "show", "gmcm2019-2")  # readable: a line a certificate
    assert code == 0 and "straight: 109,342.281 m, 12 corrections, optimal" in out
    assert "reliability: a front of 18 points" in out and len(out.splitlines()) < 30
    code, out, err = run(capsys, "library", "solve", "small-box100-u24-s1", "--model", "turn200")
    assert code == 0 and "gap 0.0000 %" in out
    code, out, err = run(capsys, "library", "verify", "gmcm2019-1")
    assert code == 0 and "6 certificates re-checked, 0 failed" in err
    code, out, err = run(capsys, "library", "show", "nonesuch")
    assert code == 2 and "no library instance 'nonesuch'" in err
    code, out, err = run(capsys, "library", "show", "small-box200-u0-s2", "--model", "robust")
    assert code == 2 and "has no robust certificate" in err


HOSTILE = [
    (["verify", "gmcm2019-1", "missing.sol"], "cannot read solution file"),
    (["verify", "gmcm2019-1", "empty.sol"], "no route"),
    (["verify", "gmcm2019-1", "model.sol", "--turn-radius", "100"], "differs from --turn-radius"),
    (["verify", "nonesuch.csv", "ok.sol"], "nonesuch.csv"),
    (["library", "show", "small-box100"], "did you mean"),
    (["library", "campaign", "small", "--out", "folder"], "folder"),
    (["library", "campaign", "small", "--seeds", "0", "--out", "c.toml"], "--seeds must lie in"),
    (["library", "campaign", "small", "--algorithm", "nonesuch", "--out", "c.toml"], "unknown algorithm 'nonesuch'"),
    (["library", "certify", "gmcm2019-1", "--out", "ok.sol"], "--out: ok.sol is not a folder"),
    (["library", "certify", "gmcm2019-1", "--out", "missing/deeper"], "does not exist, and cannot be made"),
    (["library", "leaderboard", "folder"], "folder"),
    # the unknown name is what is wrong, not the folder; a missing folder is named as such
    (["library", "certify", "nope-instance", "--out", "certs"], "no library instance 'nope-instance'"),
    (["library", "leaderboard", "nothere"], "nothere: no such campaign folder"),
]


@pytest.mark.parametrize("arguments, message", HOSTILE)
def test_bad_input_is_one_line_and_writes_nothing(tmp_path, capsys, monkeypatch, arguments, message):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "empty.sol").write_text("# nothing\n")
    (tmp_path / "ok.sol").write_text("ROUTE: 0, 612\n")
    (tmp_path / "model.sol").write_text("MODEL: turn200\nROUTE: 0, 612\n")
    (tmp_path / "folder").mkdir()
    before = sorted(str(path) for path in tmp_path.rglob("*"))
    code, out, err = run(capsys, *arguments)
    lines = [line for line in err.splitlines() if line.strip()]
    assert code == 2 and len(lines) == 1 and lines[0].startswith("uavplan: error:") and message in lines[0], err
    assert sorted(str(path) for path in tmp_path.rglob("*")) == before


def test_library_names_work_wherever_a_field_does(tmp_path, capsys, monkeypatch):
    import json

    from uavplan.library import read_certificate

    name = "small-box100-u24-s1"
    certified = read_certificate(name, "straight")["length_m"]
    code, out, err = run(capsys, "solve", name, "--json", "-")
    assert code == 0 and json.loads(out)["length_m"] == pytest.approx(certified, abs=1e-3), err
    route = ",".join(map(str, json.loads(out)["route"]))
    code, out, _ = run(capsys, "evaluate", name, "--route", route, "--json", "-")
    assert code == 0 and json.loads(out)["feasible"]
    code, _, err = run(capsys, "compare", name, "--seeds", "2", "--generations", "3", "--workers", "1",
                       "--out", tmp_path / "compare", "-q")
    assert code == 0 and (tmp_path / "compare" / "summary.json").exists(), err
    code, _, err = run(capsys, "campaign", "run", "--instance", name, "--algorithm", "ga", "--seeds", "1",
                       "--generations", "2", "--workers", "1", "--out", tmp_path / "campaign", "-q")
    assert code == 0, err
    campaign = tmp_path / "c.toml"
    campaign.write_text(f'name = "lib"\nseeds = 1\n[[instances]]\nfile = "{name}"\n[[algorithms]]\nname = "ga"\n'
                        f'generations = 2\n')
    code, _, err = run(capsys, "campaign", "run", campaign, "--workers", "1", "--out", tmp_path / "c2", "-q")
    assert code == 0, err
    monkeypatch.chdir(tmp_path)
    (tmp_path / name).write_text("id,x,y,z,kind\n0,0,0,0,A\n1,9000,0,0,B\n")  # a file of that name wins
    code, _, err = run(capsys, "solve", name)
    assert code == 2 and "unknown file type" in err


@pytest.mark.parametrize("model, radius", [("straight", "0"), ("turn200", "200")])
def test_an_exported_library_field_reloads_to_its_certificate(tmp_path, capsys, model, radius):
    import json

    from uavplan.library import read_certificate

    name = "small-corridor200-u24-s1"
    out = tmp_path / "field.csv"
    code, _, err = run(capsys, "library", "export", name, "--model", model, "--out", out)
    assert code == 0 and "certified" in err
    certified = read_certificate(name, model)
    code, text, _ = run(capsys, "solve", out, "--turn-radius", radius, "--json", "-")
    solved = json.loads(text)
    assert code == 0 and solved["length_m"] == pytest.approx(certified["length_m"], abs=1e-3)
    assert solved["limits_origin"] == "file" and solved["route"] == certified["route"]
    code, text, _ = run(capsys, "library", "export", name, "--model", model, "--format", "json", "--out", "-")
    data = json.loads(text)
    assert code == 0 and data["certificate"]["length_m"] == certified["length_m"]
    assert len(data["points"]) == 200 and data["points"][0]["kind"] == "A"
    code, _, err = run(capsys, "library", "export", "small-box200-u0-s2", "--model", "robust", "--out", out)
    assert code == 2 and "has no robust certificate" in err


def test_the_old_benchmark_spelling_keeps_working_with_a_note(capsys):
    code, out, err = run(capsys, "benchmark", "list", "--family", "official")
    assert code == 0 and "gmcm2019-1" in out
    assert "uavplan benchmark is deprecated and will be removed in uavplan 0.3; use uavplan library" in err
    code, out, err = run(capsys, "library", "list", "--family", "official")
    assert code == 0 and "deprecated" not in err
    code, out, _ = run(capsys, "--help")
    assert "library" in out


def test_certify_makes_a_new_folder_once_its_certificates_are_made(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, "library", "certify", "gmcm2019-1", "--model", "straight", "--out", "certs")
    assert code == 0, err
    assert [path.name for path in (tmp_path / "certs").iterdir()] and all(
        path.suffix == ".json" for path in (tmp_path / "certs").iterdir())

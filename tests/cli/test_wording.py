"""Wording that misstated what the tool holds: titles, seeds, names, booleans, singular counts,
and workbooks that left out the model their length is measured in."""

from __future__ import annotations

import json

import openpyxl

from commands import run_cli


def test_compare_titles_name_the_algorithms_and_the_papers_tables(capsys, tmp_path):
    out = tmp_path / "c"
    code, _, err = run_cli(capsys, "compare", "gmcm2019-1", "--algorithm", "ga,gavns,gavns+", "--seeds", "2",
                           "--generations", "2", "--workers", "1", "--out", out, "-q")
    assert code == 0, err
    summary = (out / "summary.md").read_text()
    assert summary.startswith("# ga vs gavns vs gavns+ on ") and "GA vs GAVNS" not in summary
    assert "Table 4" not in summary and summary.count("in the shape of the paper's Tables 2 and 3") == 3
    settings = json.loads((out / "summary.json").read_text())["settings"]
    assert settings["gavns+"]["vns_individuals"] == 10 and settings["ga"]["generations"] == 2


def test_the_campaign_report_names_seed_index_and_seed(capsys, tmp_path):
    out = tmp_path / "runs"
    assert run_cli(capsys, "campaign", "run", "--instance", "gmcm2019-1", "--algorithm", "ga", "--seeds", "2",
                   "--generations", "2", "--population", "6", "--pool-size", "6", "--workers", "1", "--out", out,
                   "-q")[0] == 0
    assert run_cli(capsys, "campaign", "report", out, "-q")[0] == 0
    report = (out / "report.md").read_text()
    import re

    assert re.search(r"### best route \(ga, seed index \d, seed \d{4,}\)", report)


def test_campaign_init_names_the_campaign_after_its_file(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert run_cli(capsys, "campaign", "init", "--out", "my-campaign.toml", "-q")[0] == 0
    assert 'name = "my-campaign"' in (tmp_path / "my-campaign.toml").read_text()
    code, _, err = run_cli(capsys, "campaign", "run", "my-campaign.toml", "--seeds", "1", "--generations", "1",
                           "--workers", "1", "--out", "runs")
    assert code in (0, 1) and "campaign my-campaign:" in err and "campaign campaign" not in err


def test_kml_booleans_are_xml_booleans(capsys, tmp_path):
    kml = tmp_path / "r.kml"
    assert run_cli(capsys, "solve", "gmcm2019-1", "--origin", "30.5,114.3", "--export", kml, "-q")[0] == 0
    text = kml.read_text()
    assert '<Data name="unreliable"><value>true</value>' in text and ">False<" not in text and ">True<" not in text


def test_a_workbook_records_the_model_and_the_probability(capsys, tmp_path):
    path = tmp_path / "r.xlsx"
    assert run_cli(capsys, "solve", "gmcm2019-1", "--objective", "robust", "--turn-radius", "200", "--xlsx", path,
                   "-q")[0] == 0
    rows = {row[0]: row[1] for row in openpyxl.load_workbook(path).worksheets[0].iter_rows(values_only=True) if row}
    assert rows["turn radius (m)"] == 200 and rows["success probability"] == 1
    assert rows["flight model"] == "turn radius 200 m"


def test_a_one_point_front_reads_in_the_singular(capsys):
    code, out, _ = run_cli(capsys, "library", "list")
    assert code == 0 and " 1 points" not in out

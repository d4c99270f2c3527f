"""Campaign files: parsing, seeds, validation."""

from __future__ import annotations

import re

import numpy as np
import pytest

from uavplan.errors import ConfigError
from uavplan.experiments.campaign import campaign_from_flags, load_campaign


def test_campaign_file_parses(small_campaign):
    spec = load_campaign(small_campaign)
    assert spec.name == "small" and spec.seeds == 4 and spec.total_runs == 8
    assert [a.label for a in spec.algorithms] == ["ga", "gavns"]
    assert spec.instances[0].load().preset == "gmcm2019-2"  # recognised by its content
    assert spec.algorithms[1].config().generations == 20
    instance = spec.instances[0].load()
    assert instance.n == 327 and instance.name == "gmcm2019-f-dataset2"


def test_seeds_come_from_the_seed_sequence(small_campaign):
    spec = load_campaign(small_campaign)
    expected = [int(c.generate_state(1, dtype=np.uint32)[0]) for c in np.random.SeedSequence(11).spawn(4)]
    assert spec.seed_values() == expected
    assert len(set(expected)) == 4


def test_settings_hash_changes_with_settings(small_campaign, tmp_path, data_dir):
    from campaigns import campaign_text

    one = load_campaign(small_campaign).algorithms[1]
    path = tmp_path / "other.toml"
    path.write_text(campaign_text(data_dir, generations=21))
    two = load_campaign(path).algorithms[1]
    assert one.settings_hash != two.settings_hash and one.label == two.label


@pytest.mark.parametrize("text, message", [
    ("seeds = 0\n[[instances]]\nfile='x'\n[[algorithms]]\nname='ga'", "seeds must be at least 1, got 0"),
    ("seeds = 1000000000\n[[instances]]\nfile='x'\n[[algorithms]]\nname='ga'", "seeds must be at most 100,000"),
    ("exact_reference = 'no'\n[[instances]]\nfile='x'\n[[algorithms]]\nname='ga'", "exact_reference must be true or false"),
    ("[[algorithms]]\nname='ga'", "needs at least one [[instances]]"),
    ("[[instances]]\nfile='missing.csv'\n[[algorithms]]\nname='ga'", "not found"),
    ("[[instances]]\ngenerate={points=100}\n[[algorithms]]\nname='tabu'", "unknown algorithm 'tabu'"),
    ("[[instances]]\ngenerate={points=100}\n[[algorithms]]\nname='ga'\ngenerations=-1", "generations must be >= 0"),
    ("[[instances]]\ngenerate={points=100, colour=1}\n[[algorithms]]\nname='ga'", "generate: unknown key 'colour'"),
    ("[[instances]]\nfile='a'\ngenerate={points=3}\n[[algorithms]]\nname='ga'", "exactly one of file"),
    ("[[instances]]\ngenerate={points=100}\npreset='nope'\n[[algorithms]]\nname='ga'", "unknown preset 'nope'"),
    ("colour = 1\n[[instances]]\ngenerate={points=100}\n[[algorithms]]\nname='ga'", "unknown key 'colour'"),
    ("[[instances]]\ngenerate={points=100}\n[[algorithms]]\nname='ga'\n[[algorithms]]\nname='ga'", "appears twice"),
    ("this is not toml", "not valid TOML"),
])
def test_bad_campaign_files(tmp_path, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=re.escape(message)):
        load_campaign(path)


def test_campaign_from_flags(data_dir):
    spec = campaign_from_flags("flags", [f"{data_dir / 'gmcm2019-f-dataset1.csv'}:gmcm2019-1"], ["ga", "gavns"], 3,
                               5, 200.0, {"generations": 10})
    assert spec.total_runs == 6 and spec.instances[0].turn_radius == 200.0
    assert spec.instances[0].label.endswith("@R200")


def test_campaign_export_traces_gives_every_generation_of_every_run(capsys, tmp_path):
    import csv

    from commands import run_cli

    out = tmp_path / "c"
    code, _, err = run_cli(capsys, "campaign", "run", "--instance", "gmcm2019-2", "--algorithm", "ga,gavns",
                           "--seeds", "2", "--generations", "4", "--out", out, "--workers", "1", "-q")
    assert code == 0, err
    code, _, err = run_cli(capsys, "campaign", "export", out, "--traces")
    assert code == 0 and "traces.csv" in err
    rows = list(csv.DictReader((out / "traces.csv").open()))
    assert len(rows) == 2 * 2 * 5  # algorithms x seeds x (generations + the initial population)
    first = [row for row in rows if row["algorithm"] == "ga" and row["seed_index"] == "0"]
    assert [int(row["generation"]) for row in first] == list(range(5))
    best = [float(row["best_length_m"]) for row in first]
    assert best == sorted(best, reverse=True)  # best so far never worsens
    evaluations = [int(row["evaluations"]) for row in first]
    assert evaluations == sorted(evaluations) and evaluations[0] > 0


def test_campaign_export_ioh_is_read_back_by_iohinspector_with_every_run(capsys, tmp_path):
    import warnings

    from commands import run_cli

    iohinspector = pytest.importorskip("iohinspector")
    out = tmp_path / "c"
    code, _, err = run_cli(capsys, "campaign", "run", "--instance", "gmcm2019-2", "--algorithm", "ga,gavns",
                           "--seeds", "3", "--generations", "4", "--out", out, "--workers", "1", "-q")
    assert code == 0, err
    code, _, err = run_cli(capsys, "campaign", "export", out, "--format", "ioh", "--out", tmp_path / "ioh")
    assert code == 0 and "6 runs in IOHprofiler's format" in err
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # iohinspector warns, and skips, a file it cannot read
        manager = iohinspector.DataManager()
        manager.add_folder(str(tmp_path / "ioh"))
    overview = manager.overview
    assert overview.height == 6 and sorted(set(overview["algorithm_name"])) == ["ga", "gavns"]
    assert set(overview["function_name"]) == {"gmcm2019-2"} and set(overview["dimension"]) == {327}
    data = manager.load(monotonic=False, include_meta_data=True)
    assert data["data_id"].n_unique() == 6
    # each run: evaluation 1 (no route yet), then one line per generation with the best so far
    first = data.filter(data["data_id"] == data["data_id"].min()).sort("evaluations")
    assert first["evaluations"][0] == 1 and first["raw_y"][0] == float("inf")
    assert list(first["raw_y"][1:]) == sorted(first["raw_y"][1:], reverse=True)
    refused = run_cli(capsys, "campaign", "export", out, "--format", "ioh", "--out", tmp_path / "ioh")
    assert refused[0] == 2 and "give a new one" in refused[2]

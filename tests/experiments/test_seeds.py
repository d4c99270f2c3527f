"""One seed scheme (uavplan.seeds): compare, campaigns, the GA benchmarks and the Python API
spawn the same seeds from the same default root, so the same runs come from each."""

from __future__ import annotations

import json

from commands import run_cli

from uavplan import load_instance
from uavplan.experiments.campaign import load_campaign, packaged_campaigns, seed_values
from uavplan.experiments.compare import compare
from uavplan.seeds import ROOT_SEED


def test_compare_and_the_paper_campaign_spawn_the_same_seeds_by_default(capsys, tmp_path):
    paper = load_campaign(packaged_campaigns()["paper-dataset1"])
    assert paper.root_seed == ROOT_SEED == 2019 and paper.seed_values() == seed_values(ROOT_SEED, 30)
    code, _, err = run_cli(capsys, "compare", "gmcm2019-1", "--algorithm", "ga", "--seeds", "3", "--generations", "2",
                           "--out", tmp_path / "c", "--workers", "1", "-q")
    assert code == 0, err
    runs = json.loads((tmp_path / "c" / "summary.json").read_text())["runs"]["ga"]
    assert [run["seed"] for run in runs] == seed_values(ROOT_SEED, 3) == paper.seed_values()[:3]
    # the API given a count spawns the same seeds, and gives the same runs
    comparison = compare(load_instance("gmcm2019-1"), 3, ("ga",), {"generations": 2}, workers=1)
    assert comparison.seeds == seed_values(ROOT_SEED, 3)
    assert [r.length for r in comparison.runs["ga"]] == [run["length_m"] for run in runs]
    assert compare(load_instance("gmcm2019-1"), 2, ("ga",), {"generations": 2}, workers=1,
                   root_seed=7).seeds == seed_values(7, 2)


def test_the_ga_benchmark_uses_the_scheme(monkeypatch):
    import pytest

    import uavplan.bench.ga as bench
    import uavplan.experiments.compare as module

    class Seen(Exception):
        pass

    def seen(instance, seeds, *arguments, **keywords):
        raise Seen(list(seeds))

    monkeypatch.setattr(module, "compare", seen)
    with pytest.raises(Seen) as caught:
        bench.run(seeds=4)
    assert caught.value.args[0] == seed_values(ROOT_SEED, 4)

"""Small campaign files for the experiment tests."""

from __future__ import annotations


def campaign_text(data_dir, seeds=4, generations=20, extra_instance="", extra_algorithm="", name="small") -> str:
    return f"""
name = "{name}"
seeds = {seeds}
root_seed = 11

[[instances]]
file = "{data_dir / 'gmcm2019-f-dataset2.csv'}"
{extra_instance}

[[algorithms]]
name = "ga"
generations = {generations}
population = 20
pool_size = 20

[[algorithms]]
name = "gavns"
generations = {generations}
population = 20
pool_size = 20
{extra_algorithm}
"""



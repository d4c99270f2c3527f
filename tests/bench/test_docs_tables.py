"""Every timing in the README and docs is traceable: it stands in a table made from a stored
benchmark run (docs/bench/SUITE.run.json, with the machine and load it ran on), the table in the
text is exactly what that run gives, and no timing stands outside such a table."""

from __future__ import annotations

import re

import pytest

from paths import REPOSITORY
from uavplan.bench.docs import TABLES, regions, render, stored_run

STORE = REPOSITORY / "docs" / "bench"
TEXTS = [REPOSITORY / "README.md", *sorted((REPOSITORY / "docs").glob("*.md"))]
#: A number followed by a unit of time: what a timing claim looks like.
TIMING = re.compile(r"\b\d[\d,.]*\s?(?:s|ms|seconds?|minutes?)\b(?!-)|under a second|in a second")


def test_every_docs_table_is_what_its_stored_run_gives():
    found = [(path, name, body) for path in TEXTS for name, body in regions(path.read_text(encoding="utf-8"))]
    assert {name for _, name, _ in found} == set(TABLES)  # every table is in the docs, and only those
    for path, name, body in found:
        record = stored_run(STORE, TABLES[name].suite)
        assert body.strip() == render(name, record).strip(), f"{path.name}: table {name} differs from its run"
        machine = record["machine"]
        assert machine["cores"] and machine["cpu"] and len(machine["load_average"]) == 3


def test_no_timing_stands_outside_a_table():
    outside = []
    for path in TEXTS:
        if path.name == "json.md":  # documents keys named seconds, no claims
            continue
        text = re.sub(r"<!-- bench:([a-z0-9-]+) -->.*?<!-- /bench:\1 -->", "", path.read_text(encoding="utf-8"),
                      flags=re.DOTALL)
        for number, line in enumerate(text.splitlines(), 1):
            if TIMING.search(line) and "--time-limit" not in line and "time_limit" not in line:
                outside.append(f"{path.name}: {line.strip()[:100]}")
    assert outside == []


@pytest.mark.parametrize("line, timing", [
    ("proven in 0.01 s and 3.2 s.", True), ("about 18 s, under 1 GB", True), ("later runs start in under a second", True),
    ("104,019.50 m on average", False), ("`seconds` | solve time", False), ("R = 200 m", False)])
def test_the_timing_pattern_can_fail(line, timing):
    assert bool(TIMING.search(line)) == timing

"""Shared fixtures: where the competition datasets live, and their instances.

The datasets are read from ``../shared/data`` beside the repository (or ``$UAVPLAN_DATA``).
Without them the tests that need them skip, except under ``CI=true`` where that is a failure.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from paths import data_directory


def _require_data() -> Path:
    directory = data_directory()
    if directory is None:
        reason = "competition datasets not found in ../shared/data (set UAVPLAN_DATA to their folder)"
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail(reason + "; under CI=true missing data is a failure")
        pytest.skip(reason)
    return directory


@pytest.fixture(scope="session")
def data_dir() -> Path:
    return _require_data()


@pytest.fixture(scope="session")
def dataset1(data_dir):
    from uavplan.instance import load_instance

    return load_instance(data_dir / "gmcm2019-f-dataset1.csv")


@pytest.fixture(scope="session")
def dataset2(data_dir):
    from uavplan.instance import load_instance

    return load_instance(data_dir / "gmcm2019-f-dataset2.csv")

"""Shared fixtures: the packaged competition datasets and their instances.

The official datasets ship inside the package (``uavplan/data``), so every test runs on a
clean checkout with nothing beside it.
"""

from __future__ import annotations

import atexit
import os
import shutil
import tempfile
from pathlib import Path

import pytest
from paths import data_directory

# Hypothesis keeps its example database and caches in ./.hypothesis: keep them in a temporary
# folder, so that the suite writes nothing into the checkout.
if "HYPOTHESIS_STORAGE_DIRECTORY" not in os.environ:
    _HYPOTHESIS_FOLDER = tempfile.mkdtemp(prefix="uavplan-hypothesis-")
    os.environ["HYPOTHESIS_STORAGE_DIRECTORY"] = _HYPOTHESIS_FOLDER
    atexit.register(shutil.rmtree, _HYPOTHESIS_FOLDER, ignore_errors=True)  # the process that made it removes it


@pytest.fixture(scope="session")
def data_dir() -> Path:
    return data_directory()


@pytest.fixture(scope="session")
def dataset1():
    from uavplan.formats import load_instance

    return load_instance("gmcm2019-1")


@pytest.fixture(scope="session")
def dataset2():
    from uavplan.formats import load_instance

    return load_instance("gmcm2019-2")


@pytest.fixture
def here(tmp_path, monkeypatch):
    """A temporary working folder with a small field (limits recorded in it) and dataset 1 (the
    hostile-input tests' folder: they change nothing outside it)."""
    from hostile import FIELD

    from uavplan.datasets import dataset_path
    from uavplan.formats.fields import limits_comment
    from uavplan.instance import preset

    monkeypatch.chdir(tmp_path)
    (tmp_path / "field.csv").write_text(f"{limits_comment(preset('gmcm2019-1'))}\n{FIELD}", encoding="utf-8")

    (tmp_path / "d1.csv").write_bytes(dataset_path("gmcm2019-1").read_bytes())
    return tmp_path

"""Shared fixtures: the packaged competition datasets and their instances.

The official datasets ship inside the package (``uavplan/data``), so every test runs on a
clean checkout with nothing beside it.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pytest

from paths import data_directory

# Hypothesis keeps its example database and caches in ./.hypothesis: keep them in a temporary
# folder, so that the suite writes nothing into the checkout.
os.environ.setdefault("HYPOTHESIS_STORAGE_DIRECTORY", tempfile.mkdtemp(prefix="uavplan-hypothesis-"))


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

"""Where the repository and the packaged competition data are (shared by conftest and tests)."""

from __future__ import annotations

from pathlib import Path

from uavplan.datasets import dataset_path

REPOSITORY = Path(__file__).resolve().parent.parent


def data_directory() -> Path:
    """The folder of the packaged official datasets (inside the installed package)."""
    return dataset_path("gmcm2019-1").parent

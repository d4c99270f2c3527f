"""Where the repository and the competition data are (shared by conftest and tests)."""

from __future__ import annotations

import os
from pathlib import Path

REPOSITORY = Path(__file__).resolve().parent.parent


def data_directory() -> Path | None:
    override = os.environ.get("UAVPLAN_DATA")
    candidates = [Path(override)] if override else []
    candidates.append(REPOSITORY.parent / "shared" / "data")
    for candidate in candidates:
        if (candidate / "gmcm2019-f-dataset1.csv").is_file():
            return candidate
    return None

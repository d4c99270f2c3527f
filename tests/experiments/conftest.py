"""Fixtures of the experiment tests."""

from __future__ import annotations

import pytest

from campaigns import campaign_text


@pytest.fixture
def small_campaign(tmp_path, data_dir):
    path = tmp_path / "small.toml"
    path.write_text(campaign_text(data_dir))
    return path

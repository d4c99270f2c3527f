"""Settings (uavplan.config): every rule a setting declares is enforced, and null is not a
number; unknown names answer in words."""

from __future__ import annotations

import math
from dataclasses import fields

import pytest

from uavplan.config import AdaptiveConfig, ExactConfig, GAConfig, GAVNSConfig, PluginConfig
from uavplan.errors import ConfigError

CONFIGS = (ExactConfig, AdaptiveConfig, GAConfig, GAVNSConfig, PluginConfig)


def _numeric(config):
    return [item for item in fields(config) if item.metadata and item.metadata.get("choices") is None
            and not item.metadata.get("names")]


@pytest.mark.parametrize("config", CONFIGS, ids=lambda config: config.__name__)
def test_every_numeric_setting_refuses_null_nan_inf_and_values_past_its_bounds(config):
    for item in _numeric(config):
        bad = [None, math.nan, math.inf, -math.inf, "5", True]
        if item.metadata.get("high") is not None:
            bad.append(item.metadata["high"] * 2 + 1)
        if item.metadata.get("low") is not None:
            bad.append(item.metadata["low"] - 1)
        for value in bad:
            with pytest.raises(ConfigError, match=rf"{config.__name__}\.{item.name} must be"):
                config.from_dict({item.name: value})
        assert getattr(config.from_dict({item.name: item.default}), item.name) == item.default


def test_null_says_null():
    with pytest.raises(ConfigError, match="GAConfig.generations must be a number, got null"):
        GAConfig(generations=None)


def test_a_setting_with_no_default_may_stay_unset():
    assert GAVNSConfig(neighbourhoods=None).neighbourhoods is None
    assert GAVNSConfig(neighbourhoods=["N1", "N4"]).neighbourhoods == ("N1", "N4")


def test_an_unknown_setting_is_named_with_a_suggestion():
    with pytest.raises(ConfigError, match=r"GAVNSConfig has no setting 'generatons' \(did you mean generations\?\)"):
        GAVNSConfig.from_dict({"generatons": 5})


def test_every_setting_of_the_ga_and_gavns_says_what_it_means():
    for config in (GAConfig, GAVNSConfig):
        assert all(item.metadata.get("help") for item in fields(config)), [
            item.name for item in fields(config) if not item.metadata.get("help")]


def test_a_list_of_names_may_be_given_as_text():
    assert GAVNSConfig.from_dict({"neighbourhoods": "N1, N4"}).neighbourhoods == ("N1", "N4")
    with pytest.raises(ConfigError, match="must be a list of names"):
        GAVNSConfig.from_dict({"neighbourhoods": ""})


def test_a_misspelt_keyword_is_named_in_words_not_a_type_error():
    import pickle
    from dataclasses import replace

    with pytest.raises(ConfigError, match=r"GAVNSConfig has no setting 'generatons' \(did you mean generations\?\)"):
        GAVNSConfig(generatons=5)
    config = GAVNSConfig(generations=5)
    assert pickle.loads(pickle.dumps(config)) == config and replace(config, population=10).population == 10

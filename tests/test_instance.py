"""The model: limits, presets and the immutable Instance."""

from __future__ import annotations

import numpy as np
import pytest

from uavplan.errors import InstanceError
from uavplan.instance import KIND_B, KIND_H, KIND_V, PRESETS, Instance, Limits, preset, preset_name


def test_official_counts(dataset1):
    assert int(np.count_nonzero(dataset1.kinds == KIND_V)) == 305
    assert int(np.count_nonzero(dataset1.kinds == KIND_H)) == 306
    assert int(dataset1.unreliable.sum()) == 148


def test_presets():
    assert preset("gmcm2019-2") == Limits(20, 10, 15, 20, 20, 0.001)
    assert preset_name(Limits(20, 10, 15, 20, 20, 0.001)) == "gmcm2019-2"
    assert preset_name(Limits(1, 1, 1, 1, 1, 0.001)) == "custom"


def test_leg_radius():
    limits = PRESETS["gmcm2019-1"]
    assert limits.leg_radius(KIND_V) == pytest.approx(15_000)
    assert limits.leg_radius(KIND_H) == pytest.approx(20_000)
    assert limits.leg_radius(KIND_B) == pytest.approx(30_000)


def test_instance_is_immutable(dataset1):
    with pytest.raises(ValueError):
        dataset1.coordinates[0, 0] = 1.0
    with pytest.raises(Exception):
        dataset1.turn_radius = 5.0


def test_negative_limits_and_unknown_preset():
    with pytest.raises(InstanceError, match="alpha2 must not be negative"):
        Limits(25, -1, 20, 25, 30, 0.001)
    with pytest.raises(InstanceError, match="delta must be positive"):
        Limits(25, 15, 20, 25, 30, 0)
    with pytest.raises(InstanceError, match="unknown preset 'nope'"):
        preset("nope")


def _tiny(**changes):
    arguments = dict(coordinates=[[0, 0, 0], [9000, 0, 0], [20000, 0, 0]], kinds=[0, 1, 3], unreliable=[0, 0, 0],
                     ids=[0, 1, 2], limits=PRESETS["gmcm2019-1"], name="tiny")
    arguments.update(changes)
    return Instance(**arguments)


@pytest.mark.parametrize("changes, message", [
    ({"kinds": [0, 257, 3]}, "unknown kind code 257"),
    ({"kinds": [0, 1.5, 3]}, "integer codes"),
    ({"kinds": [0, 1, 1]}, "missing B point"),
    ({"ids": [0, 1, 1]}, "duplicate id 1"),
    ({"coordinates": [[0, 0, 0], [1, 2, float("nan")], [3, 0, 0]]}, "coordinate is not finite"),
    ({"limits": "gmcm2019-1"}, "limits must be a Limits"),
    ({"turn_radius": -1}, "turn radius must be a non-negative"),
    ({"p_success": 1.5}, "success probability must lie in"),
    ({"initial_heading": (0, 0, 0)}, "initial heading must be a non-zero"),
])
def test_invalid_instances_are_refused(changes, message):
    with pytest.raises(InstanceError, match=message):
        _tiny(**changes)


def test_short_repr(dataset1):
    text = repr(dataset1)
    assert len(text) < 200 and "613 points" in text and "gmcm2019-1" in text


@pytest.mark.parametrize("changes, message", [
    ({"coordinates": ["a", "b", "c"]}, "coordinates must be numbers"),
    ({"coordinates": [["x", "1", "2"], ["0", "0", "0"]]}, "coordinates must be numbers"),
    ({"ids": ["a", "b"]}, "ids must be integers"),
    ({"ids": [0.5, 1]}, "ids must be integers"),
])
def test_arrays_that_are_not_numbers_are_instance_errors(changes, message):
    from uavplan.errors import InstanceError
    from uavplan.instance import Instance, preset

    values = {"coordinates": [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]], "kinds": [0, 3], "unreliable": [False, False],
              "ids": [0, 1], "limits": preset("gmcm2019-1"), **changes}
    with pytest.raises(InstanceError, match=message):
        Instance(**values)

"""The field generator and the embedded default."""

from __future__ import annotations

import numpy as np
import pytest

from uavplan.errors import ConfigError
from uavplan.experiments.generate import COMPETITION_DENSITY, corridor_box, default_instance, generate_field
from uavplan.instance import KIND_A, KIND_B, KIND_V
from uavplan.solvers.exact import solve_exact


def test_default_instance_is_competition_like_and_feasible():
    instance = default_instance()
    assert instance.n == 613
    a, b = instance.coordinates[instance.a_index], instance.coordinates[instance.b_index]
    assert np.linalg.norm(b - a) == pytest.approx(100_000)
    middle = instance.coordinates[(instance.kinds != KIND_A) & (instance.kinds != KIND_B)]
    assert middle.min(axis=0).min() >= 0 and np.all(middle.max(axis=0) <= [100_000, 100_000, 10_000])
    share_v = np.mean(instance.kinds[1:-1] == KIND_V)
    assert 0.4 < share_v < 0.6
    assert 0.15 < instance.unreliable.mean() < 0.35
    assert solve_exact(instance).feasible


def test_generator_is_reproducible_and_seed_dependent():
    one = generate_field(300, 5).instance
    two = generate_field(300, 5).instance
    three = generate_field(300, 6).instance
    np.testing.assert_array_equal(one.coordinates, two.coordinates)
    np.testing.assert_array_equal(one.kinds, two.kinds)
    assert not np.array_equal(one.coordinates, three.coordinates)


def test_generator_redraws_until_feasible():
    # 100 points in the competition box are mostly infeasible: seed 1 needs 11 draws.
    field = generate_field(100, 1)
    assert field.attempts > 1
    assert solve_exact(field.instance).feasible
    unchecked = generate_field(100, 1, ensure_feasible=False)
    assert unchecked.attempts == 1 and not solve_exact(unchecked.instance).feasible


def test_corridor_layout_density():
    field = generate_field(3000, 2, layout="corridor")
    length, width, height = corridor_box(3000)
    assert field.instance.coordinates[:, 0].max() == pytest.approx(length)
    assert (3000 - 2) / (length * width * height) == pytest.approx(COMPETITION_DENSITY)
    assert solve_exact(field.instance).feasible


def test_generator_rejects_bad_settings():
    with pytest.raises(ConfigError):
        generate_field(2, 1)
    with pytest.raises(ConfigError):
        generate_field(100, 1, unreliable_share=1.5)
    with pytest.raises(ConfigError, match="no feasible field"):
        generate_field(5, 1, max_attempts=3)

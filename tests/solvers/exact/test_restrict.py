"""Scale: the spatial index, the ellipsoid restriction and the generator, against the plain
matrix solver as oracle."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uavplan.cli import main
from uavplan.config import ExactConfig
from uavplan.experiments.generate import generate_field
from uavplan.formats import load_instance
from uavplan.route import evaluate_route
from uavplan.solvers.exact import restricted_instance, solve_exact


@pytest.mark.parametrize("layout, points, seed", [("box", 2500, 1), ("box", 2500, 2), ("corridor", 3000, 3)])
def test_spatial_index_matches_the_matrix_on_random_fields(layout, points, seed):
    instance = generate_field(points, seed, layout=layout).instance
    for radius in (0.0, 200.0):
        field = instance.with_options(turn_radius=radius)
        matrix = solve_exact(field, ExactConfig(legs="matrix", restrict="never"))
        kdtree = solve_exact(field.with_options(), ExactConfig(legs="kdtree", restrict="never"))
        assert matrix.route == kdtree.route and matrix.length == kdtree.length and matrix.optimal and kdtree.optimal


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 10_000), points=st.sampled_from([1500, 3000]), radius=st.sampled_from([0.0, 200.0]),
       objective=st.sampled_from(["length", "robust"]))
def test_ellipsoid_restriction_is_exact(seed, points, radius, objective):
    field = generate_field(points, seed).instance.with_options(turn_radius=radius)
    full = solve_exact(field, ExactConfig(objective=objective, restrict="never"))
    restricted = solve_exact(field.with_options(), ExactConfig(objective=objective, restrict="always"))
    assert full.feasible == restricted.feasible
    if full.feasible:
        assert restricted.length == pytest.approx(full.length, rel=1e-12)
        assert restricted.optimal and full.optimal
        assert evaluate_route(field, restricted.route).length == pytest.approx(restricted.length, rel=1e-12)


def test_restricted_instance_keeps_every_short_route(dataset1):
    optimum = solve_exact(dataset1)
    sub = restricted_instance(dataset1, optimum.length)
    assert sub.n < dataset1.n and all(point in set(sub.ids.tolist()) for point in optimum.route)
    assert solve_exact(sub).route == optimum.route


def test_dense_field_of_10k_points_uses_a_fraction_of_the_field():
    field = generate_field(10_000, 1).instance
    result = solve_exact(field)
    assert result.optimal and result.stats["restricted_points"] < 2_000
    assert result.length == pytest.approx(solve_exact(field.with_options(), ExactConfig(restrict="never")).length,
                                          rel=1e-12)


@pytest.mark.parametrize("layout", ["box", "corridor"])
def test_generate_command_writes_a_feasible_field(tmp_path, capsys, layout):
    out = tmp_path / "field.csv"
    assert main(["generate", "--points", "1200", "--seed", "5", "--layout", layout, "--out", str(out)]) == 0
    assert "feasible under gmcm2019-1" in capsys.readouterr().err
    instance = load_instance(out)
    assert instance.n == 1200 and solve_exact(instance).feasible
    np.testing.assert_array_equal(instance.coordinates, generate_field(1200, 5, layout=layout).instance.coordinates)


@pytest.mark.parametrize("arguments, message", [
    (["--points", "50", "--seed", "3"], "no feasible field"),
    (["--points", "2", "--seed", "3"], "at least 3 points"),
    (["--points", "500", "--seed", "3", "--box", "1,2"], "--box needs three positive lengths"),
    (["--points", "500", "--seed", "3", "--preset", "nope"], "unknown preset"),
])
def test_generate_command_errors(tmp_path, capsys, arguments, message):
    out = tmp_path / "field.csv"
    assert main(["generate", *arguments, "--out", str(out)]) == 2
    assert message in capsys.readouterr().err and not out.exists()

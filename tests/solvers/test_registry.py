"""The solver registry and the one dispatch every face uses."""

from __future__ import annotations

import pytest
from paths import REPOSITORY

from uavplan.config import ExactConfig, GAVNSConfig
from uavplan.errors import ConfigError
from uavplan.solvers import config_for, make_config, solve
from uavplan.solvers.registry import SolverSpec, register, solver, solver_names, solvers


def test_builtins_are_registered():
    assert solver_names()[:4] == ("exact", "gavns", "ga", "gavns+")
    assert solver("exact").exact and not solver("gavns").exact
    assert solver("exact").objectives() == ("length", "corrections", "pareto", "robust", "robust-corrections",
                                            "reliability")
    assert solver("ga").objectives() == ("length", "reliability")


def test_unknown_names_are_listed():
    with pytest.raises(ConfigError, match=r"unknown algorithm 'gavnss' \(known: exact, gavns, ga, gavns\+"):
        solver("gavnss")
    with pytest.raises(ConfigError, match="did you mean generations"):
        make_config("gavns", generatons=3)
    with pytest.raises(ConfigError, match="supports the objectives length, reliability"):
        make_config("ga", objective="pareto")


def test_configs_from_dicts_and_objects():
    assert config_for("gavns", {"generations": 7}).generations == 7
    assert config_for("gavns+", {"generations": 7}).vns_individuals == 10  # gavns+'s defaults kept
    assert config_for("exact", None, "pareto") == ExactConfig(objective="pareto")
    assert config_for("gavns", GAVNSConfig(generations=3), "reliability").objective == "reliability"
    with pytest.raises(ConfigError, match="takes a GAVNSConfig or a mapping"):
        config_for("gavns", ExactConfig())
    with pytest.raises(ConfigError, match="has no setting 'generatons'"):
        GAVNSConfig.from_dict({"generatons": 2})
    with pytest.raises(ConfigError, match="must be true or false"):
        GAVNSConfig(vns=1)


def test_a_registered_solver_is_dispatched(dataset2):
    calls = []

    def solve_first_route(instance, config, rng):
        calls.append(type(config).__name__)
        return solve("exact", instance)

    import sys
    import types

    module = types.ModuleType("registry_test_solver")
    module.solve_first_route = solve_first_route
    sys.modules["registry_test_solver"] = module
    try:
        register(SolverSpec("first-route", "registry_test_solver:solve_first_route", "uavplan.config:ExactConfig",
                            "test solver", exact=True))
        result = solve("first-route", dataset2)
        assert calls == ["ExactConfig"] and round(result.length, 2) == 109_342.28
        with pytest.raises(ConfigError, match="registered already"):
            register(solvers()["first-route"])
    finally:
        from uavplan.solvers import registry

        registry._REGISTRY.pop("first-route", None)
        sys.modules.pop("registry_test_solver", None)


def test_seeds_are_checked(dataset2):
    for seed in (-1, True, "3"):
        with pytest.raises(ConfigError, match="seed must be a non-negative integer"):
            solve("ga", dataset2, {"generations": 1}, seed=seed)


def test_plugin_names_for_help_texts_are_importlib_metadatas(tmp_path):
    # Help texts list the installed plug-ins from the entry_points.txt files on the search
    # path, as importlib.metadata reads them, without importing it.
    from importlib.metadata import distributions

    from uavplan.solvers.registry import ENTRY_POINT_GROUP, _entry_point_names

    for name, text in [("good-1.0.dist-info", f"[{ENTRY_POINT_GROUP}]\nGreedy = good:solve\nsecond=good:other\n"
                                              "[console_scripts]\ngood = good:main\n"),
                       ("other-2.0.dist-info", "[console_scripts]\nother = other:main\n"),
                       ("broken-0.1.dist-info", "[uavplan.solvers\nthis is not = an ini file ][\n")]:
        (tmp_path / name).mkdir()
        (tmp_path / name / "METADATA").write_text(f"Name: {name.split('-')[0]}\nVersion: 1\n", encoding="utf-8")
        (tmp_path / name / "entry_points.txt").write_text(text, encoding="utf-8")
    names = _entry_point_names((str(tmp_path), str(tmp_path / "missing")))
    assert names == ("Greedy", "second")
    expected = []
    for distribution in distributions(path=[str(tmp_path)]):
        try:
            expected += [point.name for point in distribution.entry_points if point.group == ENTRY_POINT_GROUP]
        except Exception:  # importlib.metadata fails on the broken file; the help text skips it
            pass
    assert sorted(expected) == sorted(names)


def test_every_declared_kernel_is_a_core_source_file():
    # The registry's kernels column names the compiled core's sources (src/core/NAME.cpp).
    sources = {path.stem for path in (REPOSITORY / "src" / "core").glob("*.cpp")}
    declared = {kernel for spec in solvers().values() for method in spec.all_methods() for kernel in method.kernels}
    assert declared and declared <= sources, sorted(declared - sources)
    assert {"ga", "vns"} <= declared

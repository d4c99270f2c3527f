"""Solvers. Each has the shape ``solve_<name>(instance, config, rng) -> Result`` and is found
through one registry (:mod:`.registry`).

=================  =========================================================================
package / module   what it holds
=================  =========================================================================
``exact``          label setting, turn-aware branch and bound, robust, fronts, their kernels
``heuristics``     construction, operators, one VNS, GA, GAVNS, gavns+
``registry``       the one table: every method, its objectives, flight models, result, kernels
``result``         the Result every solver returns, and the per-generation History
``field``          the arrays bundle of a field, and the compiled core's view of it
``status``         the status codes every kernel returns
=================  =========================================================================

:func:`solve` finds the algorithm (the CLI's ``--algorithm``) in the registry, which picks
the method for the objective and the field's flight model; it builds the generator from the
seed and records the seed in the result. The methods are loaded on first use, so importing
this package loads no kernel (every kernel is in the compiled core, ``uavplan._core``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Mapping

from ..errors import ConfigError
from .registry import SolverSpec, register, solver, solver_names, solvers

if TYPE_CHECKING:
    from .result import History, Result

__all__ = [
    "ALGORITHMS", "Result", "History", "SolverSpec", "register", "solver", "solver_names", "solvers",
    "make_config", "solve", "solve_exact", "solve_adaptive", "solve_ga", "solve_gavns", "solve_gavns_plus",
]

#: The built-in algorithm names (plug-ins are listed by :func:`solver_names`).
ALGORITHMS = solver_names()

def __getattr__(name: str):
    # The solver functions import their kernels (the compiled core), so they load on first use.
    if name in ("Result", "History"):  # numpy's: a help text loads neither
        from . import result as module
    elif name in ("solve_exact", "solve_adaptive"):
        from . import exact as module
    elif name in ("solve_ga", "solve_gavns", "solve_gavns_plus"):
        from . import heuristics as module
    else:
        raise AttributeError(f"module 'uavplan.solvers' has no attribute {name!r}")
    return getattr(module, name)


def make_config(algorithm: str, objective: str | None = None, **settings):
    """The config of ``algorithm`` for ``objective`` with ``settings``.

    Raises
    ------
    ConfigError
        An unknown algorithm or setting (named, with the known ones), a value out of range, or
        an objective the algorithm cannot pursue.

    Examples
    --------
    >>> from uavplan.solvers import make_config
    >>> make_config("gavns", generations=200).generations
    200
    >>> make_config("gavns", generatons=200)
    Traceback (most recent call last):
    ...
    uavplan.errors.ConfigError: gavns takes no generatons setting (did you mean generations?); its settings: ...
    """
    return solver(algorithm).make_config(objective, **settings)


def config_for(algorithm: str, config: Any = None, objective: str | None = None):
    """``config`` as a config of ``algorithm``: None gives the defaults, a mapping of settings
    is validated like keyword settings, a config object is kept (with ``objective`` applied).

    Raises
    ------
    ConfigError
    """
    spec = solver(algorithm)
    if config is None:
        return spec.make_config(objective)
    if isinstance(config, Mapping):
        settings = dict(config)
        chosen = objective or settings.pop("objective", None)
        settings.pop("objective", None)
        return spec.make_config(chosen, **settings)
    cls = spec.config_class()
    if not isinstance(config, cls):
        raise ConfigError(f"{algorithm} takes a {cls.__name__} or a mapping of settings, got {type(config).__name__}")
    if objective is not None and getattr(config, "objective", objective) != objective:
        return spec.make_config(objective, **{k: v for k, v in config.as_dict().items() if k != "objective"})
    return config


def _generator(seed):
    import numpy as np

    if isinstance(seed, bool) or (seed is not None and not isinstance(seed, (int, np.integer, np.random.SeedSequence,
                                                                             np.random.Generator))):
        raise ConfigError(f"seed must be a non-negative integer, got {seed!r}")
    if isinstance(seed, (int, np.integer)) and seed < 0:
        raise ConfigError(f"seed must be a non-negative integer, got {seed}")
    return np.random.default_rng(seed)


def solve(algorithm: str, instance, config: Any = None, seed: int | None = None, progress=None) -> Result:
    """Run ``algorithm`` on ``instance`` with ``config`` and ``numpy.random.default_rng(seed)``.

    ``config`` may be None (defaults), a mapping of settings, or the algorithm's config;
    ``progress`` is None or a callback ``(generation, generations, best_length)``. See
    :func:`uavplan.solve` for the keyword-style entry point.

    Raises
    ------
    ConfigError
        An unknown algorithm, setting or objective, or a bad seed.
    """
    spec = solver(algorithm)
    config = config_for(algorithm, config)
    rng = _generator(seed)
    settings = config.as_dict() if hasattr(config, "as_dict") else {}  # recorded with the result
    if not spec.builtin:
        spec.method_for(getattr(config, "objective", None) or spec.default_objective(), instance.flight_model)
        return _solve_plugin(spec, spec.load(), instance, config, rng, seed).with_changes(settings=settings)
    result = spec.run(instance, config, rng, progress=progress)
    from .result import Result, with_success_probability

    if not isinstance(result, Result):  # a policy
        return result
    if spec.exact:
        return result.with_changes(settings=settings)

    return with_success_probability(instance, result.with_changes(seed=_recorded_seed(seed), settings=settings))


def _recorded_seed(seed) -> int | None:
    """The seed a result records: an integer seed, or None (none, a SeedSequence, a Generator)."""
    return int(seed) if seed is not None and not hasattr(seed, "spawn") and not hasattr(seed, "random") else None


def _solve_plugin(spec, function, instance, config, rng, seed) -> Result:
    """Run a plug-in where it cannot end uavplan's process or write on its standard output
    (:mod:`.plugin_run`), and check its answer (:mod:`.plugin_check`); its time is measured
    here."""
    import time

    from .plugin_check import check_plugin_result
    from .plugin_run import run_guarded

    started = time.perf_counter()
    outcome = run_guarded(spec.name, function, instance, config, rng)
    seconds = time.perf_counter() - started
    objective = getattr(config, "objective", "length")
    return check_plugin_result(instance, outcome, spec.name, objective, seconds).with_changes(seed=_recorded_seed(seed))

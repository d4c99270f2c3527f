"""The solver registry: every algorithm by name, with its config and what it can pursue.

:func:`uavplan.solve`, the command line, ``compare`` and campaigns list and dispatch from
here. A solver is registered by a :class:`SolverSpec` whose function and config class are
``module:name`` references, imported only when the solver is used (so listing solvers costs
nothing). Every solver has the shape ``solve_<name>(instance, config, rng) -> Result`` and
may take a ``progress`` keyword.

Examples
--------
>>> from uavplan.solvers.registry import solver, solver_names
>>> solver_names()
('exact', 'gavns', 'ga', 'gavns+')
>>> solver("gavns").objectives()
('length', 'reliability')
>>> solver("gavns+").make_config(generations=50).vns_individuals
10

Plug-ins
--------
A package adds a solver through the entry-point group ``uavplan.solvers``: each entry point
names a :class:`SolverSpec` (its ``builtin`` is set False on loading) or a solver function.
A solver may also be named on the command line as ``module:function``. A function's config is
its ``config`` attribute (a frozen dataclass, best built on :class:`uavplan.config.Settings`),
else :class:`uavplan.config.PluginConfig`; its objectives its ``objectives`` attribute, else
``("length",)``. Entry points are read once, the first time a name is not a built-in one.
A plug-in's result is never taken as reported: :func:`uavplan.solvers.solve` evaluates its
route with uavplan's own evaluation (see :func:`check_plugin_result`).
"""

from __future__ import annotations

import difflib
import importlib
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

from ..config import GAVNS_PLUS_DEFAULTS
from ..errors import ConfigError, known

__all__ = ["SolverSpec", "register", "solver", "solver_names", "solvers", "load_plugins", "ENTRY_POINT_GROUP"]

#: The entry-point group third-party solvers register in.
ENTRY_POINT_GROUP = "uavplan.solvers"


def _resolve(reference: str) -> Any:
    module, _, name = reference.partition(":")
    try:
        target = importlib.import_module(module)
        for part in name.split("."):
            target = getattr(target, part)
    except (ImportError, AttributeError) as error:
        raise ConfigError(f"cannot load {reference!r} ({error})") from None
    return target


@dataclass(frozen=True)
class SolverSpec:
    """One registered solver.

    Attributes
    ----------
    name : str
        As ``--algorithm`` spells it.
    function : str
        ``module:function`` of ``solve_<name>(instance, config, rng[, progress]) -> Result``.
    config : str
        ``module:Class`` of its frozen, validated config dataclass.
    summary : str
        One line for help texts.
    exact : bool
        A deterministic method that may prove optimality (it takes no seed).
    defaults : mapping
        Settings that differ from the config class's defaults (gavns+'s changes to GAVNS).
    objective_names : tuple of str or None
        The objectives it pursues; None: every objective (exact) or every objective a
        metaheuristic can pursue (see :mod:`uavplan.objectives`).
    builtin : bool
        Part of uavplan (plug-ins are not, and their results are re-evaluated).
    """

    name: str
    function: str
    config: str
    summary: str
    exact: bool = False
    defaults: Mapping[str, Any] = field(default_factory=dict)
    objective_names: tuple[str, ...] | None = None
    builtin: bool = True

    def load(self) -> Callable:
        """The solver function (imported on first use)."""
        return _resolve(self.function)

    def config_class(self) -> type:
        return _resolve(self.config)

    def objectives(self) -> tuple[str, ...]:
        """Names of the objectives this solver pursues."""
        from ..objectives import OBJECTIVES, metaheuristic_objectives

        if self.objective_names is not None:
            return tuple(self.objective_names)
        return tuple(OBJECTIVES) if self.exact else metaheuristic_objectives()

    def make_config(self, objective: str = "length", **settings):
        """The config of this solver for ``objective`` with ``settings`` (unknown ones named).

        Raises
        ------
        ConfigError
            An objective it cannot pursue, an unknown setting, a value out of range.
        """
        from ..objectives import objective as objective_named

        objective_named(objective)
        if objective not in self.objectives():
            hint = "; use --algorithm exact" if not self.exact else ""
            raise ConfigError(f"{self.name} supports the objectives {', '.join(self.objectives())}, "
                              f"not {objective!r}{hint}")
        cls = self.config_class()
        known = cls.settings() if hasattr(cls, "settings") else ()
        for key in settings:
            if key not in known:
                close = difflib.get_close_matches(str(key), known, n=1)
                hint = f" (did you mean {close[0]}?)" if close else ""
                raise ConfigError(f"{self.name} takes no {key} setting{hint}; its settings: {', '.join(known)}")
        merged = {**dict(self.defaults), **settings}
        if "objective" in known:
            merged["objective"] = objective
        try:
            config = cls(**merged)
        except TypeError as error:
            raise ConfigError(f"{self.name}: {error}") from None
        if getattr(config, "neighbourhoods", None) is not None:
            from .heuristics.neighbourhoods import shapes

            shapes(config.neighbourhoods)  # unknown names are refused now, not at the first run
        return config


_REGISTRY: dict[str, SolverSpec] = {}


def register(spec: SolverSpec, replace: bool = False) -> SolverSpec:
    """Add ``spec`` to the registry.

    Raises
    ------
    ConfigError
        A name already registered (unless ``replace``).
    """
    if not isinstance(spec, SolverSpec):
        raise ConfigError(f"register() takes a SolverSpec, got {type(spec).__name__}")
    if spec.name in _REGISTRY and not replace:
        raise ConfigError(f"a solver named {spec.name!r} is registered already")
    _REGISTRY[spec.name] = spec
    return spec


def solvers(plugins: bool = False) -> dict[str, SolverSpec]:
    """Every registered solver by name, in registration order (with ``plugins``, the
    entry-point plug-ins are loaded first)."""
    if plugins:
        load_plugins()
    return dict(_REGISTRY)


def solver_names(plugins: bool = False) -> tuple[str, ...]:
    return tuple(solvers(plugins))


_PLUGINS_LOADED = False
#: Entry points that could not be loaded: name -> why (listed by ``uavplan solvers``).
PLUGIN_ERRORS: dict[str, str] = {}


def load_plugins() -> None:
    """Register every solver of the ``uavplan.solvers`` entry-point group (once). A broken
    plug-in is recorded in :data:`PLUGIN_ERRORS`, never fatal for the others."""
    global _PLUGINS_LOADED
    if _PLUGINS_LOADED:
        return
    _PLUGINS_LOADED = True
    from importlib.metadata import entry_points

    for point in entry_points(group=ENTRY_POINT_GROUP):
        if point.name in _REGISTRY:
            continue
        try:
            register(_plugin_spec(point.name, point.load(), point.value))
        except Exception as error:  # a broken plug-in must not break uavplan
            PLUGIN_ERRORS[point.name] = f"{type(error).__name__}: {error}"


def _plugin_spec(name: str, target: Any, reference: str) -> SolverSpec:
    from dataclasses import replace

    if isinstance(target, SolverSpec):
        return replace(target, name=name, builtin=False, exact=False)
    if not callable(target):
        raise ConfigError(f"plug-in {name!r} ({reference}) is neither a SolverSpec nor a function")
    config = getattr(target, "config", None)
    config_reference = (f"{config.__module__}:{config.__qualname__}" if isinstance(config, type)
                        else "uavplan.config:PluginConfig")
    module, _, function = reference.partition(":")
    objectives = getattr(target, "objectives", ("length",))
    summary = (target.__doc__ or "a plug-in solver").strip().splitlines()[0]
    return SolverSpec(name, f"{module}:{function}", config_reference, summary, objective_names=tuple(objectives),
                      builtin=False)


def solver(name: str) -> SolverSpec:
    """The solver registered as ``name``: a built-in, an entry-point plug-in, or a
    ``module:function`` reference (registered under that name on first use).

    Raises
    ------
    ConfigError
        For an unknown name (the message lists the known ones), or a reference that cannot
        be imported.
    """
    if not isinstance(name, str):
        raise ConfigError(f"algorithm must be a name, got {type(name).__name__}")
    if name not in _REGISTRY and ":" in name:
        return register(_plugin_spec(name, _resolve(name), name))
    if name not in _REGISTRY:
        load_plugins()
    return known(_REGISTRY, name, "algorithm")


_HEURISTICS = "uavplan.solvers.heuristics"
register(SolverSpec("exact", "uavplan.solvers.exact:solve_exact", "uavplan.config:ExactConfig",
                    "proven optimum: label setting, turn-aware branch and bound, exact fronts", exact=True))
register(SolverSpec("gavns", f"{_HEURISTICS}.gavns:solve_gavns", "uavplan.config:GAVNSConfig",
                    "the paper's GA with variable neighbourhood search"))
register(SolverSpec("ga", f"{_HEURISTICS}.ga:solve_ga", "uavplan.config:GAConfig",
                    "the paper's plain GA (common mutation, no VNS)"))
register(SolverSpec("gavns+", f"{_HEURISTICS}.gavns:solve_gavns_plus", "uavplan.config:GAVNSConfig",
                    "GAVNS with measured improvements (VNS on 10 individuals, growing blocks, backtracking)",
                    defaults=GAVNS_PLUS_DEFAULTS))

"""The solver registry: one table of every method, what it solves and what it needs.

Which method solves which objective, in which flight model, returning what, with which
kernels: all of it is declared here, once, and :func:`uavplan.solve`, the command line's
choices and refusals, ``uavplan solvers``, compare, campaigns and the conformance checks
(:mod:`uavplan.testing`) read it.

Two levels:

- a :class:`Method` is one algorithm: label setting, the turn-aware branch and bound, the two
  reliability fronts, the adaptive policy search, GA, GAVNS, gavns+. It declares the
  objectives it solves, its flight models (``straight``, ``turning``; climb and descent limits
  are no model of their own: every built-in method flies them, through the compiled core's
  one leg function, and :func:`uavplan.testing.check_solver` runs every case with them), its
  result type
  (``route``: a :class:`~uavplan.solvers.result.Result`, which may carry a front;
  ``policy``: an :class:`~uavplan.solvers.exact.adaptive.AdaptivePolicy`), the compiled
  core's kernels it runs and how to load its function;
- a :class:`SolverSpec` is a name ``--algorithm`` takes (``exact``, ``gavns``, ``ga``,
  ``gavns+``, ``adaptive``, plug-ins) with its config class and its methods;
  :meth:`SolverSpec.method_for` picks the method for an objective and a flight model, or
  refuses in one sentence declared with the method (the manner of networkx's
  ``not_implemented_for``).

Every method has the shape ``solve_<name>(instance, config, rng) -> Result`` (metaheuristics
also take ``progress``). Methods load on first use through a function that imports them, so
listing solvers costs nothing and imports stay visible to the layering test.

Examples
--------
>>> from uavplan.solvers.registry import solver, solver_names
>>> solver_names()[:5]  # the built-ins; plug-ins follow
('exact', 'gavns', 'ga', 'gavns+', 'adaptive')
>>> solver("gavns").objectives()
('length', 'reliability')
>>> solver("exact").method_for("reliability", "turning").name
'turn-aware-reliability-front'
>>> solver("adaptive").method_for("adaptive", "turning").name
'adaptive-policy'
>>> solver("ga").method_for("adaptive", "straight")  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
uavplan.errors.ConfigError: ga supports the objectives length, reliability, not 'adaptive'; ...
>>> solver("gavns+").make_config(generations=50).vns_individuals
10

Plug-ins
--------
A package adds a solver through the entry-point group ``uavplan.solvers``: each entry point
names a :class:`SolverSpec` (its ``builtin`` is set False on loading) or a solver function.
A solver may also be named on the command line as ``module:function``. A function's config is
its ``config`` attribute (a frozen dataclass, best built on :class:`uavplan.config.Settings`),
else :class:`uavplan.config.PluginConfig`; its objectives its ``objectives`` attribute, else
``("length",)``; its flight models its ``flight_models`` attribute, else both. Entry points
are read once, the first time a name is not a built-in one. A plug-in's result is never taken
as reported: :func:`uavplan.solvers.solve` evaluates its route with uavplan's own evaluation
(see :func:`.plugin_check.check_plugin_result`). The plug-in loader (:func:`_resolve`) is the
one place that imports a module by its name.
"""

from __future__ import annotations

import difflib
import functools
import importlib
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

from ..config import GAVNS_PLUS_DEFAULTS, AdaptiveConfig, ExactConfig, GAConfig, GAVNSConfig
from ..errors import ConfigError, known
from ..model import FLIGHT_MODELS

__all__ = ["Method", "SolverSpec", "register", "solver", "solver_names", "solvers", "load_plugins",
           "installed_plugin_names", "algorithm_help",
           "ENTRY_POINT_GROUP", "RESULT_TYPES", "FLIGHT_MODELS"]

#: The entry-point group third-party solvers register in.
ENTRY_POINT_GROUP = "uavplan.solvers"

#: What a method returns: a Result (a route, or a front of them), or an adaptive policy.
RESULT_TYPES = ("route", "policy")


def _resolve(reference: str) -> Any:
    """The object ``module:name`` names (plug-ins, and specs registered by reference)."""
    module, _, name = reference.partition(":")
    if not module or not name:
        raise ConfigError(f"a solver reference is module:function, got {reference!r}")
    try:
        target = importlib.import_module(module)
        for part in name.split("."):
            target = getattr(target, part)
    except (ImportError, AttributeError) as error:
        raise ConfigError(f"cannot load {reference!r} ({error})") from None
    except Exception as error:  # the module itself is broken: the plug-in's fault, not uavplan's
        from ..errors import PluginError

        raise PluginError(f"the plug-in {reference} could not be imported: it raised {type(error).__name__}: "
                          f"{error}") from error
    return target


@dataclass(frozen=True)
class Method:
    """One method of solving, as the registry declares it.

    Attributes
    ----------
    name : str
        Its name in the literature's words (``label-setting``, ``branch-and-bound`` ...).
    summary : str
        One line for help texts.
    objectives : tuple of str
        The objectives it solves (names of :data:`uavplan.objectives.OBJECTIVES`).
    flight_models : tuple of str
        ``straight`` (straight legs) and/or ``turning`` (a minimum turning radius).
    load : callable
        Returns the method's function ``(instance, config, rng[, progress]) -> result``,
        importing it on first use.
    result : {"route", "policy"}
        What the function returns.
    kernels : tuple of str
        The compiled core's kernels it runs, by source file (``src/core/NAME.cpp``).
    refusals : mapping
        Flight model -> the sentence that refuses it (a model it does not support).
    progress : bool
        Whether the function takes a ``progress`` keyword (generation callbacks).
    """

    name: str
    summary: str
    objectives: tuple[str, ...]
    flight_models: tuple[str, ...]
    load: Callable[[], Callable]
    result: str = "route"
    kernels: tuple[str, ...] = ()
    refusals: Mapping[str, str] = field(default_factory=dict)
    progress: bool = False

    def __post_init__(self) -> None:
        unknown = [model for model in self.flight_models if model not in FLIGHT_MODELS]
        if unknown or self.result not in RESULT_TYPES:
            raise ConfigError(f"method {self.name}: flight models are {FLIGHT_MODELS} and results {RESULT_TYPES}")

    def solves(self, objective: str, flight_model: str) -> bool:
        return objective in self.objectives and flight_model in self.flight_models


@dataclass(frozen=True)
class SolverSpec:
    """One name ``--algorithm`` takes.

    Attributes
    ----------
    name : str
        As ``--algorithm`` spells it.
    function : str or None
        ``module:function`` of a solver registered by reference (plug-ins); built-ins give
        ``methods`` instead.
    config : type or str
        Its frozen, validated config dataclass (or ``module:Class`` of it).
    summary : str
        One line for help texts.
    exact : bool
        A deterministic method that may prove optimality (it takes no seed).
    defaults : mapping
        Settings that differ from the config class's defaults (gavns+'s changes to GAVNS).
    objective_names : tuple of str or None
        With ``function``: the objectives it pursues (None: ``length``).
    builtin : bool
        Part of uavplan (plug-ins are not, and their results are re-evaluated).
    methods : tuple of Method
        Its methods, the first that solves an objective in a flight model being used.
    flight_model_names : tuple of str or None
        With ``function``: the flight models it accepts (None: both).
    """

    name: str
    function: str | None
    config: Any
    summary: str
    exact: bool = False
    defaults: Mapping[str, Any] = field(default_factory=dict)
    objective_names: tuple[str, ...] | None = None
    builtin: bool = True
    methods: tuple[Method, ...] = ()
    flight_model_names: tuple[str, ...] | None = None

    def all_methods(self) -> tuple[Method, ...]:
        """Its methods (a solver registered by reference is one method)."""
        if self.methods:
            return self.methods
        reference = self.function
        return (Method(self.name, self.summary, tuple(self.objective_names or ("length",)),
                       tuple(self.flight_model_names or FLIGHT_MODELS), lambda: _resolve(reference),
                       progress=self.builtin and not self.exact),)

    def load(self) -> Callable:
        """The function of its first method (imported on first use)."""
        return self.all_methods()[0].load()

    def config_class(self) -> type:
        return _resolve(self.config) if isinstance(self.config, str) else self.config

    def objectives(self) -> tuple[str, ...]:
        """Names of the objectives this solver pursues, in the order of the objectives table."""
        from ..objectives import OBJECTIVES

        solved = {name for method in self.all_methods() for name in method.objectives}
        return tuple(name for name in OBJECTIVES if name in solved) + tuple(sorted(solved - set(OBJECTIVES)))

    def default_objective(self) -> str:
        """``length`` where it pursues it, else its first objective (``adaptive`` for the
        adaptive policy)."""
        objectives = self.objectives()
        return "length" if "length" in objectives or not objectives else objectives[0]

    def flight_models(self) -> tuple[str, ...]:
        models = {model for method in self.all_methods() for model in method.flight_models}
        return tuple(model for model in FLIGHT_MODELS if model in models)

    def result_type(self, objective: str) -> str:
        """What it returns for ``objective`` (``route`` or ``policy``)."""
        for method in self.all_methods():
            if objective in method.objectives:
                return method.result
        raise self._objective_refusal(objective)

    def _objective_refusal(self, objective: str) -> ConfigError:
        others = [spec.name for spec in _REGISTRY.values() if spec.builtin and spec.name != self.name
                  and objective in spec.objectives()]
        hint = f"; use --algorithm {others[0]}" if others else ""
        if objective == "adaptive" and others:
            hint = "; the adaptive policy is algorithm adaptive (uavplan solve --objective adaptive)"
        return ConfigError(f"{self.name} supports the objectives {', '.join(self.objectives())}, "
                           f"not {objective!r}{hint}")

    def method_for(self, objective: str, flight_model: str) -> Method:
        """The method solving ``objective`` in ``flight_model``.

        Raises
        ------
        ConfigError
            An objective it does not pursue, or a flight model it refuses (the sentence the
            method declares).
        """
        from ..objectives import objective as objective_named

        objective_named(objective)
        known(dict.fromkeys(FLIGHT_MODELS), flight_model, "flight model")
        candidates = [method for method in self.all_methods() if objective in method.objectives]
        if not candidates:
            raise self._objective_refusal(objective)
        for method in candidates:
            if flight_model in method.flight_models:
                return method
        for method in candidates:
            if flight_model in method.refusals:
                raise ConfigError(method.refusals[flight_model])
        raise ConfigError(f"{self.name} cannot solve {objective!r} with "
                          f"{'a turning radius' if flight_model == 'turning' else 'straight legs'}")

    def make_config(self, objective: str | None = None, **settings):
        """The config of this solver for ``objective`` with ``settings`` (unknown ones named).

        Raises
        ------
        ConfigError
            An objective it cannot pursue, an unknown setting, a value out of range.
        """
        from ..objectives import objective as objective_named

        objective = objective or self.default_objective()
        objective_named(objective)
        if objective not in self.objectives():
            raise self._objective_refusal(objective)
        cls = self.config_class()
        names = cls.settings() if hasattr(cls, "settings") else ()
        for key in settings:
            if key not in names:
                close = difflib.get_close_matches(str(key), names, n=1)
                hint = f" (did you mean {close[0]}?)" if close else ""
                raise ConfigError(f"{self.name} takes no {key} setting{hint}; its settings: {', '.join(names)}")
        merged = {**dict(self.defaults), **settings}
        if "objective" in names:
            merged["objective"] = objective
        try:
            config = cls(**merged)
        except TypeError as error:
            raise ConfigError(f"{self.name}: {error}") from None
        if getattr(config, "neighbourhoods", None) is not None:
            from .heuristics.neighbourhoods import shapes

            shapes(config.neighbourhoods)  # unknown names are refused now, not at the first run
        return config

    def run(self, instance, config, rng=None, progress=None):
        """Solve ``instance`` with the method the table gives for ``config.objective`` and the
        instance's flight model. Exact route results get their success probability (front
        entries too) and the whole time taken.

        Raises
        ------
        ConfigError
            What :meth:`method_for` refuses.
        """
        started = time.perf_counter()
        objective = getattr(config, "objective", None) or self.default_objective()
        method = self.method_for(objective, instance.flight_model)
        function = method.load()
        if method.progress:
            result = function(instance, config, rng, progress=progress)
        else:
            result = function(instance, config, rng)
        if method.result == "route" and self.builtin and self.exact:
            from .result import with_success_probability

            result = with_success_probability(instance, result).with_changes(seconds=time.perf_counter() - started)
        return result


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
            from .plugin_run import guarded_import

            register(_plugin_spec(point.name, guarded_import(point.name, point.load), point.value))
        except BaseException as error:  # a broken plug-in must not break uavplan (nor exit it)
            if isinstance(error, KeyboardInterrupt):
                raise
            PLUGIN_ERRORS[point.name] = f"{type(error).__name__}: {error}"


def installed_plugin_names() -> tuple[str, ...]:
    """Names of the installed plug-ins (the entry points of :data:`ENTRY_POINT_GROUP`), read
    from the packages' metadata without importing any of them (for help texts)."""
    import sys

    # Read once per search path: every command's help asks, and reading every installed
    # package's metadata is most of a command's start-up.
    return tuple(sorted(set(_entry_point_names(tuple(sys.path))) - set(_REGISTRY)))


@functools.lru_cache(maxsize=4)
def _entry_point_names(search_path: tuple[str, ...]) -> tuple[str, ...]:
    """The names in the plug-in group of every installed distribution's ``entry_points.txt``
    on ``search_path``: what ``importlib.metadata.entry_points`` reads, without importing it
    (it and the email parser it loads are a fifth of a help text's start-up)."""
    import configparser
    import glob
    import os

    names = []
    for folder in search_path:
        if not folder or not os.path.isdir(folder):
            continue
        for path in sorted(glob.glob(os.path.join(glob.escape(folder), "*.*-info", "entry_points.txt"))):
            parser = configparser.ConfigParser(delimiters=("=",), interpolation=None)
            parser.optionxform = str  # entry point names keep their case
            try:
                parser.read(path, encoding="utf-8")
            except (configparser.Error, OSError, UnicodeDecodeError):  # a broken file must not break a help text
                continue
            if parser.has_section(ENTRY_POINT_GROUP):
                names.extend(name.strip() for name in parser.options(ENTRY_POINT_GROUP))
    return tuple(dict.fromkeys(names))


def algorithm_help(names: tuple[str, ...] | None = None) -> str:
    """The algorithms an ``--algorithm`` takes, for its help: ``names`` (default every built-in),
    the installed plug-ins, and module:function."""
    plugins = installed_plugin_names()
    listed = ", ".join(names if names is not None else tuple(spec.name for spec in _REGISTRY.values() if spec.builtin))
    return listed + (f"; installed plug-ins: {', '.join(plugins)}" if plugins else "") + "; or module:function"


def _plugin_spec(name: str, target: Any, reference: str) -> SolverSpec:
    from dataclasses import replace

    if isinstance(target, SolverSpec):
        return replace(target, name=name, builtin=False, exact=False)
    if not callable(target):
        raise ConfigError(f"plug-in {name!r} ({reference}) is neither a SolverSpec nor a function")
    config = getattr(target, "config", None)
    config_reference = config if isinstance(config, type) else "uavplan.config:PluginConfig"
    objectives = getattr(target, "objectives", ("length",))
    models = getattr(target, "flight_models", None)
    summary = (target.__doc__ or "a plug-in solver").strip().splitlines()[0]
    return SolverSpec(name, reference, config_reference, summary, objective_names=tuple(objectives), builtin=False,
                      flight_model_names=tuple(models) if models else None)


def solver(name: str) -> SolverSpec:
    """The solver registered as ``name``: a built-in, an entry-point plug-in, or a
    ``module:function`` reference (registered under that name on first use).

    Raises
    ------
    ConfigError
        For an unknown name (the message lists the known ones), or a reference that cannot
        be imported.
    PluginError
        A plug-in module that fails while it is imported.
    """
    if not isinstance(name, str):
        raise ConfigError(f"algorithm must be a name, got {type(name).__name__}")
    if name not in _REGISTRY and ":" in name:
        from .plugin_run import guarded_import

        return register(_plugin_spec(name, guarded_import(name, lambda: _resolve(name)), name))
    if name not in _REGISTRY:
        load_plugins()
    return known(_REGISTRY, name, "algorithm")


# -- the built-in methods -------------------------------------------------------------------------
# Each loader imports its method when the method is first used (its kernels load with it).

def _label_setting():
    from .exact.labels import solve_label_setting

    return solve_label_setting


def _branch_and_bound():
    from .exact.turn_aware import solve_branch_and_bound

    return solve_branch_and_bound


def _reliability_front():
    from .exact.front import solve_reliability_front

    return solve_reliability_front


def _turn_reliability_front():
    from .exact.front import solve_turn_aware_reliability_front

    return solve_turn_aware_reliability_front


def _adaptive_policy():
    from .exact.adaptive import solve_adaptive_policy

    return solve_adaptive_policy


def _gavns():
    from .heuristics.gavns import solve_gavns

    return solve_gavns


def _ga():
    from .heuristics.ga import solve_ga

    return solve_ga


def _gavns_plus():
    from functools import partial, update_wrapper

    from .heuristics.gavns import solve_gavns_plus

    # Its optional corridor search runs the exact solver, handed in from this table.
    return update_wrapper(partial(solve_gavns_plus, exact=solver("exact").run), solve_gavns_plus)


_LABEL_OBJECTIVES = ("length", "corrections", "pareto", "robust", "robust-corrections")
_BOTH = ("straight", "turning")
_GA_KERNELS = ("legs", "ga")

LABEL_SETTING = Method(
    "label-setting", "forward label setting with A* keys, made elementary by DSSR", _LABEL_OBJECTIVES,
    ("straight",), _label_setting, kernels=("legs", "labels"))
BRANCH_AND_BOUND = Method(
    "branch-and-bound", "best-first branch and bound over partial routes, with turn-aware cost-to-go floors",
    _LABEL_OBJECTIVES, ("turning",), _branch_and_bound, kernels=("legs", "labels", "bound", "turn_bound", "branch"))
RELIABILITY_FRONT = Method(
    "reliability-front", "best-first label setting over error-state distributions",
    ("reliability",), ("straight",), _reliability_front, kernels=("legs", "bound", "front"))
TURN_RELIABILITY_FRONT = Method(
    "turn-aware-reliability-front", "best-first search over elementary partial routes with their heading",
    ("reliability",), ("turning",), _turn_reliability_front, kernels=("legs", "bound", "turn_bound", "front"))
ADAPTIVE_POLICY = Method(
    "adaptive-policy", "backward search over policy subtrees (DSSR relaxations), closed by AO* over the decision tree",
    ("adaptive",), ("straight", "turning"), _adaptive_policy, result="policy", kernels=("legs", "adaptive"))
GAVNS = Method("gavns", "the paper's GA with variable neighbourhood search", ("length", "reliability"), _BOTH,
               _gavns, kernels=_GA_KERNELS + ("vns",), progress=True)
GA = Method("ga", "the paper's plain GA (common mutation, no VNS)", ("length", "reliability"), _BOTH, _ga,
            kernels=_GA_KERNELS, progress=True)
GAVNS_PLUS = Method("gavns+", "GAVNS with measured improvements", ("length", "reliability"), _BOTH, _gavns_plus,
                    kernels=_GA_KERNELS + ("vns",), progress=True)

register(SolverSpec("exact", None, ExactConfig,
                    "proven optimum: label setting, turn-aware branch and bound, exact fronts", exact=True,
                    methods=(LABEL_SETTING, BRANCH_AND_BOUND, RELIABILITY_FRONT, TURN_RELIABILITY_FRONT)))
register(SolverSpec("gavns", None, GAVNSConfig, GAVNS.summary, methods=(GAVNS,)))
register(SolverSpec("ga", None, GAConfig, GA.summary, methods=(GA,)))
register(SolverSpec("gavns+", None, GAVNSConfig,
                    "GAVNS with measured improvements (VNS on 10 individuals, growing blocks, backtracking)",
                    defaults=GAVNS_PLUS_DEFAULTS, methods=(GAVNS_PLUS,)))
register(SolverSpec("adaptive", None, AdaptiveConfig,
                    "the optimal adaptive policy: the next point chosen after each correction's outcome", exact=True,
                    methods=(ADAPTIVE_POLICY,)))

"""Solver settings as frozen dataclasses, validated in one place.

Each setting declares its rule in the field's metadata (``choices``, ``low``/``high``, ``integer``);
:func:`validate` checks them all when a config is built, raising
:class:`~uavplan.errors.ConfigError` with the setting's name. Configs are built from keyword
arguments or dictionaries (:meth:`from_dict`); an unknown setting is named with the known ones.

Examples
--------
>>> from uavplan.config import GAVNSConfig
>>> GAVNSConfig.from_dict({"generations": 200}).generations
200
>>> GAVNSConfig.from_dict({"generatons": 200})
Traceback (most recent call last):
...
uavplan.errors.ConfigError: GAVNSConfig has no setting 'generatons' (did you mean generations?); known: ...
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass, field, fields, replace
from typing import Any, Mapping

from .errors import ConfigError
from .objectives import OBJECTIVES, metaheuristic_objectives, route_objectives

__all__ = [
    "Settings",
    "PluginConfig",
    "setting",
    "MAX_SEEDS",
    "MAX_POINTS",
    "MAX_POPULATION",
    "MAX_POPULATION_BYTES",
    "check_count",
    "OBJECTIVES",
    "ExactConfig",
    "AdaptiveConfig",
    "GAConfig",
    "GAVNSConfig",
    "validate",
    "setting",
]


def setting(default: Any, *, low: float | None = None, high: float | None = None, integer: bool = False,
            choices: tuple | None = None, low_open: bool = False, names: bool = False, help: str = "",
            since: str | None = None, legacy: Any = None) -> Any:
    """A dataclass field with its validation rule (``names``: None or a tuple of names).

    ``since``: the version that added the setting; ``legacy`` (default: ``default``) the value
    that behaves as uavplan did before it. At that value the setting stays out of a run's
    identity (:meth:`_Validated.identity`), so runs stored before it keep their keys; at any
    other value (a new default included) the identity changes.
    """
    return field(default=default, metadata={
        "low": low, "high": high, "integer": integer, "choices": choices, "low_open": low_open, "names": names,
        "help": help, "since": since, "legacy": default if legacy is None else legacy,
    })


def _check_choice(name: str, value: Any, choices: tuple) -> None:
    booleans = all(isinstance(choice, bool) for choice in choices)
    if booleans and not isinstance(value, bool):
        raise ConfigError(f"{name} must be true or false, got {value!r}")
    if value not in choices or (not booleans and isinstance(value, bool)):
        raise ConfigError(f"{name} must be one of {', '.join(map(str, choices))}; got {value!r}")


def validate(config: Any) -> None:
    """Check every field of a config dataclass against its declared rule."""
    name = type(config).__name__
    for item in fields(config):
        rule = item.metadata
        if not rule:
            continue
        value = getattr(config, item.name)
        if rule.get("choices") is not None:
            _check_choice(f"{name}.{item.name}", value, rule["choices"])
            continue
        if rule.get("names"):
            if isinstance(value, str):  # "N1,N4", as --set writes a list without JSON
                value = tuple(part.strip() for part in value.split(",") if part.strip())
            if value is not None and (not isinstance(value, (list, tuple)) or not value
                                      or not all(isinstance(v, str) for v in value)):
                raise ConfigError(f"{name}.{item.name} must be a list of names, got {value!r}")
            if value is not None:
                object.__setattr__(config, item.name, tuple(value))
            continue
        if value is None:
            if item.default is None:  # a setting whose default is "none" (none today)
                continue
            raise ConfigError(f"{name}.{item.name} must be a number, got null")
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{name}.{item.name} must be a number, got {value!r}")
        if isinstance(value, float) and not math.isfinite(value):
            raise ConfigError(f"{name}.{item.name} must be finite, got {value!r}")
        if rule.get("integer") and int(value) != value:
            raise ConfigError(f"{name}.{item.name} must be an integer, got {value!r}")
        low, high = rule.get("low"), rule.get("high")
        if low is not None and (value < low or (rule.get("low_open") and value == low)):
            bound = f"> {low}" if rule.get("low_open") else f">= {low}"
            raise ConfigError(f"{name}.{item.name} must be {bound}, got {value!r}")
        if high is not None and value > high:
            raise ConfigError(f"{name}.{item.name} must be <= {high:,}, got {value!r}")


def check_count(value, what: str, low: int = 1, high: int | None = None) -> int:
    """``value`` as an integer in ``[low, high]``, or ConfigError naming ``what`` and the limit."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise ConfigError(f"{what} must be an integer, got {value!r}")
    if value < low:
        raise ConfigError(f"{what} must be at least {low}, got {value}")
    if high is not None and value > high:
        raise ConfigError(f"{what} must be at most {high:,} (the most uavplan allows), got {value:,}")
    return value


class _Validated:
    def __new__(cls, *args, **changes):
        # A misspelt keyword (GAVNSConfig(generatons=5)) is named in words, as from_dict names
        # it, before the dataclass's __init__ would raise a bare TypeError.
        if changes:
            cls._check_names(changes)
        return super().__new__(cls)

    def __post_init__(self) -> None:
        validate(self)

    def replace(self, **changes):
        self._check_names(changes)
        return replace(self, **changes)

    def as_dict(self) -> dict[str, Any]:
        return {item.name: getattr(self, item.name) for item in fields(self)}

    def identity(self) -> dict[str, Any]:
        """The settings that tell runs apart (campaign stores key runs by their hash): all of
        them, except settings added later (``since``) while at their default."""
        return {item.name: getattr(self, item.name) for item in fields(self)
                if not (item.metadata.get("since") and getattr(self, item.name) == item.metadata.get("legacy"))}

    @classmethod
    def settings(cls) -> tuple[str, ...]:
        """Names of the settings of this config."""
        return tuple(item.name for item in fields(cls))

    @classmethod
    def _check_names(cls, data: Mapping[str, Any]) -> None:
        known = cls.settings()
        for key in data:
            if key not in known:
                close = difflib.get_close_matches(str(key), known, n=1)
                hint = f" (did you mean {close[0]}?)" if close else ""
                raise ConfigError(f"{cls.__name__} has no setting {key!r}{hint}; known: {', '.join(known)}")

    @classmethod
    def from_dict(cls, data: Mapping[str, Any] | None = None, **changes):
        """A config from a mapping of settings (plus keyword changes); unknown names are an error.

        Raises
        ------
        ConfigError
            An unknown setting (named, with the known ones) or a value out of range.
        """
        if data is not None and not isinstance(data, Mapping):
            raise ConfigError(f"{cls.__name__} settings must be a mapping of names to values, got "
                              f"{type(data).__name__}")
        merged = {**dict(data or {}), **changes}
        cls._check_names(merged)
        return cls(**merged)


#: The base of every config: frozen dataclasses whose fields are :func:`setting` s, validated
#: when made. Plug-in solvers build their configs on it.
Settings = _Validated


@dataclass(frozen=True)
class PluginConfig(_Validated):
    """The config of a plug-in solver that declares none: the objective only."""

    objective: str = setting("length", choices=("length",), help="length")


#: What gavns+ changes from GAVNS by default, each measured in benchmarks/ga.py.
GAVNS_PLUS_DEFAULTS = {"vns_individuals": 10, "growing_blocks": True, "construction_backtracks": 1000,
                       "vns_moves": "best-block"}

#: Upper bounds of the sizes a user may ask for (each refused with one line above it).
MAX_SEEDS = 100_000
MAX_POINTS = 2_000_000
#: Bytes of chromosomes (population x points) a metaheuristic may hold.
MAX_POPULATION_BYTES = 2 << 30
MAX_POPULATION = 100_000
MAX_GENERATIONS = 10_000_000
MAX_LABELS = 2_000_000_000


@dataclass(frozen=True)
class ExactConfig(_Validated):
    """Settings of :func:`uavplan.solvers.exact.solve_exact`."""

    objective: str = setting("length", choices=route_objectives(), help=", ".join(route_objectives()))
    max_labels: int = setting(50_000_000, low=1, high=MAX_LABELS, integer=True,
                              help="label limit of each label-setting run")
    max_partial_routes: int = setting(5_000_000, low=1, high=MAX_LABELS, integer=True,
                                      help="partial routes the turn-aware proof may expand")
    max_critical: int = setting(62, low=0, high=62, integer=True,
                                help="points made elementary before giving up (DSSR)")
    legs: str = setting("auto", choices=("auto", "kdtree", "matrix"), help="candidate-leg construction")
    restrict: str = setting("auto", choices=("auto", "always", "never"),
                            help="solve inside the ellipsoid |A-p| + |p-B| <= U, doubling U until a route is "
                                 "found (auto: fields of 2,000 points or more, length and robust objectives)")
    max_front_levels: int = setting(10_000, low=1, integer=True, help="reliability front: most levels walked")


#: The most labels the adaptive policy search may create (memory follows its largest relaxation).
MAX_POLICY_LABELS = 50_000_000


@dataclass(frozen=True)
class AdaptiveConfig(_Validated):
    """Settings of the adaptive policy search (:mod:`uavplan.solvers.exact.adaptive`)."""

    objective: str = setting("adaptive", choices=("adaptive",), help="adaptive")
    allow_revisits: bool = setting(False, choices=(True, False),
                                   help="let a branch visit a point again (a failed point retried, each visit's "
                                        "outcome independent); by default every branch visits a point once")
    max_labels: int = setting(4_000_000, low=1, high=MAX_POLICY_LABELS, integer=True,
                              help="labels of all relaxations together; the tree search that closes them may use "
                                   "five states per label, at most 60,000,000")
    max_critical: int = setting(60, low=0, high=62, integer=True,
                                help="points remembered (made elementary) before giving up")


@dataclass(frozen=True)
class GAConfig(_Validated):
    """Settings of the plain GA (paper section 4 defaults)."""

    population: int = setting(100, low=2, high=MAX_POPULATION, integer=True,
                              help="individuals in the population (the paper's section 4: 100)")
    pool_size: int = setting(100, low=2, high=MAX_POPULATION, integer=True,
                             help="parents chosen by linear-rank selection each generation, each pair crossed "
                                  "into two children (the paper: 100)")
    generations: int = setting(500, low=0, high=MAX_GENERATIONS, integer=True,
                               help="generations evolved (the paper: 500)")
    crossover_probability: float = setting(0.8, low=0.0, high=1.0,
                                           help="probability Pc that a pair of parents is crossed (single-point "
                                                "crossover; the paper: 0.8)")
    mutation_probability: float = setting(0.25, low=0.0, high=1.0,
                                          help="probability Pm that a child is mutated (the paper: 0.25; with "
                                               "common_mutation=bitflip, of each gene)")
    penalty: float = setting(1e7, low=0.0, low_open=True, high=1e300,
                             help="M of the fitness length + (1 - P) * M: what an infeasible route pays, so "
                                  "that every feasible route ranks first")
    elitism: int = setting(2, low=0, high=MAX_POPULATION, integer=True,
                           help="best parents kept (jMetal 5 generational GA keeps 2)")
    gene_order: str = setting("projection", choices=("file", "projection"),
                              help="chromosome gene order for crossover: projection (genes in the order the route "
                                   "visits points, section 3.1's projection order; default) or file (x_i = point i "
                                   "of the file, uavplan 0.1.0)")
    objective: str = setting("length", choices=metaheuristic_objectives(),
                             help="what fitness minimises: length (the paper), or reliability (the most probable "
                                  "arrival first, then length; fields with unreliable points)")
    time_limit: float = setting(0.0, low=0.0, high=1e9, since="0.2.0",
                                help="stop after the generation that passes this many seconds (0: no limit); the "
                                     "result says it stopped on time, and is then not reproducible from its seed")
    # Readings of what the paper leaves open (docs/paper-reading.md; measured by uavplan bench paper).
    initial_population: str = setting("feasible", choices=("drawn", "feasible"), since="0.2.0", legacy="drawn",
                                      help="drawn: each individual constructed once, kept if the construction meets a "
                                           "dead end; feasible: drawn again until it reaches B (section 3.2's "
                                           "'initial feasible solutions'), at most 1,000 draws")
    replacement: str = setting("generational", choices=("generational", "plus"), since="0.2.0",
                               help="generational: the children and the elitism best parents, best N survive "
                                    "(jMetal 5's generational GA); plus: parents and children together (mu + lambda)")
    common_mutation: str = setting("gene", choices=("gene", "route", "bitflip"), since="0.2.0",
                                   help="gene: flip one random correction gene; route: flip one point of the route "
                                        "(remove it); bitflip: jMetal's BitFlipMutation, every correction gene "
                                        "flipped with the mutation probability")


@dataclass(frozen=True)
class GAVNSConfig(GAConfig):
    """Settings of GAVNS: the GA's, plus the variable neighbourhood search and the options of
    the improved variant (off in the faithful algorithm)."""

    vns: bool = setting(True, choices=(True, False),
                        help="the variable neighbourhood search on the best individual after each generation; "
                             "false leaves GAVNS's generational loop with its reselected mutation only")
    vns_individuals: int = setting(1, low=1, high=MAX_POPULATION, integer=True,
                                   help="individuals through VNS each generation: the paper's 1 (the best), "
                                        "gavns+ the best distinct ones not yet searched")
    construction_backtracks: int = setting(0, low=0, high=MAX_LABELS, integer=True,
                                           help="gavns+: steps back allowed when the initial construction meets a "
                                                "dead end (0: the paper's construction)")
    growing_blocks: bool = setting(False, choices=(True, False),
                                   help="gavns+: VNS also replaces 1-3 points by one point more (N7-N9)")
    neighbourhoods: tuple[str, ...] | None = setting(None, names=True,
                                                     help="VNS neighbourhoods in order, names from N1-N9 (N1-N6: the "
                                                          "paper's, replace 1-3 points by 1-3 points; N7-N9: 1-3 by "
                                                          "one more); default: N1-N6, with growing_blocks N1-N9; "
                                                          "--set neighbourhoods=N1,N4")
    exact_local_search: bool = setting(False, choices=(True, False),
                                       help="gavns+: exact label setting restricted to the best route's neighbourhood")
    local_search_radius: float = setting(3000.0, low=0.0, low_open=True, high=1e9,
                                         help="gavns+: corridor radius (m) of the exact local search")
    stall_generations: int = setting(0, low=0, high=MAX_GENERATIONS, integer=True,
                                     help="stop after this many generations without improvement (0: never)")
    vns_moves: str = setting("sampled", choices=("best-block", "sampled"), since="0.2.0", legacy="best-block",
                             help="best-block: each neighbourhood's best block at the first improving position; "
                                  "sampled: Algorithm 2 read literally, one random feasible neighbour per "
                                  "neighbourhood, back to N1 when it improves")
    vns_attempts: int = setting(50, low=1, high=1_000_000, integer=True, since="0.2.0",
                                help="sampled VNS: draws to find a feasible neighbour before moving on")
    vns_result: str = setting("replace", choices=("replace", "add"), since="0.2.0",
                              help="replace: the improved route takes the searched individual's place; add: it "
                                   "takes the worst individual's, the searched one stays")
    reselect_position: str = setting("route", choices=("route", "gene"), since="0.2.0",
                                     help="reselected mutation's position1: a point of the route (route), or any "
                                          "correction gene, a point off the route then swapped in for a route point "
                                          "of its type whose predecessor reaches it (gene)")

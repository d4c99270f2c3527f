"""Solver settings as frozen dataclasses, validated in one place.

Each setting declares its rule in the field's metadata (``choices``, ``low``/``high``, ``integer``);
:func:`validate` checks them all when a config is built, raising
:class:`~uavplan.errors.ConfigError` with the setting's name. Constructors store values only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any

from .errors import ConfigError

__all__ = [
    "OBJECTIVES",
    "ExactConfig",
    "GAConfig",
    "GAVNSConfig",
    "validate",
    "setting",
]

#: Objectives the solvers understand.
OBJECTIVES = ("length", "corrections", "pareto", "robust", "robust-corrections", "reliability")


def setting(default: Any, *, low: float | None = None, high: float | None = None, integer: bool = False,
            choices: tuple | None = None, low_open: bool = False, help: str = "") -> Any:
    """A dataclass field with its validation rule."""
    return field(default=default, metadata={
        "low": low, "high": high, "integer": integer, "choices": choices, "low_open": low_open, "help": help,
    })


def validate(config: Any) -> None:
    """Check every field of a config dataclass against its declared rule."""
    name = type(config).__name__
    for item in fields(config):
        rule = item.metadata
        if not rule:
            continue
        value = getattr(config, item.name)
        if rule.get("choices") is not None:
            if value not in rule["choices"]:
                raise ConfigError(f"{name}.{item.name} must be one of {', '.join(map(str, rule['choices']))}; got {value!r}")
            continue
        if value is None:
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{name}.{item.name} must be a number, got {value!r}")
        if rule.get("integer") and int(value) != value:
            raise ConfigError(f"{name}.{item.name} must be an integer, got {value!r}")
        if isinstance(value, float) and not math.isfinite(value) and rule.get("high") is not None:
            raise ConfigError(f"{name}.{item.name} must be finite, got {value!r}")
        low, high = rule.get("low"), rule.get("high")
        if low is not None and (value < low or (rule.get("low_open") and value == low)):
            bound = f"> {low}" if rule.get("low_open") else f">= {low}"
            raise ConfigError(f"{name}.{item.name} must be {bound}, got {value!r}")
        if high is not None and value > high:
            raise ConfigError(f"{name}.{item.name} must be <= {high}, got {value!r}")


class _Validated:
    def __post_init__(self) -> None:
        validate(self)

    def replace(self, **changes):
        return replace(self, **changes)

    def as_dict(self) -> dict[str, Any]:
        return {item.name: getattr(self, item.name) for item in fields(self)}


@dataclass(frozen=True)
class ExactConfig(_Validated):
    """Settings of :func:`uavplan.solvers.exact.solve_exact`."""

    objective: str = setting("length", choices=OBJECTIVES,
                             help="length, corrections, pareto, robust, robust-corrections or reliability")
    max_labels: int = setting(50_000_000, low=1, integer=True, help="label limit of each label-setting run")
    max_partial_routes: int = setting(5_000_000, low=1, integer=True,
                                      help="partial routes the turn-aware proof may expand")
    max_critical: int = setting(62, low=0, high=62, integer=True,
                                help="points made elementary before giving up (DSSR)")
    legs: str = setting("auto", choices=("auto", "kdtree", "matrix"), help="candidate-leg construction")
    restrict: str = setting("auto", choices=("auto", "always", "never"),
                            help="solve inside the ellipsoid |A-p| + |p-B| <= U, doubling U until a route is "
                                 "found (auto: fields of 2,000 points or more, length and robust objectives)")
    max_front_levels: int = setting(10_000, low=1, integer=True, help="reliability front: most levels walked")


@dataclass(frozen=True)
class GAConfig(_Validated):
    """Settings of the plain GA (paper section 4 defaults)."""

    population: int = setting(100, low=2, integer=True)
    pool_size: int = setting(100, low=2, integer=True)
    generations: int = setting(500, low=0, integer=True)
    crossover_probability: float = setting(0.8, low=0.0, high=1.0)
    mutation_probability: float = setting(0.25, low=0.0, high=1.0)
    penalty: float = setting(1e7, low=0.0, low_open=True)
    elitism: int = setting(2, low=0, integer=True, help="best parents kept (jMetal 5 generational GA keeps 2)")
    gene_order: str = setting("file", choices=("file", "projection"),
                              help="chromosome gene order for crossover: file (the paper's x_i = point i) or "
                                   "projection on AB")
    objective: str = setting("length", choices=("length", "reliability"))


@dataclass(frozen=True)
class GAVNSConfig(GAConfig):
    """Settings of GAVNS: the GA's, plus the variable neighbourhood search and the options of
    the improved variant (off in the faithful algorithm)."""

    vns: bool = setting(True, choices=(True, False))
    vns_individuals: int = setting(1, low=1, integer=True,
                                   help="individuals through VNS each generation: the paper's 1 (the best), "
                                        "gavns+ the best distinct ones not yet searched")
    construction_backtracks: int = setting(0, low=0, integer=True,
                                           help="gavns+: steps back allowed when the initial construction meets a "
                                                "dead end (0: the paper's construction)")
    growing_blocks: bool = setting(False, choices=(True, False),
                                   help="gavns+: VNS also replaces 1-3 points by one point more (N7-N9)")
    exact_local_search: bool = setting(False, choices=(True, False),
                                       help="gavns+: exact label setting restricted to the best route's neighbourhood")
    local_search_radius: float = setting(3000.0, low=0.0, low_open=True,
                                         help="gavns+: corridor radius (m) of the exact local search")
    stall_generations: int = setting(0, low=0, integer=True,
                                     help="stop after this many generations without improvement (0: never)")

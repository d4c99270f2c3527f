"""Objectives, each defined once.

An :class:`Objective` says what is optimised, independently of the algorithm that optimises
it: the label resources of the exact search (corrections counted, unreliable corrections all
failing), which end of a front is the answer, whether the result carries a front and what its
entries are, which exact method solves it (a ``module:function`` reference, imported only when
used), and how a metaheuristic evaluates a route for it (an evaluation mode of the shared
kernels, or None where a metaheuristic cannot pursue it). The solvers, the JSON and console
output and the command line all read these definitions; a new objective is one entry here
plus its kernel.

Examples
--------
>>> from uavplan.objectives import OBJECTIVES, objective
>>> list(OBJECTIVES)
['length', 'corrections', 'pareto', 'robust', 'robust-corrections', 'reliability']
>>> objective("robust").failing
True
>>> objective("reliability").front
'reliability'
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Callable

from .errors import known

__all__ = ["Objective", "OBJECTIVES", "objective", "metaheuristic_objectives",
           "EVALUATION_NOMINAL", "EVALUATION_ALL_FAIL", "EVALUATION_DISTRIBUTION"]

#: Evaluation modes of the route kernels (solvers.primitives.propagate): every correction
#: succeeds; every unreliable correction fails; the distribution of both outcomes.
EVALUATION_NOMINAL, EVALUATION_ALL_FAIL, EVALUATION_DISTRIBUTION = 0, 1, 2

_LABELS = "uavplan.solvers.exact.labels:solve_labels"
_FRONT = "uavplan.solvers.exact.front:solve_reliability_front"


@dataclass(frozen=True)
class Objective:
    """One objective.

    Attributes
    ----------
    name : str
        As the command line and the JSON spell it.
    summary : str
        One line for help texts.
    failing : bool
        Every unreliable correction fails in the search (success probability 1).
    counts : bool
        Corrections are a label resource (fewest corrections, or the front over them).
    prefer : {"length", "corrections"}
        With ``counts``, which end of the (corrections, length) front is the answer.
    front : {None, "corrections", "reliability"}
        The result carries a front of (corrections, length) or (probability, length) points.
    exact : str
        ``module:function`` of the exact method, ``function(instance, config, objective)``.
    evaluation : int or None
        How GA/GAVNS evaluate a route (an ``EVALUATION_*`` mode; fitness is
        ``length + (1 - P) * penalty``), None if they cannot pursue this objective.
    turn_aware : bool
        The exact method proves optima with a turning radius too.
    """

    name: str
    summary: str
    failing: bool = False
    counts: bool = False
    prefer: str = "length"
    front: str | None = None
    exact: str = _LABELS
    evaluation: int | None = None
    turn_aware: bool = True

    def exact_method(self) -> Callable:
        """The exact method, imported on first use."""
        module, _, function = self.exact.partition(":")
        return getattr(importlib.import_module(module), function)

    @property
    def metaheuristic(self) -> bool:
        """Whether GA and GAVNS can pursue this objective."""
        return self.evaluation is not None


#: The objectives, in the order the command line lists them.
OBJECTIVES: dict[str, Objective] = {item.name: item for item in (
    Objective("length", "the shortest feasible route", evaluation=EVALUATION_NOMINAL),
    Objective("corrections", "the fewest corrections, ties broken by length", counts=True, prefer="corrections"),
    Objective("pareto", "every non-dominated (corrections, length) pair with its route", counts=True,
              front="corrections"),
    Objective("robust", "the shortest route with success probability 1 (every unreliable correction may fail)",
              failing=True),
    Objective("robust-corrections", "the fewest corrections among the robust routes, then the shortest",
              failing=True, counts=True, prefer="corrections"),
    Objective("reliability", "the exact (success probability, length) front: every achievable probability with "
              "the shortest route reaching it", front="reliability", exact=_FRONT,
              evaluation=EVALUATION_DISTRIBUTION, turn_aware=False),
)}


def objective(name: str | Objective) -> Objective:
    """The :class:`Objective` called ``name`` (an Objective is returned as it is).

    Raises
    ------
    ConfigError
        For an unknown name (the message lists the known ones).
    """
    if isinstance(name, Objective):
        return name
    return known(OBJECTIVES, name, "objective")


def metaheuristic_objectives() -> tuple[str, ...]:
    """Names of the objectives GA and GAVNS can pursue."""
    return tuple(name for name, item in OBJECTIVES.items() if item.metaheuristic)

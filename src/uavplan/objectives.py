"""Objectives, each defined once.

An :class:`Objective` says what is optimised, independently of the algorithm that optimises
it: the label resources of the exact search (corrections counted, unreliable corrections all
failing), which end of a front is the answer, whether the result carries a front and what its
entries are, whether the answer is a policy rather than a route, and how a metaheuristic
evaluates a route for it (an evaluation mode of the shared kernels, or None where a
metaheuristic cannot pursue it). Which method solves which objective is the solver registry's
business (:mod:`uavplan.solvers.registry`); the solvers, the JSON and console output and the
command line read these definitions. A new objective is one entry here, one entry in the
registry, and its method.

Examples
--------
>>> from uavplan.objectives import OBJECTIVES, objective
>>> list(OBJECTIVES)
['length', 'corrections', 'pareto', 'robust', 'robust-corrections', 'reliability', 'adaptive']
>>> objective("robust").failing
True
>>> objective("reliability").front
'reliability'
>>> route_objectives()
('length', 'corrections', 'pareto', 'robust', 'robust-corrections', 'reliability')
"""

from __future__ import annotations

from dataclasses import dataclass

from .errors import known

__all__ = ["Objective", "OBJECTIVES", "objective", "metaheuristic_objectives", "route_objectives",
           "EVALUATION_NOMINAL", "EVALUATION_ALL_FAIL", "EVALUATION_DISTRIBUTION"]

#: Evaluation modes of the route kernels (``propagate`` in src/core/core.hpp): every correction
#: succeeds; every unreliable correction fails; the distribution of both outcomes.
EVALUATION_NOMINAL, EVALUATION_ALL_FAIL, EVALUATION_DISTRIBUTION = 0, 1, 2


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
    evaluation : int or None
        How GA/GAVNS evaluate a route (an ``EVALUATION_*`` mode; fitness is
        ``length + (1 - P) * penalty``), None if they cannot pursue this objective.
    policy : bool
        The answer is an adaptive policy (a decision tree of routes), not one route.
    """

    name: str
    summary: str
    failing: bool = False
    counts: bool = False
    prefer: str = "length"
    front: str | None = None
    evaluation: int | None = None
    policy: bool = False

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
              "the shortest route reaching it", front="reliability", evaluation=EVALUATION_DISTRIBUTION),
    Objective("adaptive", "the optimal adaptive policy: the highest probability of arriving, then the least expected "
              "length, the next point chosen after each correction's outcome", policy=True),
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


def route_objectives() -> tuple[str, ...]:
    """Names of the objectives whose answer is a route (or a front of routes), not a policy."""
    return tuple(name for name, item in OBJECTIVES.items() if not item.policy)

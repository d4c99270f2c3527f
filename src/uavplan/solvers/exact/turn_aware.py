"""Turn-aware optima with a proof: an incumbent from two heuristics, then the branch and bound
of :mod:`.branch_kernel` (one proof per correction budget for the corrections objectives).

The leg length depends on the heading, which depends on the whole route so far, so labels
cannot be compared soundly. A label setting that carries headings but compares labels as if
straight gives a good route; the straight optimum flown turn-aware gives another. The better
is the incumbent of a best-first branch and bound over elementary partial routes whose key is
the flown length plus a cost-to-go of the last point given its heading and uncorrected error:
the larger of the exact straight cost-to-go (:mod:`.bound`) and the turn-aware one of
:mod:`.turn_bound`, which adds a floor on every turn the suffix must fly (built only when the
straight bound alone has not closed the proof within :data:`QUICK_PROOF` partial routes). Both
bounds hold in the turn-aware model, so the search proves optimality when the smallest key
reaches the incumbent. If the partial-route limit stops it first, ``optimal`` is False and
``lower_bound`` the proven bound.
"""

from __future__ import annotations

import math

import numpy as np

from ...config import ExactConfig
from ...instance import Instance
from ...objectives import objective as objective_named
from ..field import compiled_field
from ..status import STATUS_DONE
from ..result import Result
from .bound import StraightBound, straight_bound
from .restrict import restricting
from .branch_kernel import branch_and_bound, no_turn_table
from .search import corrections_of, forward, infeasible_reason, repeated, route_result
from .turn_bound import TurnBound, turn_bound, uses_turn_floors

__all__ = ["solve_branch_and_bound", "prove", "LazyTurnBound", "QUICK_PROOF"]


#: Partial routes the straight bound alone may expand before the turn floors are built: most
#: proofs close long before (the official datasets after 10 and 13), and the floors' searches
#: cost more than such a proof.
QUICK_PROOF = 20_000


class LazyTurnBound:
    """The turn-aware cost-to-go of :func:`.turn_bound.turn_bound`, built on first use."""

    def __init__(self, instance: Instance, bound: StraightBound, cut: float, config: ExactConfig):
        self._arguments = (instance, bound, cut, config)
        self._built: TurnBound | None = None

    @property
    def applies(self) -> bool:
        """Whether there are floors to build: the exact turn model and a finite cut."""
        instance, _, cut, _ = self._arguments
        return uses_turn_floors(instance) and math.isfinite(cut)

    def get(self) -> TurnBound:
        if self._built is None:
            self._built = turn_bound(*self._arguments)
        return self._built

    @property
    def labels(self) -> int:
        """Labels its search created (0 if it was never needed)."""
        return self._built.labels if self._built is not None else 0


def prove(instance: Instance, config: ExactConfig, bound: StraightBound, robust: bool, upper_bound: float,
          max_corrections: int | None = None, turns: LazyTurnBound | None = None):
    """Run the branch and bound; returns ``(route, best, lower, expanded, created, status)``.

    With ``turns``: first with the straight bound alone, up to :data:`QUICK_PROOF` partial
    routes; if that does not close, again with the turn floors as well.
    """
    limit = instance.n + 1 if max_corrections is None else int(max_corrections)
    table = bound.table(use_count=bound.with_count and max_corrections is not None)
    field = compiled_field(instance, config.legs)
    cap = int(config.max_partial_routes)
    straight_only = no_turn_table(instance.n)
    if turns is None or not turns.applies:  # no floors: one pass, not the quick one twice
        return branch_and_bound(field, table, straight_only, bool(robust), limit, float(upper_bound), cap)
    quick = branch_and_bound(field, table, straight_only, bool(robust), limit, float(upper_bound), min(cap, QUICK_PROOF))
    if quick[5] == STATUS_DONE or cap <= QUICK_PROOF:
        return quick
    route, best, lower, expanded, created, status = branch_and_bound(field, table, turns.get().table, bool(robust),
                                                                     limit, float(quick[1]), cap)
    if not route.size:  # nothing shorter than what the quick pass found
        route = quick[0]
    return route, best, lower, quick[3] + expanded, quick[4] + created, status


def _flown_length(instance: Instance, path, robust: bool) -> float | None:
    """Flown length of a path of row indices if feasible (all unreliable failing if robust)."""
    from ...route import evaluate_route

    ids = [int(instance.ids[p]) for p in path]
    failures = [i for i, p in zip(ids, path) if robust and instance.unreliable[p]]
    evaluation = evaluate_route(instance, ids, failures=failures, probability=False)
    return evaluation.length if evaluation.feasible else None


def _incumbent(instance: Instance, config: ExactConfig, robust: bool, max_corrections: int | None, stats: dict):
    """The better of the turn-aware label setting (unconstrained only) and the straight
    optimum under the budget, both flown turn-aware: ``(path, length)``."""
    best_path, best_length = None, math.inf
    if max_corrections is None:
        heuristic = forward(instance, config, track_count=False, robust=robust)
        stats["heuristic_labels"] = heuristic.created
        for path in heuristic.paths:
            if not repeated(path):
                length = _flown_length(instance, path, robust)
                if length is not None and length < best_length:
                    best_path, best_length = path, length
    straight = instance.with_options(turn_radius=0.0, initial_heading=None)
    straight_search = forward(straight, config, track_count=max_corrections is not None, robust=robust)
    for path in straight_search.paths:
        if max_corrections is not None and corrections_of(instance, path) > max_corrections:
            continue
        length = _flown_length(instance, path, robust)
        if length is not None and length < best_length:
            best_path, best_length = path, length
    return best_path, best_length


def _margin(upper: float) -> float:
    """The bound's cut-off a little above ``upper`` (rounding must not cut the optimum)."""
    return upper * (1 + 1e-9) + 1e-6 if math.isfinite(upper) else math.inf


def _shortest(instance: Instance, config: ExactConfig, name: str, robust: bool) -> Result:
    stats: dict = {}
    path, upper = _incumbent(instance, config, robust, None, stats)
    bound = straight_bound(instance, upper_bound=_margin(upper), config=config)
    turns = LazyTurnBound(instance, bound, _margin(upper), config)
    route, best, lower, expanded, nodes, status = prove(instance, config, bound, robust, upper, turns=turns)
    stats.update({"bound_labels": bound.labels, "turn_bound_labels": turns.labels,
                  "partial_routes_expanded": int(expanded), "partial_routes_created": int(nodes),
                  "incumbent_m": upper})
    if route.size:
        path, upper = list(route), float(best)
    proven = status == STATUS_DONE
    if path is None:
        if proven:
            return Result.infeasible("exact", name, infeasible_reason(instance, robust), optimal=True, stats=stats)
        return Result.infeasible("exact", name, "partial-route limit reached before any route", optimal=False,
                                 lower_bound=float(lower), stats=stats)
    return route_result(instance, path, upper, name, proven, upper if proven else float(lower), stats=stats,
                        evaluations=int(nodes))


@restricting
def solve_branch_and_bound(instance: Instance, config: ExactConfig, rng: np.random.Generator | None = None) -> Result:
    """Turn-aware optimum of a label-setting objective, with its proof (the registry's
    ``branch-and-bound`` method; ``rng`` is unused).

    For the corrections and Pareto objectives: one proof per correction budget, from the
    straight model's fewest corrections upwards, until the budget allows the unconstrained
    optimum.
    """
    objective = objective_named(config.objective)
    name, robust = objective.name, objective.failing
    if not objective.counts:
        return _shortest(instance, config, name, robust)
    straight = instance.with_options(turn_radius=0.0, initial_heading=None)
    straight_front = forward(straight, config, track_count=True, robust=robust)
    if not straight_front.paths:
        return Result.infeasible("exact", name, infeasible_reason(instance, robust), optimal=True)
    fewest_straight = min(corrections_of(instance, p) for p in straight_front.paths)  # a lower bound
    unconstrained = _shortest(instance, config, name, robust)  # the same objective, corrections not counted
    if not unconstrained.feasible:
        return unconstrained.with_changes(objective=name)
    budgets = range(fewest_straight, unconstrained.corrections)
    incumbents = {budget: _incumbent(instance, config, robust, budget, {}) for budget in budgets}
    # The bound may drop suffixes only above the longest length any budget still needs.
    needed = [length for _, length in incumbents.values()]
    ceiling = max(needed + [unconstrained.length]) if all(map(math.isfinite, needed)) else math.inf
    bound = straight_bound(instance, with_count=True, upper_bound=_margin(ceiling), config=config)
    turns = LazyTurnBound(instance, bound, _margin(ceiling), config)
    entries: list[Result] = []
    all_proven = bool(unconstrained.optimal)
    expanded_total = int(unconstrained.stats.get("partial_routes_expanded", 0))
    for budget in list(budgets) + [unconstrained.corrections]:
        if budget == unconstrained.corrections:
            entry = unconstrained.with_changes(objective=name)
        else:
            path, upper = incumbents[budget]
            route, best, lower, expanded, nodes, status = prove(instance, config, bound, robust,
                                                                upper if path is not None else math.inf, budget,
                                                                turns)
            expanded_total += int(expanded)
            if route.size:
                path, upper = list(route), float(best)
            proven = status == STATUS_DONE
            all_proven &= proven
            if path is None:
                continue
            entry = route_result(instance, path, upper, name, proven, upper if proven else float(lower))
        if not entries or entry.length < entries[-1].length - 1e-9:
            entries.append(entry)
        if objective.prefer == "corrections":
            break
    stats = {"partial_routes_expanded": expanded_total, "bound_labels": bound.labels, "turn_bound_labels": turns.labels}
    if objective.prefer == "corrections":
        return entries[0].with_changes(stats=stats)
    front = tuple(sorted((e.with_changes(optimal=all_proven and e.optimal) for e in entries), key=lambda r: r.length))
    return front[0].with_changes(front=front, stats=stats, optimal=all_proven)

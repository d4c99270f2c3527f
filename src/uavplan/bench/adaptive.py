"""Adaptive policies (issue 15): the exact optimal policy on both datasets, without and with
revisits, against the robust fixed route and the shortest route, with the tree's size."""

from __future__ import annotations

from .common import dataset, print_rows, timed


def run(repeats: int = 1) -> list[dict]:
    from uavplan.config import ExactConfig
    from uavplan.solvers.exact import solve_exact
    from uavplan.solvers.exact.adaptive import solve_adaptive

    rows = []
    for number in (1, 2):
        instance = dataset(number, 0.0)
        robust = solve_exact(instance, ExactConfig(objective="robust"))
        shortest = solve_exact(instance)
        for revisits in (False, True):
            median, best, found = timed(lambda: solve_adaptive(instance, allow_revisits=revisits), repeats)
            outcome = found.evaluation
            if outcome is None:  # not proven: the search stopped at its label limit
                rows.append({"case": f"dataset {number}, adaptive, {'revisits allowed' if revisits else 'no revisits'}",
                             "median_s": median, "min_s": best, "optimal": found.optimal, "message": found.message,
                             "labels": found.labels, "critical_points": found.critical, "tree_states": found.tree_states,
                             "proven_lower_bound_m": found.lower_bound, "upper_bound_m": found.upper_bound,
                             "robust_route_m": robust.length, "shortest_route_m": shortest.length})
                continue
            rows.append({"case": f"dataset {number}, adaptive, {'revisits allowed' if revisits else 'no revisits'}",
                         "median_s": median, "min_s": best, "optimal": found.optimal,
                         "success_probability": outcome.probability, "expected_length_m": outcome.expected_length,
                         "worst_case_length_m": outcome.worst_case_length,
                         "all_success_length_m": outcome.nominal_length, "nodes": outcome.nodes,
                         "branches": outcome.branches, "labels": found.labels, "critical_points": found.critical,
                         "tree_states": found.tree_states,
                         "robust_route_m": robust.length, "shortest_route_m": shortest.length,
                         "saving_vs_robust_m": robust.length - outcome.expected_length})
    return rows


if __name__ == "__main__":
    print_rows("adaptive policies", run())

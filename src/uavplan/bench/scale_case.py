"""One scale measurement in a fresh process (so that its peak memory is its own).

    python -m uavplan.bench.scale_case --family dense --points 10000 --solver exact [--radius 200]

Prints one JSON object: wall time of the solve (candidate legs included), labels created,
partial routes, peak resident memory, the result.
"""

from __future__ import annotations

import argparse
import json
import resource
import time


def _warm_up() -> None:
    from uavplan.experiments.generate import generate_field
    from uavplan.solvers import make_config, solve

    field = generate_field(200, 1).instance
    for radius in (0.0, 200.0):
        solve("exact", field.with_options(turn_radius=radius))
    solve("gavns", field, make_config("gavns", generations=2, population=4, pool_size=4), seed=0)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--family", required=True, choices=("dense", "long", "official"))
    parser.add_argument("--points", type=int, default=0)
    parser.add_argument("--dataset", type=int, default=1)
    parser.add_argument("--solver", required=True, choices=("exact", "gavns"))
    parser.add_argument("--radius", type=float, default=0.0)
    args = parser.parse_args()
    from uavplan.experiments.generate import generate_field
    from uavplan.solvers import make_config, solve

    _warm_up()
    baseline = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    if args.family == "official":
        from uavplan.bench.common import dataset

        instance = dataset(args.dataset)
    else:
        instance = generate_field(args.points, 1, layout="box" if args.family == "dense" else "corridor").instance
    instance = instance.with_options(turn_radius=args.radius)  # a fresh object: legs are built inside the timing
    start = time.perf_counter()
    if args.solver == "exact":
        result = solve("exact", instance)
    else:
        result = solve("gavns", instance, make_config("gavns"), seed=0)
    seconds = time.perf_counter() - start
    print(json.dumps({
        "n": instance.n, "seconds": seconds, "length_m": result.length, "corrections": result.corrections,
        "optimal": result.optimal, "labels": result.stats.get("labels_created", result.stats.get("heuristic_labels")),
        "partial_routes": result.stats.get("partial_routes_expanded"), "evaluations": result.evaluations,
        "restricted_points": result.stats.get("restricted_points"),
        "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, "baseline_mb": baseline,
    }))


if __name__ == "__main__":
    main()

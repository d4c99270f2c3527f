"""Unreliable points (issue 6): robust exact planning and the exact (probability, length)
front on both datasets, straight and at R = 200 m (issue 15), in process after warm-up, with
the front's points listed."""

from __future__ import annotations

from .common import dataset, exact_cases, print_rows, timed


def run(repeats: int = 5) -> list[dict]:
    from uavplan.config import ExactConfig
    from uavplan.solvers.exact import solve_exact

    rows = []
    for number in (1, 2):
        for case, median, best, result in exact_cases(("robust", "robust-corrections"), repeats, numbers=(number,)):
            rows.append({"case": case, "median_s": median, "min_s": best, "length_m": result.length,
                         "corrections": result.corrections, "success_probability": result.success_probability,
                         "optimal": result.optimal})
        for radius in (0.0, 200.0):
            instance = dataset(number, radius)
            median, best, result = timed(lambda: solve_exact(instance, ExactConfig(objective="reliability")),
                                         repeats)
            model = "R = 200 m" if radius else "straight"
            points = f"{len(result.front)} point{'s' if len(result.front) != 1 else ''}"
            rows.append({"case": f"dataset {number}, {model}, reliability front ({points})",
                         "median_s": median, "min_s": best, "length_m": result.length,
                         "success_probability": result.success_probability, "optimal": result.optimal,
                         "labels": result.stats["labels_created"]})
            for rank, entry in enumerate(result.front, start=1):
                rows.append({"case": f"  dataset {number}, {model}, front point {rank}", "length_m": entry.length,
                             "corrections": entry.corrections, "success_probability": entry.success_probability,
                             "route": " ".join(map(str, entry.route))})
    from uavplan.experiments.generate import generate_field

    for layout in ("box", "corridor"):  # issue 15: < 60 s each
        instance = generate_field(10_000, 1, unreliable_share=0.15, layout=layout).instance
        median, best, result = timed(lambda: solve_exact(instance, ExactConfig(objective="reliability")), 1)
        points = f"{len(result.front)} point{'' if len(result.front) == 1 else 's'}"
        rows.append({"case": f"generated {layout} 10,000 points, 15 % unreliable, reliability front ({points})",
                     "median_s": median, "min_s": best,
                     "length_m": result.length, "success_probability": result.success_probability,
                     "optimal": result.optimal, "labels": result.stats["labels_created"]})
    return rows


if __name__ == "__main__":
    print_rows("unreliable points", run())

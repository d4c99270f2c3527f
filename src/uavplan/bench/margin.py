"""The tracking margin (``--tracking-margin M``): what planning for legs flown up to M metres
longer costs in length, on both datasets, straight and at R = 200 m, each proven optimal."""

from __future__ import annotations

from .common import dataset, print_rows, timed

MARGINS = (0.0, 50.0, 200.0, 500.0)


def run(repeats: int = 3) -> list[dict]:
    from uavplan.solvers.exact import solve_exact

    rows = []
    for number in (1, 2):
        for radius in (0.0, 200.0):
            planned = None
            for margin in MARGINS:
                instance = dataset(number, radius).with_options(tracking_margin=margin)
                median, _, result = timed(lambda: solve_exact(instance), repeats)
                planned = result.length if margin == 0 else planned
                rows.append({"case": f"dataset {number}, {'R = 200 m' if radius else 'straight'}",
                             "margin_m": margin, "length_m": result.length if result.feasible else None,
                             "cost_m": result.length - planned if result.feasible else None,
                             "cost_pct": 100 * (result.length - planned) / planned if result.feasible else None,
                             "corrections": result.corrections, "optimal": result.optimal, "median_s": median})
    return rows


if __name__ == "__main__":
    print_rows("tracking margin", run())

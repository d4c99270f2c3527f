"""Scale (issue 5): each solver on the official datasets and on generated fields of two
families, dense (the competition's box with more points) and long (the competition's density
in a corridor as long as the points need), from 1k to 100k points. Reports wall time, peak
memory and labels; writes scale.csv and a log-log plot of time against n (scale.png) with the
fitted growth exponent of each family and solver."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from .common import print_rows

SIZES = (1000, 3000, 10000, 30000, 100000)
CASES = [
    # (family, sizes, solver, radius)
    ("dense", SIZES, "exact", 0.0),
    ("dense", SIZES, "exact", 200.0),
    ("long", SIZES, "exact", 0.0),
    ("long", SIZES, "exact", 200.0),
    ("dense", (1000, 3000, 10000), "gavns", 0.0),
    ("long", (1000, 3000, 10000), "gavns", 0.0),
]


def _measure(arguments: list[str]) -> dict:
    command = [sys.executable, "-m", "uavplan.bench.scale_case", *arguments]
    completed = subprocess.run(command, capture_output=True, text=True, timeout=3600)
    if completed.returncode != 0:
        return {"error": completed.stderr.strip().splitlines()[-1] if completed.stderr else "failed"}
    return json.loads(completed.stdout.strip().splitlines()[-1])


def growth_exponent(sizes, seconds) -> float:
    """Slope of log(time) against log(n), least squares."""
    sizes, seconds = np.asarray(sizes, float), np.asarray(seconds, float)
    keep = np.isfinite(seconds) & (seconds > 0)
    if keep.sum() < 2:
        return float("nan")
    return float(np.polyfit(np.log(sizes[keep]), np.log(seconds[keep]), 1)[0])


def run(out: Path | None = None) -> list[dict]:
    rows = []
    for number in (1, 2):
        for radius in (0.0, 200.0):
            data = _measure(["--family", "official", "--dataset", str(number), "--solver", "exact",
                             "--radius", str(radius)])
            rows.append({"family": f"official dataset {number}", "solver": "exact", "radius_m": radius, **data})
        data = _measure(["--family", "official", "--dataset", str(number), "--solver", "gavns"])
        rows.append({"family": f"official dataset {number}", "solver": "gavns", "radius_m": 0.0, **data})
    for family, sizes, solver, radius in CASES:
        for size in sizes:
            data = _measure(["--family", family, "--points", str(size), "--solver", solver, "--radius", str(radius)])
            rows.append({"family": family, "solver": solver, "radius_m": radius, **data})
    # Growth exponents and the log-log plot.
    fits = []
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, ax = plt.subplots(figsize=(7.5, 5), layout="constrained")
    for family, sizes, solver, radius in CASES:
        series = [r for r in rows if r["family"] == family and r["solver"] == solver and r["radius_m"] == radius
                  and "seconds" in r]
        if not series:
            continue
        n = [r["n"] for r in series]
        seconds = [r["seconds"] for r in series]
        exponent = growth_exponent(n, seconds)
        label = f"{family}, {solver}{', R = 200 m' if radius else ''} (exponent {exponent:.2f})"
        ax.loglog(n, seconds, marker="o", label=label)
        fits.append({"family": family, "solver": solver, "radius_m": radius, "growth_exponent": exponent,
                     "sizes": f"{min(n)}-{max(n)}"})
    ax.set_xlabel("points n")
    ax.set_ylabel("wall time of the solve (s)")
    ax.set_title("uavplan: time against field size")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small")
    out = out or Path("bench-results")
    out.mkdir(parents=True, exist_ok=True)
    figure.savefig(out / "scale.png", dpi=130)
    print_rows("growth exponents of time in n", fits)
    return rows + [{"family": f["family"], "solver": f["solver"], "radius_m": f["radius_m"],
                    "growth_exponent": f["growth_exponent"], "sizes": f["sizes"]} for f in fits]


if __name__ == "__main__":
    print_rows("scale", run())

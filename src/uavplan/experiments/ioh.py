"""A campaign's anytime data in IOHprofiler's format (``campaign export --format ioh``), which
IOHanalyzer and iohinspector read.

IOHprofiler's analyzer format (de Nobel et al. 2024, "IOHexperimenter: benchmarking platform for
iterative optimization heuristics", Evolutionary Computation 32(3)) keeps, per algorithm and
problem, one JSON file of meta-data beside a folder of ``.dat`` files, a table of
``evaluations raw_y`` lines per run, each run starting at evaluation 1 with its header line
repeated. Here a problem is an instance of the campaign (``function_id`` its place in the
campaign, ``function_name`` its label, ``dimension`` its number of points), ``raw_y`` the
shortest feasible route's length (minimised), and a run one seed of an algorithm (its
``instance`` 1: the field is the problem itself). Each run's first line, at evaluation 1, holds
``inf``: no route is known before the first one is evaluated; then one line per generation at
the evaluations counted by the run, with the best length so far (``inf`` while none is
feasible). The layout::

    OUT/ALGORITHM/IOHprofiler_f{id}_{label}.json
    OUT/ALGORITHM/data_f{id}_{label}/IOHprofiler_f{id}_DIM{points}.dat
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

from ..errors import ConfigError

__all__ = ["write_ioh"]

#: The analyzer-format version written (IOHexperimenter's ``version`` key).
IOH_VERSION = "0.3.3"


def _name(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._+-]+", "-", text).strip("-") or "x"


def write_ioh(folder: str | Path, out: str | Path, campaign: str | None = None) -> int:
    """Write the finished runs' histories of the campaign store in ``folder`` into the new
    folder ``out`` in IOHprofiler's format; returns the number of runs written.

    Raises
    ------
    ConfigError
        No store, no campaign of that name, no run with a history, or ``out`` not a new folder.
    """
    from .export import trace_rows

    out = Path(out)
    if out.exists() or out.is_symlink():
        raise ConfigError(f"--out {out}: IOHprofiler data is a folder; give a new one")
    if not out.absolute().parent.is_dir():
        raise ConfigError(f"--out {out}: folder {out.absolute().parent} does not exist")
    rows = trace_rows(folder, campaign)
    if not rows:
        raise ConfigError(f"{folder}: the store holds no run histories to export")
    points = _points(folder)
    runs: dict[tuple, list[dict]] = {}
    for row in rows:
        runs.setdefault((row["campaign"], row["instance"], row["algorithm"], row["seed_index"]), []).append(row)
    instances = sorted({(key[0], key[1]) for key in runs})
    function_id = {item: number for number, item in enumerate(instances, 1)}
    files: dict[Path, str] = {}
    for (campaign_name, instance, algorithm) in sorted({key[:3] for key in runs}):
        fid = function_id[(campaign_name, instance)]
        label = _name(instance)
        dimension = points.get((campaign_name, instance), 0)
        stem = f"f{fid}_{label}"
        data_name = f"data_{stem}/IOHprofiler_f{fid}_DIM{dimension}.dat"
        lines, meta_runs = [], []
        for key in sorted(key for key in runs if key[:3] == (campaign_name, instance, algorithm)):
            trace = sorted(runs[key], key=lambda row: row["generation"])
            lines += ["evaluations raw_y", "1 inf"]
            best, best_evaluations = math.inf, 1
            for row in trace:
                value = row["best_length_m"] if row["best_length_m"] is not None else math.inf
                evaluations = max(2, int(row["evaluations"]))
                lines.append(f"{evaluations} {value!r}" if math.isfinite(value) else f"{evaluations} inf")
                if value < best:
                    best, best_evaluations = value, evaluations
            meta_runs.append({"instance": 1, "evals": max(2, int(trace[-1]["evaluations"])),
                              "best": {"evals": best_evaluations, "x": [], "y": best if math.isfinite(best) else None},
                              "seed_index": key[3], "seed": trace[0]["seed"]})
        meta = {"version": IOH_VERSION, "suite": f"uavplan:{campaign_name}", "function_id": fid,
                "function_name": instance, "maximization": False,
                "algorithm": {"name": algorithm, "info": f"uavplan campaign {campaign_name}"},
                "attributes": ["evaluations", "raw_y"],
                "scenarios": [{"dimension": dimension, "path": data_name, "runs": meta_runs}]}
        files[Path(_name(algorithm)) / f"IOHprofiler_{stem}.json"] = json.dumps(meta, indent=1) + "\n"
        files[Path(_name(algorithm)) / data_name] = "\n".join(lines) + "\n"
    from ..formats.safe_write import write_folder

    write_folder(out, files)
    return len(runs)


def _points(folder) -> dict:
    """Each stored instance's number of points (the problem's dimension)."""
    from .store import Store

    with Store(folder, create=False, readonly=True) as store:
        return {(item["campaign"], item["instance"]):
                sum(1 for line in item["field_csv"].splitlines() if line.strip() and not line.startswith("#")) - 1
                for item in store.instances()}

"""A campaign's runs as a table: CSV (standard library) or Parquet (pyarrow), one row per run.

Columns (also in ``docs/json.md``), in this order:

=====================  ========================================================================
campaign               campaign name
instance               instance label
instance_digest        digest of the instance's points, limits and model options
algorithm              algorithm label (as in the campaign file)
solver                 solver name (ga, gavns, gavns+, exact)
settings_hash          hash of the algorithm's full settings
settings               the algorithm's full settings (JSON)
seed_index             k, the run's place in the seed sequence
seed                   the run's seed (``SeedSequence(root).spawn(seeds)[k]``)
status                 done or failed
feasible               whether a feasible route was found (empty for failed runs)
length_m               the best route's length (empty if none)
corrections            correction points on it
optimal                the solver's optimality claim (exact: true; metaheuristics: empty)
optimum_m              the instance's exact optimum (empty if not computed or none exists)
gap_pct                100 (length - optimum) / optimum
seconds                the run's time
evaluations            objective evaluations (labels for exact)
route                  point ids from A to B, separated by spaces
error                  the failure's last line, for failed runs
=====================  ========================================================================

With ``traces`` (``campaign export --traces``), one row per generation of every run's history
instead, the anytime data (best so far against evaluations and seconds):

=====================  ========================================================================
campaign, instance     as above
algorithm, seed_index  as above
seed                   as above
generation             0 (the initial population) to the run's last
evaluations            objective evaluations up to that generation (the run's own count)
seconds                time into the run at that generation
best_length_m          best feasible length so far (empty while none is feasible)
mean_length_m          the population's mean length (empty where infeasible or not recorded)
feasible_share         share of the population that is feasible
=====================  ========================================================================
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path
from typing import Any

from ..errors import ConfigError

__all__ = ["COLUMNS", "TRACE_COLUMNS", "campaign_rows", "trace_rows", "export_runs"]

COLUMNS = ("campaign", "instance", "instance_digest", "algorithm", "solver", "settings_hash", "settings", "seed_index",
           "seed", "status", "feasible", "length_m", "corrections", "optimal", "optimum_m", "gap_pct", "seconds",
           "evaluations", "route", "error")
TRACE_COLUMNS = ("campaign", "instance", "algorithm", "seed_index", "seed", "generation", "evaluations", "seconds",
                 "best_length_m", "mean_length_m", "feasible_share")


def campaign_rows(folder: str | Path, campaign: str | None = None, every: bool = False) -> list[dict[str, Any]]:
    """The runs stored in ``folder`` (the report's by default, every stored row with
    ``every``), one dictionary per run with :data:`COLUMNS` as keys.

    Raises
    ------
    ConfigError
        No store in ``folder``, or no campaign named ``campaign``.
    """
    from .report import current_runs
    from .store import Store

    with Store(folder, create=False, readonly=True) as store:
        campaigns = store.campaigns()
        if campaign is not None and campaign not in campaigns:
            raise ConfigError(f"{folder}: no campaign named {campaign!r} (stored: {', '.join(campaigns)})")
        optima = {(item["campaign"], item["instance"], item["digest"]): item["optimum_m"]
                  for item in store.instances()}
        rows = []
        for name in [campaign] if campaign else sorted(campaigns):
            stored = store.runs(name)
            for run in stored if every else current_runs(campaigns[name], stored):
                settings = json.loads(run.settings) if run.settings else {}
                optimum = optima.get((run.campaign, run.instance, run.digest))
                done = run.status == "done"
                rows.append({
                    "campaign": run.campaign, "instance": run.instance, "instance_digest": run.digest,
                    "algorithm": run.algorithm, "solver": settings.get("algorithm"), "settings_hash": run.settings_hash,
                    "settings": run.settings, "seed_index": run.seed_index, "seed": run.seed, "status": run.status,
                    "feasible": run.feasible if done else None, "length_m": run.length_m,
                    "corrections": run.corrections, "optimal": run.optimal, "optimum_m": optimum,
                    "gap_pct": (100.0 * (run.length_m - optimum) / optimum
                                if run.length_m is not None and optimum else None),
                    "seconds": run.seconds, "evaluations": run.evaluations,
                    "route": " ".join(str(point) for point in run.route),
                    "error": run.error.strip().splitlines()[-1] if run.error else None,
                })
    return rows


def trace_rows(folder: str | Path, campaign: str | None = None, every: bool = False) -> list[dict[str, Any]]:
    """Every generation of every finished run's history (:data:`TRACE_COLUMNS`), the runs as
    :func:`campaign_rows` chooses them.

    Raises
    ------
    ConfigError
        No store in ``folder``, or no campaign named ``campaign``.
    """
    import math

    from .report import current_runs
    from .store import Store, decode_history

    def finite(value) -> float | None:
        return float(value) if math.isfinite(value) else None

    with Store(folder, create=False, readonly=True) as store:
        campaigns = store.campaigns()
        if campaign is not None and campaign not in campaigns:
            raise ConfigError(f"{folder}: no campaign named {campaign!r} (stored: {', '.join(campaigns)})")
        rows = []
        for name in [campaign] if campaign else sorted(campaigns):
            stored = store.runs(name)
            for run in stored if every else current_runs(campaigns[name], stored):
                if run.status != "done" or not run.history:
                    continue
                history = decode_history(run.history)
                for generation in range(len(history)):
                    rows.append({
                        "campaign": run.campaign, "instance": run.instance, "algorithm": run.algorithm,
                        "seed_index": run.seed_index, "seed": run.seed, "generation": generation,
                        "evaluations": int(history.evaluations[generation]),
                        "seconds": float(history.seconds[generation]),
                        "best_length_m": finite(history.best_length[generation]),
                        "mean_length_m": finite(history.mean_length[generation]),
                        "feasible_share": float(history.feasible_share[generation]),
                    })
    return rows


def _csv_text(rows: list[dict], columns: tuple[str, ...] = COLUMNS) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({key: ("" if value is None else str(value).lower() if isinstance(value, bool) else value)
                         for key, value in row.items()})
    return buffer.getvalue()


def _parquet_bytes(rows: list[dict], columns: tuple[str, ...] = COLUMNS) -> bytes:
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise ConfigError("Parquet needs pyarrow: pip install 'uavplan[parquet]' (or export --format csv)") from None
    types = {"seed_index": pa.int64(), "seed": pa.int64(), "corrections": pa.int64(), "evaluations": pa.int64(),
             "feasible": pa.bool_(), "optimal": pa.bool_(), "length_m": pa.float64(), "optimum_m": pa.float64(),
             "gap_pct": pa.float64(), "seconds": pa.float64(), "generation": pa.int64(),
             "best_length_m": pa.float64(), "mean_length_m": pa.float64(), "feasible_share": pa.float64()}
    schema = pa.schema([(name, types.get(name, pa.string())) for name in columns])
    table = pa.Table.from_pylist(rows, schema=schema)
    sink = io.BytesIO()
    pq.write_table(table, sink)
    return sink.getvalue()


def export_runs(folder: str | Path, out: str | Path, format: str | None = None, campaign: str | None = None,
                every: bool = False, traces: bool = False) -> int:
    """Write the runs of ``folder`` to ``out`` as CSV or Parquet (``format`` None: by the
    extension, else CSV); with ``traces``, every generation of every run's history instead
    (:data:`TRACE_COLUMNS`). Returns the number of rows.

    Raises
    ------
    ConfigError
        No store, no runs, an unknown format, or Parquet without pyarrow.
    """
    from ..formats.safe_write import check_output, write_bytes, write_text

    format = format or ("parquet" if Path(out).suffix.lower() in (".parquet", ".pq") else "csv")
    if format not in ("csv", "parquet"):
        raise ConfigError(f"unknown export format {format!r} (csv or parquet)")
    from .store import require_store, store_files

    require_store(folder)
    check_output(out, "--out", inputs=store_files(folder))
    rows = trace_rows(folder, campaign, every) if traces else campaign_rows(folder, campaign, every)
    if not rows:
        raise ConfigError(f"{folder}: the store holds no {'run histories' if traces else 'runs'} to export")
    columns = TRACE_COLUMNS if traces else COLUMNS
    if format == "csv":
        write_text(out, _csv_text(rows, columns))
    else:
        write_bytes(out, _parquet_bytes(rows, columns))
    return len(rows)

"""The result store: an SQLite database in the campaign folder, one row per run.

Rows are written as each run finishes, each in its own transaction (WAL journal, full sync),
so a campaign killed at any point (even with ``kill -9``) keeps every finished run and a
re-run skips them: the primary key is (campaign, instance, algorithm, settings hash, seed
index). Histories are stored compactly (compressed numpy arrays); each instance's field is
stored too, so reports need nothing but the folder.
"""

from __future__ import annotations

import io
import json
import sqlite3
import time
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..solvers.result import History, Result

__all__ = ["Store", "RunRow", "DATABASE_NAME", "encode_history", "decode_history"]

DATABASE_NAME = "results.sqlite"

_SCHEMA = """
CREATE TABLE IF NOT EXISTS campaigns (
    campaign TEXT PRIMARY KEY,
    spec TEXT NOT NULL,
    updated_at TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS instances (
    campaign TEXT NOT NULL,
    instance TEXT NOT NULL,
    spec TEXT NOT NULL,
    field BLOB NOT NULL,
    optimum_m REAL,
    optimum_route TEXT,
    optimum_corrections INTEGER,
    optimum_proven INTEGER,
    PRIMARY KEY (campaign, instance)
);
CREATE TABLE IF NOT EXISTS runs (
    campaign TEXT NOT NULL,
    instance TEXT NOT NULL,
    algorithm TEXT NOT NULL,
    settings_hash TEXT NOT NULL,
    seed_index INTEGER NOT NULL,
    settings TEXT NOT NULL,
    seed INTEGER NOT NULL,
    status TEXT NOT NULL CHECK (status IN ('done', 'failed')),
    length_m REAL,
    corrections INTEGER,
    feasible INTEGER,
    optimal INTEGER,
    seconds REAL,
    evaluations INTEGER,
    route TEXT,
    history BLOB,
    error TEXT,
    finished_at TEXT NOT NULL,
    PRIMARY KEY (campaign, instance, algorithm, settings_hash, seed_index)
);
"""


def encode_history(history: History) -> bytes:
    buffer = io.BytesIO()
    np.savez_compressed(buffer, best=history.best_length, mean=history.mean_length, share=history.feasible_share,
                        evaluations=history.evaluations, seconds=history.seconds)
    return buffer.getvalue()


def decode_history(blob: bytes | None) -> History:
    if not blob:
        return History.empty()
    with np.load(io.BytesIO(blob)) as data:
        return History(data["best"], data["mean"], data["share"], data["evaluations"], data["seconds"])


@dataclass(frozen=True)
class RunRow:
    campaign: str
    instance: str
    algorithm: str
    settings_hash: str
    seed_index: int
    settings: str
    seed: int
    status: str
    length_m: float | None
    corrections: int | None
    feasible: bool | None
    optimal: bool | None
    seconds: float | None
    evaluations: int | None
    route: tuple[int, ...]
    history: bytes | None
    error: str | None

    def outcome(self) -> tuple:
        """The part of a row that must not depend on where or how fast it ran."""
        return (self.campaign, self.instance, self.algorithm, self.settings_hash, self.seed_index, self.seed,
                self.status, self.length_m, self.corrections, self.feasible, self.optimal, self.evaluations,
                self.route, decode_history(self.history).best_length.tobytes(),
                decode_history(self.history).mean_length.tobytes())


def _now() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%S%z")


class Store:
    """The campaign database in ``folder`` (created if needed)."""

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.path = self.folder / DATABASE_NAME
        self._connection = sqlite3.connect(self.path, timeout=60)
        self._connection.execute("PRAGMA journal_mode=WAL")
        self._connection.execute("PRAGMA synchronous=FULL")
        self._connection.executescript(_SCHEMA)
        self._connection.commit()

    def close(self) -> None:
        self._connection.close()

    def __enter__(self) -> "Store":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- campaigns and instances ------------------------------------------------------------
    def save_campaign(self, name: str, spec: dict) -> None:
        with self._connection:
            self._connection.execute("INSERT OR REPLACE INTO campaigns VALUES (?, ?, ?)",
                                     (name, json.dumps(spec, sort_keys=True), _now()))

    def campaigns(self) -> dict[str, dict]:
        rows = self._connection.execute("SELECT campaign, spec FROM campaigns").fetchall()
        return {name: json.loads(spec) for name, spec in rows}

    def has_instance(self, campaign: str, instance: str) -> bool:
        return self._connection.execute("SELECT 1 FROM instances WHERE campaign = ? AND instance = ?",
                                        (campaign, instance)).fetchone() is not None

    def save_instance(self, campaign: str, label: str, spec: dict, field_csv: str, optimum: Result | None) -> None:
        values = (campaign, label, json.dumps(spec, sort_keys=True), zlib.compress(field_csv.encode(), 6),
                  optimum.length if optimum is not None and optimum.feasible else None,
                  json.dumps(list(optimum.route)) if optimum is not None and optimum.feasible else None,
                  optimum.corrections if optimum is not None and optimum.feasible else None,
                  int(bool(optimum.optimal)) if optimum is not None else None)
        with self._connection:
            self._connection.execute("INSERT OR REPLACE INTO instances VALUES (?, ?, ?, ?, ?, ?, ?, ?)", values)

    def instances(self, campaign: str | None = None) -> list[dict]:
        query = "SELECT campaign, instance, spec, field, optimum_m, optimum_route, optimum_corrections, optimum_proven " \
                "FROM instances" + (" WHERE campaign = ?" if campaign else "")
        rows = self._connection.execute(query, (campaign,) if campaign else ()).fetchall()
        return [{"campaign": r[0], "instance": r[1], "spec": json.loads(r[2]), "field_csv": zlib.decompress(r[3]).decode(),
                 "optimum_m": r[4], "optimum_route": json.loads(r[5]) if r[5] else None, "optimum_corrections": r[6],
                 "optimum_proven": None if r[7] is None else bool(r[7])} for r in rows]

    # -- runs ---------------------------------------------------------------------------------
    def finished_keys(self, campaign: str) -> set[tuple]:
        rows = self._connection.execute(
            "SELECT instance, algorithm, settings_hash, seed_index FROM runs WHERE campaign = ? AND status = 'done'",
            (campaign,)).fetchall()
        return {tuple(row) for row in rows}

    def record(self, key, settings: str, seed: int, result: Result | None, error: str | None) -> None:
        """Write one finished (or failed) run in its own transaction. A finished run is never
        overwritten; a failed one is replaced when it later succeeds."""
        done = result is not None and error is None
        values = (
            key.campaign, key.instance, key.algorithm, key.settings_hash, key.seed_index, settings, int(seed),
            "done" if done else "failed",
            (result.length if result.feasible else None) if done else None,
            result.corrections if done else None,
            int(result.feasible) if done else None,
            None if not done or result.optimal is None else int(result.optimal),
            result.seconds if done else None,
            int(result.evaluations) if done else None,
            json.dumps(list(result.route)) if done else "[]",
            encode_history(result.history) if done else None,
            error, _now(),
        )
        with self._connection:
            existing = self._connection.execute(
                "SELECT status FROM runs WHERE campaign = ? AND instance = ? AND algorithm = ? AND settings_hash = ? "
                "AND seed_index = ?", (key.campaign, key.instance, key.algorithm, key.settings_hash, key.seed_index)
            ).fetchone()
            if existing is not None and existing[0] == "done":
                return
            self._connection.execute("INSERT OR REPLACE INTO runs VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
                                     "?, ?, ?, ?)", values)

    def runs(self, campaign: str | None = None, status: str | None = None) -> list[RunRow]:
        conditions, parameters = [], []
        if campaign:
            conditions.append("campaign = ?")
            parameters.append(campaign)
        if status:
            conditions.append("status = ?")
            parameters.append(status)
        where = (" WHERE " + " AND ".join(conditions)) if conditions else ""
        rows = self._connection.execute(
            "SELECT campaign, instance, algorithm, settings_hash, seed_index, settings, seed, status, length_m, "
            "corrections, feasible, optimal, seconds, evaluations, route, history, error FROM runs" + where +
            " ORDER BY campaign, instance, algorithm, settings_hash, seed_index", parameters).fetchall()
        return [RunRow(*row[:10], None if row[10] is None else bool(row[10]),
                       None if row[11] is None else bool(row[11]), row[12], row[13],
                       tuple(json.loads(row[14] or "[]")), row[15], row[16]) for row in rows]

    def count(self, campaign: str | None = None, status: str = "done") -> int:
        query = "SELECT COUNT(*) FROM runs WHERE status = ?" + (" AND campaign = ?" if campaign else "")
        return int(self._connection.execute(query, (status, campaign) if campaign else (status,)).fetchone()[0])

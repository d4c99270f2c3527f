"""The result store: an SQLite database in the campaign folder, one row per run.

Rows are written as each run finishes, each in its own write transaction (WAL journal, full
sync), so a campaign killed at any point (even with ``kill -9``) keeps every finished run and
a re-run skips them.

What identifies a run, so that a result is never reused for something else:

- an instance by its label *and its digest*: the points, their kinds and flags, the limits,
  the flight model and the unreliable-point model (:func:`instance_digest`); a changed file,
  preset or ``p_success`` under an old label is a new instance, never merged with the old;
- a run by that, the algorithm's label and a hash of all its settings, the seed index and the
  seed itself (a changed root seed gives new runs).

Concurrent runners on one store split the work: a runner *claims* a run in the store before
it starts it and skips runs another live runner has claimed; a claim of a process that has
died (``kill -9``) is stale and taken over. Histories are stored compactly (compressed numpy
arrays); each instance's field is stored too, so reports need nothing but the folder.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import socket
import sqlite3
import time
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from ..solvers.result import History, Result

__all__ = ["Store", "RunKey", "RunRow", "store_files", "require_store", "write_stopped", "write_stopped_message",
           "DATABASE_NAME", "SCHEMA_VERSION", "encode_history", "decode_history",
           "instance_digest", "owner_token"]

DATABASE_NAME = "results.sqlite"
SCHEMA_VERSION = 2

#: The columns that name a run (up to its seed), shared by the tables of runs and of claims.
_RUN_COLUMNS = """    campaign TEXT NOT NULL,
    instance TEXT NOT NULL,
    digest TEXT NOT NULL,
    algorithm TEXT NOT NULL,
    settings_hash TEXT NOT NULL,
    seed_index INTEGER NOT NULL,
"""

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS campaigns (
    campaign TEXT PRIMARY KEY,
    spec TEXT NOT NULL,
    updated_at TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS instances (
    campaign TEXT NOT NULL,
    instance TEXT NOT NULL,
    digest TEXT NOT NULL,
    spec TEXT NOT NULL,
    field BLOB NOT NULL,
    optimum_m REAL,
    optimum_route TEXT,
    optimum_corrections INTEGER,
    optimum_proven INTEGER,
    PRIMARY KEY (campaign, instance, digest)
);
CREATE TABLE IF NOT EXISTS runs (
{run_columns}    settings TEXT NOT NULL,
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
    PRIMARY KEY (campaign, instance, digest, algorithm, settings_hash, seed_index, seed)
);
CREATE TABLE IF NOT EXISTS claims (
{run_columns}    seed INTEGER NOT NULL,
    owner TEXT NOT NULL,
    claimed_at REAL NOT NULL,
    PRIMARY KEY (campaign, instance, digest, algorithm, settings_hash, seed_index, seed)
);
""".format(run_columns=_RUN_COLUMNS)

_RUN_KEY = "campaign, instance, digest, algorithm, settings_hash, seed_index, seed"


def encode_history(history: History) -> bytes:
    buffer = io.BytesIO()
    np.savez_compressed(buffer, best=history.best_length, mean=history.mean_length, share=history.feasible_share,
                        evaluations=history.evaluations, seconds=history.seconds)
    return buffer.getvalue()


def decode_history(blob: bytes | None) -> History:
    """The history stored in ``blob`` (None or empty: no history).

    Raises
    ------
    ConfigError
        A blob that is not a history uavplan wrote (pickled objects are never loaded).
    """
    if not blob:
        return History.empty()
    try:
        with np.load(io.BytesIO(blob), allow_pickle=False) as data:
            return History(data["best"], data["mean"], data["share"], data["evaluations"], data["seconds"])
    except Exception as error:  # not an archive, a member missing, an object array (a pickle): unreadable
        from ..errors import ConfigError

        raise ConfigError(f"its history cannot be read ({type(error).__name__}: {error})") from None


def write_stopped(error: BaseException) -> bool:
    """Whether a database error is the disk (full, failing) or a file-size limit stopping a write."""
    text = str(error).lower()
    return "disk i/o error" in text or "disk is full" in text or "file too large" in text


def write_stopped_message(path, error: BaseException) -> str:
    return (f"{path}: the disk or a file-size limit (ulimit -f) stopped a write to the campaign store ({error}); "
            f"the store is left as it was before that write and is usable: free space or raise the limit, then "
            f"run the same command again to resume")


def store_files(folder: str | Path) -> list[Path]:
    """The files a campaign store in ``folder`` consists of (the database and SQLite's side
    files): inputs that no output may replace."""
    path = Path(folder) / DATABASE_NAME
    return [path, path.with_name(path.name + "-wal"), path.with_name(path.name + "-shm")]


def require_store(folder: str | Path) -> Path:
    """``folder``, checked to hold a campaign store (before any output is checked).

    Raises
    ------
    ConfigError
        No such folder, a file, or no store in it.
    """
    folder = Path(folder)
    if not folder.exists():
        raise ConfigError(f"{folder}: no such campaign folder")
    if not folder.is_dir():
        raise ConfigError(f"{folder} is a file, not a campaign folder")
    if not (folder / DATABASE_NAME).is_file():
        raise ConfigError(f"{folder}: no campaign results here ({DATABASE_NAME} not found)")
    return folder


def instance_digest(instance) -> str:
    """A digest of everything about an instance that can change a run's result (not its name)."""
    digest = hashlib.sha256()
    for array, dtype in ((instance.ids, "<i8"), (instance.kinds, "i1"), (instance.unreliable, "?"),
                         (instance.coordinates, "<f8")):
        digest.update(np.ascontiguousarray(array, dtype=dtype).tobytes())
    model = {"limits": instance.limits.as_tuple(), "turn_radius": instance.turn_radius,
             "initial_heading": instance.initial_heading, "approximate_turns": instance.approximate_turns,
             "p_success": instance.p_success, "fail_residual": instance.fail_residual}
    if instance.tracking_margin:  # added in 0.3: absent at 0, so earlier digests stay the same
        model["tracking_margin"] = instance.tracking_margin
    if instance.flight.limited:  # likewise: absent without flight-path limits
        model["max_climb"], model["max_descent"] = instance.max_climb, instance.max_descent
    digest.update(json.dumps(model, sort_keys=True).encode())
    return digest.hexdigest()[:16]


def _process_start(pid: int) -> str:
    try:
        with open(f"/proc/{pid}/stat", "rb") as handle:
            return handle.read().rsplit(b")", 1)[1].split()[19].decode()  # field 22: start time
    except (OSError, IndexError):
        return "?"


def owner_token() -> str:
    """This process as a claim owner: host, pid and start time (a reused pid is not the owner)."""
    return f"{socket.gethostname()}:{os.getpid()}:{_process_start(os.getpid())}"


#: Seconds after which a claim of a process on another host is taken to be stale.
CLAIM_LIFETIME = 24 * 3600.0


def _alive(owner: str, claimed_at: float) -> bool:
    host, _, rest = owner.partition(":")
    pid_text, _, start = rest.partition(":")
    if host != socket.gethostname():
        return time.time() - claimed_at < CLAIM_LIFETIME
    try:
        pid = int(pid_text)
        os.kill(pid, 0)
    except (ValueError, ProcessLookupError):
        return False
    except PermissionError:
        return True
    return _process_start(pid) == start


@dataclass(frozen=True)
class RunKey:
    """Identity of one run in the store: the instance by label and content digest, the
    algorithm by label and settings hash, the seed by index and value."""

    campaign: str
    instance: str
    digest: str
    algorithm: str
    settings_hash: str
    seed_index: int
    seed: int


@dataclass(frozen=True)
class RunRow(RunKey):
    """One stored run: its key, its settings and what it found."""

    settings: str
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
        return (self.campaign, self.instance, self.digest, self.algorithm, self.settings_hash, self.seed_index,
                self.seed, self.status, self.length_m, self.corrections, self.feasible, self.optimal,
                self.evaluations, self.route, decode_history(self.history).best_length.tobytes(),
                decode_history(self.history).mean_length.tobytes())


def _now() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%S%z")


def _key_values(key) -> tuple:
    return (key.campaign, key.instance, key.digest, key.algorithm, key.settings_hash, key.seed_index, key.seed)


class Store:
    """The campaign database in ``folder``.

    Parameters
    ----------
    folder : path
        The campaign folder.
    create : bool
        Create the folder and the database if missing (False: both must exist).
    readonly : bool
        Open without writing anything (reports read so).

    Raises
    ------
    ConfigError
        No store in ``folder`` (``create=False``), a folder that cannot hold one, or a file that
        is not a campaign store.
    """

    def __init__(self, folder: str | Path, create: bool = True, readonly: bool = False) -> None:
        self.folder = Path(folder)
        self.path = self.folder / DATABASE_NAME
        self.readonly = readonly
        if self.folder.exists() and not self.folder.is_dir():
            raise ConfigError(f"{self.folder} is a file, not a campaign folder")
        if not self.path.is_file():
            if not create or readonly:
                raise ConfigError(f"{self.folder}: no campaign results here ({DATABASE_NAME} not found)")
            self.folder.mkdir(parents=True, exist_ok=True)
        if not readonly and not os.access(self.folder, os.W_OK | os.X_OK):
            raise ConfigError(f"{self.folder}: the campaign folder is not writable")
        try:
            self._open_retrying()
        except sqlite3.DatabaseError as error:
            if write_stopped(error):
                raise ConfigError(write_stopped_message(self.path, error)) from None
            raise ConfigError(f"{self.path}: not a readable campaign store ({error})") from None

    def _open(self) -> None:
        if self.readonly:
            self._connection = sqlite3.connect(f"file:{self.path}?mode=ro", uri=True, timeout=60,
                                               isolation_level=None)
        else:
            self._connection = sqlite3.connect(self.path, timeout=60, isolation_level=None)
            self._check_readable()  # before WAL mode, so that a damaged file gets no side files
            self._connection.execute("PRAGMA journal_mode=WAL")
            self._connection.execute("PRAGMA synchronous=FULL")
            self._prepare_schema()
        self._connection.execute("SELECT COUNT(*) FROM runs").fetchone()

    def _open_retrying(self, seconds: float = 60.0) -> None:
        """:meth:`_open`, again while the store is locked. SQLite answers "database is locked"
        at once, without its busy wait, where waiting could deadlock: while another runner
        switches the journal mode (opening in WAL mode, or the last one out going back to a
        single file) or recovers the WAL. Those last milliseconds; a runner starting then waits."""
        deadline = time.monotonic() + seconds
        pause = 0.01
        while True:
            try:
                return self._open()
            except sqlite3.OperationalError as error:
                with contextlib.suppress(Exception):
                    self._connection.close()
                if "locked" not in str(error) and "busy" not in str(error) or time.monotonic() > deadline:
                    raise
            time.sleep(pause * (1 + (os.getpid() % 7) / 7))  # two runners out of step
            pause = min(pause * 2, 0.5)

    # -- schema ---------------------------------------------------------------------------------
    def _columns(self, table: str) -> set[str]:
        return {row[1] for row in self._connection.execute(f"PRAGMA table_info({table})")}

    def _prepare_schema(self) -> None:
        with self._transaction():
            if "runs" in {row[0] for row in self._connection.execute("SELECT name FROM sqlite_master")} \
                    and "digest" not in self._columns("runs"):
                self._migrate_version_1()
            for statement in _SCHEMA.split(";"):
                if statement.strip():
                    self._connection.execute(statement)
            self._connection.execute("INSERT OR REPLACE INTO meta VALUES ('schema_version', ?)", (str(SCHEMA_VERSION),))

    def _migrate_version_1(self) -> None:
        """Stores of uavplan 0.1.0 keyed runs by label only: give every stored instance and run
        the digest of the instance stored with them."""
        from ..formats import parse_csv_bytes
        from ..formats.results import with_header_models
        from ..instance import Limits

        digests = {}
        for campaign, label, spec, field in self._connection.execute(
                "SELECT campaign, instance, spec, field FROM instances").fetchall():
            header = json.loads(spec)["header"]
            instance = parse_csv_bytes(zlib.decompress(field), Limits(**header["limits"]), label)
            instance = with_header_models(instance, header)
            digests[(campaign, label)] = instance_digest(instance)
        for old in ("instances", "runs"):
            self._connection.execute(f"ALTER TABLE {old} RENAME TO {old}_version_1")
        for statement in _SCHEMA.split(";"):
            if statement.strip():
                self._connection.execute(statement)
        for row in self._connection.execute("SELECT * FROM instances_version_1").fetchall():
            self._connection.execute("INSERT INTO instances VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                                     (row[0], row[1], digests[(row[0], row[1])], *row[2:]))
        for row in self._connection.execute("SELECT * FROM runs_version_1").fetchall():
            self._connection.execute("INSERT INTO runs VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                                     (row[0], row[1], digests.get((row[0], row[1]), "?"), *row[2:]))
        self._connection.execute("DROP TABLE instances_version_1")
        self._connection.execute("DROP TABLE runs_version_1")

    class _Transaction:
        def __init__(self, connection) -> None:
            self.connection = connection

        def __enter__(self):
            self.connection.execute("BEGIN IMMEDIATE")  # the write lock first: read-then-write is atomic
            return self.connection

        def __exit__(self, kind, value, traceback) -> None:
            self.connection.execute("COMMIT" if kind is None else "ROLLBACK")

    def _transaction(self) -> "_Transaction":
        return Store._Transaction(self._connection)

    def _check_readable(self) -> None:
        tables = {row[0] for row in self._connection.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        if "runs" in tables:
            self._connection.execute("SELECT COUNT(*) FROM runs").fetchone()

    def close(self) -> None:
        """Close; the last writer out leaves one file at rest (WAL mode is for concurrent runs
        only, and its side files would be written even by a read-only report)."""
        if not self.readonly:
            try:
                self._connection.execute("PRAGMA busy_timeout = 0")
                self._connection.execute("PRAGMA journal_mode = DELETE")  # fails while others are connected
            except sqlite3.Error:
                pass
        self._connection.close()

    def __enter__(self) -> "Store":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- campaigns and instances ------------------------------------------------------------
    def save_campaign(self, name: str, spec: dict) -> None:
        with self._transaction() as connection:
            connection.execute("INSERT OR REPLACE INTO campaigns VALUES (?, ?, ?)",
                               (name, json.dumps(spec, sort_keys=True), _now()))

    def campaigns(self) -> dict[str, dict]:
        rows = self._connection.execute("SELECT campaign, spec FROM campaigns").fetchall()
        return {name: json.loads(spec) for name, spec in rows}

    def has_instance(self, campaign: str, instance: str, digest: str) -> bool:
        return self._connection.execute("SELECT 1 FROM instances WHERE campaign = ? AND instance = ? AND digest = ?",
                                        (campaign, instance, digest)).fetchone() is not None

    def save_instance(self, campaign: str, label: str, digest: str, spec: dict, field_csv: str,
                      optimum: Result | None) -> None:
        feasible = optimum is not None and optimum.feasible
        values = (campaign, label, digest, json.dumps(spec, sort_keys=True), zlib.compress(field_csv.encode(), 6),
                  optimum.length if feasible else None, json.dumps(list(optimum.route)) if feasible else None,
                  optimum.corrections if feasible else None,
                  int(bool(optimum.optimal)) if optimum is not None else None)
        with self._transaction() as connection:
            connection.execute("INSERT OR REPLACE INTO instances VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)", values)

    def instances(self, campaign: str | None = None) -> list[dict]:
        query = ("SELECT campaign, instance, digest, spec, field, optimum_m, optimum_route, optimum_corrections, "
                 "optimum_proven FROM instances" + (" WHERE campaign = ?" if campaign else ""))
        rows = self._connection.execute(query, (campaign,) if campaign else ()).fetchall()
        return [{"campaign": r[0], "instance": r[1], "digest": r[2], "spec": json.loads(r[3]),
                 "field_csv": zlib.decompress(r[4]).decode(), "optimum_m": r[5],
                 "optimum_route": json.loads(r[6]) if r[6] else None, "optimum_corrections": r[7],
                 "optimum_proven": None if r[8] is None else bool(r[8])} for r in rows]

    # -- runs ---------------------------------------------------------------------------------
    def finished_keys(self, campaign: str) -> set[tuple]:
        """``(instance, digest, algorithm, settings_hash, seed_index, seed)`` of the finished runs."""
        rows = self._connection.execute(
            "SELECT instance, digest, algorithm, settings_hash, seed_index, seed FROM runs "
            "WHERE campaign = ? AND status = 'done'", (campaign,)).fetchall()
        return {tuple(row) for row in rows}

    def claim(self, key, owner: str) -> bool:
        """Claim the run ``key`` for ``owner``; False when it is finished or claimed by another
        live runner (a stale claim is taken over)."""
        values = _key_values(key)
        where = " AND ".join(f"{column.strip()} = ?" for column in _RUN_KEY.split(","))
        with self._transaction() as connection:
            if connection.execute(f"SELECT 1 FROM runs WHERE {where} AND status = 'done'", values).fetchone():
                return False
            claim = connection.execute(f"SELECT owner, claimed_at FROM claims WHERE {where}", values).fetchone()
            if claim is not None and claim[0] != owner and _alive(*claim):
                return False
            connection.execute(f"INSERT OR REPLACE INTO claims ({_RUN_KEY}, owner, claimed_at) "
                               f"VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)", (*values, owner, time.time()))
        return True

    def release(self, owner: str) -> None:
        """Drop every claim of ``owner``."""
        with self._transaction() as connection:
            connection.execute("DELETE FROM claims WHERE owner = ?", (owner,))

    def record(self, key, settings: str, result: Result | None, error: str | None, owner: str | None = None) -> None:
        """Write one finished (or failed) run, in one write transaction. A finished run is never
        overwritten; a failed one is replaced when it later succeeds. The run's claim goes.
        ``error`` holds a failed run's traceback; for a finished plug-in run, what its claim
        and uavplan's evaluation disagree on (``stats["plugin_check"]``), if anything."""
        done = result is not None and error is None
        values = (*_key_values(key), settings, "done" if done else "failed",
                  (result.length if result.feasible else None) if done else None,
                  result.corrections if done else None, int(result.feasible) if done else None,
                  None if not done or result.optimal is None else int(result.optimal),
                  result.seconds if done else None, int(result.evaluations) if done else None,
                  json.dumps(list(result.route)) if done else "[]", encode_history(result.history) if done else None,
                  (result.stats or {}).get("plugin_check") if done else error, _now())
        where = " AND ".join(f"{column.strip()} = ?" for column in _RUN_KEY.split(","))
        with self._transaction() as connection:
            existing = connection.execute(f"SELECT status FROM runs WHERE {where}", _key_values(key)).fetchone()
            if existing is None or existing[0] != "done":
                connection.execute(
                    "INSERT OR REPLACE INTO runs (campaign, instance, digest, algorithm, settings_hash, seed_index, "
                    "seed, settings, status, length_m, corrections, feasible, optimal, seconds, evaluations, route, "
                    "history, error, finished_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                    values)
            connection.execute(f"DELETE FROM claims WHERE {where}", _key_values(key))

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
            "SELECT campaign, instance, digest, algorithm, settings_hash, seed_index, seed, settings, status, "
            "length_m, corrections, feasible, optimal, seconds, evaluations, route, history, error FROM runs" + where +
            " ORDER BY campaign, instance, digest, algorithm, settings_hash, seed_index, seed", parameters).fetchall()
        return [RunRow(*row[:11], None if row[11] is None else bool(row[11]),
                       None if row[12] is None else bool(row[12]), row[13], row[14],
                       tuple(json.loads(row[15] or "[]")), row[16], row[17]) for row in rows]

    def count(self, campaign: str | None = None, status: str = "done") -> int:
        query = "SELECT COUNT(*) FROM runs WHERE status = ?" + (" AND campaign = ?" if campaign else "")
        return int(self._connection.execute(query, (status, campaign) if campaign else (status,)).fetchone()[0])

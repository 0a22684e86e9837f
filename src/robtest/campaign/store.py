"""The results store of a campaign: one SQLite file, one transaction per result.

Contract: ``runs`` holds one row per run key (see
:mod:`robtest.campaign.tasks`), written in a single transaction once the
run's files are in place, so a row always describes files that exist and
nothing is ever half-recorded: a process killed at any moment leaves the
store as it was after its last committed result (SQLite rolls back what was
not committed). ``attempts`` keeps every failed attempt with its error. The
file is in WAL mode, so ``robtest campaign --summary`` can read it while a
campaign writes. ``synchronous=NORMAL``: a commit survives the process being
killed; a power loss or an operating system crash may lose the last commits
(never the store's consistency), whose runs are then simply run again; a
synced commit (FULL) measured 6 ms per result here, a fifth of a small
scene's run, and the run's files are not synced either.

Why SQLite: it is in Python's standard library, one file, transactional,
and answers "is this run done?" by key at once; a Parquet dataset would need
pyarrow, cannot update a row (a retry, a failure), and turns one result per
file into thousands of small files.

Schema (version :data:`SCHEMA_VERSION`)::

    meta(key TEXT PRIMARY KEY, value TEXT)       -- schema, robtest version that created it
    runs(key TEXT PRIMARY KEY,                   -- SHA-256 of the run's inputs
         campaign TEXT, scene TEXT, label TEXT, source TEXT, arm TEXT, kind TEXT,
         scene_hash TEXT, settings_hash TEXT, settings TEXT (JSON), robtest TEXT,
         status TEXT,                            -- optimal|feasible|infeasible|unknown|built|failed
         cost REAL, bound REAL, gap REAL, time_s REAL,
         times TEXT (JSON), figures TEXT (JSON), files TEXT (JSON list),
         folder TEXT,                            -- relative to the results folder
         attempts INTEGER, error TEXT, worker TEXT,
         started REAL, finished REAL, recorded REAL)   -- Unix times
    attempts(key TEXT, attempt INTEGER, error TEXT, detail TEXT, worker TEXT, at REAL,
             PRIMARY KEY (key, attempt))
"""

from __future__ import annotations

import json
import math
import sqlite3
import time
from dataclasses import dataclass
from pathlib import Path

from ..errors import CampaignError

__all__ = ["ResultStore", "RunRecord", "STORE_NAME", "SCHEMA_VERSION"]

#: The store's file name in the results folder.
STORE_NAME = "campaign.sqlite"

SCHEMA_VERSION = 1

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS runs (
    key TEXT PRIMARY KEY,
    campaign TEXT, scene TEXT NOT NULL, label TEXT NOT NULL, source TEXT, arm TEXT,
    kind TEXT NOT NULL, scene_hash TEXT NOT NULL, settings_hash TEXT NOT NULL,
    settings TEXT NOT NULL, robtest TEXT NOT NULL, status TEXT NOT NULL,
    cost REAL, bound REAL, gap REAL, time_s REAL,
    times TEXT, figures TEXT, files TEXT, folder TEXT,
    attempts INTEGER NOT NULL, error TEXT, worker TEXT,
    started REAL, finished REAL, recorded REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS attempts (
    key TEXT NOT NULL, attempt INTEGER NOT NULL, error TEXT NOT NULL, detail TEXT,
    worker TEXT, at REAL NOT NULL, PRIMARY KEY (key, attempt)
);
"""

_COLUMNS = ("key", "campaign", "scene", "label", "source", "arm", "kind", "scene_hash",
            "settings_hash", "settings", "robtest", "status", "cost", "bound", "gap", "time_s",
            "times", "figures", "files", "folder", "attempts", "error", "worker",
            "started", "finished", "recorded")


@dataclass(frozen=True)
class RunRecord:
    """One row of ``runs``, JSON columns decoded."""

    key: str
    campaign: str | None
    scene: str
    label: str
    source: str | None
    arm: str | None
    kind: str
    scene_hash: str
    settings_hash: str
    settings: dict
    robtest: str
    status: str
    cost: float | None
    bound: float | None
    gap: float | None
    time_s: float | None
    times: dict
    figures: dict
    files: list
    folder: str | None
    attempts: int
    error: str | None
    worker: str | None
    started: float | None
    finished: float | None
    recorded: float


def _number(value) -> float | None:
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


class ResultStore:
    """The store at ``path`` (created with its folder unless ``read_only``).

    A read-only store whose file does not exist yet holds no runs.

    Raises
    ------
    CampaignError
        The file is not a robtest store, or its schema is newer than this
        robtest reads.
    """

    def __init__(self, path: str | Path, read_only: bool = False):
        self.path = Path(path)
        self.read_only = read_only
        self._db = None
        if read_only and not self.path.exists():
            return
        try:
            if read_only:
                self._db = sqlite3.connect(f"{self.path.resolve().as_uri()}?mode=ro", uri=True,
                                           timeout=30, isolation_level=None)
                if not self._tables():
                    self.close()  # being created by a campaign that has just started: no runs yet
                    return
            else:
                self.path.parent.mkdir(parents=True, exist_ok=True)
                self._db = sqlite3.connect(self.path, timeout=30, isolation_level=None)
                self._db.execute("PRAGMA journal_mode=WAL")
                self._db.execute("PRAGMA synchronous=NORMAL")
                with self._transaction():
                    if not self._tables():
                        for statement in _SCHEMA.split(";"):
                            if statement.strip():
                                self._db.execute(statement)
                        self._db.execute("INSERT INTO meta VALUES ('schema', ?)", (str(SCHEMA_VERSION),))
            if "meta" not in self._tables():
                raise sqlite3.DatabaseError("it has tables of its own")
            row = self._db.execute("SELECT value FROM meta WHERE key = 'schema'").fetchone()
        except sqlite3.DatabaseError as exc:
            self.close()
            raise CampaignError(f"{self.path}: not a robtest results store ({exc})") from None
        except OSError as exc:
            self.close()
            raise CampaignError(f"{self.path}: cannot open ({exc.strerror})") from None
        if row is None or not str(row[0]).isdigit() or int(row[0]) > SCHEMA_VERSION:
            self.close()
            raise CampaignError(f"{self.path}: a results store of a newer robtest (schema {row and row[0]})")

    def _tables(self) -> set[str]:
        return {r[0] for r in self._db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}

    def _transaction(self):
        return _Transaction(self._db)

    def close(self) -> None:
        if self._db is not None:
            self._db.close()
            self._db = None

    def __enter__(self) -> "ResultStore":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- reading -------------------------------------------------------------

    def records(self, keys=None) -> dict[str, RunRecord]:
        """The rows of ``keys`` (every row when None) that exist, by key."""
        if self._db is None:
            return {}
        query = f"SELECT {', '.join(_COLUMNS)} FROM runs"
        if keys is None:
            rows = self._db.execute(query).fetchall()
        else:
            keys = list(keys)
            rows = []
            for k in range(0, len(keys), 500):  # SQLite's limit on parameters
                chunk = keys[k : k + 500]
                rows += self._db.execute(
                    query + f" WHERE key IN ({', '.join('?' * len(chunk))})", chunk).fetchall()
        out = {}
        for row in rows:
            data = dict(zip(_COLUMNS, row))
            for column in ("settings", "times", "figures"):
                data[column] = json.loads(data[column]) if data[column] else {}
            data["files"] = json.loads(data["files"]) if data["files"] else []
            out[data["key"]] = RunRecord(**data)
        return out

    def attempts(self, key: str) -> list[dict]:
        """The failed attempts of run ``key``, in order."""
        if self._db is None:
            return []
        rows = self._db.execute(
            "SELECT attempt, error, detail, worker, at FROM attempts WHERE key = ? ORDER BY attempt",
            (key,)).fetchall()
        return [dict(zip(("attempt", "error", "detail", "worker", "at"), r)) for r in rows]

    def attempt_count(self, key: str) -> int:
        if self._db is None:
            return 0
        row = self._db.execute("SELECT MAX(attempt) FROM attempts WHERE key = ?", (key,)).fetchone()
        return int(row[0] or 0)

    # -- writing -------------------------------------------------------------

    def record(self, task, outcome, attempts: int, files: list[str], campaign: str | None = None) -> None:
        """Record ``task``'s result in one transaction (the files must be written first)."""
        self._writable()
        values = {
            "key": task.key,
            "campaign": campaign,
            "scene": task.scene_name,
            "label": task.label,
            "source": task.source,
            "arm": task.arm,
            "kind": task.kind,
            "scene_hash": task.scene_hash,
            "settings_hash": task.settings_hash,
            "settings": task.settings_json,
            "robtest": task.version,
            "status": outcome.status,
            "cost": _number(outcome.cost),
            "bound": _number(outcome.bound),
            "gap": _number(outcome.gap),
            "time_s": _number(outcome.time_s),
            "times": json.dumps(outcome.times, sort_keys=True),
            "figures": json.dumps(outcome.figures, sort_keys=True),
            "files": json.dumps(sorted(files)),
            "folder": task.folder if files else None,
            "attempts": attempts,
            "error": outcome.error,
            "worker": outcome.worker or None,
            "started": outcome.started or None,
            "finished": outcome.finished or None,
            "recorded": time.time(),
        }
        with self._transaction():
            self._db.execute(
                f"INSERT OR REPLACE INTO runs ({', '.join(_COLUMNS)}) VALUES ({', '.join('?' * len(_COLUMNS))})",
                [values[c] for c in _COLUMNS],
            )

    def record_attempt(self, key: str, attempt: int, error: str, detail: str | None = None,
                       worker: str | None = None) -> None:
        """Record failed attempt number ``attempt`` (1-based) of run ``key``."""
        self._writable()
        with self._transaction():
            self._db.execute(
                "INSERT OR REPLACE INTO attempts VALUES (?, ?, ?, ?, ?, ?)",
                (key, attempt, error, detail, worker, time.time()),
            )

    def forget_attempts(self, key: str) -> None:
        """Drop the failed attempts of ``key`` (before running a failed run again)."""
        self._writable()
        with self._transaction():
            self._db.execute("DELETE FROM attempts WHERE key = ?", (key,))

    def _writable(self) -> None:
        if self._db is None or self.read_only:
            raise CampaignError(f"{self.path}: opened read-only")


class _Transaction:
    """``BEGIN IMMEDIATE`` ... ``COMMIT``, or ``ROLLBACK`` on any exception."""

    def __init__(self, db: sqlite3.Connection):
        self.db = db

    def __enter__(self):
        self.db.execute("BEGIN IMMEDIATE")
        return self.db

    def __exit__(self, kind, value, tb) -> None:
        if kind is None:
            self.db.execute("COMMIT")
        else:
            self.db.execute("ROLLBACK")

"""Results file: one SQLite row per finished run, written the moment the run ends.

Rows are keyed by (namespace, run key, settings fingerprint), so an interrupted experiment
resumes where it stopped, a finished one recomputes nothing, and runs made with different
settings never mix. The database runs in WAL mode and commits every row on its own.
"""

from __future__ import annotations

import json
import sqlite3
import time
from collections.abc import Iterable
from pathlib import Path
from types import TracebackType

from vastpath.experiments.experiment import Record, Settings

FILENAME = "results.sqlite"

_SCHEMA = """
CREATE TABLE IF NOT EXISTS runs (
    namespace TEXT NOT NULL,
    key TEXT NOT NULL,
    settings TEXT NOT NULL,
    record TEXT NOT NULL,
    seconds REAL NOT NULL,
    finished_at REAL NOT NULL,
    PRIMARY KEY (namespace, key, settings)
);
CREATE TABLE IF NOT EXISTS settings (
    fingerprint TEXT PRIMARY KEY,
    json TEXT NOT NULL
);
"""


class ResultStore:
    """The runs stored in ``<folder>/results.sqlite`` for one namespace and one set of settings."""

    def __init__(self, folder: str | Path, namespace: str, settings: Settings) -> None:
        self.path = Path(folder) / FILENAME
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.namespace = namespace
        self.fingerprint = settings.fingerprint()
        self._db = sqlite3.connect(self.path, timeout=60, isolation_level=None)
        self._db.execute("PRAGMA journal_mode=WAL")
        self._db.execute("PRAGMA synchronous=NORMAL")
        self._db.executescript(_SCHEMA)
        self._db.execute(
            "INSERT OR IGNORE INTO settings VALUES (?, ?)", (self.fingerprint, settings.identity())
        )

    def done_keys(self) -> set[str]:
        """Keys of the runs already stored."""
        rows = self._db.execute(
            "SELECT key FROM runs WHERE namespace = ? AND settings = ?",
            (self.namespace, self.fingerprint),
        )
        return {key for (key,) in rows}

    def add(self, key: str, record_json: str, seconds: float) -> None:
        """Store one finished run; a run already stored keeps its first record."""
        self._db.execute(
            "INSERT OR IGNORE INTO runs VALUES (?, ?, ?, ?, ?, ?)",
            (self.namespace, key, self.fingerprint, record_json, seconds, time.time()),
        )

    def records(self, keys: Iterable[str]) -> list[Record]:
        """Records of ``keys``, in that order (a missing key is a KeyError)."""
        rows = self._db.execute(
            "SELECT key, record FROM runs WHERE namespace = ? AND settings = ?",
            (self.namespace, self.fingerprint),
        )
        stored = dict(rows.fetchall())
        return [json.loads(stored[key]) for key in keys]

    def close(self) -> None:
        self._db.close()

    def __enter__(self) -> ResultStore:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

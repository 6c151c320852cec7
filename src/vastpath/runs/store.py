"""Results file: one SQLite row per finished run, written the moment the run ends.

Rows are keyed by (namespace, run key, settings fingerprint), so an interrupted campaign
resumes where it stopped, a finished one recomputes nothing, and runs made with different
settings never mix. The database runs in WAL mode and commits every row on its own.

Safety of the file, checked before anything is read or written (each a one-line
:class:`~vastpath.errors.InputError` naming the file, exit 2 at the CLI):

- ``results.sqlite`` (and its ``-wal`` / ``-shm`` / ``-journal`` companions) must be a regular
  file; a folder, a FIFO or a device is refused.
- a symlink is followed only when it resolves to a file inside the output folder; one that
  points outside it, or nowhere, is refused (nothing is ever written outside ``--out``).
- an existing file must be an SQLite database whose tables are this store's (``runs``,
  ``settings`` with their columns), or an empty one; anything else is refused untouched.
- the file is created only when the first run is stored, whole: the schema is written to a
  temporary file beside it that is then hard-linked into place. A run that fails or is killed
  before its first result leaves no ``results.sqlite`` (and no output folder) behind.
"""

from __future__ import annotations

import contextlib
import json
import os
import sqlite3
import tempfile
import time
from collections.abc import Iterable, Iterator
from pathlib import Path

from vastpath.errors import InputError
from vastpath.runs.campaign import Record, Settings

FILENAME = "results.sqlite"
COMPANIONS = ("-wal", "-shm", "-journal")
"""Suffixes of the files SQLite keeps beside the database."""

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
COLUMNS = {
    "runs": ["namespace", "key", "settings", "record", "seconds", "finished_at"],
    "settings": ["fingerprint", "json"],
}
"""The store's tables and their columns, in order."""


def check_location(folder: Path, path: Path) -> None:
    """Error unless ``path`` and its SQLite companions are absent or regular files that stay
    inside ``folder`` (a symlink must resolve inside it)."""
    inside = folder.resolve()
    for p in (path, *(path.with_name(path.name + s) for s in COMPANIONS)):
        if p.is_symlink():
            target = p.resolve()
            if not target.is_relative_to(inside):
                raise InputError(
                    str(p), f"is a symlink to {target}, outside {folder}: refusing to follow it"
                )
            if not target.exists():
                raise InputError(str(p), f"is a symlink to {target}, which does not exist")
        if p.exists() and not p.is_file():
            kind = "a folder" if p.is_dir() else "not a regular file"
            raise InputError(str(p), f"is {kind}, not a results database")


def check_schema(db: sqlite3.Connection, path: Path) -> None:
    """Error unless the database holds no tables or exactly this store's tables."""
    names = [
        name
        for (name,) in db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")
        if not name.startswith("sqlite_")
    ]
    foreign = sorted(set(names) - set(COLUMNS))
    if foreign:
        raise InputError(
            str(path), f"is an SQLite database of something else (tables {foreign}), not results"
        )
    for table in names:
        columns = [row[1] for row in db.execute(f"PRAGMA table_info({table})")]
        if columns != COLUMNS[table]:
            raise InputError(str(path), f"has a {table!r} table with other columns {columns}")


class ResultStore:
    """The runs stored in ``<folder>/results.sqlite`` for one namespace and one set of settings."""

    def __init__(self, folder: str | Path, namespace: str, settings: Settings) -> None:
        self.folder = Path(folder)
        self.path = self.folder / FILENAME
        self.namespace = namespace
        self.fingerprint = settings.fingerprint()
        self._identity = settings.identity()
        self._db: sqlite3.Connection | None = None
        if self.folder.exists() and not self.folder.is_dir():
            raise InputError(str(self.folder), "exists and is not a folder")
        check_location(self.folder, self.path)
        if self.path.exists():
            self._db = self._connect()

    @contextlib.contextmanager
    def _errors(self) -> Iterator[None]:
        """SQLite's errors (corrupt file, disk full, locked) as one line naming the file."""
        try:
            yield
        except sqlite3.Error as err:
            problem = f"cannot be used as the results database: {err}"
            raise InputError(str(self.path), problem) from None

    def _connect(self) -> sqlite3.Connection:
        """Open the existing database, check it is this store's and make the tables."""
        with self._errors():
            db = sqlite3.connect(self.path, timeout=60, isolation_level=None)
            try:
                check_schema(db, self.path)  # reads the header: "file is not a database"
                db.execute("PRAGMA journal_mode=WAL")
                db.execute("PRAGMA synchronous=NORMAL")
                db.executescript(_SCHEMA)
                db.execute(
                    "INSERT OR IGNORE INTO settings VALUES (?, ?)",
                    (self.fingerprint, self._identity),
                )
            except BaseException:
                db.close()
                raise
        return db

    def _create(self) -> sqlite3.Connection:
        """Create the database whole: schema in a temporary file, hard-linked into place."""
        self.folder.mkdir(parents=True, exist_ok=True)
        check_location(self.folder, self.path)
        fd, name = tempfile.mkstemp(prefix=".results.", suffix=".sqlite", dir=self.folder)
        os.close(fd)
        tmp = Path(name)
        try:
            with self._errors():
                db = sqlite3.connect(tmp, isolation_level=None)
                try:
                    db.executescript(_SCHEMA)
                    db.execute("PRAGMA journal_mode=WAL")
                finally:
                    db.close()
            try:
                os.link(tmp, self.path)
            except FileExistsError:
                pass  # another runner created it meanwhile: use theirs
            except OSError:  # no hard links on this file system
                if not self.path.exists():
                    os.replace(tmp, self.path)
        finally:
            for p in (tmp, *(tmp.with_name(tmp.name + s) for s in COMPANIONS)):
                p.unlink(missing_ok=True)
        check_location(self.folder, self.path)
        return self._connect()

    def _opened(self) -> sqlite3.Connection | None:
        """The database, opened if another process has created it since."""
        if self._db is None and self.path.exists():
            check_location(self.folder, self.path)
            self._db = self._connect()
        return self._db

    def done_keys(self) -> set[str]:
        """Keys of the runs already stored (by this process or another)."""
        if self._opened() is None:
            return set()
        with self._errors():
            rows = self._db.execute(
                "SELECT key FROM runs WHERE namespace = ? AND settings = ?",
                (self.namespace, self.fingerprint),
            )
            return {key for (key,) in rows}

    def add(self, key: str, record_json: str, seconds: float) -> None:
        """Store one finished run; a run already stored keeps its first record."""
        if self._db is None:
            self._db = self._create()
        with self._errors():
            self._db.execute(
                "INSERT OR IGNORE INTO runs VALUES (?, ?, ?, ?, ?, ?)",
                (self.namespace, key, self.fingerprint, record_json, seconds, time.time()),
            )

    def records(self, keys: Iterable[str]) -> list[Record]:
        """Records of ``keys``, in that order (a missing key is a KeyError)."""
        stored: dict[str, str] = {}
        if self._opened() is not None:
            with self._errors():
                rows = self._db.execute(
                    "SELECT key, record FROM runs WHERE namespace = ? AND settings = ?",
                    (self.namespace, self.fingerprint),
                )
                stored = dict(rows.fetchall())
        out = []
        for key in keys:
            try:
                out.append(json.loads(stored[key]))
            except (json.JSONDecodeError, TypeError, RecursionError):
                raise InputError(str(self.path), f"holds an unreadable record of {key}") from None
        return out

    def close(self) -> None:
        if self._db is not None:
            self._db.close()
            self._db = None

    def __enter__(self) -> ResultStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

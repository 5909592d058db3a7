"""The results store: one SQLite file per ``--out`` folder, one record per task key.

Every experiment and the soak keep their records in ``OUT/tasks.sqlite`` (the standard
library's :mod:`sqlite3`, write-ahead log). A record is the task key (the PRIMARY KEY), the hash
of the settings it was computed under and the row as JSON (so numbers, booleans and text come
back with their type), written in its own transaction: a run killed at any moment leaves every
finished task stored exactly once and no half record. ``OUT/tasks.csv`` is an export written
from the store (a temporary file renamed over the old one), never read back while the store is
there.

Only the process that runs the command writes: worker processes and Dask workers return their
rows to it (:mod:`mwnav.experiments.workers`), so there is one writer and no lock to share.

What a damaged folder gives:

- a ``tasks.sqlite`` that SQLite cannot read, that fails its integrity check or that misses a
  table is moved aside to ``tasks.sqlite.damaged``; the records still readable in it and the
  rows of the last ``tasks.csv`` export are kept, the rest is recomputed, and one warning line
  names the file;
- records that SQLite reads but that are not what a task writes (a row that is not JSON, not
  an object of scalars, without the store's columns, or whose key its task columns do not
  give) are dropped and recomputed, with one warning line; the file as found is copied to
  ``tasks.sqlite.damaged`` first;
- an empty ``tasks.sqlite`` (a run killed while it created the file, or a truncation) beside a
  ``tasks.csv`` takes the export's rows, with one warning line;
- a ``tasks.csv`` imported into a new store (the results committed before the store existed)
  loses only its damaged lines (:func:`~mwnav.experiments.tasks_csv.read_export` says which);
  the file as found is kept as ``tasks.csv.damaged``;
- a directory in place of either file, an unreadable header or the records of another
  experiment: :class:`StoreError` (``mwnav`` exit code 2) naming the file.
"""

from __future__ import annotations

import csv
import hashlib
import json
import shutil
import sqlite3
import sys
import tempfile
from collections import Counter
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from mwnav.experiments.report import atomic_path
from mwnav.experiments.salvage import copy_with_true_size, intact_row, readable_rows
from mwnav.experiments.tasks_csv import (
    ResultsMismatch,
    StoreError,
    read_export,
    refuse_directory,
)

__all__ = ["ResultsMismatch", "ResultsStore", "StoreError", "settings_hash"]

FORMAT = "mwnav-results 1"
_SCHEMA = (
    "CREATE TABLE IF NOT EXISTS meta (name TEXT PRIMARY KEY, value TEXT NOT NULL)",
    "CREATE TABLE IF NOT EXISTS records (key TEXT PRIMARY KEY, settings TEXT NOT NULL, "
    "row TEXT NOT NULL)",
)
_PLAIN = (bool, int, float, str)


class _Damaged(Exception):
    """The store file is there but SQLite cannot use it; the message says why."""


def settings_hash(settings: Mapping[str, Any]) -> str:
    """A short stable hash of the settings records are computed under.

    Examples
    --------
    >>> from mwnav.experiments.store import settings_hash
    >>> settings_hash({"a": 1, "b": "x"}) == settings_hash({"b": "x", "a": 1})
    True
    >>> len(settings_hash({}))
    16
    """
    text = json.dumps(dict(settings), sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _plain(value: Any) -> Any:
    # numpy scalars (np.float64, np.int64, np.bool_) become the Python scalars JSON knows.
    if not isinstance(value, _PLAIN) and hasattr(value, "item"):
        value = value.item()
    if value is not None and not isinstance(value, _PLAIN):
        raise ValueError(f"a result must be a scalar (int, float, str, bool), got {value!r}")
    return value


class ResultsStore:
    """The records of one ``--out`` folder (see the module's notes); use as a context manager.

    Parameters
    ----------
    path : path-like
        The SQLite file (created when missing).
    task_columns : sequence of str
        The columns that identify a task (key first); the store refuses records of others.
    settings : mapping
        What the records depend on besides the task's own fields; records computed under other
        settings are not reused (:meth:`records` leaves them out, :attr:`stale` counts them).
    key_of : callable
        ``key_of(row) -> str``: the key a row's task columns give, to check imported rows.
    export : path-like, optional
        The ``tasks.csv`` beside it: imported when the store is new or damaged.
    timeout : float
        Seconds to wait for another process writing the store before giving up.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from mwnav.experiments.store import ResultsStore
    >>> d = Path(tempfile.mkdtemp())
    >>> opts = dict(task_columns=["key"], settings={"n": 1}, key_of=lambda r: r["key"])
    >>> with ResultsStore(d / "tasks.sqlite", **opts) as store:
    ...     store.put("a", {"key": "a", "cost": 3.5})
    ...     store.put("a", {"key": "a", "cost": 3.5})  # the same key replaces, never duplicates
    >>> with ResultsStore(d / "tasks.sqlite", **opts) as store:
    ...     store.records(), store.export(d / "tasks.csv", order=["a"]).read_text()
    ({'a': {'key': 'a', 'cost': 3.5}}, 'key,cost\\na,3.5\\n')
    >>> with ResultsStore(d / "tasks.sqlite", **{**opts, "settings": {"n": 2}}) as store:
    ...     store.records(), store.stale
    ({}, 1)
    """

    def __init__(
        self,
        path: str | Path,
        *,
        task_columns: Sequence[str],
        settings: Mapping[str, Any],
        key_of: Callable[[dict], str],
        export: str | Path | None = None,
        timeout: float = 30.0,
    ) -> None:
        self.path = Path(path)
        self._timeout = timeout
        self.task_columns = list(task_columns)
        self.settings = settings_hash(settings)
        self._key_of = key_of
        self._export = Path(export) if export is not None else None
        refuse_directory(self.path, "a results store")
        refuse_directory(self.path.with_name(self.path.name + ".damaged"), "a results store")
        if self._export is not None:
            refuse_directory(self._export, "a results table")
            refuse_directory(self._export.with_name(self._export.name + ".damaged"), "a table")
        self._db: sqlite3.Connection | None = None
        self._found_in: dict[str, Path] = {}  # keys not found in self.path: where they were
        existed = self.path.exists()
        try:
            try:
                self._db = self._connect(self.path)
                if self._check() is None:
                    self._new(empty=existed)
                self._check_task_columns()
                self.columns: list[str] | None = self._meta("columns")
                self._stored = self._load()
            except _Damaged as err:
                self._recover(str(err))
                self.columns = self._meta("columns")
                self._stored = self._load()
        except BaseException:
            self.close()
            raise
        self.stale = sum(1 for s, _ in self._stored.values() if s != self.settings)

    # --- opening, checking, recovering -------------------------------------------------------
    def _connect(self, path: Path) -> sqlite3.Connection:
        try:
            db = sqlite3.connect(path, timeout=self._timeout, isolation_level=None)
        except sqlite3.Error as err:
            raise _unusable(path, err) from None
        try:
            db.execute("PRAGMA journal_mode=WAL")
            db.execute("PRAGMA synchronous=NORMAL")  # a killed process loses no commit in WAL
        except sqlite3.DatabaseError as err:
            db.close()
            if isinstance(err, sqlite3.OperationalError):  # locked, read-only, no space: not damage
                raise _unusable(path, err) from None
            raise _Damaged(str(err)) from None
        return db

    def _check(self) -> dict | None:
        """The meta table when the store is sound; None when it is empty (new)."""
        try:
            tables = {r[0] for r in self._db.execute("SELECT name FROM sqlite_master")}
            if not tables & {"meta", "records"}:
                return None
            if {"meta", "records"} - tables:
                raise _Damaged(f"table {sorted({'meta', 'records'} - tables)[0]} missing")
            (ok,) = self._db.execute("PRAGMA quick_check").fetchone()
            if ok != "ok":
                raise _Damaged(ok)
            meta = dict(self._db.execute("SELECT name, value FROM meta"))
        except sqlite3.OperationalError as err:
            raise _unusable(self.path, err) from None
        except sqlite3.DatabaseError as err:
            raise _Damaged(str(err)) from None
        if meta.get("format") != json.dumps(FORMAT) or "task_columns" not in meta:
            raise _Damaged("not a results store of this format")
        return meta

    def _create(self, records: Iterable[tuple[str, str, dict]], *, columns: list | None) -> None:
        """Schema, meta and the imported records: one transaction, so a kill leaves none of it."""
        with self._transaction():
            for statement in _SCHEMA:
                self._db.execute(statement)
            meta = {"format": FORMAT, "task_columns": self.task_columns, "columns": columns}
            self._db.executemany(
                "INSERT OR REPLACE INTO meta VALUES (?, ?)",
                [(k, json.dumps(v)) for k, v in meta.items()],
            )
            self._db.executemany(
                "INSERT OR REPLACE INTO records VALUES (?, ?, ?)",
                [(key, s, json.dumps(row)) for key, s, row in records],
            )

    def _new(self, *, empty: bool) -> None:
        """A new store holding the export's rows; ``empty``: the file was there, with no tables."""
        header, records = self._import_export()
        self._create(records, columns=header)
        self._found_in = {key: self._export for key, _, _ in records}
        if empty and self._export is not None and self._export.exists():
            _warn(
                f"{self.path} was empty (a run killed while creating it, or damage): took "
                f"{_count(len(records), 'record')} from {self._export.name}, the rest is "
                "recomputed"
            )

    def _import_export(
        self, *, quiet: bool = False
    ) -> tuple[list[str] | None, list[tuple[str, str, dict]]]:
        """Header and intact rows of the ``tasks.csv`` beside the store, with these settings."""
        if self._export is None or not self._export.exists():
            return None, []
        header, rows, problems = read_export(
            self._export, task_columns=self.task_columns, key_of=self._key_of
        )
        if problems and not quiet:
            damaged = self._export.with_name(self._export.name + ".damaged")
            shutil.copyfile(self._export, damaged)
            more = f" and {len(problems) - 1} more" if len(problems) > 1 else ""
            _warn(
                f"{self._export}: {_count(len(problems), 'damaged line')} dropped "
                f"({problems[0]}{more}); kept {_count(len(rows), 'row')}, the rest is "
                f"recomputed; the file as found is in {damaged.name}"
            )
        return header, [(key, self.settings, row) for key, row in rows.items()]

    def _recover(self, reason: str) -> None:
        """Move the damaged file aside; a new store of what it and the export still hold."""
        if self._db is not None:
            self._db.close()
        aside = self.path.with_name(self.path.name + ".damaged")
        for suffix in ("", "-wal", "-shm"):
            part = Path(f"{self.path}{suffix}")
            if part.exists():
                part.replace(f"{aside}{suffix}")
            else:
                Path(f"{aside}{suffix}").unlink(missing_ok=True)
        saved = self._salvage(aside)
        self._db = self._connect(self.path)
        try:
            header, imported = self._import_export(quiet=True)
        except StoreError:  # the export is damaged too: keep what the store held
            header, imported = None, []
        if header is None and saved:
            header = list(next(iter(saved.values()))[1])
        saved = {k: (s, row) for k, (s, row) in saved.items() if list(row) == header}
        merged = {key: (key, s, row) for key, s, row in imported}
        merged.update({key: (key, s, row) for key, (s, row) in saved.items()})
        self._create(merged.values(), columns=header)
        self._found_in = {key: aside if key in saved else self._export for key in merged}
        export = self._export.name if self._export else "the export"
        _warn(
            f"{self.path} is damaged ({' '.join(reason.split())}): kept "
            f"{_count(len(merged), 'intact record')} ({len(saved)} from it, the others from "
            f"{export}), the rest is recomputed; the file as found is in {aside.name}"
        )

    def _salvage(self, damaged: Path) -> dict[str, tuple[str, dict]]:
        """The records still readable in a damaged store, each checked against its key."""
        saved: dict[str, tuple[str, dict]] = {}
        with tempfile.TemporaryDirectory(dir=self.path.parent, prefix=".salvage-") as tmp:
            copy = Path(tmp) / "copy.sqlite"
            copy_with_true_size(damaged, copy)
            if Path(f"{damaged}-wal").exists():
                shutil.copyfile(f"{damaged}-wal", f"{copy}-wal")
            try:
                db = sqlite3.connect(copy, isolation_level=None)
            except sqlite3.DatabaseError:
                return saved
            try:
                rows = readable_rows(db)
            finally:
                db.close()
        for key, s, text in rows:
            row, _ = intact_row(key, text, key_of=self._key_of)
            if row is not None and isinstance(s, str):
                saved[key] = (s, row)
        return saved

    def _check_task_columns(self) -> None:
        found = self._meta("task_columns")
        if found != self.task_columns:
            raise ResultsMismatch(
                f"{self.path} holds tasks with columns {found} but these tasks have "
                f"{self.task_columns}: it was written by another experiment or other options; "
                "use another --out directory or delete the file"
            )

    def _meta(self, name: str) -> Any:
        row = self._db.execute("SELECT value FROM meta WHERE name = ?", (name,)).fetchone()
        return json.loads(row[0]) if row else None

    def _load(self) -> dict[str, tuple[str, dict]]:
        """The records; those that are not rows a task writes are dropped (one warning)."""
        try:
            rows = self._db.execute("SELECT key, settings, row FROM records").fetchall()
        except sqlite3.OperationalError as err:
            raise _unusable(self.path, err) from None
        except sqlite3.DatabaseError as err:
            raise _Damaged(str(err)) from None
        stored, bad = {}, {}
        for key, s, text in rows:
            row, why = intact_row(key, text, key_of=self._key_of, columns=self.columns)
            if row is None or not isinstance(s, str):
                bad[key] = why or "its settings hash is not text"
            else:
                stored[key] = (s, row)
        if bad:
            self._drop(bad, kept=len(stored))
        return stored

    def _drop(self, bad: dict[str, str], *, kept: int) -> None:
        """Delete the damaged records, after a copy of the file as found; one warning."""
        aside = self.path.with_name(self.path.name + ".damaged")
        try:
            for suffix in ("", "-wal", "-shm"):
                Path(f"{aside}{suffix}").unlink(missing_ok=True)
            copy = sqlite3.connect(aside)
        except (OSError, sqlite3.Error) as err:
            raise StoreError(
                f"{aside}: cannot write it ({err}): free space or use another --out"
            ) from None
        try:
            self._db.backup(copy)
        except sqlite3.Error as err:
            raise _unusable(aside, err) from None
        finally:
            copy.close()
        with self._transaction():
            self._db.executemany("DELETE FROM records WHERE key = ?", [(k,) for k in bad])
        key, why = next(iter(bad.items()))
        more = f" and {len(bad) - 1} more" if len(bad) > 1 else ""
        _warn(
            f"{self.path}: {_count(len(bad), 'damaged record')} dropped ({key}: {why}{more}); "
            f"kept {_count(kept, 'record')}, the rest is recomputed; the file as found is in "
            f"{aside.name}"
        )

    @contextmanager
    def _transaction(self) -> Iterator[None]:
        """``BEGIN IMMEDIATE`` ... ``COMMIT``, or ``ROLLBACK`` when the block raises."""
        try:
            self._db.execute("BEGIN IMMEDIATE")
            try:
                yield
            except BaseException:
                if self._db.in_transaction:
                    self._db.execute("ROLLBACK")
                raise
            self._db.execute("COMMIT")
        except sqlite3.Error as err:
            raise _unusable(self.path, err) from None

    # --- the public side ---------------------------------------------------------------------
    def records(self) -> dict[str, dict]:
        """Rows by key of the records computed under this store's settings."""
        return {key: row for key, (s, row) in self._stored.items() if s == self.settings}

    def found_in(self, keys: Iterable[str]) -> str:
        """Where the records of ``keys`` were when the store opened: the store, or the files a
        damaged or new store took them from (with counts when there are several).

        Examples
        --------
        >>> import tempfile
        >>> from pathlib import Path
        >>> from mwnav.experiments.store import ResultsStore
        >>> d = Path(tempfile.mkdtemp())
        >>> _ = (d / "tasks.csv").write_text("key,x\\na,1\\nb,2\\n")
        >>> opts = dict(task_columns=["key"], settings={}, key_of=lambda r: r["key"])
        >>> with ResultsStore(d / "tasks.sqlite", export=d / "tasks.csv", **opts) as store:
        ...     store.put("c", {"key": "c", "x": 3})
        ...     store.found_in(["a", "b"]) == str(d / "tasks.csv")
        True
        >>> with ResultsStore(d / "tasks.sqlite", export=d / "tasks.csv", **opts) as store:
        ...     store.found_in(["a", "b", "c"]) == str(d / "tasks.sqlite")
        True
        """
        counts = Counter(self._found_in.get(key, self.path) for key in keys)
        if len(counts) <= 1:
            return str(next(iter(counts), self.path))
        return " and ".join(f"{path} ({n})" for path, n in counts.most_common())

    def put(self, key: str, row: Mapping[str, Any]) -> None:
        """Store one record in its own transaction (replacing any record of the same key)."""
        row = {k: _plain(v) for k, v in row.items()}
        if self.columns is not None and list(row) != self.columns:
            n = len(self.task_columns)
            raise ResultsMismatch(
                f"task {key} returned columns {list(row)[n:]} but {self.path} has "
                f"{self.columns[n:]}: use another --out directory"
            )
        with self._transaction():
            if self.columns is None:
                self._db.execute(
                    "INSERT OR REPLACE INTO meta VALUES ('columns', ?)", (json.dumps(list(row)),)
                )
            self._db.execute(
                "INSERT OR REPLACE INTO records VALUES (?, ?, ?)",
                (key, self.settings, json.dumps(row)),
            )
        self.columns = self.columns or list(row)
        self._stored[key] = (self.settings, row)

    def export(self, path: str | Path, *, order: Sequence[str] = ()) -> Path:
        """Write every record as CSV (keys in ``order`` first, then the others by key)."""
        path = Path(path)
        refuse_directory(path, "a results table")
        first = [k for k in dict.fromkeys(order) if k in self._stored]
        keys = first + sorted(set(self._stored) - set(first))
        with atomic_path(path) as tmp, tmp.open("w", newline="") as f:
            writer = csv.writer(f)
            if self.columns:
                writer.writerow(self.columns)
                writer.writerows([self._stored[k][1].get(c) for c in self.columns] for k in keys)
        return path

    def close(self) -> None:
        """Close the database (the write-ahead log is folded back into the file)."""
        if self._db is not None:
            self._db.close()

    def __enter__(self) -> ResultsStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _unusable(path: Path, err: sqlite3.Error) -> StoreError:
    """The one-line error for a store SQLite cannot open or write (no space, read-only, busy)."""
    return StoreError(
        f"{path}: cannot use it ({err}): free space, make it writable, stop the other run "
        "writing it, or use another --out"
    )


def _count(n: int, thing: str) -> str:
    """``1 record``, ``2 records``."""
    return f"{n} {thing}" if n == 1 else f"{n} {thing}s"


def _warn(message: str) -> None:
    print(f"warning: {message}", file=sys.stderr)

"""What a damaged SQLite results store still holds (:class:`~mwnav.experiments.store.ResultsStore`).

Two steps get back the records before the damage: :func:`copy_with_true_size` copies the file
with the page count its length gives (SQLite trusts the header's count and calls a truncated
file malformed as a whole), and :func:`readable_rows` scans the ``records`` table, then asks
for each rowid past the point where the scan broke off. :func:`intact_row` says which of the
records read are rows a task writes, in a sound store as in a damaged one.
"""

from __future__ import annotations

import json
import sqlite3
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

__all__ = ["copy_with_true_size", "intact_row", "readable_rows"]


def intact_row(
    key: str,
    text: Any,
    *,
    key_of: Callable[[dict], str],
    columns: Sequence[str] | None = None,
) -> tuple[dict | None, str]:
    """The row a stored record holds, or None and why it is not a row that a task writes.

    A task's row is a JSON object of scalars (or nulls), with the store's ``columns`` in their
    order when given, whose ``key`` is the record's and the one its task columns give
    (``key_of(row)``).

    Examples
    --------
    >>> from mwnav.experiments.salvage import intact_row
    >>> key_of = lambda row: f"t{row['n']}"
    >>> intact_row("t1", '{"key": "t1", "n": 1}', key_of=key_of)
    ({'key': 't1', 'n': 1}, '')
    >>> intact_row("t1", "[1, 2]", key_of=key_of), intact_row("t1", "{}", key_of=key_of)
    ((None, 'not a row of scalars'), (None, 'its key does not match its task columns'))
    >>> intact_row("t1", '{"key": "t1", "n": 1}', key_of=key_of, columns=["key", "n", "x"])
    (None, "not the store's columns")
    """
    try:
        row = json.loads(text)
    except (TypeError, ValueError):
        return None, "not JSON"
    if not isinstance(row, dict) or not all(
        v is None or isinstance(v, bool | int | float | str) for v in row.values()
    ):
        return None, "not a row of scalars"
    if columns is not None and list(row) != list(columns):
        return None, "not the store's columns"
    try:
        good = row.get("key") == key == key_of(row)
    except (ValueError, TypeError, KeyError, AttributeError):
        good = False
    return (row, "") if good else (None, "its key does not match its task columns")


def copy_with_true_size(source: Path, target: Path) -> None:
    """Copy a database file; a truncated one gets the page count its length gives.

    SQLite trusts the page count in the header and calls the whole file malformed when pages
    are missing at its end; with the count of the pages present, the pages before the cut read.
    """
    data = bytearray(source.read_bytes())
    if data[:16] == b"SQLite format 3\x00" and len(data) >= 100:
        size = int.from_bytes(data[16:18], "big")
        page = 65536 if size == 1 else size
        if page >= 512:
            data[28:32] = (len(data) // page).to_bytes(4, "big")
    target.write_bytes(bytes(data))


def readable_rows(db: sqlite3.Connection, *, probe: int = 10_000) -> list[tuple]:
    """The records a damaged database still gives: a scan, then one rowid at a time past it.

    ``probe`` rowids are tried past the scan when the table's largest rowid cannot be read.

    Examples
    --------
    >>> import sqlite3
    >>> from mwnav.experiments.salvage import readable_rows
    >>> db = sqlite3.connect(":memory:")
    >>> _ = db.execute("CREATE TABLE records (key TEXT PRIMARY KEY, settings TEXT, row TEXT)")
    >>> _ = db.execute("INSERT INTO records VALUES ('a', 'f00d', '{}')")
    >>> readable_rows(db)
    [('a', 'f00d', '{}')]
    """
    rows: list[tuple] = []
    query = "SELECT rowid, key, settings, row FROM records"
    try:
        for row in db.execute(query):
            rows.append(row)
        return [r[1:] for r in rows]
    except sqlite3.DatabaseError:
        pass  # a page the scan needed is gone: try each rowid the scan did not reach
    last = rows[-1][0] if rows else 0
    try:
        top = int(db.execute("SELECT max(rowid) FROM records").fetchone()[0] or 0)
    except sqlite3.DatabaseError:
        top = last + probe
    for rowid in range(last + 1, top + 1):
        try:
            row = db.execute(query + " WHERE rowid = ?", (rowid,)).fetchone()
        except sqlite3.DatabaseError:
            continue
        if row is not None:
            rows.append(row)
    return [r[1:] for r in rows]

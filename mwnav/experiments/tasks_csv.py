"""Reading a ``tasks.csv`` back: the rows it holds intact, and the lines that are damaged.

A results folder written before the store existed (:mod:`mwnav.experiments.store`) has only its
``tasks.csv``; the store imports it once, and after damage it takes the rows of the last export.
:func:`read_export` keeps every intact row and names each damaged line: torn (a run killed
mid-write), an unterminated quote or another malformed line, bytes that are not UTF-8, a wrong
number of fields, a key that the row's own task columns do not give, text in a column whose
other rows hold numbers (or booleans), and a key written twice with different values (both
copies dropped: which one is right cannot be known). A directory in place of the file, a first
line that is not a header, and the columns of another experiment raise.
"""

from __future__ import annotations

import csv
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from mwnav.arguments import UsageError

__all__ = ["ResultsMismatch", "StoreError", "parse_scalar", "read_export", "refuse_directory"]


class StoreError(UsageError):
    """The store or the ``tasks.csv`` beside it cannot be used as it is (exit 2, names the file)."""


class ResultsMismatch(StoreError):
    """The results in ``--out`` were written by another experiment or other options."""


def parse_scalar(text: str) -> bool | int | float | str:
    """A CSV cell back to its type: booleans, ints, floats (``repr`` round-trips), else text.

    Examples
    --------
    >>> from mwnav.experiments.tasks_csv import parse_scalar
    >>> parse_scalar("True"), parse_scalar("3"), parse_scalar("0.5"), parse_scalar("4,4 6,3")
    (True, 3, 0.5, '4,4 6,3')
    """
    if text in ("True", "False"):
        return text == "True"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def _kind(value: Any) -> str:
    if isinstance(value, bool):
        return "bool"
    return "number" if isinstance(value, int | float) else "text"


def refuse_directory(path: Path, what: str) -> None:
    """:class:`StoreError` when ``path`` is a directory where a file of ``what`` belongs."""
    if path.is_dir():
        raise StoreError(f"{path} is a directory, not {what}: move it away or use another --out")


def read_export(
    path: Path, *, task_columns: Sequence[str], key_of: Callable[[dict], str]
) -> tuple[list[str], dict[str, dict], list[str]]:
    """Header, intact rows by key and the damaged lines (a phrase each) of a ``tasks.csv``."""
    refuse_directory(path, "a results table")
    try:
        raw = path.read_bytes()
    except OSError as err:
        raise StoreError(f"{path}: cannot read it: {err.strerror or err}") from None
    lines = raw.split(b"\n")
    problems = [] if lines[-1] == b"" else [f"line {len(lines)} torn"]
    lines = [x.rstrip(b"\r") for x in lines[:-1]]
    header = _fields(lines[0]) if lines else None
    if not lines or header is None or len(set(header)) != len(header) or "key" not in header:
        raise StoreError(
            f"{path}: line 1 is not a header of results: fix it, or move the file away to "
            "recompute its tasks"
        )
    if header[: len(task_columns)] != list(task_columns):
        raise ResultsMismatch(
            f"{path} has columns {header[: len(task_columns)]} but these tasks have "
            f"{list(task_columns)}: it was written by another experiment or other options; "
            "use another --out directory or delete the file"
        )
    rows: dict[str, dict] = {}
    twice: set[str] = set()
    for number, line in enumerate(lines[1:], start=2):
        values = _fields(line) if line else []
        if values is None or (values and len(values) != len(header)):
            problems.append(f"line {number} unreadable")
            continue
        if not values:
            continue
        row = {k: v if k == "key" else parse_scalar(v) for k, v in zip(header, values, strict=True)}
        try:
            good = key_of(row) == row["key"]
        except (ValueError, TypeError, KeyError):
            good = False
        if not good:
            problems.append(f"line {number}: key does not match its columns")
        elif row["key"] in rows and rows[row["key"]] != row:
            twice.add(row["key"])
        else:
            rows[row["key"]] = row
    for key in twice:
        del rows[key]
        problems.append(f"key {key} written twice with different values")
    problems += _text_in_numbers(rows, header[len(task_columns) :])
    return header, rows, problems


def _fields(line: bytes) -> list[str] | None:
    """One CSV line's fields, or None when it is not UTF-8 or not a well-formed CSV line."""
    try:
        return next(csv.reader([line.decode()], strict=True), [])
    except (UnicodeDecodeError, csv.Error):
        return None


def _text_in_numbers(rows: dict[str, dict], columns: Sequence[str]) -> list[str]:
    """Drop rows with text where most rows of a column hold numbers (or booleans)."""
    problems = []
    for column in columns:
        kinds = [_kind(r[column]) for r in rows.values()]
        major = max(set(kinds), key=kinds.count) if kinds else "text"
        if major == "text":
            continue
        for key in [k for k, r in rows.items() if _kind(r[column]) != major]:
            problems.append(f"{column} of {key} is {rows.pop(key)[column]!r}")
    return problems

"""Reading world descriptions safely: size and nesting limits, bounded number literals, short reprs.

:meth:`mwnav.GridWorld.from_json` must turn *any* text into a world or an :class:`InvalidWorld`
naming the problem, and never into a ``RecursionError`` (``json`` recurses once per bracket), an
``OverflowError`` (a 400-digit ``cell_size``) or Python's "exceeds the limit for integer string
conversion" (a 5000-digit ``size``). So, before anything is allocated:

- the text is at most :data:`MAX_JSON_CHARS` characters (a file's size is checked before reading);
- brackets nest at most :data:`MAX_NESTING` deep, found by one linear scan outside strings before
  ``json.loads`` runs (a world nests 3 deep: object, list of cells, cell);
- number literals longer than :data:`MAX_LITERAL_CHARS` are not converted at all: they become a
  :class:`Unparsed` placeholder that every field check refuses by name.

Examples
--------
>>> load_object('{"size": 10}')
{'size': 10}
>>> load_object("[" * 100000 + "]" * 100000)
Traceback (most recent call last):
...
mwnav.world.InvalidWorld: JSON nests 100000 brackets deep: a world nests 3 deep, at most 32
>>> load_object('{"size": ' + "9" * 5000 + "}")["size"]
9999999999…(5000 chars)
>>> short(10**5000)
'an int of about 5000 digits'
"""

from __future__ import annotations

import itertools
import json
import os
import re
import reprlib
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from mwnav.checks import is_integer

__all__ = [
    "MAX_JSON_CHARS",
    "MAX_LITERAL_CHARS",
    "MAX_NESTING",
    "InvalidWorld",
    "Unparsed",
    "load_object",
    "read_text",
    "short",
]

MAX_JSON_CHARS = 10_000_000  #: characters; a 200 x 200 world listing every cell is ~0.5 MB
MAX_NESTING = 32  #: brackets deep (a world needs 3)
MAX_LITERAL_CHARS = 40  #: digits of a number literal (an int64 has 19, a float's repr <= 24)

# A JSON string: quote, then anything but quote/backslash or an escape pair, then quote. The two
# alternatives cannot match the same character, so the scan is linear (no backtracking).
_STRING = re.compile(r'"(?:[^"\\]|\\.)*"', re.DOTALL)


class InvalidWorld(ValueError):
    """A world description that cannot be a world; the message names the field and the value."""


InvalidWorld.__module__ = "mwnav.world"  # where users import it from


class Unparsed:
    """A number literal too long to convert; kept as text so that the field check can name it."""

    __slots__ = ("text",)

    def __init__(self, text: str) -> None:
        self.text = text

    def __repr__(self) -> str:  # reads as the number in messages: "got 1000000000…(401 chars)"
        return f"{self.text[:10]}…({len(self.text)} chars)"


class _Short(reprlib.Repr):
    """``reprlib`` that also shortens huge ints (``repr`` refuses ints over 4300 digits)."""

    def __init__(self) -> None:
        super().__init__()
        self.maxlevel, self.maxlist, self.maxtuple, self.maxother = 3, 4, 4, 60
        self.maxstring, self.maxlong = 60, 40

    def repr_int(self, x: int, level: int) -> str:
        if x.bit_length() > 128:  # log10(2) digits per bit; str() of a 5000-digit int raises
            return f"an int of about {round(x.bit_length() * 0.30103)} digits"
        return super().repr_int(x, level)


_SHORT = _Short()


def short(value: Any) -> str:
    """A repr of ``value`` for an error message: at most ~60 characters, never an exception.

    Examples
    --------
    >>> short([[1, 2]] * 100)
    '[[1, 2], [1, 2], [1, 2], [1, 2], ...]'
    >>> short(float("nan")), short("x" * 100)
    ('nan', "'xxxxxxxxxxxxxxxxxxxxxxxxxxx...xxxxxxxxxxxxxxxxxxxxxxxxxxxx'")
    """
    if isinstance(value, np.integer):
        value = int(value)
    try:
        return _SHORT.repr(value)
    except Exception:  # a user object whose __repr__ fails must not hide the real error
        return f"<{type(value).__name__} object>"


def _int(literal: str) -> int | Unparsed:
    return int(literal) if len(literal) <= MAX_LITERAL_CHARS else Unparsed(literal)


def _float(literal: str) -> float | Unparsed:
    # float("1e400") is inf, which the field checks refuse as not finite: only length matters here.
    return float(literal) if len(literal) <= MAX_LITERAL_CHARS else Unparsed(literal)


def nesting(text: str) -> int:
    """The deepest bracket nesting of JSON ``text`` outside strings (one linear pass).

    An unterminated string counts as ending the text: ``json.loads`` then reports it.

    Examples
    --------
    >>> nesting('{"a": [[1, 2]], "b": "[[[["}')
    3
    """
    stripped = _STRING.sub('""', text)
    cut = stripped.find('"', 0)
    while cut != -1 and stripped.startswith('""', cut):  # skip the emptied strings
        cut = stripped.find('"', cut + 2)
    if cut != -1:
        stripped = stripped[:cut]
    codes = np.frombuffer(stripped.encode("utf-8", "surrogatepass"), dtype=np.uint8)
    step = np.isin(codes, (91, 123)).astype(np.int32) - np.isin(codes, (93, 125))
    return int(np.cumsum(step).max(initial=0))


def read_text(text_or_path: str | os.PathLike[str]) -> str:
    """JSON text itself, or the text of the file it names (at most :data:`MAX_JSON_CHARS`)."""
    if isinstance(text_or_path, os.PathLike):
        path = Path(text_or_path)
    elif isinstance(text_or_path, str):
        stripped = text_or_path.lstrip()
        if stripped.startswith(("{", "[")):
            return text_or_path
        try:
            is_file = os.path.isfile(text_or_path)
        except (OSError, ValueError):  # e.g. a name too long or with NUL: not a path
            is_file = False
        if not is_file:
            if stripped.endswith(".json") or os.sep in stripped:
                raise InvalidWorld(f"world file {short(text_or_path)} does not exist")
            return text_or_path  # JSON like `3`, or a mistyped file name: load_object says which
        path = Path(text_or_path)
    else:
        kind = type(text_or_path).__name__
        raise InvalidWorld(f"from_json needs JSON text or a path, got {kind}")
    try:
        if path.stat().st_size > 4 * MAX_JSON_CHARS:  # UTF-8 takes at most 4 bytes a character
            raise InvalidWorld(
                f"world file {short(str(path))} has {path.stat().st_size} bytes: "
                f"at most {MAX_JSON_CHARS} characters"
            )
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InvalidWorld(f"world file {short(str(path))} does not exist") from None
    except (OSError, UnicodeDecodeError) as err:
        raise InvalidWorld(f"world file {short(str(path))} cannot be read: {err}") from None


def _unique(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    # JSON allows a key twice and Python keeps the last: a world that says its size twice is
    # ambiguous, so it is refused rather than read one way.
    data: dict[str, Any] = {}
    for key, value in pairs:
        if key in data:
            raise InvalidWorld(f"field {short(key)} is given twice: give each field once")
        data[key] = value
    return data


def load_object(text: str) -> dict[str, Any]:
    """Parse JSON ``text`` into a dict within the limits above, or raise :class:`InvalidWorld`."""
    if len(text) > MAX_JSON_CHARS:
        raise InvalidWorld(f"the world's JSON has {len(text)} characters: at most {MAX_JSON_CHARS}")
    depth = nesting(text)
    if depth > MAX_NESTING:
        raise InvalidWorld(
            f"JSON nests {depth} brackets deep: a world nests 3 deep, at most {MAX_NESTING}"
        )
    try:
        data = json.loads(text, parse_int=_int, parse_float=_float, object_pairs_hook=_unique)
    except InvalidWorld:
        raise
    except json.JSONDecodeError as err:
        if not text.lstrip().startswith(("{", "[")) and os.sep not in text:
            raise InvalidWorld(
                f"{short(text)} is not JSON text and no world file of that name exists: give "
                "a path to an existing file or the world as JSON"
            ) from None
        raise InvalidWorld(
            f"malformed JSON at line {err.lineno} column {err.colno}: {err.msg}"
        ) from None
    except (RecursionError, ValueError, MemoryError) as err:  # belt and braces: never leak these
        raise InvalidWorld(f"the world's JSON cannot be read: {short(str(err))}") from None
    if not isinstance(data, dict):
        raise InvalidWorld(f"a world must be a JSON object {{...}}, got {type(data).__name__}")
    return data


# --- field values: cells and lists of them, read only as far as needed -------------------------
def _not_a_list(value: Any) -> bool:
    return isinstance(value, str | bytes | dict | Unparsed) or not isinstance(value, Iterable)


def _take(values: Iterable[Any], limit: int, name: str) -> list[Any]:
    """At most ``limit`` items of ``values`` (which may be endless), or InvalidWorld naming it."""
    try:
        items = list(itertools.islice(values, limit + 1))
    except Exception as err:  # a user iterable that fails: its message, under the field's name
        raise InvalidWorld(f"{name} cannot be read: {short(str(err))}") from None
    if len(items) > limit:
        raise InvalidWorld(f"{name} lists more than {limit} items: at most {limit}")
    return items


def read_cell(value: Any, name: str) -> tuple[int, int]:
    """Normalise ``value`` to an ``(i, j)`` tuple of Python ints or raise InvalidWorld naming it."""
    items = None if _not_a_list(value) else _take(value, 3, name)  # 3 read: a cell has 2
    if items is None or len(items) != 2 or not all(is_integer(v) for v in items):
        raise InvalidWorld(f"{name} {short(value)} is not a cell: give a pair of ints [i, j]")
    return (int(items[0]), int(items[1]))


def read_cells(values: Any, name: str, limit: int) -> list[tuple[int, int]]:
    if _not_a_list(values):
        raise InvalidWorld(f"{name} must be a list of cells [[i, j], ...], got {short(values)}")
    if isinstance(values, set | frozenset):
        try:
            values = sorted(values)  # a stable index for the messages
        except TypeError:
            values = list(values)
    return [read_cell(v, f"{name}[{k}]") for k, v in enumerate(_take(values, limit, name))]

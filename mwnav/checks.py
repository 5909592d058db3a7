"""The checks vocabulary: one meaning of "a real number", "an int", "a probability" in mwnav.

Every settings class (``DiffDrive``, ``NavigatorConfig``, ``MapConfig``, ``MPCConfig``, the sensor
configs...) and the command line check their values with these functions, so a value means the
same everywhere:

- a **real number** is any ``numbers.Real`` (``int``, ``float``, ``np.float32``, ``np.int64``...)
  except a bool (``True`` is not a speed), finite unless ``finite=False``;
- an **int** is any ``numbers.Integral`` (``np.int64`` included) except a bool;
- a bad value raises :class:`InvalidSetting` (a ``ValueError``, and a ``TypeError`` too, so code
  that catches either keeps working) with one line naming the owner and the field: ``"DiffDrive.
  max_angular_speed must be a finite real number > 0, got True"``.

Each check returns the value as a plain ``float``, ``int``, ``str`` or ``Path``. This module
imports nothing of mwnav (and not numpy either: numpy registers its scalars with :mod:`numbers`).

Examples
--------
>>> import numpy as np
>>> positive(np.float32(2.0), "DiffDrive.max_angular_speed")
2.0
>>> positive(True, "DiffDrive.max_angular_speed")
Traceback (most recent call last):
...
mwnav.checks.InvalidSetting: DiffDrive.max_angular_speed must be a finite real number > 0, got True
>>> integer(np.int64(3), "MPCConfig.horizon", lo=1)
3
>>> probability(1.5, "LidarConfig.dropout")
Traceback (most recent call last):
...
mwnav.checks.InvalidSetting: LidarConfig.dropout must be a probability in [0, 1], got 1.5
"""

from __future__ import annotations

import math
import numbers
import os
from collections.abc import Iterable
from pathlib import Path

__all__ = [
    "InvalidSetting",
    "boolean",
    "describe_int",
    "describe_real",
    "folder_to_write",
    "integer",
    "interval",
    "is_integer",
    "is_real",
    "non_negative",
    "one_of",
    "path_to_write",
    "positive",
    "probability",
    "real",
    "reals",
    "shown",
]

NAME_MAX = 255  # bytes in one file or folder name: ext4, xfs, btrfs, tmpfs and APFS
PATH_MAX = 4096  # bytes in a whole path, on Linux


_NP_BOOLS = ("bool", "bool_")


class InvalidSetting(ValueError, TypeError):
    """A setting or argument that is not what its field allows; the message names the field."""


def shown(value: object) -> str:
    """``repr(value)``, cut to its first 20 characters and its length when longer than 40.

    Examples
    --------
    >>> shown("abc"), shown("x" * 50)
    ("'abc'", "'xxxxxxxxxxxxxxxxxxx…(52 characters)")
    """
    text = repr(value)
    return text if len(text) <= 40 else f"{text[:20]}…({len(text)} characters)"


def _is_bool(value: object) -> bool:
    kind = type(value)  # numpy's bool too (numpy.bool, numpy.bool_ before numpy 2)
    return isinstance(value, bool) or (kind.__module__ == "numpy" and kind.__name__ in _NP_BOOLS)


def is_real(value: object, *, finite: bool = True) -> bool:
    """Whether ``value`` is a real number (not a bool; finite unless ``finite=False``; not NaN).

    Examples
    --------
    >>> import numpy as np
    >>> is_real(np.float32(2.0)), is_real(True), is_real(float("inf")), is_real("1")
    (True, False, False, False)
    >>> is_real(float("inf"), finite=False), is_real(float("nan"), finite=False)
    (True, False)
    """
    if type(value) is float:  # the common case first: the checks also run inside the tick loop
        number = value
    elif _is_bool(value) or not isinstance(value, numbers.Real):
        return False
    else:
        number = float(value)
    return math.isfinite(number) if finite else not math.isnan(number)


def is_integer(value: object) -> bool:
    """Whether ``value`` is an int (``np.int64`` too), not a bool.

    Examples
    --------
    >>> import numpy as np
    >>> is_integer(np.int64(3)), is_integer(True), is_integer(3.0)
    (True, False, False)
    """
    return isinstance(value, numbers.Integral) and not _is_bool(value)


def _g(value: float) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def _bounds(lo: float | None, hi: float | None, lo_open: bool, hi_open: bool) -> str:
    if lo is not None and hi is not None:
        if lo_open or hi_open:
            return f" in {'(' if lo_open else '['}{_g(lo)}, {_g(hi)}{')' if hi_open else ']'}"
        return f" from {_g(lo)} to {_g(hi)}"
    if lo is not None:
        return f" {'>' if lo_open else '>='} {_g(lo)}"
    if hi is not None:
        return f" {'<' if hi_open else '<='} {_g(hi)}"
    return ""


def _inside(x: float, lo: float | None, hi: float | None, lo_open: bool, hi_open: bool) -> bool:
    if lo is not None and (x <= lo if lo_open else x < lo):
        return False
    return hi is None or (x < hi if hi_open else x <= hi)


def real(
    value: object,
    name: str,
    *,
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = False,
    hi_open: bool = False,
    finite: bool = True,
    unit: str = "",
    optional: bool = False,
) -> float | None:
    """``value`` as a float if it is a real number in the bounds, else :class:`InvalidSetting`.

    Parameters
    ----------
    value : object
        The value to check.
    name : str
        ``"Owner.field"`` (or a flag such as ``"--gamma"``): the message starts with it.
    lo, hi : float, optional
        Bounds, inclusive unless ``lo_open`` / ``hi_open``.
    finite : bool
        Refuse infinities (NaN is always refused).
    unit : str
        Appended to the allowed range in the message, e.g. ``"m"``.
    optional : bool
        Accept ``None`` as well (and return it).

    Examples
    --------
    >>> real(3, "SimConfig.mass", lo=0, lo_open=True)
    3.0
    >>> real(float("inf"), "PathConfig.turn_threshold", lo=0, lo_open=True)
    Traceback (most recent call last):
    ...
    mwnav.checks.InvalidSetting: PathConfig.turn_threshold must be a finite real number > 0, got inf
    >>> real(0.2, "SimConfig.physics_dt", lo=0, hi=0.1, lo_open=True, unit="s")
    Traceback (most recent call last):
    ...
    mwnav.checks.InvalidSetting: SimConfig.physics_dt must be a ... number in (0, 0.1] s, got 0.2
    """
    if optional and value is None:
        return None
    if type(value) is float and lo is None and hi is None and math.isfinite(value):
        return value  # a plain finite float with no bounds: no more to check (the tick loop's case)
    if not is_real(value, finite=finite) or not _inside(float(value), lo, hi, lo_open, hi_open):  # type: ignore[arg-type]
        allowed = describe_real(lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open, finite=finite)
        allowed += (f" {unit}" if unit else "") + (" or None" if optional else "")
        raise InvalidSetting(f"{name} must be {allowed}, got {shown(value)}")
    return float(value)  # type: ignore[arg-type]


def describe_real(
    *,
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = False,
    hi_open: bool = False,
    finite: bool = True,
) -> str:
    """What :func:`real` allows, in words (the command line's messages use it too).

    Examples
    --------
    >>> describe_real(lo=1)
    'a finite real number >= 1'
    >>> describe_real(lo=0, hi=3600, lo_open=True)
    'a finite real number in (0, 3600]'
    """
    kind = "a finite real number" if finite else "a real number"
    return kind + _bounds(lo, hi, lo_open, hi_open)


def describe_int(lo: int | None = None, hi: int | None = None) -> str:
    """What :func:`integer` allows, in words.

    Examples
    --------
    >>> describe_int(0, 9), describe_int(1)
    ('an int from 0 to 9', 'an int >= 1')
    """
    return "an int" + _bounds(lo, hi, False, False)


def positive(
    value: object, name: str, *, finite: bool = True, unit: str = "", optional: bool = False
) -> float | None:
    """A real number > 0 (finite unless ``finite=False``).

    Examples
    --------
    >>> positive(0.5, "NavigatorConfig.cruise_speed")
    0.5
    >>> positive(0, "NavigatorConfig.cruise_speed")
    Traceback (most recent call last):
    ...
    mwnav.checks.InvalidSetting: NavigatorConfig.cruise_speed must be a finite real number > 0, ...
    """
    return real(value, name, lo=0, lo_open=True, finite=finite, unit=unit, optional=optional)


def non_negative(value: object, name: str, *, finite: bool = True, unit: str = "") -> float:
    """A real number >= 0 (finite unless ``finite=False``).

    Examples
    --------
    >>> non_negative(0, "ScanVoteRule.protect_radius")
    0.0
    """
    return real(value, name, lo=0, finite=finite, unit=unit)


def probability(value: object, name: str, *, open_: bool = False) -> float:
    """A probability in [0, 1] (in (0, 1) with ``open_=True``).

    Examples
    --------
    >>> probability(0.99, "EstimatorConfig.gate_probability", open_=True)
    0.99
    >>> probability(1, "EstimatorConfig.gate_probability", open_=True)
    Traceback (most recent call last):
    ...
    mwnav.checks.InvalidSetting: EstimatorConfig.gate_probability must be a probability in (0, 1)...
    """
    if not (is_real(value) and _inside(float(value), 0, 1, open_, open_)):  # type: ignore[arg-type]
        allowed = "(0, 1)" if open_ else "[0, 1]"
        raise InvalidSetting(f"{name} must be a probability in {allowed}, got {shown(value)}")
    return float(value)  # type: ignore[arg-type]


def integer(value: object, name: str, *, lo: int | None = None, hi: int | None = None) -> int:
    """``value`` as an int if it is an int (not a bool) in ``[lo, hi]``, else InvalidSetting.

    Examples
    --------
    >>> integer(0, "ContactConfig.max_contacts", lo=0)
    0
    >>> integer(2.0, "ContactConfig.max_contacts", lo=0)
    Traceback (most recent call last):
    ...
    mwnav.checks.InvalidSetting: ContactConfig.max_contacts must be an int >= 0, got 2.0
    """
    if not (is_integer(value) and _inside(int(value), lo, hi, False, False)):  # type: ignore[call-overload]
        raise InvalidSetting(f"{name} must be {describe_int(lo, hi)}, got {shown(value)}")
    return int(value)  # type: ignore[call-overload]


def boolean(value: object, name: str) -> bool:
    """``value`` if it is a bool (``np.bool_`` too), else :class:`InvalidSetting`.

    Examples
    --------
    >>> boolean(1, "Features.turn_correction")
    Traceback (most recent call last):
    ...
    mwnav.checks.InvalidSetting: Features.turn_correction must be a bool, got 1
    """
    if not _is_bool(value):
        raise InvalidSetting(f"{name} must be a bool, got {shown(value)}")
    return bool(value)


def one_of(value: object, name: str, names: Iterable[str]) -> str:
    """``value`` if it is one of ``names``, else :class:`InvalidSetting` listing them.

    Examples
    --------
    >>> one_of("rti", "MPCConfig.solver", ("ipopt", "fatrop", "rti"))
    'rti'
    >>> one_of("fast", "MPCConfig.solver", ("ipopt", "fatrop", "rti"))
    Traceback (most recent call last):
    ...
    mwnav.checks.InvalidSetting: MPCConfig.solver must be one of 'ipopt', 'fatrop', ... got 'fast'
    """
    allowed = tuple(names)
    try:
        ok = value in allowed
    except TypeError:  # an unhashable or incomparable value
        ok = False
    if not ok:
        raise InvalidSetting(
            f"{name} must be one of {', '.join(map(repr, allowed))}, got {shown(value)}"
        )
    return value  # type: ignore[return-value]


def _path(value: object, name: str) -> Path:
    """``value`` as a Path if it is one or a str whose every name the file system allows."""
    if not isinstance(value, str | os.PathLike):
        raise InvalidSetting(f"{name} must be a path (str or Path), got {shown(value)}")
    if not os.fspath(value):  # Path("") is "." : an empty flag would write into the current folder
        raise InvalidSetting(f"{name} '': an empty path; give a file or folder name".strip())
    path = Path(value).expanduser()
    if len(os.fsencode(str(path))) >= PATH_MAX:
        raise InvalidSetting(
            f"{name} {shown(str(path))}: a path of {len(os.fsencode(str(path)))} bytes; the "
            f"file system allows fewer than {PATH_MAX}"
        )
    for part in path.parts:
        size = len(os.fsencode(part))
        if size > NAME_MAX:
            raise InvalidSetting(
                f"{name} {shown(str(path))}: a file or folder name of {size} bytes; the file "
                f"system allows at most {NAME_MAX}"
            )
    return path


def _no_file_above(path: Path, name: str) -> None:
    base = next((p for p in path.parents if p.exists()), Path("."))
    if not base.is_dir():
        raise InvalidSetting(f"{name} {str(path)!r}: {str(base)!r} is a file, not a folder")


def path_to_write(value: object, name: str, *, suffixes: Iterable[str] = ()) -> Path:
    """A file path to write: names the file system allows, not a directory, no file among its
    folders, ending in one of ``suffixes`` (case-insensitive) when given.

    Nothing is created; the folders need not exist yet.

    Examples
    --------
    >>> path_to_write("out/run.json", "--json", suffixes=(".json",))
    PosixPath('out/run.json')
    >>> path_to_write("run.txt", "--json", suffixes=(".json",))
    Traceback (most recent call last):
    ...
    mwnav.checks.InvalidSetting: --json 'run.txt' must end in .json
    >>> path_to_write("x" * 300 + ".json", "--json")
    Traceback (most recent call last):
    ...
    mwnav.checks.InvalidSetting: --json ...: a file or folder name of 305 bytes; ... at most 255
    """
    path = _path(value, name)
    allowed = tuple(suffixes)
    if path.is_dir():
        raise InvalidSetting(f"{name} {str(path)!r} is a directory: give a file name")
    if allowed and path.suffix.lower() not in allowed:
        raise InvalidSetting(f"{name} {str(path)!r} must end in {' or '.join(allowed)}")
    _no_file_above(path, name)
    return path


def folder_to_write(value: object, name: str) -> Path:
    """A folder path to write into: names the file system allows, not a file, no file above it.

    Nothing is created; the folder need not exist yet.

    Examples
    --------
    >>> folder_to_write("results/new", "--out")
    PosixPath('results/new')
    """
    path = _path(value, name)
    if path.exists() and not path.is_dir():
        raise InvalidSetting(f"{name} {str(path)!r} is a file, not a folder")
    _no_file_above(path, name)
    return path


def reals(
    value: object,
    name: str,
    *,
    size: int | None = None,
    lo: float | None = None,
    hi: float | None = None,
) -> tuple[float, ...]:
    """``value`` as a tuple of floats if it is a sequence of ``size`` finite real numbers in
    ``[lo, hi]``, else :class:`InvalidSetting`.

    Examples
    --------
    >>> import numpy as np
    >>> reals(np.array([1, 2.5, 0]), "MPCConfig.Q", size=3, lo=0)
    (1.0, 2.5, 0.0)
    >>> reals((1.0, True), "MPCConfig.R", size=2, lo=0)
    Traceback (most recent call last):
    ...
    mwnav.checks.InvalidSetting: MPCConfig.R must be 2 finite real numbers >= 0, got (1.0, True)
    """
    try:
        items = tuple(value)  # type: ignore[call-overload]
    except TypeError:
        items = None
    good = items is not None and (size is None or len(items) == size)
    good = good and all(is_real(v) and _inside(float(v), lo, hi, False, False) for v in items)
    if not good:
        count = "" if size is None else f"{size} "
        raise InvalidSetting(
            f"{name} must be {count}finite real numbers{_bounds(lo, hi, False, False)}, "
            f"got {shown(value)}"
        )
    return tuple(float(v) for v in items)  # type: ignore[union-attr]


def interval(value: object, name: str, *, unit: str = "") -> tuple[float, float]:
    """``value`` as ``(lo, hi)`` if it is two finite real numbers with ``lo < hi``.

    Examples
    --------
    >>> interval([-1, 1], "MPCConfig.v_bounds")
    (-1.0, 1.0)
    >>> interval((1, 1), "MPCConfig.v_bounds", unit="m/s")
    Traceback (most recent call last):
    ...
    mwnav.checks.InvalidSetting: MPCConfig.v_bounds must be (lo, hi) ... lo < hi (m/s), got (1, 1)
    """
    try:
        lo, hi = reals(value, name, size=2)
    except InvalidSetting:
        lo = hi = math.nan
    if not lo < hi:
        units = f" ({unit})" if unit else ""
        raise InvalidSetting(
            f"{name} must be (lo, hi) finite with lo < hi{units}, got {shown(value)}"
        )
    return lo, hi

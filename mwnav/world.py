"""Grid worlds: cells, obstacles, waypoints; random paper worlds; JSON load and save; validation.

A world is a square grid of ``size x size`` cells of ``cell_size`` metres. Cell ``(i, j)`` has its
centre at ``((i + 0.5) * cell_size, (j + 0.5) * cell_size)``; x to the right, y up. The robot starts
in ``start``, visits the intermediate ``waypoints`` in some order and ends in ``goal``.

Only the simulator may read :attr:`GridWorld.obstacles` (the robot does not know them);
the navigator gets a :class:`Task`, which is the same world without its obstacles.
"""

from __future__ import annotations

import json
import math
import os
from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["Cell", "GridWorld", "InvalidWorld", "Task", "cell_center", "cell_of"]

Cell = tuple[int, int]

_JSON_KEYS = ("size", "start", "goal", "waypoints", "obstacles", "cell_size")


class InvalidWorld(ValueError):
    """A world description that cannot be a world; the message names the field and the cell."""


def cell_center(cell: Cell, cell_size: float = 1.0) -> tuple[float, float]:
    """Return the world coordinates (metres) of the centre of ``cell``.

    Examples
    --------
    >>> cell_center((2, 3), cell_size=0.5)
    (1.25, 1.75)
    """
    return ((cell[0] + 0.5) * cell_size, (cell[1] + 0.5) * cell_size)


def cell_of(x: float, y: float, cell_size: float = 1.0) -> Cell:
    """Return the cell that contains the point ``(x, y)`` (floor division, no clipping).

    Examples
    --------
    >>> cell_of(2.99, 0.0), cell_of(-0.1, 1.0, cell_size=0.5)
    ((2, 0), (-1, 2))
    """
    if not (math.isfinite(x) and math.isfinite(y)):
        raise ValueError(f"cell_of needs finite coordinates, got ({x}, {y})")
    return (math.floor(x / cell_size), math.floor(y / cell_size))


def _is_int(value: Any) -> bool:
    # bool is a subclass of int, but True is no grid index: reject it explicitly.
    return isinstance(value, int | np.integer) and not isinstance(value, bool | np.bool_)


def _as_cell(value: Any, name: str) -> Cell:
    """Normalise ``value`` to an ``(i, j)`` tuple of Python ints or raise InvalidWorld naming it."""
    if isinstance(value, str | bytes) or not isinstance(value, Iterable):
        raise InvalidWorld(f"{name} {value!r} is not a cell: give a pair of ints [i, j]")
    items = tuple(value)
    if len(items) != 2 or not all(_is_int(v) for v in items):
        raise InvalidWorld(f"{name} {value!r} is not a cell: give a pair of ints [i, j]")
    return (int(items[0]), int(items[1]))


def _as_cells(values: Any, name: str) -> list[Cell]:
    if isinstance(values, str | bytes | dict) or not isinstance(values, Iterable):
        raise InvalidWorld(f"{name} must be a list of cells [[i, j], ...], got {values!r}")
    if isinstance(values, set | frozenset):
        values = sorted(values)  # a stable index for the messages
    return [_as_cell(v, f"{name}[{k}]") for k, v in enumerate(values)]


class _Grid:
    """Geometry shared by :class:`GridWorld` and :class:`Task` (uses ``size``, ``cell_size``)."""

    size: int
    cell_size: float

    @property
    def extent(self) -> float:
        """Side length of the square world in metres (``size * cell_size``)."""
        return self.size * self.cell_size

    def center(self, cell: Cell) -> tuple[float, float]:
        """World coordinates (metres) of the centre of ``cell``."""
        return cell_center(cell, self.cell_size)

    def cell_of(self, x: float, y: float) -> Cell:
        """The cell containing ``(x, y)``; may be outside the grid (see :meth:`in_bounds`)."""
        return cell_of(x, y, self.cell_size)

    def in_bounds(self, cell: Cell) -> bool:
        """Whether ``cell`` lies inside the ``size x size`` grid."""
        return 0 <= cell[0] < self.size and 0 <= cell[1] < self.size


def _check_layout(obj: Any) -> None:
    """Validate and normalise the fields common to GridWorld and Task (in place, frozen-safe)."""
    if not _is_int(obj.size):
        raise InvalidWorld(f"size must be an int, got {obj.size!r}")
    if obj.size < 2:
        raise InvalidWorld(f"size must be at least 2, got {obj.size}")
    size = int(obj.size)
    cs = obj.cell_size
    if not isinstance(cs, int | float | np.integer | np.floating) or isinstance(cs, bool):
        raise InvalidWorld(f"cell_size must be a number of metres, got {cs!r}")
    if not (math.isfinite(cs) and cs > 0):
        raise InvalidWorld(f"cell_size must be finite and > 0 metres, got {cs}")
    start = _as_cell(obj.start, "start")
    goal = _as_cell(obj.goal, "goal")
    waypoints = _as_cells(obj.waypoints, "waypoints")
    for name, cell in [("start", start), ("goal", goal)] + [
        (f"waypoints[{k}]", w) for k, w in enumerate(waypoints)
    ]:
        if not (0 <= cell[0] < size and 0 <= cell[1] < size):
            raise InvalidWorld(
                f"{name} {cell} is outside the {size}x{size} grid: indices run from 0 to {size - 1}"
            )
    if start == goal:
        raise InvalidWorld(f"start and goal are the same cell {start}: the goal must differ")
    seen: dict[Cell, int] = {}
    for k, w in enumerate(waypoints):
        if w == start or w == goal:
            which = "start" if w == start else "goal"
            raise InvalidWorld(
                f"waypoints[{k}] {w} equals the {which}: list only intermediate waypoints"
            )
        if w in seen:
            raise InvalidWorld(
                f"waypoints[{k}] {w} duplicates waypoints[{seen[w]}]: each waypoint once"
            )
        seen[w] = k
    object.__setattr__(obj, "size", size)
    object.__setattr__(obj, "cell_size", float(cs))
    object.__setattr__(obj, "start", start)
    object.__setattr__(obj, "goal", goal)
    object.__setattr__(obj, "waypoints", tuple(waypoints))


@dataclass(frozen=True)
class Task(_Grid):
    """What the robot is told: the grid, start, goal and waypoints, but no obstacles.

    Examples
    --------
    >>> task = mwnav.GridWorld(4, (0, 0), (3, 3), [(1, 2)], [(2, 2)]).task()
    >>> task.waypoints, task.center(task.goal), hasattr(task, "obstacles")
    (((1, 2),), (3.5, 3.5), False)
    """

    size: int
    cell_size: float
    start: Cell
    goal: Cell
    waypoints: tuple[Cell, ...]

    def __post_init__(self) -> None:
        _check_layout(self)


@dataclass(frozen=True, repr=False)
class GridWorld(_Grid):
    """A square grid world with obstacle cells, a start, a goal and intermediate waypoints.

    Validated on construction: bad input raises :class:`InvalidWorld` naming the field and cell.
    Immutable and hashable; cells are normalised to tuples of ints, obstacles to a frozenset.

    Examples
    --------
    >>> world = mwnav.GridWorld(3, (0, 0), (2, 2), [(0, 2)], [(1, 1)])
    >>> world
    GridWorld(size=3, start=(0, 0), goal=(2, 2), waypoints=1, obstacles=1, cell_size=1.0)
    >>> world.center((1, 1)), world.cell_of(2.5, 0.2), world.in_bounds((3, 0))
    ((1.5, 1.5), (2, 0), False)
    >>> mwnav.GridWorld.from_json(world.to_json()) == world
    True
    """

    size: int
    start: Cell
    goal: Cell
    waypoints: tuple[Cell, ...]
    obstacles: frozenset[Cell] = field(default_factory=frozenset)
    cell_size: float = 1.0

    def __post_init__(self) -> None:
        _check_layout(self)
        obstacles = _as_cells(self.obstacles, "obstacles")
        for k, cell in enumerate(obstacles):
            if not self.in_bounds(cell):
                raise InvalidWorld(
                    f"obstacles[{k}] {cell} is outside the {self.size}x{self.size} grid: "
                    f"indices run from 0 to {self.size - 1}"
                )
        blocked = frozenset(obstacles)
        named = [("start", self.start), ("goal", self.goal)]
        named += [(f"waypoints[{k}]", w) for k, w in enumerate(self.waypoints)]
        for name, cell in named:
            if cell in blocked:
                raise InvalidWorld(
                    f"{name} {cell} is on an obstacle: remove it from 'obstacles' or move the "
                    f"{name.split('[')[0].rstrip('s')}"
                )
        object.__setattr__(self, "obstacles", blocked)

    def __repr__(self) -> str:
        return (
            f"GridWorld(size={self.size}, start={self.start}, goal={self.goal}, "
            f"waypoints={len(self.waypoints)}, obstacles={len(self.obstacles)}, "
            f"cell_size={self.cell_size})"
        )

    # --- derived views -------------------------------------------------------------------------
    def task(self) -> Task:
        """The world as the robot is told it: everything but the obstacles."""
        return Task(self.size, self.cell_size, self.start, self.goal, self.waypoints)

    def with_obstacles(self, obstacles: Iterable[Cell]) -> GridWorld:
        """A copy of this world with another obstacle set (validated again)."""
        return replace(self, obstacles=obstacles)

    def reachable(self) -> frozenset[Cell]:
        """Free cells reachable from the start through 4-connected free cells (ground truth)."""
        return _flood(self.size, self.obstacles, self.start)

    def unreachable(self) -> list[Cell]:
        """Waypoints (in their order), then the goal, that no free 4-connected path reaches.

        Examples
        --------
        >>> walled = mwnav.GridWorld(3, (0, 0), (2, 0), [(2, 2)], [(1, 2), (2, 1)])
        >>> walled.unreachable()
        [(2, 2)]
        """
        seen = self.reachable()
        return [c for c in (*self.waypoints, self.goal) if c not in seen]

    # --- random paper worlds -------------------------------------------------------------------
    @classmethod
    def random(
        cls,
        seed: int | np.random.Generator | None,
        *,
        size: int = 10,
        n_waypoints: int = 10,
        n_obstacles: int | tuple[int, int] = (25, 35),
    ) -> GridWorld:
        """A random world as in the paper's experiments (Section V-C).

        Start ``(0, 0)``, goal ``(size-1, size-1)``, an obstacle count drawn uniformly from the
        inclusive range ``n_obstacles``, waypoints on distinct free cells. Obstacle layouts are
        redrawn until the goal and at least ``n_waypoints`` free cells are reachable from the
        start; the waypoints are then drawn among the reachable cells, so every waypoint and the
        goal can be reached. Same seed, same world (``numpy.random.default_rng(seed)``).

        Examples
        --------
        >>> world = mwnav.GridWorld.random(7)
        >>> len(world.waypoints), 25 <= len(world.obstacles) <= 35, world.unreachable()
        (10, True, [])
        >>> world == mwnav.GridWorld.random(7)
        True
        """
        lo, hi = (n_obstacles, n_obstacles) if _is_int(n_obstacles) else tuple(n_obstacles)
        if not (_is_int(size) and size >= 2):
            raise ValueError(f"size must be an int >= 2, got {size!r}")
        if not (_is_int(n_waypoints) and n_waypoints >= 0):
            raise ValueError(f"n_waypoints must be an int >= 0, got {n_waypoints!r}")
        if not (_is_int(lo) and _is_int(hi) and 0 <= lo <= hi):
            raise ValueError(
                f"n_obstacles must be an int or a range (lo, hi), 0 <= lo <= hi, "
                f"got {n_obstacles!r}"
            )
        if lo + n_waypoints + 2 > size * size:
            raise ValueError(
                f"a {size}x{size} grid has no room for {lo} obstacles, {n_waypoints} waypoints, "
                "start and goal: use fewer obstacles or waypoints or a larger size"
            )
        rng = np.random.default_rng(seed)
        start, goal = (0, 0), (size - 1, size - 1)
        cells = [(i, j) for i in range(size) for j in range(size) if (i, j) not in (start, goal)]
        for _ in range(1000):
            count = int(rng.integers(lo, hi + 1))
            picks = rng.choice(len(cells), size=min(count, len(cells)), replace=False)
            obstacles = frozenset(cells[k] for k in picks)
            seen = _flood(size, obstacles, start)
            free = [c for c in cells if c in seen]  # grid order keeps it reproducible
            if goal in seen and len(free) >= n_waypoints:
                chosen = rng.choice(len(free), size=n_waypoints, replace=False)
                return cls(size, start, goal, [free[k] for k in chosen], obstacles)
        raise ValueError(
            f"no {size}x{size} world with {lo}-{hi} obstacles left {n_waypoints} waypoints and the "
            "goal reachable in 1000 draws: use fewer obstacles"
        )

    # --- JSON ----------------------------------------------------------------------------------
    def to_json(self) -> str:
        """The world as JSON in the format :meth:`from_json` reads (obstacles sorted)."""
        data = {
            "size": self.size,
            "start": list(self.start),
            "goal": list(self.goal),
            "waypoints": [list(w) for w in self.waypoints],
            "obstacles": [list(c) for c in sorted(self.obstacles)],
            "cell_size": self.cell_size,
        }
        return json.dumps(data)

    @classmethod
    def from_json(cls, text_or_path: str | os.PathLike[str]) -> GridWorld:
        """Read a world from JSON text or from a file path (``str`` or :class:`pathlib.Path`).

        A ``str`` that names an existing file is read; any other ``str`` is parsed as JSON.
        Format: ``{"size": 10, "start": [0, 0], "goal": [9, 9], "waypoints": [[i, j], ...],
        "obstacles": [[i, j], ...], "cell_size": 1.0}`` (``cell_size`` optional).
        """
        text = _read_text(text_or_path)
        try:
            data = json.loads(text)
        except json.JSONDecodeError as err:
            raise InvalidWorld(
                f"malformed JSON at line {err.lineno} column {err.colno}: {err.msg}"
            ) from None
        if not isinstance(data, dict):
            raise InvalidWorld(f"a world must be a JSON object {{...}}, got {type(data).__name__}")
        unknown = sorted(set(data) - set(_JSON_KEYS))
        if unknown:
            raise InvalidWorld(f"unknown field {unknown[0]!r}: the fields are {list(_JSON_KEYS)}")
        missing = [k for k in _JSON_KEYS[:-1] if k not in data]
        if missing:
            needs = list(_JSON_KEYS[:-1])
            raise InvalidWorld(f"missing field {missing[0]!r}: a world needs {needs}")
        return cls(
            data["size"],
            data["start"],
            data["goal"],
            data["waypoints"],
            data["obstacles"],
            data.get("cell_size", 1.0),
        )


def _read_text(text_or_path: str | os.PathLike[str]) -> str:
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
                raise InvalidWorld(f"world file {text_or_path!r} does not exist")
            try:  # neither JSON-looking nor a file: JSON like `3` or a mistyped file name
                json.loads(text_or_path)
            except json.JSONDecodeError:
                raise InvalidWorld(
                    f"{text_or_path[:60]!r} is not JSON text and no world file of that name "
                    "exists: give a path to an existing file or the world as JSON"
                ) from None
            return text_or_path
        path = Path(text_or_path)
    else:
        kind = type(text_or_path).__name__
        raise InvalidWorld(f"from_json needs JSON text or a path, got {kind}")
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InvalidWorld(f"world file {str(path)!r} does not exist") from None
    except (OSError, UnicodeDecodeError) as err:
        raise InvalidWorld(f"world file {str(path)!r} cannot be read: {err}") from None


def _flood(size: int, blocked: frozenset[Cell], start: Cell) -> frozenset[Cell]:
    """Breadth-first search over free 4-connected cells from ``start``."""
    if start in blocked:
        return frozenset()
    seen = {start}
    queue = deque([start])
    while queue:
        i, j = queue.popleft()
        for nxt in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
            if 0 <= nxt[0] < size and 0 <= nxt[1] < size and nxt not in blocked and nxt not in seen:
                seen.add(nxt)
                queue.append(nxt)
    return frozenset(seen)

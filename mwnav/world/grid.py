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
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from mwnav.checks import is_integer
from mwnav.interfaces import Cell
from mwnav.world.generate import MAX_SIZE, check_seed, draw_layout, reachable_cells
from mwnav.world.json_io import (
    InvalidWorld,
    Unparsed,
    load_object,
    read_cell,
    read_cells,
    read_text,
    short,
)

__all__ = [
    "CELL_SIZE_RANGE",
    "MAX_SIZE",
    "Cell",
    "GridWorld",
    "InvalidWorld",
    "Task",
    "cell_center",
    "cell_of",
    "check_fits",
    "check_seed",
]


_JSON_KEYS = ("size", "start", "goal", "waypoints", "obstacles", "cell_size")

CELL_SIZE_RANGE = (0.1, 100.0)  #: metres; why, in :class:`GridWorld`
MAX_LISTED = 2 * MAX_SIZE**2  #: obstacle entries: each cell twice; ~1 s to check them all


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
    lo, hi = CELL_SIZE_RANGE
    if not (is_integer(obj.size) and 2 <= obj.size <= MAX_SIZE):
        raise InvalidWorld(f"size must be an int from 2 to {MAX_SIZE}, got {short(obj.size)}")
    size = int(obj.size)
    cs = obj.cell_size
    number = isinstance(cs, int | float | np.integer | np.floating) and not isinstance(cs, bool)
    if not (number or isinstance(cs, Unparsed)):
        raise InvalidWorld(f"cell_size must be a number of metres, got {short(cs)}")
    # Compared before float(): an int like 10**400 compares exactly but does not convert.
    if isinstance(cs, Unparsed) or not lo <= cs <= hi:  # NaN fails the comparison too
        raise InvalidWorld(f"cell_size must be from {lo} to {hi} metres, got {short(cs)}")
    start = read_cell(obj.start, "start")
    goal = read_cell(obj.goal, "goal")
    waypoints = read_cells(obj.waypoints, "waypoints", size * size)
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

    Limits, checked before anything is allocated:

    - ``size`` from 2 to :data:`MAX_SIZE` = 200 cells per side. The known map is a networkx
      graph of ``size**2`` nodes and the planner searches it on every replan: at 200 x 200 the
      empty graph takes 37 MB (tracemalloc) and 0.6 s to build, and one corner-to-corner A* 0.4 s
      (2 shared cores, load average 6). Memory grows with ``size**2``, A* a bit faster; the paper's
      worlds are 10 x 10.
    - ``cell_size`` from 0.1 to 100 m: below 0.1 m the known map's hit push (2 cm) and the LiDAR's
      noise are a large part of a cell; above 100 m the LiDAR (10 m range) sees no wall from a
      cell's centre and the world's extent leaves the MPC's numerically safe range. A robot also
      needs cells at least as wide as itself: :func:`check_fits`.
    - at most ``size**2`` waypoints and :data:`MAX_LISTED` (80 000) obstacle entries (1 s to
      check at the limit); any iterable, even an endless one, is read only that far.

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
        obstacles = read_cells(self.obstacles, "obstacles", MAX_LISTED)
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
        return reachable_cells(self.size, self.obstacles, self.start)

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
        n_obstacles: int | tuple[int, int] | None = None,
    ) -> GridWorld:
        """A random world as in the paper's experiments (Section V-C).

        Start ``(0, 0)``, goal ``(size-1, size-1)``, an obstacle count drawn uniformly from the
        inclusive range ``n_obstacles`` (default: the paper's 25-35 per 100 cells, so 25-35 in
        its 10 x 10 worlds), waypoints on distinct free cells. Obstacle layouts are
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
        start, goal, waypoints, obstacles = draw_layout(
            seed, size=size, n_waypoints=n_waypoints, n_obstacles=n_obstacles
        )
        return cls(size, start, goal, waypoints, obstacles)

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
        data = load_object(read_text(text_or_path))
        unknown = sorted(set(data) - set(_JSON_KEYS))
        if unknown:
            raise InvalidWorld(
                f"unknown field {short(unknown[0])}: the fields are {list(_JSON_KEYS)}"
            )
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


CORRIDOR_CLEARANCE = 0.08
"""Clearance (m) each side of the robot that a one-cell corridor needs: measured with
``mwnav bench narrow`` (realistic noise: contacts at 0.65 m cells, none from 0.7 m for the 0.54 m
base)."""


def min_cell_size(robot: Any, *, clearance: float = CORRIDOR_CLEARANCE) -> float:
    """The smallest cell (m) ``robot`` drives: its diameter plus ``clearance`` each side.

    Examples
    --------
    >>> min_cell_size(mwnav.DiffDrive())
    0.7
    """
    return round(float(robot.diameter) + 2 * clearance, 6)


def check_fits(
    world: GridWorld | Task, robot: Any, *, clearance: float = CORRIDOR_CLEARANCE
) -> None:
    """Refuse a world whose cells are too narrow for ``robot`` (:class:`~mwnav.robot.DiffDrive`).

    Paths run through cell centres, one cell wide between obstacles: in cells narrower than the
    robot the base touches the walls in every such corridor (0.5 m cells: hundreds of contacts,
    no end), and with less than ``clearance`` each side the estimate's and the tracking's errors
    make it touch them (:func:`min_cell_size`). The :class:`InvalidWorld` names ``cell_size``,
    its value, the robot's diameter and the smallest cell it drives.

    Examples
    --------
    >>> world = mwnav.GridWorld(4, (0, 0), (3, 3), [], cell_size=0.5)
    >>> check_fits(world, mwnav.DiffDrive())
    Traceback (most recent call last):
    ...
    mwnav.world.InvalidWorld: cell_size 0.5 m is narrower than the robot (diameter 0.54 m): \
use cells of at least 0.7 m
    >>> check_fits(mwnav.GridWorld(4, (0, 0), (3, 3), [], cell_size=0.6), mwnav.DiffDrive())
    Traceback (most recent call last):
    ...
    mwnav.world.InvalidWorld: cell_size 0.6 m leaves the robot (diameter 0.54 m) 0.03 m each side \
in a one-cell corridor, under the 0.08 m it needs: use cells of at least 0.7 m
    """
    diameter = float(robot.diameter)
    smallest = min_cell_size(robot, clearance=clearance)
    if world.cell_size < diameter:
        raise InvalidWorld(
            f"cell_size {world.cell_size:g} m is narrower than the robot "
            f"(diameter {diameter:g} m): use cells of at least {smallest:g} m"
        )
    if world.cell_size < smallest:
        side = (world.cell_size - diameter) / 2
        raise InvalidWorld(
            f"cell_size {world.cell_size:g} m leaves the robot (diameter {diameter:g} m) "
            f"{side:.2g} m each side in a one-cell corridor, under the {clearance:g} m it needs: "
            f"use cells of at least {smallest:g} m"
        )

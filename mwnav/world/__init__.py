"""The world: a grid of cells, its obstacles and waypoints, read from JSON or drawn at random.

:mod:`~mwnav.world.grid` holds :class:`GridWorld` and its checks, :mod:`~mwnav.world.json_io`
the safe reading of world files, :mod:`~mwnav.world.generate` the paper's random layouts.
"""

from mwnav.world.grid import (
    CELL_SIZE_RANGE,
    MAX_LISTED,
    MAX_SIZE,
    Cell,
    GridWorld,
    InvalidWorld,
    Task,
    cell_center,
    cell_of,
    check_fits,
    check_seed,
    min_cell_size,
)

__all__ = [
    "CELL_SIZE_RANGE",
    "MAX_LISTED",
    "MAX_SIZE",
    "Cell",
    "GridWorld",
    "InvalidWorld",
    "Task",
    "cell_center",
    "cell_of",
    "check_fits",
    "check_seed",
    "min_cell_size",
]

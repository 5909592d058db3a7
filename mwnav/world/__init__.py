"""The world: a grid of cells, its obstacles and waypoints, read from JSON or drawn at random.

:mod:`~mwnav.world.grid` holds :class:`GridWorld` and its checks, :mod:`~mwnav.world.json_io`
the safe reading of world files, :mod:`~mwnav.world.generate` the paper's random layouts.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from mwnav.lazy import lazy_exports

# Where each name lives: imported on first use (module ``__getattr__``), so that a light
# module of the package (read by ``mwnav --help`` or a usage check) does not load the rest.
_WHERE = {
    "CELL_SIZE_RANGE": "grid",
    "MAX_LISTED": "grid",
    "MAX_SIZE": "grid",
    "Cell": "grid",
    "GridWorld": "grid",
    "InvalidWorld": "grid",
    "Task": "grid",
    "cell_center": "grid",
    "cell_of": "grid",
    "check_fits": "grid",
    "check_seed": "grid",
    "min_cell_size": "grid",
}

if TYPE_CHECKING:  # for type checkers and editors: the same names, imported eagerly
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

__getattr__, __dir__ = lazy_exports(__name__, _WHERE, __all__)

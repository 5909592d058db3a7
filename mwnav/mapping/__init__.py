"""What the robot knows of the grid: log-odds occupancy from LiDAR, the known map, searches on it.

:mod:`~mwnav.mapping.occupancy` turns hits and pass-throughs into log-odds,
:mod:`~mwnav.mapping.known_map` keeps the blocked cells the planner sees,
:mod:`~mwnav.mapping.grid_search` and :mod:`~mwnav.mapping.reachability` search the free cells.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from mwnav.lazy import lazy_exports

# Where each name lives: imported on first use (module ``__getattr__``), so that a light
# module of the package (read by ``mwnav --help`` or a usage check) does not load the rest.
_WHERE = {
    "NoPath": "grid_search",
    "KnownMap": "known_map",
    "MapUpdate": "known_map",
    "MapConfig": "occupancy",
    "OccupancyGrid": "occupancy",
}

if TYPE_CHECKING:  # for type checkers and editors: the same names, imported eagerly
    from mwnav.mapping.grid_search import NoPath
    from mwnav.mapping.known_map import KnownMap, MapUpdate
    from mwnav.mapping.occupancy import MapConfig, OccupancyGrid

__all__ = ["KnownMap", "MapConfig", "MapUpdate", "NoPath", "OccupancyGrid"]

__getattr__, __dir__ = lazy_exports(__name__, _WHERE, __all__)

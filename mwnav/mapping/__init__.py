"""What the robot knows of the grid: log-odds occupancy from LiDAR, the known map, searches on it.

:mod:`~mwnav.mapping.occupancy` turns hits and pass-throughs into log-odds,
:mod:`~mwnav.mapping.known_map` keeps the blocked cells the planner sees,
:mod:`~mwnav.mapping.grid_search` and :mod:`~mwnav.mapping.reachability` search the free cells.
"""

from mwnav.mapping.grid_search import NoPath
from mwnav.mapping.known_map import KnownMap, MapUpdate
from mwnav.mapping.occupancy import MapConfig, OccupancyGrid

__all__ = ["KnownMap", "MapConfig", "MapUpdate", "NoPath", "OccupancyGrid"]

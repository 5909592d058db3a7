"""What the robot knows of the grid: log-odds occupancy from LiDAR, the known map, searches on it.

:mod:`~mwnav.mapping.occupancy` turns hits and pass-throughs into log-odds,
:mod:`~mwnav.mapping.known_map` keeps the blocked cells the planner sees,
:mod:`~mwnav.mapping.grid_search` and :mod:`~mwnav.mapping.reachability` search the free cells.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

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


def __getattr__(name: str) -> object:
    """Import a re-exported name, or a submodule, on first use."""
    if name in _WHERE:
        value = getattr(importlib.import_module(f"{__name__}.{_WHERE[name]}"), name)
    else:
        try:
            value = importlib.import_module(f"{__name__}.{name}")
        except ModuleNotFoundError as err:
            if err.name != f"{__name__}.{name}":
                raise  # a missing dependency of a real submodule: say so
            raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    globals()[name] = value  # cached: the next lookup does not come here
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})

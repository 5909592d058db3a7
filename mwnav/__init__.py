"""mwnav: multiple-waypoint navigation of a differential-drive robot in unknown indoor worlds.

The package follows Sood et al., "Multiple Waypoint Navigation in Unknown Indoor Environments"
(IROS-RSJ 2021): a known map built from LiDAR, a choice of the next waypoint, A* reference paths,
and a CasADi MPC, driven in a pymunk simulator that stands in for Webots.

The planning and control names are re-exported here, with the contracts of the swap points
(:class:`Controller`, :class:`OrderingStrategy`, :class:`Estimator`, :class:`MissionRecorder`,
:mod:`mwnav.contracts`); the simulator (:mod:`mwnav.sim`), the plots
and 3-D scenes (:mod:`mwnav.viz`) and the experiments (:mod:`mwnav.experiments`) are subpackages.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from mwnav.lazy import lazy_exports

# Where each name lives. They are imported on first use (module ``__getattr__``), so that
# ``import mwnav`` and ``mwnav --help`` do not wait for CasADi, pymunk, networkx and scipy:
# ``mwnav.MPC`` loads the MPC when it is first asked for, ``mwnav.sim`` the simulator.
_WHERE = {
    "Controller": "contracts", "Estimator": "contracts", "MissionRecorder": "contracts",
    "OrderingStrategy": "contracts",
    "AdaptiveWeights": "navigation.adaptive", "Features": "navigation.adaptive",
    "WeightSchedule": "navigation.adaptive",
    "Event": "events", "EventKind": "events",
    "Command": "interfaces", "LidarScan": "interfaces", "Observation": "interfaces",
    "Tick": "interfaces", "TickLog": "interfaces", "as_cell": "interfaces",
    "KnownMap": "mapping", "MapConfig": "mapping", "NoPath": "mapping",
    "Metrics": "mission.metrics",
    "MissionConfig": "mission", "MissionResult": "mission", "Trajectory": "mission",
    "simulate": "mission",
    "MPC": "mpc", "MPCConfig": "mpc", "MPCSolution": "mpc",
    "Navigator": "navigation", "NavigatorConfig": "navigation",
    "order_waypoints": "ordering", "tour_cost": "ordering",
    "PathConfig": "reference", "ReferencePath": "reference", "build_reference_path": "reference",
    "heading_change": "reference", "nearest_index": "reference", "reference_window": "reference",
    "DiffDrive": "robot",
    "under_test": "test_mode",
    "GridWorld": "world", "InvalidWorld": "world", "Task": "world",
    "fix_yaw": "reference.yaw", "unwrap_towards": "reference.yaw", "wrap_to_pi": "reference.yaw",
}  # fmt: skip

if TYPE_CHECKING:  # for type checkers and editors: the same names, imported eagerly
    from mwnav.contracts import Controller, Estimator, MissionRecorder, OrderingStrategy
    from mwnav.events import Event, EventKind
    from mwnav.interfaces import Command, LidarScan, Observation, Tick, TickLog, as_cell
    from mwnav.mapping.known_map import KnownMap, MapConfig, NoPath
    from mwnav.mission.metrics import Metrics
    from mwnav.mission.simulation import MissionConfig, MissionResult, Trajectory, simulate
    from mwnav.mpc import MPC, MPCConfig, MPCSolution
    from mwnav.navigation.adaptive import AdaptiveWeights, Features, WeightSchedule
    from mwnav.navigation.navigator import Navigator, NavigatorConfig
    from mwnav.ordering import order_waypoints, tour_cost
    from mwnav.reference import (
        PathConfig,
        ReferencePath,
        build_reference_path,
        heading_change,
        nearest_index,
        reference_window,
    )
    from mwnav.reference.yaw import fix_yaw, unwrap_towards, wrap_to_pi
    from mwnav.robot import DiffDrive
    from mwnav.test_mode import under_test
    from mwnav.world.grid import GridWorld, InvalidWorld, Task


__version__ = "0.1.0"

__all__ = [
    "MPC",
    "AdaptiveWeights",
    "Command",
    "Controller",
    "DiffDrive",
    "Estimator",
    "Event",
    "EventKind",
    "Features",
    "GridWorld",
    "InvalidWorld",
    "KnownMap",
    "LidarScan",
    "MPCConfig",
    "MPCSolution",
    "MapConfig",
    "Metrics",
    "MissionConfig",
    "MissionRecorder",
    "MissionResult",
    "Navigator",
    "NavigatorConfig",
    "NoPath",
    "Observation",
    "OrderingStrategy",
    "PathConfig",
    "ReferencePath",
    "Task",
    "Tick",
    "TickLog",
    "Trajectory",
    "WeightSchedule",
    "as_cell",
    "build_reference_path",
    "fix_yaw",
    "heading_change",
    "nearest_index",
    "order_waypoints",
    "reference_window",
    "simulate",
    "tour_cost",
    "under_test",
    "unwrap_towards",
    "wrap_to_pi",
]

__getattr__, __dir__ = lazy_exports(__name__, _WHERE, __all__)

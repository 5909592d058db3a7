"""mwnav: multiple-waypoint navigation of a differential-drive robot in unknown indoor worlds.

The package follows Sood et al., "Multiple Waypoint Navigation in Unknown Indoor Environments"
(IROS-RSJ 2021): a known map built from LiDAR, a choice of the next waypoint, A* reference paths,
and a CasADi MPC, driven in a pymunk simulator that stands in for Webots.

The planning and control names are re-exported here; the simulator (:mod:`mwnav.sim`), the plots
and 3-D scenes (:mod:`mwnav.viz`) and the experiments (:mod:`mwnav.experiments`) are subpackages.
"""

from mwnav.adaptive import AdaptiveWeights, Features, WeightSchedule
from mwnav.events import Event, EventKind
from mwnav.interfaces import Command, LidarScan, Observation, Tick, TickLog, as_cell
from mwnav.mapping import KnownMap, MapConfig, NoPath
from mwnav.metrics import Metrics
from mwnav.mission import MissionConfig, MissionResult, Trajectory, simulate
from mwnav.mpc import MPC, MPCConfig, MPCSolution
from mwnav.navigator import Navigator, NavigatorConfig
from mwnav.ordering import order_waypoints, tour_cost
from mwnav.paths import (
    PathConfig,
    ReferencePath,
    build_reference_path,
    heading_change,
    nearest_index,
    reference_window,
)
from mwnav.robot import DiffDrive
from mwnav.test_mode import under_test
from mwnav.world import GridWorld, InvalidWorld, Task
from mwnav.yaw import fix_yaw, unwrap_towards, wrap_to_pi

__version__ = "0.1.0"

__all__ = [
    "MPC",
    "AdaptiveWeights",
    "Command",
    "DiffDrive",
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
    "MissionResult",
    "Navigator",
    "NavigatorConfig",
    "NoPath",
    "Observation",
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

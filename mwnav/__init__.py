"""mwnav: multiple-waypoint navigation of a differential-drive robot in unknown indoor worlds.

The package follows Sood et al., "Multiple Waypoint Navigation in Unknown Indoor Environments"
(IROS-RSJ 2021): a known map built from LiDAR, a choice of the next waypoint, A* reference paths,
and a CasADi MPC, driven in a pymunk simulator that stands in for Webots.
"""

__version__ = "0.1.0"

# --- world (mwnav/world.py) ---
from mwnav.world import GridWorld as GridWorld
from mwnav.world import InvalidWorld as InvalidWorld
from mwnav.world import Task as Task
# --- ordering (mwnav/ordering.py) ---
from mwnav.ordering import order_waypoints as order_waypoints
from mwnav.ordering import tour_cost as tour_cost
# --- mapping (mwnav/mapping.py) ---
from mwnav.mapping import KnownMap as KnownMap
from mwnav.mapping import MapConfig as MapConfig
from mwnav.mapping import NoPath as NoPath
# --- paths and yaw (mwnav/paths.py, mwnav/yaw.py) ---
from mwnav.paths import PathConfig as PathConfig
from mwnav.paths import ReferencePath as ReferencePath
from mwnav.paths import build_reference_path as build_reference_path
from mwnav.paths import heading_change as heading_change
from mwnav.paths import nearest_index as nearest_index
from mwnav.paths import reference_window as reference_window
from mwnav.yaw import fix_yaw as fix_yaw
from mwnav.yaw import unwrap_towards as unwrap_towards
from mwnav.yaw import wrap_to_pi as wrap_to_pi
# --- robot, controller, adaptive (mwnav/robot.py, mwnav/mpc.py, mwnav/adaptive.py) ---
from mwnav.adaptive import AdaptiveWeights as AdaptiveWeights
from mwnav.adaptive import Features as Features
from mwnav.adaptive import WeightSchedule as WeightSchedule
from mwnav.mpc import MPC as MPC
from mwnav.mpc import MPCConfig as MPCConfig
from mwnav.mpc import MPCSolution as MPCSolution
from mwnav.robot import DiffDrive as DiffDrive
# --- events and metrics (mwnav/events.py, mwnav/metrics.py) ---
# --- mission (mwnav/mission.py) ---

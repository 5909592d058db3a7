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
# --- mapping (mwnav/mapping.py) ---
# --- paths and yaw (mwnav/paths.py, mwnav/yaw.py) ---
# --- robot, controller, adaptive (mwnav/robot.py, mwnav/mpc.py, mwnav/adaptive.py) ---
# --- events and metrics (mwnav/events.py, mwnav/metrics.py) ---
# --- mission (mwnav/mission.py) ---

"""A mission: the simulator and the navigator run together, and what the run leaves behind.

:mod:`~mwnav.mission.simulation` holds :func:`simulate` and :class:`MissionConfig`,
:mod:`~mwnav.mission.result` the :class:`MissionResult`, :mod:`~mwnav.mission.metrics` the
paper's measures (CTE, jerk), :mod:`~mwnav.mission.time_limit` the default time limit.
"""

from mwnav.mission.result import MissionResult, Trajectory
from mwnav.mission.simulation import MissionConfig, simulate, with_sensor_specs
from mwnav.mission.time_limit import default_max_time

__all__ = [
    "MissionConfig",
    "MissionResult",
    "Trajectory",
    "default_max_time",
    "simulate",
    "with_sensor_specs",
]

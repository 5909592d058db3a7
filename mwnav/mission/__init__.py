"""A mission: the simulator and the navigator run together, and what the run leaves behind.

:mod:`~mwnav.mission.simulation` holds :func:`simulate` and :class:`MissionConfig`,
:mod:`~mwnav.mission.result` the :class:`MissionResult`, :mod:`~mwnav.mission.metrics` the
paper's measures (CTE, jerk), :mod:`~mwnav.mission.time_limit` the default time limit.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from mwnav.lazy import lazy_exports

# Where each name lives: imported on first use (module ``__getattr__``), so that a light
# module of the package (read by ``mwnav --help`` or a usage check) does not load the rest.
_WHERE = {
    "MissionResult": "result",
    "Trajectory": "result",
    "MissionConfig": "simulation",
    "simulate": "simulation",
    "with_sensor_specs": "simulation",
    "default_max_time": "time_limit",
}

if TYPE_CHECKING:  # for type checkers and editors: the same names, imported eagerly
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

__getattr__, __dir__ = lazy_exports(__name__, _WHERE, __all__)

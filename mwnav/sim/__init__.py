"""The simulator that stands in for Webots: pymunk physics, a 2-D LiDAR, GPS and IMU.

Only this subpackage reads a world's obstacles; the navigator sees :class:`Observation` only.

- :mod:`mwnav.sim.physics`: :class:`Simulator`, :class:`Contact`.
- :mod:`mwnav.sim.config`: :class:`SimConfig`.
- :mod:`mwnav.sim.lidar`: :class:`LidarConfig`, :class:`LidarScan`, the ray casters.
- :mod:`mwnav.sim.sensors`: :class:`GpsConfig`, :class:`ImuConfig`, :class:`OdometryConfig`.
- :mod:`mwnav.sim.noise`: :func:`noise_preset` and :data:`NOISE_PRESETS` (named noise levels).
- :mod:`mwnav.sim.faults`: :func:`fault_preset` and :data:`FAULT_PRESETS` (named sensor faults).

:class:`LidarScan` and :class:`Observation` live in :mod:`mwnav.interfaces` (re-exported here).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from mwnav.lazy import lazy_exports

# Where each name lives: imported on first use (module ``__getattr__``), so that a light
# module of the package (read by ``mwnav --help`` or a usage check) does not load the rest.
_WHERE = {
    "SimConfig": "config",
    "FAULT_PRESETS": "faults",
    "fault_preset": "faults",
    "LidarConfig": "lidar",
    "LidarScan": "lidar",
    "cast_boxes": "lidar",
    "cast_pymunk": "lidar",
    "NOISE_PRESETS": "noise",
    "noise_preset": "noise",
    "Contact": "physics",
    "Simulator": "physics",
    "GpsConfig": "sensors",
    "ImuConfig": "sensors",
    "Observation": "sensors",
    "OdometryConfig": "sensors",
}

if TYPE_CHECKING:  # for type checkers and editors: the same names, imported eagerly
    from mwnav.sim.config import SimConfig
    from mwnav.sim.faults import FAULT_PRESETS, fault_preset
    from mwnav.sim.lidar import LidarConfig, LidarScan, cast_boxes, cast_pymunk
    from mwnav.sim.noise import NOISE_PRESETS, noise_preset
    from mwnav.sim.physics import Contact, Simulator
    from mwnav.sim.sensors import GpsConfig, ImuConfig, Observation, OdometryConfig

__all__ = [
    "FAULT_PRESETS",
    "NOISE_PRESETS",
    "Contact",
    "GpsConfig",
    "ImuConfig",
    "LidarConfig",
    "LidarScan",
    "Observation",
    "OdometryConfig",
    "SimConfig",
    "Simulator",
    "cast_boxes",
    "cast_pymunk",
    "fault_preset",
    "noise_preset",
]

__getattr__, __dir__ = lazy_exports(__name__, _WHERE, __all__)

"""Named sensor faults for the simulator, applied on top of a noise level.

A noise preset (:mod:`mwnav.sim.noise`) says how good the sensors are on a normal day; a fault
says what breaks. Each fault changes one or two sensors and keeps every other setting:

================  ============================================================================
fault             what breaks
================  ============================================================================
none              nothing
gps-outage        no GPS from 40 s to 70 s (a 30 s outage mid-mission)
gps-gone          no GPS reading at all
gps-bias          every GPS reading 0.5 m off (0.35 m in x and in y)
imu-gone          no IMU yaw at all
gps-imu-gone      neither GPS nor IMU
lidar-blind       every LiDAR ray returns nothing
odometry-slip     the wheels read 10 % too much motion, with 10 % noise per reading
odometry-gone     no wheel encoders
================  ============================================================================

Examples
--------
>>> from mwnav.sim import FAULT_PRESETS, fault_preset, noise_preset
>>> FAULT_PRESETS[:3]
('none', 'gps-outage', 'gps-gone')
>>> sim = fault_preset("gps-bias", base=noise_preset("realistic"))
>>> sim.gps.bias, sim.gps.noise_std
((0.35, 0.35), 0.05)
>>> fault_preset("gps-lost")
Traceback (most recent call last):
...
ValueError: unknown fault 'gps-lost': choose one of 'none', 'gps-outage', 'gps-gone', \
'gps-bias', 'imu-gone', 'gps-imu-gone', 'lidar-blind', 'odometry-slip', 'odometry-gone'
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the names are read by `mwnav --help`: no simulator (pymunk) for them
    from mwnav.sim.config import SimConfig

__all__ = ["FAULT_PRESETS", "fault_preset"]


def _gps(**changes) -> Callable[[SimConfig], SimConfig]:
    return lambda sim: replace(sim, gps=replace(sim.gps, **changes))


def _imu_gone(sim: SimConfig) -> SimConfig:
    return replace(sim, imu=replace(sim.imu, dropout=1.0))


_FAULTS: dict[str, Callable[[SimConfig], SimConfig]] = {
    "none": lambda sim: sim,
    "gps-outage": _gps(outages=((40.0, 70.0),)),
    "gps-gone": _gps(dropout=1.0),
    "gps-bias": _gps(bias=(0.35, 0.35)),
    "imu-gone": _imu_gone,
    "gps-imu-gone": lambda sim: _imu_gone(_gps(dropout=1.0)(sim)),
    "lidar-blind": lambda sim: replace(sim, lidar=replace(sim.lidar, dropout=1.0)),
    "odometry-slip": lambda sim: replace(
        sim, odometry=replace(sim.odometry, noise_std=0.1, scale_error=0.1)
    ),
    "odometry-gone": lambda sim: replace(sim, odometry=replace(sim.odometry, enabled=False)),
}

FAULT_PRESETS: tuple[str, ...] = tuple(_FAULTS)
"""The fault names, ``"none"`` first."""


def fault_preset(name: str, *, base: SimConfig | None = None) -> SimConfig:
    """The simulator settings ``base`` with the named fault.

    Parameters
    ----------
    name : str
        One of :data:`FAULT_PRESETS`.
    base : SimConfig, optional
        Settings to break (default ``SimConfig()``), e.g. ``noise_preset("realistic")``.

    Returns
    -------
    SimConfig

    Raises
    ------
    ValueError
        For a name that is not a fault (the message lists the faults).
    TypeError
        When ``base`` is not a :class:`~mwnav.sim.SimConfig`.

    Examples
    --------
    >>> from mwnav.sim import fault_preset
    >>> fault_preset("lidar-blind").lidar.dropout, fault_preset("gps-outage").gps.outages
    (1.0, ((40.0, 70.0),))
    """
    if not isinstance(name, str) or name not in _FAULTS:
        choices = ", ".join(repr(n) for n in FAULT_PRESETS)
        raise ValueError(f"unknown fault {name!r}: choose one of {choices}")
    from mwnav.sim.config import SimConfig

    if base is None:
        base = SimConfig()
    elif not isinstance(base, SimConfig):
        raise TypeError(f"fault_preset(base=...) must be a SimConfig, got {type(base).__name__}")
    return _FAULTS[name](base)

"""Named sensor-noise levels for the simulator: ``"none"``, ``"realistic"`` and ``"harsh"``.

Each preset sets the Gaussian noise and the dropout probability of the LiDAR, the GPS and the IMU
and leaves every other simulator setting as it was (physics step, LiDAR rays, odometry, ...):

============  ====================  ===================  =====================
preset        LiDAR range           GPS position         IMU yaw
============  ====================  ===================  =====================
none          0 m, 0 % dropout      0 m, 0 %             0 rad, 0 %
realistic     0.015 m, 2 %          0.05 m, 5 %          0.01 rad, 5 %
harsh         0.03 m, 5 %           0.10 m, 10 %         0.02 rad, 10 %
============  ====================  ===================  =====================

"harsh" doubles every standard deviation and dropout rate of "realistic", except the LiDAR's
dropouts, which rise from 2 % to 5 %.

Examples
--------
>>> from mwnav.sim import NOISE_PRESETS, noise_preset
>>> NOISE_PRESETS
('none', 'realistic', 'harsh')
>>> sim = noise_preset("realistic")
>>> sim.lidar.noise_std, sim.lidar.dropout, sim.gps.noise_std, sim.imu.dropout
(0.015, 0.02, 0.05, 0.05)
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING, NamedTuple

if TYPE_CHECKING:  # the names are read by `mwnav --help`: no simulator (pymunk) for them
    from mwnav.sim.config import SimConfig

__all__ = ["NOISE_PRESETS", "noise_preset"]


class _Level(NamedTuple):
    # (standard deviation, dropout probability) per sensor
    lidar: tuple[float, float]
    gps: tuple[float, float]
    imu: tuple[float, float]


_LEVELS: dict[str, _Level] = {
    "none": _Level(lidar=(0.0, 0.0), gps=(0.0, 0.0), imu=(0.0, 0.0)),
    "realistic": _Level(lidar=(0.015, 0.02), gps=(0.05, 0.05), imu=(0.01, 0.05)),
    "harsh": _Level(lidar=(0.03, 0.05), gps=(0.10, 0.10), imu=(0.02, 0.10)),
}

NOISE_PRESETS: tuple[str, ...] = tuple(_LEVELS)
"""The preset names, from no noise to the most."""


def noise_preset(name: str, *, base: SimConfig | None = None) -> SimConfig:
    """The simulator settings of a named noise level.

    Parameters
    ----------
    name : str
        One of :data:`NOISE_PRESETS`.
    base : SimConfig, optional
        Settings to start from (default ``SimConfig()``): only the LiDAR's, the GPS's and the
        IMU's ``noise_std`` and ``dropout`` are replaced; everything else (physics step, LiDAR
        rays, wheel odometry, ...) is kept.

    Returns
    -------
    SimConfig

    Raises
    ------
    ValueError
        For a name that is not a preset (the message lists the presets).
    TypeError
        When ``base`` is not a :class:`~mwnav.sim.SimConfig`.

    Examples
    --------
    >>> from mwnav.sim import SimConfig, noise_preset
    >>> harsh = noise_preset("harsh", base=SimConfig(physics_dt=0.005))
    >>> harsh.physics_dt, harsh.gps.noise_std, harsh.gps.dropout, harsh.imu.noise_std
    (0.005, 0.1, 0.1, 0.02)
    >>> noise_preset("none") == SimConfig()
    True
    >>> noise_preset("loud")
    Traceback (most recent call last):
    ...
    ValueError: unknown noise preset 'loud': choose one of 'none', 'realistic', 'harsh'
    """
    if not isinstance(name, str) or name not in _LEVELS:
        choices = ", ".join(repr(n) for n in NOISE_PRESETS)
        raise ValueError(f"unknown noise preset {name!r}: choose one of {choices}")
    from mwnav.sim.config import SimConfig

    if base is None:
        base = SimConfig()
    elif not isinstance(base, SimConfig):
        raise TypeError(f"noise_preset(base=...) must be a SimConfig, got {type(base).__name__}")
    level = _LEVELS[name]
    return replace(
        base,
        lidar=replace(base.lidar, noise_std=level.lidar[0], dropout=level.lidar[1]),
        gps=replace(base.gps, noise_std=level.gps[0], dropout=level.gps[1]),
        imu=replace(base.imu, noise_std=level.imu[0], dropout=level.imu[1]),
    )

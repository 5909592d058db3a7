"""GPS, IMU and wheel-odometry readings with noise and dropouts, for the navigator's Observation.

The paper localises the robot with Webots' GPS (position) and IMU (yaw). Here both read the
simulator's ground truth and may add Gaussian noise or miss a reading (``None``); both are off by
default. Wheel odometry reports the body speeds the wheels turned at (what encoders measure: it
does not see a wheel slipping against a wall), with a relative noise.
The navigator gets an :class:`Observation` and never the true pose.

Examples
--------
>>> from mwnav.sim.sensors import GpsConfig, read_gps
>>> rng = np.random.default_rng(0)
>>> read_gps((1.0, 2.0), GpsConfig(), rng)
(1.0, 2.0)
>>> read_gps((1.0, 2.0), GpsConfig(dropout=1.0), rng) is None
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mwnav.interfaces import Observation
from mwnav.yaw import wrap_to_pi

__all__ = [
    "GpsConfig",
    "ImuConfig",
    "Observation",
    "OdometryConfig",
    "read_gps",
    "read_imu",
    "read_odometry",
]


def _check_noise(owner: str, noise_std: object, dropout: object) -> None:
    def number(v: object) -> bool:
        return isinstance(v, int | float | np.integer | np.floating) and not isinstance(v, bool)

    if not (number(noise_std) and 0 <= noise_std < math.inf):  # type: ignore[operator]
        raise ValueError(f"{owner}.noise_std must be a finite number >= 0, got {noise_std!r}")
    if not (number(dropout) and 0 <= dropout <= 1):  # type: ignore[operator]
        raise ValueError(f"{owner}.dropout must be a probability in [0, 1], got {dropout!r}")


@dataclass(frozen=True)
class GpsConfig:
    """GPS settings.

    Parameters
    ----------
    noise_std : float
        Standard deviation (m) of Gaussian noise on each of x and y.
    dropout : float
        Probability that a reading is missing (``None``).

    Examples
    --------
    >>> from mwnav.sim import GpsConfig
    >>> GpsConfig(noise_std=-1)
    Traceback (most recent call last):
    ...
    ValueError: GpsConfig.noise_std must be a finite number >= 0, got -1
    """

    noise_std: float = 0.0
    dropout: float = 0.0

    def __post_init__(self) -> None:
        _check_noise("GpsConfig", self.noise_std, self.dropout)


@dataclass(frozen=True)
class ImuConfig:
    """IMU (yaw) settings.

    Parameters
    ----------
    noise_std : float
        Standard deviation (rad) of Gaussian noise on the yaw.
    dropout : float
        Probability that a reading is missing (``None``).

    Examples
    --------
    >>> from mwnav.sim import ImuConfig
    >>> ImuConfig(dropout=2)
    Traceback (most recent call last):
    ...
    ValueError: ImuConfig.dropout must be a probability in [0, 1], got 2
    """

    noise_std: float = 0.0
    dropout: float = 0.0

    def __post_init__(self) -> None:
        _check_noise("ImuConfig", self.noise_std, self.dropout)


@dataclass(frozen=True)
class OdometryConfig:
    """Wheel-odometry settings.

    Parameters
    ----------
    noise_std : float
        Relative standard deviation of the measured ``(v, w)``: 0.02 is 2 % of each speed.
    dropout : float
        Probability that a reading is missing (``None``).
    enabled : bool
        False: the robot has no wheel encoders (``Observation.odometry`` is always ``None``).

    Examples
    --------
    >>> from mwnav.sim.sensors import OdometryConfig, read_odometry
    >>> read_odometry((0.5, 0.1), OdometryConfig(), np.random.default_rng(0))
    (0.5, 0.1)
    >>> read_odometry((0.5, 0.1), OdometryConfig(enabled=False), np.random.default_rng(0)) is None
    True
    """

    noise_std: float = 0.0
    dropout: float = 0.0
    enabled: bool = True

    def __post_init__(self) -> None:
        _check_noise("OdometryConfig", self.noise_std, self.dropout)
        if not isinstance(self.enabled, bool):
            raise ValueError(f"OdometryConfig.enabled must be a bool, got {self.enabled!r}")


def _dropped(dropout: float, rng: np.random.Generator) -> bool:
    # No draw when dropouts are off, so the default configuration never touches the stream.
    return dropout > 0 and rng.random() < dropout


def read_gps(
    xy: tuple[float, float], config: GpsConfig, rng: np.random.Generator
) -> tuple[float, float] | None:
    """A GPS reading of the true position ``xy``: noisy, or ``None`` on a dropout."""
    if _dropped(config.dropout, rng):
        return None
    x, y = float(xy[0]), float(xy[1])
    if config.noise_std > 0:
        nx, ny = rng.normal(0.0, config.noise_std, 2)
        x, y = x + float(nx), y + float(ny)
    return (x, y)


def read_imu(yaw: float, config: ImuConfig, rng: np.random.Generator) -> float | None:
    """An IMU yaw reading of the true ``yaw``, wrapped to ``(-pi, pi]``; ``None`` on a dropout.

    Examples
    --------
    >>> from mwnav.sim.sensors import ImuConfig, read_imu
    >>> round(read_imu(3 * np.pi / 2, ImuConfig(), np.random.default_rng(0)), 6)
    -1.570796
    """
    if _dropped(config.dropout, rng):
        return None
    if config.noise_std > 0:
        yaw = float(yaw) + float(rng.normal(0.0, config.noise_std))
    return wrap_to_pi(float(yaw))


def read_odometry(
    twist: tuple[float, float], config: OdometryConfig, rng: np.random.Generator
) -> tuple[float, float] | None:
    """The wheels' measured ``(v, w)``: the true wheel twist times ``1 + noise``, or ``None``."""
    if not config.enabled or _dropped(config.dropout, rng):
        return None
    v, w = float(twist[0]), float(twist[1])
    if config.noise_std > 0:
        nv, nw = rng.normal(0.0, config.noise_std, 2)
        v, w = v * (1 + float(nv)), w * (1 + float(nw))
    return (v, w)

"""GPS and IMU readings with noise and dropouts, and the Observation the navigator receives.

The paper localises the robot with Webots' GPS (position) and IMU (yaw). Here both read the
simulator's ground truth and may add Gaussian noise or miss a reading (``None``); both are off by
default. The navigator gets an :class:`Observation` and never the true pose.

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

from mwnav.sim.lidar import LidarScan

__all__ = ["GpsConfig", "ImuConfig", "Observation", "read_gps", "read_imu"]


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


@dataclass(frozen=True, eq=False)
class Observation:
    """What the robot's sensors report at time ``t``.

    Attributes
    ----------
    t : float
        Simulated time (s).
    gps : (x, y) or None
        Measured position (m), ``None`` when the reading dropped out.
    imu_yaw : float or None
        Measured yaw (rad), wrapped to ``(-pi, pi]``, ``None`` when the reading dropped out.
    lidar : LidarScan
        The laser scan (``inf`` = no return).
    """

    t: float
    gps: tuple[float, float] | None
    imu_yaw: float | None
    lidar: LidarScan


def _wrap(angle: float) -> float:
    # math.remainder maps to [-pi, pi]; the contract's interval is (-pi, pi].
    a = math.remainder(angle, 2 * math.pi)
    return math.pi if a <= -math.pi else a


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
    return _wrap(float(yaw))

"""GPS, IMU and wheel-odometry readings with noise and dropouts, for the navigator's Observation.

The paper localises the robot with Webots' GPS (position) and IMU (yaw). Here both read the
simulator's ground truth and may add Gaussian noise or miss a reading (``None``); both are off by
default. The GPS may also carry a constant bias and go silent for whole time intervals
(outages: under a roof, in a corridor). Wheel odometry reports the body's actual motion over the
last tick as the encoders count it (a robot stalled against a wall reads about zero), times a
scale error and a relative noise (slip). The navigator gets an :class:`Observation` and never
the true pose.

Examples
--------
>>> from mwnav.sim.sensors import GpsConfig, read_gps
>>> rng = np.random.default_rng(0)
>>> read_gps((1.0, 2.0), GpsConfig(), rng)
(1.0, 2.0)
>>> read_gps((1.0, 2.0), GpsConfig(dropout=1.0), rng) is None
True
>>> read_gps((1.0, 2.0), GpsConfig(bias=(0.5, 0.0)), rng)
(1.5, 2.0)
>>> read_gps((1.0, 2.0), GpsConfig(outages=((10.0, 40.0),)), rng, t=12.0) is None
True
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mwnav import checks
from mwnav.interfaces import Observation
from mwnav.reference.yaw import wrap_to_pi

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
    checks.non_negative(noise_std, f"{owner}.noise_std")
    checks.probability(dropout, f"{owner}.dropout")


@dataclass(frozen=True)
class GpsConfig:
    """GPS settings.

    Parameters
    ----------
    noise_std : float
        Standard deviation (m) of Gaussian noise on each of x and y.
    dropout : float
        Probability that a reading is missing (``None``).
    bias : (bx, by)
        A constant offset (m) added to every reading (multipath, a wrong datum).
    outages : tuple of (t0, t1)
        Time intervals (s, ``t0 <= t < t1``) without any reading.

    Examples
    --------
    >>> from mwnav.sim import GpsConfig
    >>> GpsConfig(noise_std=-1)
    Traceback (most recent call last):
    ...
    mwnav.checks.InvalidSetting: GpsConfig.noise_std must be a finite real number >= 0, got -1
    >>> GpsConfig(outages=((5.0, 2.0),))
    Traceback (most recent call last):
    ...
    mwnav.checks.InvalidSetting: GpsConfig.outages[0] must be (t0, t1) with 0 <= t0 < t1 (s), ...
    """

    noise_std: float = 0.0
    dropout: float = 0.0
    bias: tuple[float, float] = (0.0, 0.0)
    outages: tuple[tuple[float, float], ...] = ()

    def __post_init__(self) -> None:
        _check_noise("GpsConfig", self.noise_std, self.dropout)
        object.__setattr__(self, "bias", checks.reals(self.bias, "GpsConfig.bias (m)", size=2))
        if not isinstance(self.outages, tuple | list):
            raise checks.InvalidSetting(
                f"GpsConfig.outages must be a tuple of (t0, t1), got {self.outages!r}"
            )
        outages = []
        for k, span in enumerate(self.outages):
            ok = isinstance(span, tuple | list) and len(span) == 2
            ok = ok and all(checks.is_real(t, finite=False) for t in span)
            if not (ok and 0 <= span[0] < span[1]):
                raise checks.InvalidSetting(
                    f"GpsConfig.outages[{k}] must be (t0, t1) with 0 <= t0 < t1 (s), got {span!r}"
                )
            outages.append((float(span[0]), float(span[1])))
        object.__setattr__(self, "outages", tuple(outages))

    def silent(self, t: float) -> bool:
        """Whether time ``t`` (s) falls in an outage."""
        return any(t0 <= t < t1 for t0, t1 in self.outages)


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
    mwnav.checks.InvalidSetting: ImuConfig.dropout must be a probability in [0, 1], got 2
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
        Relative standard deviation of the measured ``(v, w)``: 0.02 is 2 % of each speed
        (wheel slip, uneven floor), drawn afresh for every reading.
    dropout : float
        Probability that a reading is missing (``None``).
    enabled : bool
        False: the robot has no wheel encoders (``Observation.odometry`` is always ``None``).
    scale_error : float
        Systematic relative error of both speeds (a worn wheel, a wrong radius): 0.1 reads
        10 % more motion than the body made; in (-1, 1).

    Examples
    --------
    >>> from mwnav.sim.sensors import OdometryConfig, read_odometry
    >>> read_odometry((0.5, 0.1), OdometryConfig(), np.random.default_rng(0))
    (0.5, 0.1)
    >>> read_odometry((0.5, 0.1), OdometryConfig(enabled=False), np.random.default_rng(0)) is None
    True
    >>> v, w = read_odometry((0.5, 0.1), OdometryConfig(scale_error=0.1), np.random.default_rng(0))
    >>> round(v, 6), round(w, 6)
    (0.55, 0.11)
    """

    noise_std: float = 0.0
    dropout: float = 0.0
    enabled: bool = True
    scale_error: float = 0.0

    def __post_init__(self) -> None:
        _check_noise("OdometryConfig", self.noise_std, self.dropout)
        checks.boolean(self.enabled, "OdometryConfig.enabled")
        checks.real(
            self.scale_error, "OdometryConfig.scale_error", lo=-1, hi=1, lo_open=True, hi_open=True
        )


def _dropped(dropout: float, rng: np.random.Generator) -> bool:
    # No draw when dropouts are off, so the default configuration never touches the stream.
    return dropout > 0 and rng.random() < dropout


def read_gps(
    xy: tuple[float, float], config: GpsConfig, rng: np.random.Generator, *, t: float = 0.0
) -> tuple[float, float] | None:
    """A GPS reading of the true position ``xy`` at time ``t``: biased, noisy, or ``None``.

    ``None`` during an outage (no random draw then) or on a dropout.
    """
    if config.outages and config.silent(t):
        return None
    if _dropped(config.dropout, rng):
        return None
    x, y = float(xy[0]) + config.bias[0], float(xy[1]) + config.bias[1]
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
    """The encoders' ``(v, w)``: the body's true twist times ``(1 + scale_error)(1 + noise)``.

    ``None`` without encoders or on a dropout.
    """
    if not config.enabled or _dropped(config.dropout, rng):
        return None
    v, w = float(twist[0]), float(twist[1])
    if config.scale_error:
        v, w = v * (1 + config.scale_error), w * (1 + config.scale_error)
    if config.noise_std > 0:
        nv, nw = rng.normal(0.0, config.noise_std, 2)
        v, w = v * (1 + float(nv)), w * (1 + float(nw))
    return (v, w)

"""Settings of the pose estimator: noise models, gate, and the per-sensor reading counts.

See :mod:`mwnav.estimation` for how the filter uses them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, fields
from typing import Literal

import numpy as np
from scipy.stats import chi2

from mwnav import checks

__all__ = ["EstimatorConfig", "SensorCounts", "Status"]

Status = Literal["accepted", "forced", "gated", "dropped"]
"""What happened to a reading: used, used after too many rejections, gated out, or missing."""

# Floors from_noise puts under a noise-free sensor's std: a zero measurement noise would make the
# innovation covariance singular once P has converged.
_MIN_GPS_STD = 1e-3
_MIN_IMU_STD = 1e-4


@dataclass(frozen=True)
class EstimatorConfig:
    """Noise models and gating of :class:`PoseEstimator`; defaults match the "realistic" sensors.

    Parameters
    ----------
    gps_std : float
        Standard deviation (m) of the GPS noise on each of x and y; > 0.
    imu_std : float
        Standard deviation (rad) of the IMU yaw noise; > 0.
    v_std_rel, w_std_rel : float
        Odometry noise as a fraction of ``|v|`` and ``|w|`` (0.05 = 5 %).
    v_std_min : float
        Floor (m/s) of the odometry's speed noise, so a robot at rest is not certain it is.
    w_std_min : float
        Floor (rad/s) of the odometry's turn-rate noise.
    slip_std : float
        Random walk (m per sqrt(s)) on x and y for motion the wheels do not measure (slip,
        contact); after 1 s it adds this much position std.
    yaw_slip_std : float
        Random walk (rad per sqrt(s)) on yaw for the same reason.
    contact_slip_std : float
        The x, y random walk (m per sqrt(s)) used instead of ``slip_std`` while the GPS says the
        wheels are wrong (two consecutive readings beyond the 95 % ellipse, until one falls
        inside the 50 % one): a robot pushing against a wall turns its wheels without moving.
        About the top speed times sqrt(dt) admits a robot that stops dead; 0 turns it off.
    init_x_std, init_y_std, init_yaw_std : float
        Standard deviations (m, m, rad) of the initial pose; > 0.
    gate_probability : float
        A reading is gated out when its squared Mahalanobis distance exceeds the chi-square
        quantile of this probability (2 degrees of freedom for GPS, 1 for IMU); in (0, 1).
        0.999 rejects one good reading in a thousand.
    max_rejections : int
        After this many consecutive gated-out readings of one sensor, the next one is accepted
        and the covariance inflated (see the module notes); >= 0 (0 accepts every reading).
    gps_floor_std : float
        Std (m) of an error common to every GPS reading, such as what is left of a bias that
        was measured and subtracted: the x and y variances never fall below its square. 0 (the
        default) for a GPS whose readings' errors are independent.
    slip_memory : float
        Seconds over which the odometry is checked against the IMU: the wheels' turn between
        two yaw readings against the readings' difference. Their disagreement beyond the IMU's
        own noise, per radian turned, estimates the odometry's actual relative error (slip, a
        wrong wheel radius), used instead of ``v_std_rel`` and ``w_std_rel`` while larger;
        0 turns the check off.
    scale_std : float
        Prior std of the odometry scale, the filter's fourth state (the body moves ``k`` times
        what the wheels report, ``k = 1`` at the start): how far a wheel radius may be off,
        0.1 for 10 %. From the first GPS reading on, the along-track uncertainty grows by this
        fraction of the distance driven until the GPS has measured ``k``; 0 pins ``k`` at 1.

    Examples
    --------
    >>> cfg = EstimatorConfig()
    >>> round(cfg.gps_gate, 2), round(cfg.imu_gate, 2)  # chi-square 99.9 %, 2 and 1 dof
    (13.82, 10.83)
    >>> EstimatorConfig.from_noise(gps_std=0.1, imu_std=0.0).imu_std  # floored when noise-free
    0.0001
    >>> EstimatorConfig(gps_std=0)
    Traceback (most recent call last):
    ...
    mwnav.checks.InvalidSetting: EstimatorConfig.gps_std must be a finite real number > 0, got 0...
    """

    gps_std: float = 0.05
    imu_std: float = 0.01
    v_std_rel: float = 0.01
    w_std_rel: float = 0.01
    v_std_min: float = 0.01
    w_std_min: float = 0.02
    slip_std: float = 0.005
    yaw_slip_std: float = 0.01
    contact_slip_std: float = 0.15
    init_x_std: float = 0.1
    init_y_std: float = 0.1
    init_yaw_std: float = 0.1
    gate_probability: float = 0.999
    max_rejections: int = 10
    slip_memory: float = 30.0
    gps_floor_std: float = 0.0
    scale_std: float = 0.1

    def __post_init__(self) -> None:
        positive = ("gps_std", "imu_std", "init_x_std", "init_y_std", "init_yaw_std")
        for f in fields(self):
            value, name = getattr(self, f.name), f"EstimatorConfig.{f.name}"
            if f.name == "max_rejections":
                checks.integer(value, name, lo=0)
            elif f.name == "gate_probability":
                checks.probability(value, name, open_=True)
            elif f.name in positive:
                if not checks.is_real(value) or value <= 0:  # type: ignore[operator]
                    raise checks.InvalidSetting(
                        f"{name} must be a finite real number > 0, got {checks.shown(value)}; "
                        "for a noise-free sensor use EstimatorConfig.from_noise or a small value"
                    )
            else:
                checks.non_negative(value, name)

    @classmethod
    def from_noise(
        cls,
        *,
        gps_std: float,
        imu_std: float,
        odometry_std_rel: float | None = None,
        **overrides: float,
    ) -> EstimatorConfig:
        """A configuration for sensors of these noise levels; 0 is floored at 1 mm and 1e-4 rad.

        Parameters
        ----------
        gps_std : float
            GPS noise std (m) the simulator uses.
        imu_std : float
            IMU yaw noise std (rad) the simulator uses.
        odometry_std_rel : float, optional
            Relative noise of the wheel odometry (on both ``v`` and ``w``); sets ``v_std_rel`` and
            ``w_std_rel``. The floors ``v_std_min``, ``w_std_min`` stay. None keeps the defaults.
        **overrides
            Any other field of :class:`EstimatorConfig`.

        Examples
        --------
        >>> cfg = EstimatorConfig.from_noise(gps_std=0.1, imu_std=0.02, odometry_std_rel=0.02)
        >>> cfg.gps_std, cfg.v_std_rel, cfg.w_std_rel
        (0.1, 0.02, 0.02)
        """
        given = [("gps_std", gps_std), ("imu_std", imu_std)]
        if odometry_std_rel is not None:
            given.append(("odometry_std_rel", odometry_std_rel))
            overrides = {"v_std_rel": odometry_std_rel, "w_std_rel": odometry_std_rel, **overrides}
        for name, value in given:
            checks.non_negative(value, f"EstimatorConfig.from_noise: {name}")
        return cls(
            gps_std=max(float(gps_std), _MIN_GPS_STD),
            imu_std=max(float(imu_std), _MIN_IMU_STD),
            **overrides,
        )

    @property
    def gps_gate(self) -> float:
        """Squared Mahalanobis distance above which a GPS reading is gated out (2 dof)."""
        return float(chi2.ppf(self.gate_probability, 2))

    @property
    def imu_gate(self) -> float:
        """Squared Mahalanobis distance above which an IMU reading is gated out (1 dof)."""
        return float(chi2.ppf(self.gate_probability, 1))


@dataclass(frozen=True)
class SensorCounts:
    """How many readings of one sensor were used, gated out or missing.

    Attributes
    ----------
    accepted : int
        Readings used in an update, including the forced ones.
    forced : int
        Readings accepted after ``max_rejections`` consecutive rejections (covariance inflated).
    gated : int
        Readings rejected by the Mahalanobis gate.
    dropped : int
        Missing readings: ``None``, NaN or inf.
    """

    accepted: int = 0
    forced: int = 0
    gated: int = 0
    dropped: int = 0


def reading_or_none(value: object, size: int, name: str) -> Sequence[float] | None:
    """``value`` as ``size`` floats; None if missing or not finite (a dropout)."""
    if value is None:
        return None
    if type(value) is float and size == 1:  # the per-tick readings: no numpy round trip
        return (value,) if math.isfinite(value) else None
    if type(value) is tuple and len(value) == size and all(type(v) is float for v in value):
        return value if all(map(math.isfinite, value)) else None
    try:
        arr = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be {size} number(s) or None, got {value!r}") from None
    if arr.shape != (size,):
        raise ValueError(f"{name} must be {size} number(s) or None, got {value!r}")
    return arr if np.all(np.isfinite(arr)) else None

"""The built-in estimators behind :class:`mwnav.Estimator`: the EKF, and the readings as they come.

Both take one :class:`~mwnav.interfaces.Observation` per tick and return ``(pose, cov)``; both
treat a missing odometry reading the same way, by :func:`~mwnav.estimation.ekf.odometry_or_command`
(the last command sent to the wheels stands in for it). The navigator tells them that command
through :meth:`commanded` after every tick; an estimator of your own may have the same method.

Examples
--------
>>> from mwnav.interfaces import LidarScan, Observation
>>> scan = LidarScan(np.zeros(1), np.full(1, np.inf))
>>> raw = PassThrough(start=(0.5, 0.5, 0.0))
>>> raw.commanded((1.0, 0.0))
>>> pose, cov = raw.step(Observation(0.1, None, None, scan, None), 0.1)  # dead reckoning
>>> np.round(pose, 3) + 0.0, bool(cov.any())  # + 0.0: no -0.0
(array([0.6, 0.5, 0. ]), False)
>>> ekf = FilterEstimator(start=(0.5, 0.5))
>>> pose, cov = ekf.step(Observation(0.0, (0.52, 0.49), 0.01, scan, (0.0, 0.0)), 0.1)
>>> np.round(pose, 2), round(ekf.position_std, 2)  # started at the first fix
(array([0.52, 0.49, 0.01]), 0.1)
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import replace

import numpy as np

from mwnav.estimation.config import EstimatorConfig, SensorCounts, Status
from mwnav.estimation.ekf import PoseEstimator, odometry_or_command
from mwnav.events import EventKind
from mwnav.interfaces import Cell, Observation, finite_reading
from mwnav.reference.yaw import wrap_to_pi

__all__ = ["FilterEstimator", "PassThrough"]

GpsCheck = Callable[[tuple, tuple, tuple], tuple[tuple | None, str | None]]
Log = Callable[[EventKind, Cell | None, str], None]


class PassThrough:
    """The readings as they come: the GPS position and the IMU yaw, trusted as read.

    Between readings (a GPS or IMU dropout) the pose moves by dead reckoning on the odometry,
    or on the last command when the odometry is missing too. Its covariance is zero: it claims
    no uncertainty (the paper's use of the sensors, ``NavigatorConfig(estimation="raw")``).

    Parameters
    ----------
    start : (x, y, yaw)
        The pose before the first reading (m, m, rad).
    """

    def __init__(self, start: Sequence[float] = (0.0, 0.0, 0.0)) -> None:
        self.pose = np.array([float(v) for v in start])
        self._command = (0.0, 0.0)

    def commanded(self, command: Sequence[float]) -> None:
        """The command just sent to the wheels: the motion to assume without odometry."""
        self._command = (float(command[0]), float(command[1]))

    def step(self, observation: Observation, dt: float) -> tuple[np.ndarray, np.ndarray]:
        gps, yaw = finite_reading(observation.gps, 2), finite_reading(observation.imu_yaw, 1)
        v, w, _ = odometry_or_command(finite_reading(observation.odometry, 2), self._command)
        x, y, heading = self.pose
        heading += w * dt
        mid = heading - w * dt / 2
        x, y = x + v * dt * math.cos(mid), y + v * dt * math.sin(mid)
        x, y = (float(gps[0]), float(gps[1])) if gps is not None else (x, y)
        heading = float(yaw[0]) if yaw is not None else heading
        self.pose = np.array([x, y, float(wrap_to_pi(heading))])
        return self.pose, np.zeros((3, 3))


class FilterEstimator:
    """The extended Kalman filter (:class:`~mwnav.estimation.PoseEstimator`) behind the contract.

    It starts at the first observation, then predicts with the odometry (or the last command,
    :func:`~mwnav.estimation.ekf.odometry_or_command`) and corrects with the GPS and the IMU.

    Parameters
    ----------
    config : EstimatorConfig, optional
        The filter's noise model and gates.
    start : (x, y)
        The known start. The filter starts at the first GPS fix, or here without one.
    start_std : float, optional
        Trust the known start instead of the first fix (which may be biased), with this std in
        x and y (m).
    gps_check : callable, optional
        ``gps_check(reading, predicted_xy, predicted_cov) -> (reading or None, why or None)``,
        called on every GPS reading before the update (the navigator's bias check);
        ``predicted_cov`` is the prediction's ``(var x, cov xy, var y)``.
    log : callable, optional
        ``log(kind, cell, detail)``: where the rejected readings are reported.
    gps_floor : callable, optional
        ``gps_floor() -> float``: the std (m) of what a measured GPS bias leaves in every later
        reading (the navigator's bias check); the filter's x and y variance never goes below
        it, since that error is the same in every fix and no number of fixes averages it out.
    """

    def __init__(
        self,
        config: EstimatorConfig | None = None,
        *,
        start: Sequence[float] = (0.0, 0.0),
        start_std: float | None = None,
        gps_check: GpsCheck | None = None,
        log: Log | None = None,
        gps_floor: Callable[[], float] | None = None,
    ) -> None:
        self.config = EstimatorConfig() if config is None else config
        self.start = (float(start[0]), float(start[1]))
        self.start_std = start_std
        self.filter: PoseEstimator | None = None  # made at the first observation
        self._gps_check, self._log, self._gps_floor = gps_check, log, gps_floor
        self._command = (0.0, 0.0)

    def commanded(self, command: Sequence[float]) -> None:
        """The command just sent to the wheels: the motion to predict with without odometry."""
        self._command = (float(command[0]), float(command[1]))

    def step(self, observation: Observation, dt: float) -> tuple[np.ndarray, np.ndarray]:
        gps, yaw = finite_reading(observation.gps, 2), finite_reading(observation.imu_yaw, 1)
        odometry = finite_reading(observation.odometry, 2)
        if self.filter is None:
            self.filter = self._start(gps, yaw)
            return self.filter.pose, self.filter.cov
        est = self.filter
        v, w, _ = odometry_or_command(odometry, self._command)
        est.predict(v, w, dt)
        if self._gps_check is not None and gps is not None:
            est.open_scale()  # a GPS is there to measure the scale, even if this one is withheld
            raw = gps
            gps, why = self._gps_check(gps, tuple(est.pose[:2]), est.xy_cov)
            if why is not None:
                self._report(f"GPS {raw[0]:.2f}, {raw[1]:.2f}: {why}")
            floor = 0.0 if self._gps_floor is None else float(self._gps_floor())
            if floor > est.config.gps_floor_std:  # the filter learns of the bias's own error
                est.config = replace(est.config, gps_floor_std=floor)
        if est.update_gps(gps) is False and gps is not None:
            self._report(f"GPS {gps[0]:.2f}, {gps[1]:.2f} gated")
        heading = None if yaw is None else yaw[0]
        if est.update_imu(heading) is False and heading is not None:
            self._report(f"IMU yaw {heading:.3f} gated")
        return est.pose, est.cov

    def _start(self, gps, yaw) -> PoseEstimator:
        cfg = self.config
        if self.start_std is None:
            x0, y0 = gps if gps is not None else self.start
        else:
            x0, y0 = self.start
            cfg = replace(cfg, init_x_std=self.start_std, init_y_std=self.start_std)
        return PoseEstimator((x0, y0, yaw[0] if yaw is not None else 0.0), cfg)

    def _report(self, detail: str) -> None:
        if self._log is not None:
            self._log(EventKind.READING_REJECTED, None, detail)

    # --- the filter's belief, for plots and the consistency benchmark -----------------------
    def _started(self) -> PoseEstimator:
        if self.filter is None:
            raise RuntimeError("the filter starts at its first observation: call step() first")
        return self.filter

    @property
    def pose(self) -> np.ndarray:
        return self._started().pose

    @property
    def cov(self) -> np.ndarray:
        return self._started().cov

    @property
    def position_std(self) -> float:
        return self._started().position_std

    @property
    def yaw_std(self) -> float:
        return self._started().yaw_std

    @property
    def counts(self) -> dict[str, SensorCounts]:
        return self._started().counts

    @property
    def gps_status(self) -> Status | None:
        return self._started().gps_status

    @property
    def imu_status(self) -> Status | None:
        return self._started().imu_status

    @property
    def last_nis(self) -> dict[str, float | None]:
        return self._started().last_nis

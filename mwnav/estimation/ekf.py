"""The extended Kalman filter over odometry, GPS and IMU yaw (see :mod:`mwnav.estimation`)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.stats import chi2

from mwnav.estimation.config import EstimatorConfig, SensorCounts, Status, _number, _reading
from mwnav.yaw import wrap_to_pi

__all__ = ["PoseEstimator"]


def _wrap(angle: float) -> float:
    # Adding 0.0 turns wrap_to_pi's -0.0 for a zero angle into 0.0.
    return float(wrap_to_pi(angle)) + 0.0


def _symmetric(p: np.ndarray) -> np.ndarray:
    # Round-off makes P drift from symmetric; an asymmetric P has complex eigenvalues.
    return 0.5 * (p + p.T)


class PoseEstimator:
    """An extended Kalman filter of the pose ``[x, y, yaw]`` from odometry, GPS and IMU yaw.

    Parameters
    ----------
    pose0 : (x, y, yaw)
        The initial pose estimate (m, m, rad); its uncertainty is ``config.init_*_std``.
    config : EstimatorConfig, optional
        Noise models and gating; the defaults suit the "realistic" sensor noise.

    Examples
    --------
    A GPS reading 2 m away from a confident estimate is gated out and changes nothing:

    >>> est = PoseEstimator((1.0, 2.0, 0.0))
    >>> est.update_gps((1.02, 1.99)), est.update_gps((3.0, 2.0)), est.gps_status
    (True, False, 'gated')
    >>> np.round(est.pose, 2)
    array([1.02, 1.99, 0.  ])
    >>> est.update_imu(float("nan")), est.counts["imu"]  # NaN is a dropout
    (False, SensorCounts(accepted=0, forced=0, gated=0, dropped=1))
    """

    def __init__(self, pose0: Sequence[float], config: EstimatorConfig | None = None) -> None:
        cfg = EstimatorConfig() if config is None else config
        if not isinstance(cfg, EstimatorConfig):
            raise TypeError(f"config must be an EstimatorConfig, got {type(cfg).__name__}")
        pose = _reading(pose0, 3, "pose0")
        if pose is None:
            raise ValueError(f"pose0 must be three finite numbers (x, y, yaw), got {pose0!r}")
        self.config = cfg
        self._x = np.array([pose[0], pose[1], _wrap(pose[2])])
        self._P = np.diag([cfg.init_x_std**2, cfg.init_y_std**2, cfg.init_yaw_std**2])
        self._gates = {"gps": cfg.gps_gate, "imu": cfg.imu_gate}
        self._counts = {
            s: dict.fromkeys(("accepted", "forced", "gated", "dropped"), 0)
            for s in ("gps", "imu", "odometry")
        }
        self._rejections = {"gps": 0, "imu": 0}  # consecutive, reset by any accepted reading
        self._status: dict[str, Status | None] = {"gps": None, "imu": None, "odometry": None}
        # Slip watch (see EstimatorConfig.contact_slip_std): GPS distances beyond the 95 % ellipse
        # twice running switch to the contact random walk, one inside the 50 % ellipse ends it.
        self._slip_enter, self._slip_exit = float(chi2.ppf(0.95, 2)), float(chi2.ppf(0.5, 2))
        self._suspicious = 0
        self._slipping = False
        self._last_odometry = (0.0, 0.0)

    # -- the belief -------------------------------------------------------------------------

    @property
    def pose(self) -> np.ndarray:
        """The estimated pose ``[x, y, yaw]`` (a copy), yaw in (-pi, pi]."""
        return self._x.copy()

    @property
    def cov(self) -> np.ndarray:
        """The 3x3 covariance of ``[x, y, yaw]`` (a copy)."""
        return self._P.copy()

    @property
    def position_std(self) -> float:
        """Std (m) in the most uncertain horizontal direction (the xy block's top eigenvalue)."""
        return math.sqrt(max(float(np.linalg.eigvalsh(self._P[:2, :2])[-1]), 0.0))

    @property
    def yaw_std(self) -> float:
        """Std (rad) of the yaw."""
        return math.sqrt(float(self._P[2, 2]))

    @property
    def counts(self) -> dict[str, SensorCounts]:
        """Readings so far per sensor, ``"gps"``, ``"imu"`` and ``"odometry"``."""
        return {s: SensorCounts(**c) for s, c in self._counts.items()}

    @property
    def gps_status(self) -> Status | None:
        """What happened to the last GPS reading (None before the first)."""
        return self._status["gps"]

    @property
    def imu_status(self) -> Status | None:
        """What happened to the last IMU reading (None before the first)."""
        return self._status["imu"]

    @property
    def slipping(self) -> bool:
        """Whether the GPS currently says the wheels are wrong (contact random walk in use)."""
        return self._slipping

    def __repr__(self) -> str:
        x, y, yaw = self._x
        return (
            f"PoseEstimator(pose=({x:.3f}, {y:.3f}, {yaw:.3f}), "
            f"position_std={self.position_std:.3g}, yaw_std={self.yaw_std:.3g})"
        )

    # -- prediction -------------------------------------------------------------------------

    def predict(self, v: float, w: float, dt: float) -> np.ndarray:
        """Move the belief by the odometry ``(v, w)`` measured over ``dt``; returns the pose.

        The unicycle model at the tick's middle yaw ``m = yaw + w*dt/2``::

            x += v*dt*cos(m),  y += v*dt*sin(m),  yaw += w*dt
            P  = F P F^T + G diag(sv^2, sw^2) G^T + dt*diag(slip^2, slip^2, yaw_slip^2)

        with ``F`` the Jacobian in the state, ``G`` in ``(v, w)`` and ``sv``, ``sw`` the
        odometry noise of :class:`EstimatorConfig`.

        Examples
        --------
        >>> est = PoseEstimator((0.0, 0.0, 0.0))
        >>> np.round(est.predict(1.0, np.pi, 0.5), 3)  # a quarter turn while driving 0.5 m
        array([0.354, 0.354, 1.571])
        """
        v, w, dt = (self._finite(value, name) for value, name in ((v, "v"), (w, "w"), (dt, "dt")))
        self._propagate(v, w, dt, *self._odometry_std(v, w))
        return self.pose

    def _odometry_std(self, v: float, w: float) -> tuple[float, float]:
        cfg = self.config
        return math.hypot(cfg.v_std_min, cfg.v_std_rel * v), math.hypot(
            cfg.w_std_min, cfg.w_std_rel * w
        )

    @staticmethod
    def _finite(value: object, name: str) -> float:
        if not _number(value) or not math.isfinite(value):  # type: ignore[arg-type]
            raise ValueError(f"{name} must be a finite number, got {value!r}")
        if name == "dt" and value <= 0:  # type: ignore[operator]
            raise ValueError(f"dt must be > 0 (s), got {value!r}")
        return float(value)  # type: ignore[arg-type]

    def _propagate(self, v: float, w: float, dt: float, sv: float, sw: float) -> None:
        cfg = self.config
        x, y, yaw = self._x
        mid = yaw + 0.5 * w * dt
        c, s = math.cos(mid), math.sin(mid)
        self._x = np.array([x + v * dt * c, y + v * dt * s, _wrap(yaw + w * dt)])
        f = np.array([[1.0, 0.0, -v * dt * s], [0.0, 1.0, v * dt * c], [0.0, 0.0, 1.0]])
        g = np.array([[dt * c, -0.5 * v * dt * dt * s], [dt * s, 0.5 * v * dt * dt * c], [0.0, dt]])
        q = g @ np.diag([sv * sv, sw * sw]) @ g.T
        slip = max(cfg.slip_std, cfg.contact_slip_std) if self._slipping else cfg.slip_std
        q += dt * np.diag([slip**2, slip**2, cfg.yaw_slip_std**2])
        self._P = _symmetric(f @ self._P @ f.T + q)

    # -- updates ----------------------------------------------------------------------------

    def update_gps(self, xy: Sequence[float] | None) -> bool:
        """Correct the belief with a GPS position; returns whether the reading was used.

        ``None``, NaN or inf is a dropout (no update). A reading outside the gate is ignored,
        unless it is the one after ``max_rejections`` consecutive rejections.
        """
        z = _reading(xy, 2, "gps")
        if z is None:
            return self._record("gps", "dropped")
        h = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
        r = self.config.gps_std**2 * np.eye(2)
        return self._record("gps", self._update("gps", z - self._x[:2], h, r))

    def update_imu(self, yaw: float | None) -> bool:
        """Correct the belief with an IMU yaw; returns whether the reading was used.

        The innovation is wrapped to (-pi, pi], so readings of pi - 0.01 and -pi + 0.01 are
        0.02 rad apart, not 6.26. Dropouts and gating as in :meth:`update_gps`.

        Examples
        --------
        >>> est = PoseEstimator((0.0, 0.0, np.pi - 0.01))
        >>> est.update_imu(-np.pi + 0.01)  # 0.02 rad from the estimate: accepted
        True
        >>> round(float(est.pose[2]), 4)  # moved 0.0198 rad, across the +-pi seam
        -3.1318
        """
        z = _reading(yaw, 1, "imu_yaw")
        if z is None:
            return self._record("imu", "dropped")
        h = np.array([[0.0, 0.0, 1.0]])
        r = np.array([[self.config.imu_std**2]])
        return self._record(
            "imu", self._update("imu", np.array([wrap_to_pi(z[0] - self._x[2])]), h, r)
        )

    def _update(self, sensor: str, innovation: np.ndarray, h: np.ndarray, r: np.ndarray) -> Status:
        p = self._P
        s = h @ p @ h.T + r
        d2 = float(innovation @ np.linalg.solve(s, innovation))
        if sensor == "gps" and self.config.contact_slip_std > 0:
            self._watch_slip(d2)
        status: Status = "accepted"
        if d2 > self._gates[sensor]:
            if self._rejections[sensor] < self.config.max_rejections:
                self._rejections[sensor] += 1
                return "gated"
            # The filter disagreed with this sensor too long to blame the sensor: widen the
            # measured block by the disagreement itself (its distance drops to d2/(1+d2) < 1).
            p = p + h.T @ np.outer(innovation, innovation) @ h
            s = h @ p @ h.T + r
            status = "forced"
        self._rejections[sensor] = 0
        k = np.linalg.solve(s, h @ p).T  # P H^T S^-1, with P and S symmetric
        x = self._x + k @ innovation
        x[2] = _wrap(x[2])
        self._x = x
        a = np.eye(3) - k @ h
        self._P = _symmetric(a @ p @ a.T + k @ r @ k.T)  # Joseph form: PSD whatever the gain
        return status

    def _watch_slip(self, d2: float) -> None:
        # One far reading is an outlier; several in a row mean the odometry is moving the
        # estimate where the robot is not going (wheels turning against a wall).
        self._suspicious = self._suspicious + 1 if d2 > self._slip_enter else 0
        if self._suspicious >= 2:
            self._slipping = True
        elif d2 < self._slip_exit:
            self._slipping = False

    def _record(self, sensor: str, status: Status) -> bool:
        counts = self._counts[sensor]
        counts[status] += 1
        if status == "forced":
            counts["accepted"] += 1
        self._status[sensor] = status
        return status in ("accepted", "forced")

    # -- one tick ---------------------------------------------------------------------------

    def step(
        self,
        gps: Sequence[float] | None,
        imu_yaw: float | None,
        odometry: Sequence[float] | None,
        dt: float,
    ) -> np.ndarray:
        """One tick: predict with ``odometry = (v, w)`` over ``dt``, then GPS and IMU updates.

        Any reading may be ``None``, NaN or inf (a dropout). Without odometry the last valid one
        is used again with its own size added to its noise std: the robot may have stopped or
        doubled its speed since.

        Returns
        -------
        numpy.ndarray
            The pose ``[x, y, yaw]`` after the tick.

        Examples
        --------
        >>> est = PoseEstimator((0.0, 0.0, 0.0))
        >>> _ = est.step(None, None, (1.0, 0.0), 0.1)
        >>> np.round(est.step(None, None, None, 0.1), 2)  # odometry lost: keeps driving
        array([0.2, 0. , 0. ])
        >>> est.counts["odometry"].dropped, est.position_std > 0.1
        (1, True)
        """
        dt = self._finite(dt, "dt")
        u = _reading(odometry, 2, "odometry")
        if u is None:
            v, w = self._last_odometry
            sv, sw = self._odometry_std(v, w)
            sv, sw = math.hypot(sv, v), math.hypot(sw, w)
            self._record("odometry", "dropped")
        else:
            v, w = float(u[0]), float(u[1])
            sv, sw = self._odometry_std(v, w)
            self._last_odometry = (v, w)
            self._record("odometry", "accepted")
        self._propagate(v, w, dt, sv, sw)
        self.update_gps(gps)
        self.update_imu(imu_yaw)
        return self.pose

"""The extended Kalman filter over odometry, GPS and IMU yaw (see :mod:`mwnav.estimation`)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.stats import chi2

from mwnav import checks
from mwnav.estimation.config import (
    EstimatorConfig,
    SensorCounts,
    Status,
    reading_or_none,
)
from mwnav.reference.yaw import wrap_to_pi

__all__ = ["PoseEstimator", "odometry_or_command", "position_std"]


# The odometry check against the IMU: segments of at least a second (a turn long enough for a
# scale error to stand out of the IMU's noise); one segment's disagreement counts at most
# (0.5 rad)^2, so that a glitch cannot dominate; the configured noise weighs as much as 0.1 rad^2
# of squared ticks (ten ticks turning 0.1 rad each, a second's turn at 1 rad/s).
_SEGMENT = 1.0
_MAX_DISAGREEMENT = 0.25
_PRIOR_TURNS = 0.1
_SCALE_RANGE = (0.5, 2.0)


def _wrap(angle: float) -> float:
    # Adding 0.0 turns wrap_to_pi's -0.0 for a zero angle into 0.0.
    return float(wrap_to_pi(angle)) + 0.0


class PoseEstimator:
    """An extended Kalman filter of the pose ``[x, y, yaw]`` from odometry, GPS and IMU yaw.

    Its state has a fourth part, the odometry scale ``k``: the body moves ``k`` times what the
    wheels report, ``(k v, k w)`` for a reading ``(v, w)``. A wheel radius off by some percent is
    not white noise: it puts every tick's error on the same side, so the dead-reckoned pose runs
    ahead (or behind) by that fraction of the distance driven. With ``k`` in the state the filter
    knows it: its along-track uncertainty grows with the distance (``scale_std`` times it), and
    the GPS measures ``k`` (the position against the distance driven). The IMU does not: its
    yaw update leaves ``k`` and its variance as they are (a Schmidt "consider" state), because
    one yaw reading against one tick's wheel turn cannot tell a scale error from the odometry's
    white noise, and a spinning start with noisy wheels would otherwise fix ``k`` wrong within
    a tick or two; the GPS integrates over metres. The scale is a calibration, and a GPS is
    what calibrates it: ``k`` is held at 1, certain, until the first GPS reading arrives
    (:meth:`open_scale`), so that a robot without any GPS dead-reckons on its configured
    odometry model as a three-state filter would.
    ``EstimatorConfig.scale_std = 0`` pins ``k`` at 1 for good.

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

    Wheels reading 10 % too much motion: driving 2 m between GPS fixes of the truth teaches the
    filter the scale (1 / 1.1 = 0.91):

    >>> est = PoseEstimator((0.0, 0.0, 0.0), EstimatorConfig(gps_std=0.02))
    >>> for i in range(1, 41):
    ...     _ = est.predict(0.55, 0.0, 0.1)  # the body moves 0.05 m a tick, the wheels say 0.055
    ...     _ = est.update_gps((0.05 * i, 0.0))
    >>> round(est.scale, 2), round(float(est.pose[0]), 2)
    (0.91, 2.0)
    """

    def __init__(self, pose0: Sequence[float], config: EstimatorConfig | None = None) -> None:
        cfg = EstimatorConfig() if config is None else config
        if not isinstance(cfg, EstimatorConfig):
            raise TypeError(f"config must be an EstimatorConfig, got {type(cfg).__name__}")
        pose = reading_or_none(pose0, 3, "pose0")
        if pose is None:
            raise ValueError(f"pose0 must be three finite numbers (x, y, yaw), got {pose0!r}")
        self.config = cfg
        # Plain floats, not numpy: the 3x3 and 2x2 algebra in closed form costs a few
        # microseconds a tick, where numpy's call overhead on such tiny arrays costs ~0.8 ms.
        self._x = [float(pose[0]), float(pose[1]), _wrap(pose[2])]
        self._k = 1.0  # the odometry scale, the state's fourth part
        # The 4x4 covariance's upper triangle over (x, y, yaw, k):
        # P00 P01 P02 P03 P11 P12 P13 P22 P23 P33.
        self._P = [cfg.init_x_std**2, 0.0, 0.0, 0.0, cfg.init_y_std**2, 0.0, 0.0]
        self._P += [cfg.init_yaw_std**2, 0.0, 0.0]  # k certain until open_scale
        self._scale_open = False
        self._gates = {"gps": cfg.gps_gate, "imu": cfg.imu_gate}
        self._gps_var, self._imu_var = cfg.gps_std**2, cfg.imu_std**2
        self._slip_q = (cfg.slip_std**2, max(cfg.slip_std, cfg.contact_slip_std) ** 2)
        self._yaw_slip_q = cfg.yaw_slip_std**2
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
        self.last_nis: dict[str, float | None] = {"gps": None, "imu": None}
        # Odometry check against the IMU (see EstimatorConfig.slip_memory): the raw yaw reading
        # that opened the current segment, the odometry's turn since (and its per-tick squares),
        # and the decayed sums of the excess squared disagreement and of the squared ticks.
        self._imu_last: float | None = None
        self._turn = self._turn2 = self._since = 0.0
        self._excess = self._turns = 0.0
        self._odometry_rel = 0.0

    # -- the belief -------------------------------------------------------------------------

    @property
    def pose(self) -> np.ndarray:
        """The estimated pose ``[x, y, yaw]`` (a copy), yaw in (-pi, pi]."""
        return np.array(self._x)

    @property
    def cov(self) -> np.ndarray:
        """The 3x3 covariance of ``[x, y, yaw]`` (a copy)."""
        p00, p01, p02, _, p11, p12, _, p22, _, _ = self._P
        return np.array([[p00, p01, p02], [p01, p11, p12], [p02, p12, p22]])

    @property
    def position_std(self) -> float:
        """Std (m) in the most uncertain horizontal direction (the xy block's top eigenvalue)."""
        p = self._P
        return position_std(p[0], p[1], p[4])

    @property
    def xy_cov(self) -> tuple[float, float, float]:
        """The position's covariance ``(var x, cov xy, var y)`` (m^2)."""
        p = self._P
        return p[0], p[1], p[4]

    @property
    def yaw_std(self) -> float:
        """Std (rad) of the yaw."""
        return math.sqrt(max(self._P[7], 0.0))

    @property
    def scale(self) -> float:
        """The estimated odometry scale ``k``: the body moves ``k`` times what the wheels say."""
        return self._k

    @property
    def scale_std(self) -> float:
        """Std of the odometry scale (0 when ``EstimatorConfig.scale_std`` pins it at 1)."""
        return math.sqrt(max(self._P[9], 0.0))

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
    def odometry_std_rel(self) -> float:
        """The relative odometry noise in use: the configured one, or the IMU-checked if larger."""
        cfg = self.config
        return max(cfg.v_std_rel, cfg.w_std_rel, self._odometry_rel)

    @property
    def slipping(self) -> bool:
        """Whether the GPS currently says the wheels are wrong (contact random walk in use)."""
        return self._slipping

    def __repr__(self) -> str:
        x, y, yaw = self._x
        return (
            f"PoseEstimator(pose=({x:.3f}, {y:.3f}, {yaw:.3f}), "
            f"position_std={self.position_std:.3g}, yaw_std={self.yaw_std:.3g}, "
            f"scale={self._k:.3f})"
        )

    def open_scale(self) -> None:
        """Give the odometry scale its prior std ``config.scale_std`` (once; then a no-op).

        :meth:`update_gps` calls it at the first reading (used or gated out); a reading a check
        withholds from the filter is a GPS too (see :class:`~mwnav.estimation.FilterEstimator`).
        """
        if not self._scale_open:
            self._scale_open = True
            self._P[9] = max(self._P[9], self.config.scale_std**2)

    # -- prediction -------------------------------------------------------------------------

    def predict(self, v: float, w: float, dt: float) -> np.ndarray:
        """Move the belief by the odometry ``(v, w)`` measured over ``dt``; returns the pose.

        The unicycle model driven by the scaled reading ``(k v, k w)``, at the tick's middle
        yaw ``m = yaw + k*w*dt/2``::

            x += k*v*dt*cos(m),  y += k*v*dt*sin(m),  yaw += k*w*dt,  k unchanged
            P  = F P F^T + G diag(sv^2, sw^2) G^T + dt*diag(slip^2, slip^2, yaw_slip^2, 0)

        with ``F`` the Jacobian in the state ``(x, y, yaw, k)`` (identity plus ``dx/dyaw = a``,
        ``dy/dyaw = b``, ``dx/dk = v*dt*cos(m) + a*w*dt/2``, ``dy/dk = v*dt*sin(m) + b*w*dt/2``,
        ``dyaw/dk = w*dt``, where ``a = -k*v*dt*sin(m)``, ``b = k*v*dt*cos(m)``), ``G`` the
        Jacobian in the reading ``(v, w)`` (``k*dt*cos(m)``, ``a*k*dt/2``; ``k*dt*sin(m)``,
        ``b*k*dt/2``; ``0``, ``k*dt``) and ``sv``, ``sw`` the odometry noise of
        :class:`EstimatorConfig`. All in closed form on plain floats.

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
        cfg, rel = self.config, self._odometry_rel
        return math.hypot(cfg.v_std_min, max(cfg.v_std_rel, rel) * v), math.hypot(
            cfg.w_std_min, max(cfg.w_std_rel, rel) * w
        )

    def _check_odometry(self, z: float) -> None:
        # Over a segment of at least _SEGMENT s the IMU turned by the difference of its two raw
        # readings and the wheels by the odometry's turn. The filter expects them to disagree by
        # the readings' noise (variance 2 R) plus its own odometry noise summed over the
        # segment's ticks, rel^2 * sum((w dt)^2) (the wheels' turn scaled by the estimated k:
        # what is left is the error the scale does not explain); the decayed excess over the
        # decayed sums of
        # (w dt)^2 is the rel that makes the expectation match what happened (covariance
        # matching), random and systematic error alike. It applies to v as well: a slipping or
        # mis-scaled wheel falsifies both.
        memory = self.config.slip_memory
        if memory <= 0:
            return
        if self._imu_last is not None and self._since < _SEGMENT:
            return
        if self._imu_last is not None:
            e = _wrap(z - self._imu_last - self._k * self._turn)
            keep = math.exp(-self._since / memory)
            self._excess = keep * self._excess + min(e * e, _MAX_DISAGREEMENT) - 2 * self._imu_var
            self._turns = keep * self._turns + self._turn2
            # The configured noise as a prior worth _PRIOR_TURNS of turning: the estimate starts
            # there and moves with the first turns, without a division by nearly nothing.
            prior = max(self.config.v_std_rel, self.config.w_std_rel) ** 2 * _PRIOR_TURNS
            ratio = (max(self._excess, 0.0) + prior) / (self._turns + _PRIOR_TURNS)
            self._odometry_rel = min(math.sqrt(ratio), 1.0)
        self._imu_last, self._turn, self._turn2, self._since = z, 0.0, 0.0, 0.0

    @staticmethod
    def _finite(value: object, name: str) -> float:
        if name == "dt":
            return checks.positive(value, name, unit="s")
        return checks.real(value, name)

    def _propagate(self, v: float, w: float, dt: float, sv: float, sw: float) -> None:
        turn = w * dt
        self._turn, self._turn2, self._since = (
            self._turn + turn,
            self._turn2 + turn * turn,
            self._since + dt,
        )
        x, y, yaw = self._x
        k = self._k
        half = 0.5 * turn
        mid = yaw + k * half
        c, s = math.cos(mid), math.sin(mid)
        vdt = v * dt
        kvdt = k * vdt
        self._x = [x + kvdt * c, y + kvdt * s, _wrap(yaw + k * turn)]
        # F = I + [[0, 0, a, fa], [0, 0, b, fb], [0, 0, 0, turn], [0, 0, 0, 0]] (see predict).
        a, b = -kvdt * s, kvdt * c
        fa, fb = vdt * c + a * half, vdt * s + b * half
        p00, p01, p02, p03, p11, p12, p13, p22, p23, p33 = self._P
        # M = F P, the rows of the state that depend on others; then F P F^T = M F^T.
        m00 = p00 + a * p02 + fa * p03
        m01 = p01 + a * p12 + fa * p13
        m02 = p02 + a * p22 + fa * p23
        m03 = p03 + a * p23 + fa * p33
        m11 = p11 + b * p12 + fb * p13
        m12 = p12 + b * p22 + fb * p23
        m13 = p13 + b * p23 + fb * p33
        m22 = p22 + turn * p23
        m23 = p23 + turn * p33
        # G = [[g00, g01], [g10, g11], [0, g21], [0, 0]] in (v, w).
        kdt = k * dt
        g00, g10, g01, g11, g21 = kdt * c, kdt * s, 0.5 * kdt * a, 0.5 * kdt * b, kdt
        qv, qw = sv * sv, sw * sw
        slip = (self._slip_q[1] if self._slipping else self._slip_q[0]) * dt
        self._P = [
            m00 + a * m02 + fa * m03 + g00 * g00 * qv + g01 * g01 * qw + slip,
            m01 + b * m02 + fb * m03 + g00 * g10 * qv + g01 * g11 * qw,
            m02 + turn * m03 + g01 * g21 * qw,
            m03,
            m11 + b * m12 + fb * m13 + g10 * g10 * qv + g11 * g11 * qw + slip,
            m12 + turn * m13 + g11 * g21 * qw,
            m13,
            m22 + turn * m23 + g21 * g21 * qw + dt * self._yaw_slip_q,
            m23,
            p33,
        ]

    # -- updates ----------------------------------------------------------------------------

    def update_gps(self, xy: Sequence[float] | None) -> bool:
        """Correct the belief with a GPS position; returns whether the reading was used.

        ``None``, NaN or inf is a dropout (no update). A reading outside the gate is ignored,
        unless it is the one after ``max_rejections`` consecutive rejections.
        """
        if xy is None:
            return self._record("gps", "dropped")
        z = reading_or_none(xy, 2, "gps")
        if z is None:
            return self._record("gps", "dropped")
        self.open_scale()
        return self._record("gps", self._update_xy(float(z[0]), float(z[1])))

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
        if yaw is None:
            return self._record("imu", "dropped")
        z = reading_or_none(yaw, 1, "imu_yaw")
        if z is None:
            return self._record("imu", "dropped")
        self._check_odometry(float(z[0]))
        return self._record("imu", self._update_yaw(float(wrap_to_pi(float(z[0]) - self._x[2]))))

    def _update_xy(self, zx: float, zy: float) -> Status:
        # H = [I2 0 0]: S = P_xy + R, K = P[:, :2] S^-1, P -= K S K^T (= P H^T S^-1 H P).
        p00, p01, p02, p03, p11, p12, p13, p22, p23, p33 = self._P
        ex, ey = zx - self._x[0], zy - self._x[1]
        r = self._gps_var
        s00, s01, s11 = p00 + r, p01, p11 + r
        det = s00 * s11 - s01 * s01
        d2 = (ex * ex * s11 - 2 * ex * ey * s01 + ey * ey * s00) / det
        self.last_nis["gps"] = d2
        if self.config.contact_slip_std > 0:
            self._watch_slip(d2)
        status: Status = "accepted"
        if d2 > self._gates["gps"]:
            if self._rejections["gps"] < self.config.max_rejections:
                self._rejections["gps"] += 1
                return "gated"
            # The filter disagreed with this sensor too long to blame the sensor: widen the
            # measured block by the disagreement itself (its distance drops to d2/(1+d2) < 1).
            p00, p01, p11 = p00 + ex * ex, p01 + ex * ey, p11 + ey * ey
            s00, s01, s11 = p00 + r, p01, p11 + r
            det = s00 * s11 - s01 * s01
            status = "forced"
        self._rejections["gps"] = 0
        i00, i01, i11 = s11 / det, -s01 / det, s00 / det  # S^-1
        # B = P H^T is the first two columns of P, row i (P_i0, P_i1); K = B S^-1, row i
        # (ka_i, kb_i); P -= K B^T, written out for the ten entries of the triangle.
        ka0, kb0 = p00 * i00 + p01 * i01, p00 * i01 + p01 * i11
        ka1, kb1 = p01 * i00 + p11 * i01, p01 * i01 + p11 * i11
        ka2, kb2 = p02 * i00 + p12 * i01, p02 * i01 + p12 * i11
        ka3, kb3 = p03 * i00 + p13 * i01, p03 * i01 + p13 * i11
        x, y, yaw = self._x
        self._x = [
            x + ka0 * ex + kb0 * ey,
            y + ka1 * ex + kb1 * ey,
            _wrap(yaw + ka2 * ex + kb2 * ey),
        ]
        self._k += ka3 * ex + kb3 * ey
        self._P = [
            p00 - ka0 * p00 - kb0 * p01, p01 - ka0 * p01 - kb0 * p11,
            p02 - ka0 * p02 - kb0 * p12, p03 - ka0 * p03 - kb0 * p13,
            p11 - ka1 * p01 - kb1 * p11, p12 - ka1 * p02 - kb1 * p12,
            p13 - ka1 * p03 - kb1 * p13, p22 - ka2 * p02 - kb2 * p12,
            p23 - ka2 * p03 - kb2 * p13, p33 - ka3 * p03 - kb3 * p13,
        ]  # fmt: skip
        self._floor()
        return status

    def _update_yaw(self, e: float) -> Status:
        # H = [0 0 1 0]: S = P22 + R, K = P[:, 2] / S, P -= K S K^T.
        p00, p01, p02, p03, p11, p12, p13, p22, p23, p33 = self._P
        s = p22 + self._imu_var
        d2 = e * e / s
        self.last_nis["imu"] = d2
        status: Status = "accepted"
        if d2 > self._gates["imu"]:
            if self._rejections["imu"] < self.config.max_rejections:
                self._rejections["imu"] += 1
                return "gated"
            p22 += e * e
            s = p22 + self._imu_var
            status = "forced"
        self._rejections["imu"] = 0
        # The scale is a consider state here (Schmidt): the gain's k row is 0, so k and its
        # variance stay, while its correlations with the pose follow the update (see the class
        # notes for why the IMU does not measure k).
        k0, k1, k2 = p02 / s, p12 / s, p22 / s
        x, y, yaw = self._x
        self._x = [x + k0 * e, y + k1 * e, _wrap(yaw + k2 * e)]
        self._P = [
            p00 - k0 * p02, p01 - k0 * p12, p02 - k0 * p22, p03 - k0 * p23,
            p11 - k1 * p12, p12 - k1 * p22, p13 - k1 * p23,
            p22 - k2 * p22, p23 - k2 * p23, p33,
        ]  # fmt: skip
        self._floor()
        return status

    def _floor(self) -> None:
        # Round-off of P - K S K^T can leave a variance a hair below zero when a precise
        # sensor has just pinned it; a covariance is never negative.
        # A GPS whose bias was measured and subtracted keeps the measurement's own error, the
        # same in every reading: no number of readings averages it away (gps_floor_std).
        # The scale stays within _SCALE_RANGE: a body moving twice or half what its wheels say
        # is no longer a wheel-radius error, and a runaway k would wreck every prediction.
        p, xy = self._P, max(self.config.gps_floor_std**2, 1e-12)
        p[0], p[4], p[7] = max(p[0], xy), max(p[4], xy), max(p[7], 1e-12)
        p[9] = max(p[9], 0.0)
        self._k = min(max(self._k, _SCALE_RANGE[0]), _SCALE_RANGE[1])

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
        *,
        command: Sequence[float] = (0.0, 0.0),
    ) -> np.ndarray:
        """One tick: predict with ``odometry = (v, w)`` over ``dt``, then GPS and IMU updates.

        Any reading may be ``None``, NaN or inf (a dropout). Without odometry the prediction
        uses ``command``, the last command sent to the wheels (:func:`odometry_or_command`).

        Returns
        -------
        numpy.ndarray
            The pose ``[x, y, yaw]`` after the tick.

        Examples
        --------
        >>> est = PoseEstimator((0.0, 0.0, 0.0))
        >>> _ = est.step(None, None, (1.0, 0.0), 0.1)
        >>> np.round(est.step(None, None, None, 0.1, command=(1.0, 0.0)), 2)  # odometry lost
        array([0.2, 0. , 0. ])
        >>> est.counts["odometry"].dropped
        1
        """
        dt = self._finite(dt, "dt")
        v, w, measured = odometry_or_command(reading_or_none(odometry, 2, "odometry"), command)
        self._record("odometry", "accepted" if measured else "dropped")
        self.predict(v, w, dt)
        self.update_gps(gps)
        self.update_imu(imu_yaw)
        return self.pose


def odometry_or_command(
    odometry: Sequence[float] | None, command: Sequence[float]
) -> tuple[float, float, bool]:
    """The wheel motion ``(v, w)`` to predict with, and whether the wheels measured it.

    The one policy for a missing odometry reading (``odometry`` None: a dropout, or no
    encoders): the last command sent to the wheels stands in for it, with the noise model of a
    reading. Measured with the "odometry-gone" fault on 8 random 8 x 8 worlds (realistic noise,
    seeds 20-27), this drives every mission to success, where holding the last valid reading
    (zero, without encoders) failed all 8.

    Examples
    --------
    >>> odometry_or_command((0.5, 0.1), (0.4, 0.0)), odometry_or_command(None, (0.4, 0.0))
    ((0.5, 0.1, True), (0.4, 0.0, False))
    """
    if odometry is None:
        return float(command[0]), float(command[1]), False
    return float(odometry[0]), float(odometry[1]), True


def position_std(p00: float, p01: float, p11: float) -> float:
    """Std (m) in the most uncertain horizontal direction: the xy covariance's top eigenvalue.

    Examples
    --------
    >>> position_std(0.04, 0.0, 0.01)
    0.2
    """
    half = 0.5 * (p00 + p11)
    top = half + math.sqrt(max(0.25 * (p00 - p11) ** 2 + p01 * p01, 0.0))
    return math.sqrt(max(top, 0.0))

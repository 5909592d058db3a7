"""Pose estimation: an extended Kalman filter over odometry, GPS and IMU yaw.

Behind the :class:`mwnav.Estimator` contract (``step(observation, dt) -> (pose, cov)``) sit
:class:`FilterEstimator` (this filter) and :class:`PassThrough` (the readings as they come), in
:mod:`mwnav.estimation.estimators`.

The filter keeps a belief about the robot's pose as a Gaussian: a mean ``[x, y, yaw]`` and a 3x3
covariance ``P`` saying how unsure each part is and how the parts are correlated. A fourth part
of its state, the odometry scale ``k`` (the body moves ``k`` times what the wheels report),
stays out of the pose and its ``cov``, but not out of the filter (see *Scale* below).

*Prediction.* Every tick the odometry (the wheel motion ``v``, ``w`` over the last ``dt``) moves
the mean by the unicycle model, evaluated at the tick's middle yaw. ``P`` grows: it is carried
through the model's Jacobian ``F`` (a yaw error turns into a sideways position error), plus the
odometry's own noise (a few percent of ``v`` and ``w`` and a floor) and a random walk for what
the wheels cannot see: slip, bumps, a push from a wall.

*Update.* A GPS reading measures ``x, y``; an IMU reading measures ``yaw``. The innovation (the
reading minus what the mean predicts, the yaw difference wrapped to (-pi, pi]) is weighed by the
Kalman gain: a precise sensor and an unsure belief move the mean a lot, and ``P`` shrinks
(``P -= K S K^T``, its variances floored at zero against round-off).

*Gating.* An innovation far outside its expected spread ``S`` (squared Mahalanobis distance above
a chi-square quantile) is a glitch, not information, and is ignored. But a filter that has drifted
sees every correct reading as a glitch, so after ``max_rejections`` consecutive rejections the
next reading is accepted and ``P`` inflated by the innovation's outer product: the filter admits
it was wrong by about that much and snaps to the sensor.

*Slip.* Wheels turning against a wall report motion the robot does not make. When two GPS
readings in a row fall outside their 95 % ellipse, the filter stops trusting the wheels as much
(a larger position random walk, ``contact_slip_std``) until a reading fits well again. And the
wheels are checked against the IMU: over each second the odometry's turn and the IMU's differ by
the readings' noise plus the odometry's error; the disagreement beyond what the filter expects,
per radian turned, estimates the odometry's real relative error (covariance matching), used for
``v`` and ``w`` while it exceeds the configured one. Slipping wheels so widen the filter's
uncertainty instead of making it over-confident.

*Scale.* A wheel radius a few percent off is not white noise: every tick errs the same way, and
the dead-reckoned pose runs ahead (or behind) by that fraction of the distance driven. The
filter carries the scale ``k`` in its state (prior std ``EstimatorConfig.scale_std``, from the
first GPS reading on), so its along-track uncertainty grows with the distance and the GPS
measures ``k``; the odometry check against the IMU then sees only what ``k`` does not explain.

*Dropouts* (``None``, NaN or inf) of the GPS or the IMU are skipped updates: no information, so
the prediction stands and ``P`` keeps growing until a reading arrives. This is how ROS's
robot_localization handles them. Without odometry the prediction uses the last command sent to
the wheels (:func:`odometry_or_command`, the one policy for a missing reading).

Examples
--------
>>> from mwnav.estimation import PoseEstimator
>>> est = PoseEstimator((0.0, 0.0, 0.0))
>>> for _ in range(10):  # one second straight ahead at 0.5 m/s, perfect sensors
...     pose = est.step(None, 0.0, (0.5, 0.0), 0.1)
>>> np.round(pose, 3)
array([0.5, 0. , 0. ])
>>> round(float(est.step((0.55, 0.0), None, (0.0, 0.0), 0.1)[0]), 3)  # GPS pulls x forward
0.54
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from mwnav.lazy import lazy_exports

# Where each name lives: imported on first use (module ``__getattr__``), so that a light
# module of the package (read by ``mwnav --help`` or a usage check) does not load the rest.
_WHERE = {
    "EstimatorConfig": "config",
    "SensorCounts": "config",
    "Status": "config",
    "PoseEstimator": "ekf",
    "odometry_or_command": "ekf",
    "position_std": "ekf",
    "FilterEstimator": "estimators",
    "PassThrough": "estimators",
}

if TYPE_CHECKING:  # for type checkers and editors: the same names, imported eagerly
    from mwnav.estimation.config import EstimatorConfig, SensorCounts, Status
    from mwnav.estimation.ekf import PoseEstimator, odometry_or_command, position_std
    from mwnav.estimation.estimators import FilterEstimator, PassThrough

__all__ = [
    "EstimatorConfig",
    "FilterEstimator",
    "PassThrough",
    "PoseEstimator",
    "SensorCounts",
    "Status",
    "odometry_or_command",
    "position_std",
]

__getattr__, __dir__ = lazy_exports(__name__, _WHERE, __all__)

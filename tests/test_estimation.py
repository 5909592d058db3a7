"""The pose estimator against a known truth: synthetic drives, seeded noise, no simulator.

Run as a script to print the accuracy table for the three sensor-noise levels::

    .venv/bin/python tests/test_estimation.py
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
from scipy.stats import chi2

from mwnav.estimation import EstimatorConfig, PoseEstimator
from mwnav.reference.yaw import wrap_to_pi

DT = 0.1
# Sensor noise levels (gps_std m, gps_dropout, imu_std rad, imu_dropout), as in the noise presets.
NOISE = {
    "none": (0.0, 0.0, 0.0, 0.0),
    "realistic": (0.05, 0.05, 0.01, 0.05),
    "harsh": (0.10, 0.10, 0.02, 0.10),
}
INSIDE_3_SIGMA = chi2.ppf(0.9973, 3)  # squared Mahalanobis radius of the 3-D "3-sigma" ellipsoid


@dataclass
class Drive:
    """A true trajectory and what the sensors reported along it."""

    truth: np.ndarray  # (n + 1, 3): pose before tick 0, then after each tick
    gps: list
    imu: list
    odometry: list


def commands(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Speeds and turn rates of a drive with gentle curves and sharp turns (several full loops)."""
    t = np.arange(n) * DT
    v = 0.35 + 0.1 * np.sin(0.1 * t)
    w = 0.4 * np.sin(0.13 * t)
    w[(np.arange(n) % 80) < 20] += 1.2  # a sharp 1.2 rad/s turn every 8 s
    return v, w


def arc(pose: np.ndarray, v: float, w: float, dt: float) -> np.ndarray:
    """The exact unicycle motion (a circular arc), not the filter's midpoint rule."""
    x, y, yaw = pose
    if abs(w) < 1e-9:
        return np.array([x + v * dt * math.cos(yaw), y + v * dt * math.sin(yaw), yaw])
    yaw1 = yaw + w * dt
    r = v / w
    return np.array(
        [x + r * (math.sin(yaw1) - math.sin(yaw)), y - r * (math.cos(yaw1) - math.cos(yaw)), yaw1]
    )


def drive(
    n: int,
    *,
    seed: int,
    noise: str,
    config: EstimatorConfig,
    pose0=(1.0, 2.0, 0.3),
    blocked: range = range(0),
) -> Drive:
    """Drive ``n`` ticks; odometry and slip noise drawn from ``config``'s own model when noisy.

    On the ticks in ``blocked`` the robot is stuck against a wall: the wheels (and so the
    odometry) turn as commanded, the robot does not move.
    """
    rng = np.random.default_rng(seed)
    gps_std, gps_drop, imu_std, imu_drop = NOISE[noise]
    noisy = noise != "none"
    v_cmd, w_cmd = commands(n)
    truth = [np.asarray(pose0, dtype=float)]
    gps, imu, odometry = [], [], []
    for k, (v, w) in enumerate(zip(v_cmd, w_cmd, strict=True)):
        pose = truth[-1].copy() if k in blocked else arc(truth[-1], v, w, DT)
        if noisy:
            # The wheels measure (v, w) with the filter's assumed noise; slip moves the robot
            # by the filter's assumed random walk. A consistent filter then has NEES ~ 3.
            sv = math.hypot(config.v_std_min, config.v_std_rel * v)
            sw = math.hypot(config.w_std_min, config.w_std_rel * w)
            odometry.append((v + rng.normal(0, sv), w + rng.normal(0, sw)))
            pose = pose + rng.normal(0, 1, 3) * math.sqrt(DT) * np.array(
                [config.slip_std, config.slip_std, config.yaw_slip_std]
            )
        else:
            odometry.append((v, w))
        truth.append(pose)
        gps.append(None if rng.random() < gps_drop else tuple(pose[:2] + rng.normal(0, gps_std, 2)))
        imu.append(
            None if rng.random() < imu_drop else float(wrap_to_pi(pose[2] + rng.normal(0, imu_std)))
        )
    return Drive(np.array(truth), gps, imu, odometry)


def run(d: Drive, est: PoseEstimator) -> tuple[np.ndarray, np.ndarray]:
    """Errors (n, 3), yaw wrapped, and NEES (n,) of ``est`` along the drive."""
    errors, nees = [], []
    for k in range(len(d.odometry)):
        e = est.step(d.gps[k], d.imu[k], d.odometry[k], DT) - d.truth[k + 1]
        e[2] = wrap_to_pi(e[2])
        errors.append(e)
        nees.append(float(e @ np.linalg.solve(est.cov, e)))
    return np.array(errors), np.array(nees)


def noisy_start(d: Drive, config: EstimatorConfig, rng: np.random.Generator) -> np.ndarray:
    std = np.array([config.init_x_std, config.init_y_std, config.init_yaw_std])
    return d.truth[0] + rng.normal(0, 1, 3) * std


def accuracy(noise: str, *, seeds: int = 8, n: int = 400) -> dict[str, float]:
    """Position/yaw RMS, mean NEES and the share of ticks inside the 3-sigma ellipsoid."""
    gps_std, _, imu_std, _ = NOISE[noise]
    config = EstimatorConfig.from_noise(gps_std=gps_std, imu_std=imu_std)
    errors, nees, gated = [], [], 0
    for seed in range(seeds):
        d = drive(n, seed=seed, noise=noise, config=config)
        start = (
            d.truth[0]
            if noise == "none"
            else noisy_start(d, config, np.random.default_rng(99 + seed))
        )
        est = PoseEstimator(start, config)
        e, q = run(d, est)
        errors.append(e[20:])  # after the initial uncertainty has been corrected
        nees.append(q[20:])
        gated += est.counts["gps"].gated + est.counts["imu"].gated
    e, q = np.concatenate(errors), np.concatenate(nees)
    return {
        "position_rms": float(np.sqrt(np.mean(np.sum(e[:, :2] ** 2, axis=1)))),
        "yaw_rms": float(np.sqrt(np.mean(e[:, 2] ** 2))),
        "nees_mean": float(np.mean(q)),
        "inside_3_sigma": float(np.mean(q <= INSIDE_3_SIGMA)),
        "gated": gated,
    }


# -- accuracy against the truth ---------------------------------------------------------------


def test_noise_free_dead_reckoning_is_exact():
    # Truth integrated by the filter's own midpoint rule: prediction alone reproduces it.
    v_cmd, w_cmd = commands(300)
    est = PoseEstimator((1.0, 2.0, 3.0))
    pose = np.array([1.0, 2.0, 3.0])
    for v, w in zip(v_cmd, w_cmd, strict=True):
        mid = pose[2] + 0.5 * w * DT
        pose = pose + np.array([v * DT * math.cos(mid), v * DT * math.sin(mid), w * DT])
        est.step(None, None, (v, w), DT)
    assert np.allclose(est.pose[:2], pose[:2], atol=1e-12)
    assert abs(wrap_to_pi(est.pose[2] - pose[2])) < 1e-12
    assert est.counts["gps"].dropped == est.counts["imu"].dropped == 300


def test_noise_free_sensors_track_truth():
    result = accuracy("none", seeds=2)
    assert result["position_rms"] < 1e-4
    assert result["yaw_rms"] < 1e-5
    assert result["gated"] == 0


@pytest.mark.parametrize("noise", ["realistic", "harsh"])
def test_error_stays_within_covariance(noise):
    result = accuracy(noise)
    gps_std = NOISE[noise][0]
    assert 2.4 < result["nees_mean"] < 3.6, result  # chi-square with 3 dof has mean 3
    assert result["inside_3_sigma"] >= 0.95, result
    assert result["position_rms"] < 0.6 * gps_std, result  # fusing beats the raw GPS
    assert result["yaw_rms"] < NOISE[noise][2], result


# -- outliers, dropouts, outages --------------------------------------------------------------


def converged(seed: int = 0, n: int = 150) -> tuple[PoseEstimator, Drive]:
    config = EstimatorConfig()
    d = drive(n, seed=seed, noise="realistic", config=config)
    est = PoseEstimator(d.truth[0], config)
    run(d, est)
    return est, d


def test_gps_outlier_is_gated_and_changes_nothing():
    est, d = converged()
    twin, _ = converged()
    truth = d.truth[-1]
    assert est.step((truth[0] + 2.0, truth[1]), None, (0.0, 0.0), DT) is not None
    twin.step(None, None, (0.0, 0.0), DT)
    assert est.gps_status == "gated"
    np.testing.assert_array_equal(est.pose, twin.pose)
    np.testing.assert_array_equal(est.cov, twin.cov)
    assert np.hypot(*(est.pose[:2] - truth[:2])) < 0.05
    # One outlier does not count towards a forced acceptance: the next good reading resets it.
    est.step(tuple(truth[:2]), None, (0.0, 0.0), DT)
    assert est.gps_status == "accepted"


@pytest.mark.parametrize(
    "gps, imu",
    [
        (None, None),
        ((math.nan, 1.0), math.nan),
        ((1.0, math.inf), math.inf),
        ((-math.inf, math.nan), -math.inf),
        (np.array([math.nan, math.nan]), np.float64(math.nan)),
    ],
)
def test_missing_readings_are_dropouts(gps, imu):
    est, _ = converged(n=30)
    twin, _ = converged(n=30)
    before = est.counts
    assert est.update_gps(gps) is False and est.update_imu(imu) is False
    assert (est.gps_status, est.imu_status) == ("dropped", "dropped")
    assert est.counts["gps"].dropped == before["gps"].dropped + 1
    assert est.counts["imu"].dropped == before["imu"].dropped + 1
    np.testing.assert_array_equal(est.pose, twin.pose)
    np.testing.assert_array_equal(est.cov, twin.cov)
    est.step(gps, imu, (math.nan, 0.0), DT)  # and in step, odometry too
    assert est.counts["odometry"].dropped == 1


def test_malformed_readings_are_errors_not_dropouts():
    est = PoseEstimator((0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="gps must be 2 number"):
        est.update_gps((1.0, 2.0, 3.0))
    with pytest.raises(TypeError, match="imu_yaw must be 1 number"):
        est.update_imu("north")
    with pytest.raises(ValueError, match="dt must be a finite real number > 0 s"):
        est.step(None, None, (0.1, 0.0), 0.0)
    with pytest.raises(ValueError, match="v must be a finite real number"):
        est.predict(math.nan, 0.0, DT)
    with pytest.raises(ValueError, match="pose0 must be three finite numbers"):
        PoseEstimator((0.0, math.nan, 0.0))
    with pytest.raises(TypeError, match="config must be an EstimatorConfig"):
        PoseEstimator((0.0, 0.0, 0.0), {"gps_std": 0.1})


def test_gps_outage_grows_uncertainty_and_recovers():
    config = EstimatorConfig()
    d = drive(700, seed=3, noise="realistic", config=config)
    d.gps[200:500] = [None] * 300  # 30 s without GPS
    est = PoseEstimator(d.truth[0], config)
    stds, errors = [], []
    for k in range(700):
        est.step(d.gps[k], d.imu[k], d.odometry[k], DT)
        stds.append(est.position_std)
        errors.append(np.hypot(*(est.pose[:2] - d.truth[k + 1][:2])))
    assert stds[499] > 3 * stds[199]
    # The IMU pins the yaw, not the position: the std grows, but for the little an IMU reading
    # takes back through the yaw's correlation with the position (and the odometry scale).
    growth = np.diff(stds[200:500])
    assert np.all(growth > -0.01 * np.asarray(stds[200:499])) and np.mean(growth > 0) > 0.8
    assert max(errors[520:]) < 3 * 0.05  # back to GPS accuracy within 2 s
    assert est.counts["gps"].forced == 0  # the grown covariance made the return acceptable


@pytest.mark.parametrize(
    "max_rejections, contact_slip_std, back_by",
    [(10, 0.15, 480), (10, 0.0, 480), (10**6, 0.15, 650), (10**6, 0.0, None)],
)
def test_drifted_filter_is_not_stuck_rejecting(max_rejections, contact_slip_std, back_by):
    # During a GPS outage the wheels over-read the speed by 40 %, far beyond the odometry
    # model: the filter drifts ~2 m while believing itself within ~0.3 m, so it gates the
    # returning GPS at tick 450. The forced acceptance after max_rejections brings it back in
    # about a second; the slip watch alone (gated readings raise the process noise until they
    # fit) in about 15 s; without both it stays lost.
    config = EstimatorConfig(max_rejections=max_rejections, contact_slip_std=contact_slip_std)
    d = drive(700, seed=4, noise="realistic", config=config)
    for k in range(150, 450):
        d.gps[k] = None
        d.odometry[k] = (1.4 * d.odometry[k][0], d.odometry[k][1])
    est = PoseEstimator(d.truth[0], config)
    errors, slipping = [], []
    for k in range(700):
        est.step(d.gps[k], d.imu[k], d.odometry[k], DT)
        errors.append(np.hypot(*(est.pose[:2] - d.truth[k + 1][:2])))
        slipping.append(est.slipping)
    assert errors[449] > 1.0  # it did drift
    assert est.counts["gps"].gated >= min(max_rejections, 10)
    assert est.counts["gps"].forced == (1 if max_rejections == 10 else 0)
    assert any(slipping[450:]) == (contact_slip_std > 0)
    if back_by is None:
        assert min(errors[450:]) > 0.5
    else:
        assert max(errors[back_by:]) < 3 * 0.05
        assert not est.slipping


@pytest.mark.parametrize("noise", ["realistic", "harsh"])
def test_slip_watch_follows_a_robot_stuck_against_a_wall(noise):
    # 4 s stuck while the wheels keep reporting 0.3-0.45 m/s: the odometry claims ~1.5 m.
    worst = {}
    for contact_slip_std in (0.15, 0.0):
        gps_std, _, imu_std, _ = NOISE[noise]
        config = EstimatorConfig.from_noise(
            gps_std=gps_std, imu_std=imu_std, contact_slip_std=contact_slip_std
        )
        d = drive(500, seed=6, noise=noise, config=config, blocked=range(200, 240))
        est = PoseEstimator(d.truth[0], config)
        errors, slipping = [], []
        for k in range(500):
            est.step(d.gps[k], d.imu[k], d.odometry[k], DT)
            errors.append(np.hypot(*(est.pose[:2] - d.truth[k + 1][:2])))
            slipping.append(est.slipping)
        worst[contact_slip_std] = max(errors[200:300])
        assert any(slipping[200:240]) == (contact_slip_std > 0)
        assert np.mean(slipping[300:]) < 0.05  # false alarms while driving freely are rare
        assert max(errors[300:]) < 3 * gps_std  # either way it is back once the robot moves
    assert worst[0.15] < 0.6 * worst[0.0], worst
    assert worst[0.15] < 6 * NOISE[noise][0], worst


def test_yaw_wraps_around_pi():
    # Heading west (yaw ~ pi) and weaving, so the true yaw and the IMU cross the +-pi seam.
    config = EstimatorConfig()
    rng = np.random.default_rng(5)
    est = PoseEstimator((0.0, 0.0, math.pi), config)
    truth = np.array([0.0, 0.0, math.pi])
    crossings, worst = 0, 0.0
    for k in range(400):
        w = 0.3 * math.sin(0.05 * k)
        new = arc(truth, 0.3, w, DT)
        crossings += np.sign(wrap_to_pi(new[2])) != np.sign(wrap_to_pi(truth[2]))
        truth = new
        est.step(None, wrap_to_pi(truth[2] + rng.normal(0, 0.01)), (0.3, w), DT)
        assert -math.pi < est.pose[2] <= math.pi
        worst = max(worst, abs(wrap_to_pi(est.pose[2] - truth[2])))
    assert crossings >= 4
    assert worst < 0.04
    assert est.counts["imu"].gated == 0


if __name__ == "__main__":
    print(
        "| noise | GPS std (m) | position RMS (m) | RMS / GPS std per axis | yaw RMS (rad) |"
        " mean NEES | inside 3-sigma | gated |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for name in NOISE:
        r = accuracy(name)
        gps_std = NOISE[name][0]
        ratio = f"{r['position_rms'] / gps_std:.2f}" if gps_std else "-"
        print(
            f"| {name} | {gps_std:.2f} | {r['position_rms']:.4f} | {ratio} | {r['yaw_rms']:.4f} |"
            f" {r['nees_mean']:.2f} | {100 * r['inside_3_sigma']:.1f} % | {r['gated']} |"
        )

"""Sensor faults: realistic encoders, GPS bias and outages, the bumper, the fault presets, and a
navigator that knows where it is or says that it does not."""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np
import pytest

from mwnav import GridWorld
from mwnav.benchmarks.soak import false_reaches
from mwnav.cli.run import FAULT_NAMES
from mwnav.estimation import EstimatorConfig, PoseEstimator
from mwnav.estimation.estimators import FilterEstimator
from mwnav.events import EventKind
from mwnav.interfaces import LidarScan, Observation
from mwnav.mission import MissionConfig, default_max_time, simulate
from mwnav.navigation.contact import ContactConfig, ContactGuard
from mwnav.navigation.localization import LocalizationConfig, LocalizationMonitor
from mwnav.navigation.navigator import Navigator
from mwnav.sim import (
    FAULT_PRESETS,
    GpsConfig,
    OdometryConfig,
    SimConfig,
    Simulator,
    fault_preset,
    noise_preset,
)


def _open_world() -> GridWorld:
    return GridWorld(5, (0, 0), (4, 4), [], [(2, 0)])


# --- the simulator ----------------------------------------------------------------------------
def test_odometry_reads_the_body_motion_not_the_command():
    sim = Simulator(_open_world())
    sim.step(0.5, 0.0, 0.5)
    assert sim.observe().odometry == (0.5, 0.0)  # free: exactly what the wheels were told
    sim.step(0.5, 0.0, 2.0)  # into the box of cell (2, 0)
    for _ in range(5):
        sim.step(0.5, 0.0, 0.1)  # pushing against it
        obs = sim.observe()
        assert obs.bumper and abs(obs.odometry[0]) < 0.05, obs.odometry
    sim.step(-0.2, 0.0, 1.0)
    obs = sim.observe()
    assert not obs.bumper and obs.odometry[0] == pytest.approx(-0.2)


def test_bumper_reports_a_contact_that_began_and_ended_between_readings():
    sim = Simulator(_open_world())
    assert not sim.observe().bumper
    sim.step(0.5, 0.0, 3.0)
    sim.step(-0.3, 0.0, 1.0)  # touched, then backed away: not touching now
    assert not sim.touching and sim.collisions
    assert sim.observe().bumper  # but the bumper was pressed since the last reading
    assert not sim.observe().bumper


def test_odometry_scale_error_and_noise():
    config = SimConfig(odometry=OdometryConfig(scale_error=0.1))
    sim = Simulator(_open_world(), config=config)
    sim.step(0.4, 0.2, 0.5)
    v, w = sim.observe().odometry
    assert (v, w) == pytest.approx((0.44, 0.22))
    with pytest.raises(ValueError, match="scale_error"):
        OdometryConfig(scale_error=1.0)


def test_gps_bias_and_outages():
    config = SimConfig(gps=GpsConfig(bias=(0.3, -0.4), outages=((1.0, 2.0),)))
    sim = Simulator(_open_world(), config=config)
    assert sim.observe().gps == pytest.approx((0.8, 0.1))
    sim.step(0.0, 0.0, 1.0)
    assert sim.observe().gps is None  # t = 1.0: the outage begins
    sim.step(0.0, 0.0, 1.0)
    assert sim.observe().gps is not None  # t = 2.0: it is over
    for bad, field in [
        (dict(bias=(0.1,)), "bias"),
        (dict(bias=(math.nan, 0.0)), "bias"),
        (dict(outages=((2.0, 1.0),)), r"outages\[0\]"),
        (dict(outages=((-1.0, 1.0),)), r"outages\[0\]"),
        (dict(outages=((0.0, math.nan),)), r"outages\[0\]"),
    ]:
        with pytest.raises(ValueError, match=field):
            GpsConfig(**bad)


def test_fault_presets_break_only_their_sensor():
    base = noise_preset("realistic")
    assert FAULT_NAMES == FAULT_PRESETS  # the CLI offers the owner's names, loaded when used
    assert fault_preset("none", base=base) == base
    assert fault_preset("gps-gone", base=base).gps.dropout == 1.0
    assert fault_preset("gps-gone", base=base).imu == base.imu
    both = fault_preset("gps-imu-gone", base=base)
    assert (both.gps.dropout, both.imu.dropout, both.lidar) == (1.0, 1.0, base.lidar)
    assert fault_preset("lidar-blind", base=base).lidar.dropout == 1.0
    assert fault_preset("odometry-gone").odometry.enabled is False
    with pytest.raises(ValueError, match="unknown fault 'gps'.*'gps-gone'.*'lidar-blind'"):
        fault_preset("gps")
    with pytest.raises(TypeError):
        fault_preset("none", base="realistic")


# --- the filter: closed form, same maths, fast ------------------------------------------------
def _reference_ekf(x, p, steps, cfg):
    """The filter written out with numpy matrices (Joseph form), to check the closed form.

    The state is ``(x, y, yaw, k)``: the body moves ``k`` times the odometry reading.
    """
    x, p = np.array([*x, 1.0], float), np.array(p, float)
    scale_var, p[3, 3] = p[3, 3], 0.0  # the scale's prior applies from the first GPS reading
    for (v, w), gps, yaw in steps:
        dt, k = 0.1, x[3]
        m = x[2] + 0.5 * k * w * dt
        c, s = math.cos(m), math.sin(m)
        x = x + [k * v * dt * c, k * v * dt * s, k * w * dt, 0.0]
        a, b = -k * v * dt * s, k * v * dt * c  # d(x, y)/d(yaw)
        f = np.eye(4)
        f[0, 2], f[1, 2] = a, b
        f[0, 3], f[1, 3], f[2, 3] = v * dt * c + a * w * dt / 2, v * dt * s + b * w * dt / 2, w * dt
        g = np.array(
            [[k * dt * c, a * k * dt / 2], [k * dt * s, b * k * dt / 2], [0, k * dt], [0, 0]]
        )
        sv = math.hypot(cfg.v_std_min, cfg.v_std_rel * v)
        sw = math.hypot(cfg.w_std_min, cfg.w_std_rel * w)
        q = g @ np.diag([sv * sv, sw * sw]) @ g.T
        q += dt * np.diag([cfg.slip_std**2, cfg.slip_std**2, cfg.yaw_slip_std**2, 0.0])
        p = f @ p @ f.T + q
        p[3, 3], scale_var = max(p[3, 3], scale_var), 0.0
        for h, reading, r in (
            (np.eye(4)[:2], np.array(gps), cfg.gps_std**2 * np.eye(2)),
            (np.eye(4)[2:3], np.array([yaw]), np.array([[cfg.imu_std**2]])),
        ):
            gain = p @ h.T @ np.linalg.inv(h @ p @ h.T + r)
            if h[0, 2]:  # the IMU leaves the scale alone (a consider state: its gain row 0)
                gain[3] = 0.0
            x = x + gain @ (reading - h @ x)
            a = np.eye(4) - gain @ h
            p = a @ p @ a.T + gain @ r @ gain.T
    return x, p


@pytest.mark.parametrize("scale_std, scale_error", [(0.0, 0.0), (0.1, 0.0), (0.1, 0.1)])
def test_closed_form_filter_matches_the_matrix_form(scale_std, scale_error):
    rng = np.random.default_rng(3)
    # No gating, no odometry check against the IMU (the matrix form has neither).
    cfg = EstimatorConfig(
        contact_slip_std=0.0, gate_probability=1 - 1e-15, slip_memory=0.0, scale_std=scale_std
    )
    steps, truth = [], np.zeros(3)
    for _ in range(200):
        v, w = 0.5 + 0.1 * rng.normal(), 0.3 * rng.normal()
        m = truth[2] + 0.05 * w
        truth = truth + [0.1 * v * math.cos(m), 0.1 * v * math.sin(m), 0.1 * w]
        gps = (truth[0] + 0.05 * rng.normal(), truth[1] + 0.05 * rng.normal())
        odometry = ((1 + scale_error) * v, (1 + scale_error) * w)
        steps.append((odometry, gps, truth[2] + 0.01 * rng.normal()))
    est = PoseEstimator((0.0, 0.0, 0.0), cfg)
    for odo, gps, yaw in steps:
        est.predict(*odo, 0.1)
        assert est.update_gps(gps) and est.update_imu(yaw)
    x, p = _reference_ekf([0, 0, 0], np.diag([0.01, 0.01, 0.01, scale_std**2]), steps, cfg)
    np.testing.assert_allclose(est.pose, x[:3], atol=1e-12)
    np.testing.assert_allclose(est.cov, p[:3, :3], rtol=1e-9, atol=1e-15)
    assert est.scale == pytest.approx(x[3], abs=1e-12)
    assert est.scale_std == pytest.approx(math.sqrt(p[3, 3]), rel=1e-9, abs=1e-15)
    top = float(np.linalg.eigvalsh(p[:2, :2])[-1])
    assert est.position_std == pytest.approx(math.sqrt(top), rel=1e-12)
    if scale_error:  # 20 s of driving has measured the wheels' 10 % over-reading
        assert est.scale == pytest.approx(1 / 1.1, abs=0.01) and est.scale_std < 0.01


def test_filter_is_plain_float_fast():
    """Well under 0.1 ms a tick on a quiet machine (about 0.04 ms measured); timing on a shared
    machine is noisy, so the check is the ratio to the same maths with numpy matrices, measured
    in the same run, plus a loose absolute bound."""
    rng = np.random.default_rng(0)
    steps = [
        ((0.3, 0.1), (float(a), float(b)), float(c)) for a, b, c in rng.normal(0, 0.05, (300, 3))
    ]
    cfg = EstimatorConfig()
    fast = slow = math.inf
    for _ in range(3):
        est = PoseEstimator((0.0, 0.0, 0.0), cfg)
        tic = time.perf_counter()
        for odo, gps, yaw in steps:
            est.step(gps, yaw, odo, 0.1)
        fast = min(fast, (time.perf_counter() - tic) / len(steps))
        tic = time.perf_counter()
        _reference_ekf([0, 0, 0], np.diag([0.01, 0.01, 0.01, cfg.scale_std**2]), steps, cfg)
        slow = min(slow, (time.perf_counter() - tic) / len(steps))
    assert fast * 3 < slow, f"closed form {fast * 1e3:.3f} ms, matrices {slow * 1e3:.3f} ms"
    assert fast < 1e-3, f"{fast * 1e3:.3f} ms per tick"


def test_uncertainty_grows_without_fixes():
    est = PoseEstimator((0.0, 0.0, 0.0))
    stds = []
    for _ in range(100):
        est.step(None, 0.0, (0.5, 0.0), 0.1)
        stds.append(est.position_std)
    assert all(b > a for a, b in zip(stds, stds[1:], strict=False))
    assert stds[-1] > 0.1  # 10 s: sqrt(0.1^2 + 10 * 0.02^2 + odometry noise)


# --- the integrity monitor --------------------------------------------------------------------
def test_monitor_states_events_and_the_reach_rule():
    cfg = LocalizationConfig()
    monitor = LocalizationMonitor(cfg, start=(0.5, 0.5))
    assert monitor.assess(0.0, cfg.degraded_std) == "ok"
    assert monitor.assess(1.0, cfg.degraded_std + 1e-3) == "degraded"
    assert monitor.assess(2.0, cfg.lost_std + 1e-3) == "lost"
    assert monitor.lost_for(5.0) == pytest.approx(3.0)
    assert monitor.assess(6.0, 0.01) == "ok" and monitor.lost_for(7.0) == 0.0
    kinds = [k for k, _ in monitor.take_events()]
    assert kinds == [
        EventKind.LOCALIZATION_DEGRADED,
        EventKind.LOCALIZATION_LOST,
        EventKind.LOCALIZATION_RECOVERED,
    ]
    assert monitor.may_claim(cfg.reach_max_std) and not monitor.may_claim(cfg.reach_max_std + 1e-3)
    with pytest.raises(ValueError, match="degraded_std"):
        LocalizationConfig(degraded_std=0.2, lost_std=0.1)


def test_monitor_measures_a_gps_bias_at_the_known_start():
    monitor = LocalizationMonitor(LocalizationConfig(calibration_readings=5), start=(0.5, 0.5))
    rng = np.random.default_rng(1)
    for _ in range(5):
        z = (0.5 + 0.4 + 0.05 * rng.normal(), 0.5 - 0.3 + 0.05 * rng.normal())
        assert monitor.correct_gps(z, (0.5, 0.5))[0] is None  # withheld while checking
    assert monitor.gps_offset == pytest.approx((0.4, -0.3), abs=0.05)
    assert monitor.correct_gps((1.4, 0.2), (1.0, 0.5))[0] == pytest.approx((1.0, 0.5), abs=0.05)
    clean = LocalizationMonitor(LocalizationConfig(calibration_readings=5), start=(0.5, 0.5))
    for _ in range(5):
        clean.correct_gps((0.5 + 0.05 * rng.normal(), 0.5), (0.5, 0.5))
    assert clean.gps_offset == (0.0, 0.0) and not clean.take_events()
    # The subtracted offset is a mean of five readings: its own error, about 0.05 / sqrt(5),
    # is common to every corrected reading, and the filter's position std stays above it.
    assert 0.01 < monitor.bias_std < 0.05 and clean.bias_std == 0.0
    estimator = FilterEstimator(
        start=(1.0, 0.5), start_std=0.05, gps_check=monitor.correct_gps,
        gps_floor=lambda: monitor.bias_std, log=lambda *a: None,
    )  # fmt: skip
    scan = LidarScan(np.zeros(1), np.full(1, np.inf))
    for k in range(200):
        estimator.step(Observation(0.1 * k, (1.4, 0.2), 0.0, scan, (0.0, 0.0)), 0.1)
    est = estimator.filter
    assert est.config.gps_floor_std == monitor.bias_std
    assert est.position_std == pytest.approx(monitor.bias_std, rel=0.05)


def _calibrate(monitor, bias, *, scale_error=0.15, known_drift=True):
    # Ten readings over 2 m along x (0.2 m apart) from wheels reading `scale_error` too much:
    # the dead-reckoned prediction runs ahead by that fraction of the distance, and its variance
    # says so (as the filter's scale state makes it) unless `known_drift` is False.
    rng = np.random.default_rng(4)
    for i in range(10):
        d = 0.2 * (i + 1)
        gps = (0.5 + d + bias[0] + 0.05 * rng.normal(), 0.5 + bias[1] + 0.05 * rng.normal())
        cov = ((0.15 * d) ** 2 + 4e-4, 0.0, 4e-4) if known_drift else (4e-4, 0.0, 4e-4)
        monitor.correct_gps(gps, (0.5 + (1 + scale_error) * d, 0.5), cov)
    return monitor


def test_the_bias_check_is_not_fooled_by_dead_reckoning_drift():
    def fresh():
        return LocalizationMonitor(LocalizationConfig(), start=(0.5, 0.5))

    # The mean offset, about -0.16 m along x, is beyond the 0.15 m threshold, but it is what the
    # prediction's own covariance allows: no bias. Blind to that covariance, the check would
    # subtract a bias that is not there (a map built from the shifted pose walls targets in).
    assert _calibrate(fresh(), (0.0, 0.0)).gps_offset == (0.0, 0.0)
    assert _calibrate(fresh(), (0.0, 0.0), known_drift=False).gps_offset != (0.0, 0.0)
    # A real bias stands out of the same drift: measured (with the drift in it) and subtracted.
    biased = _calibrate(fresh(), (0.3, 0.35))
    assert biased.gps_offset == pytest.approx((0.3 - 0.16, 0.35), abs=0.05)
    assert [k for k, _ in biased.take_events()] == [EventKind.LOCALIZATION_DEGRADED]
    # Without drift the threshold alone decides, as before.
    assert _calibrate(fresh(), (0.0, 0.0), scale_error=0.0).gps_offset == (0.0, 0.0)
    with pytest.raises(ValueError, match="bias_probability"):
        LocalizationConfig(bias_probability=1.0)


def test_no_target_is_claimed_while_the_gps_is_checked_against_the_start():
    cfg = LocalizationConfig(calibration_readings=3)
    monitor = LocalizationMonitor(cfg, start=(0.5, 0.5))
    assert monitor.may_claim(0.01)  # no GPS read yet: the dead-reckoned pose decides alone
    for i in range(3):
        monitor.correct_gps((0.5 + 0.1 * i, 0.5), (0.5 + 0.1 * i, 0.5), (4e-4, 0.0, 4e-4))
        # Until the third reading, the readings are withheld or let in by the pose they test.
        assert monitor.may_claim(0.01) == (i == 2)
    assert not monitor.may_claim(cfg.reach_max_std + 1e-3)


def test_the_odometry_scale_waits_for_a_gps_and_is_measured_by_it():
    cfg = EstimatorConfig(gps_std=0.05)
    est = PoseEstimator((0.0, 0.0, 0.0), cfg)
    for _ in range(20):  # dead reckoning on the configured model: nothing to calibrate against
        est.step(None, 0.0, (0.55, 0.0), 0.1)
    assert est.scale == 1.0 and est.scale_std == 0.0
    assert est.position_std < 0.11
    est.update_gps((1.0, 0.0))  # the first fix opens the scale's prior
    assert est.scale_std == pytest.approx(cfg.scale_std)
    before = est.position_std
    for i in range(1, 21):  # 1 m more, the body moving 1 / 1.1 of what the wheels say
        est.step((1.0 + 0.05 * i, 0.0), 0.0, (0.55, 0.0), 0.1)
    assert est.scale == pytest.approx(1 / 1.1, abs=0.02) and est.scale_std < 0.05
    assert est.position_std < before
    pinned = PoseEstimator((0.0, 0.0, 0.0), replace(cfg, scale_std=0.0))
    pinned.update_gps((0.0, 0.0))
    for i in range(1, 21):
        pinned.step((0.05 * i, 0.0), 0.0, (0.55, 0.0), 0.1)
    assert pinned.scale == 1.0 and pinned.scale_std == 0.0


def test_a_common_gps_error_floors_the_position_variance():
    est = PoseEstimator((0.0, 0.0, 0.0), EstimatorConfig(gps_floor_std=0.03))
    for _ in range(500):
        est.step((0.0, 0.0), 0.0, (0.0, 0.0), 0.1)
    assert est.position_std == pytest.approx(0.03)
    free = PoseEstimator((0.0, 0.0, 0.0))
    for _ in range(500):
        free.step((0.0, 0.0), 0.0, (0.0, 0.0), 0.1)
    assert free.position_std < 0.02


def test_contact_guard_counts_per_target():
    guard = ContactGuard(ContactConfig(max_contacts=1))
    guard.press((1, 1))
    assert not guard.exhausted((1, 1))
    guard.press((1, 1))
    assert guard.exhausted((1, 1)) and not guard.exhausted((2, 2)) and guard.total == 2
    with pytest.raises(ValueError, match="backoff_speed"):
        ContactConfig(backoff_speed=0.1)


# --- the navigator ----------------------------------------------------------------------------
def test_a_pressed_bumper_stops_the_robot_at_once_and_is_logged():
    world = GridWorld(6, (0, 0), (5, 5), [(3, 0)], [])
    nav = Navigator(world.task())
    scan = LidarScan(np.linspace(-1.5, 1.5, 30), np.full(30, 3.0))
    for k in range(5):
        tick = nav.step(Observation(0.1 * k, (0.5, 0.5), 0.0, scan, (0.0, 0.0)), 0.1)
    tick = nav.step(Observation(0.5, (0.5, 0.5), 0.0, scan, (0.0, 0.0), bumper=True), 0.1)
    assert tick.command.v <= 0.0 and tick.command.w == 0.0
    assert [e.kind for e in tick.events] == [EventKind.CONTACT]
    limit = nav.config.contact.max_contacts
    for k in range(limit + 3):  # presses farther apart than the back-off: each is a new contact
        tick = nav.step(
            Observation(1.0 + 2 * k, (0.5, 0.5), 0.0, scan, (0.0, 0.0), bumper=True), 0.1
        )
    aborted = [e for e in nav.events if e.kind == EventKind.MISSION_ABORTED]
    assert nav.done and len(aborted) == 1 and "contacts" in aborted[0].detail


def _faulty(fault: str, seed: int, **kwargs):
    world = GridWorld.random(seed, size=6, n_waypoints=3, n_obstacles=(4, 6))
    config = MissionConfig(sim=fault_preset(fault, base=noise_preset("realistic")))
    return world, simulate(world, config=config, seed=seed, max_time=240.0, **kwargs)


@pytest.mark.parametrize("fault", ["gps-imu-gone", "lidar-blind"])
def test_a_lost_sensor_ends_the_mission_safely_and_says_why(fault):
    world, result = _faulty(fault, 11)
    assert result.metrics.collisions == 0
    assert false_reaches(result) == 0
    (aborted,) = result.events_of(EventKind.MISSION_ABORTED)
    assert aborted.t < 240.0 and ("LiDAR" in aborted.detail or "localisation" in aborted.detail)
    if fault != "lidar-blind":
        lost = result.events_of(EventKind.LOCALIZATION_LOST)[0]
        limit = MissionConfig().navigator.localization.reach_max_std
        claims = [
            t for t in result.ticks if any(e.kind == EventKind.WAYPOINT_REACHED for e in t.events)
        ]
        assert all(t.pose_std[0] <= limit for t in claims)  # claimed only while certain
        assert not [
            e for e in result.events if e.kind == EventKind.WAYPOINT_REACHED and e.t > lost.t
        ]


def test_without_any_gps_the_wheels_and_the_imu_carry_a_short_mission_honestly():
    world, result = _faulty("gps-gone", 11)
    assert result.metrics.success and false_reaches(result) == 0
    std, pose, truth = result.log.position_std, result.log.pose, result.trajectory
    assert np.all(np.diff(std) > -1e-9)  # no fix: the uncertainty only grows
    # The truth a tick's estimate is of: the trajectory's row before (rows follow the physics).
    error = np.hypot(pose[1:, 0] - truth.x[:-1], pose[1:, 1] - truth.y[:-1])
    assert np.all(error < 3 * std[1:])


def test_a_biased_gps_is_measured_and_the_mission_succeeds():
    world, result = _faulty("gps-bias", 12)
    assert result.metrics.success and false_reaches(result) == 0
    assert any("GPS biased" in e.detail for e in result.events_of(EventKind.LOCALIZATION_DEGRADED))


def _outage_mission(estimator: EstimatorConfig | None = None):
    world = GridWorld.random(13, size=6, n_waypoints=3, n_obstacles=(4, 6))
    sim = fault_preset("none", base=noise_preset("realistic"))
    sim = SimConfig(**{**sim.__dict__, "gps": GpsConfig(noise_std=0.05, outages=((5.0, 25.0),))})
    navigator = replace(MissionConfig().navigator, estimator=estimator)
    config = MissionConfig(sim=sim, navigator=navigator)
    return simulate(world, config=config, seed=13, max_time=240.0)


def test_a_gps_outage_is_driven_through_on_the_wheels_and_the_imu():
    result = _outage_mission()
    assert result.metrics.success and result.metrics.collisions == 0
    assert not result.events_of(EventKind.LOCALIZATION_LOST)
    t, std = result.log.t, result.log.position_std
    # Grows without fixes, from what it was when they stopped (the first seconds, while the
    # GPS measures the odometry scale, it is higher still).
    assert std[(t > 6.0) & (t < 25.0)].max() > 1.2 * std[t < 5.0][-1]


def test_a_gps_outage_stops_the_robot_until_fixes_return():
    # A filter that trusts its wheels less (5 % odometry noise, a 2 cm/sqrt(s) random walk)
    # is lost within the outage: the robot stands still until the fixes return.
    cautious = EstimatorConfig(gps_std=0.05, v_std_rel=0.05, w_std_rel=0.05, slip_std=0.02)
    result = _outage_mission(cautious)
    assert result.metrics.success and result.metrics.collisions == 0
    (lost,) = result.events_of(EventKind.LOCALIZATION_LOST)
    assert 5.0 < lost.t < 25.0
    stopped = (result.log.t > lost.t + 0.2) & (result.log.t < 24.9)
    assert np.all(result.log.v[stopped] == 0.0)
    assert any(e.t >= 25.0 for e in result.events_of(EventKind.LOCALIZATION_RECOVERED))


def test_false_reaches_are_judged_against_the_truth():
    world, result = _faulty("none", 14)
    assert result.order and false_reaches(result) == 0
    assert false_reaches(result, distance=0.0) == len(result.order)


# --- big worlds: the time limit scales, and running out of it is said ------------------------
def test_default_max_time_scales_with_the_task_and_a_timeout_is_an_event():
    small = GridWorld.random(0)
    big = GridWorld.random(0, size=40, n_waypoints=30, n_obstacles=400)
    assert default_max_time(small) == 600.0 < default_max_time(big)
    result = simulate(GridWorld.random(3, size=6, n_waypoints=3, n_obstacles=(4, 6)), max_time=3.0)
    (timeout,) = result.events_of(EventKind.MISSION_TIMEOUT)
    assert "out of time" in timeout.detail and "4 targets left" in timeout.detail


def test_no_target_is_claimed_while_the_estimate_is_not_certain_enough():
    from dataclasses import replace

    from mwnav.navigation.navigator import NavigatorConfig

    world = GridWorld(5, (0, 0), (4, 0), [(2, 0)], [])
    strict = LocalizationConfig(reach_max_std=0.005)  # the filter's std stays near 0.02 m here
    sim = noise_preset("realistic")
    config = MissionConfig(sim=sim, navigator=replace(NavigatorConfig(), localization=strict))
    assert not simulate(world, config=config, max_time=15.0).order
    assert simulate(world, config=MissionConfig(sim=sim), max_time=15.0).order[:1] == [(2, 0)]


# --- the benchmarks' command lines ------------------------------------------------------------
@pytest.mark.parametrize(
    "argv",
    [
        ["bench", "consistency", "--worlds", "0"],
        ["bench", "consistency", "--faults", "gps-lost"],
        ["bench", "narrow", "--cells", "-1"],
        ["bench", "narrow", "--seeds", "0"],
        ["bench", "soak", "--faults", "gps-lost"],
        ["run", "--fault", "gps-lost"],
    ],
)
def test_bad_fault_options_are_one_line_errors(argv, capsys):
    from mwnav.cli.main import main

    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and ("gps-lost" in err[0] or "must be" in err[0]), err


def test_consistency_and_narrow_print_their_tables(capsys):
    from mwnav.cli.main import main

    assert main(["bench", "consistency", "--worlds", "1", "--faults", "none", "gps-gone"]) == 0
    out = capsys.readouterr().out
    assert "| none |" in out and "| gps-gone |" in out and "NEES mean (3 dof)" in out
    assert main(["bench", "narrow", "--cells", "0.6", "1.0", "--seeds", "1"]) == 0
    out = capsys.readouterr().out
    assert "| 0.6 | refused |" in out and "| 1 | driven | 1/1 | 0 | 0 |" in out


def _turning_drive(odometry_scale: float, odometry_noise: float, seed: int = 5):
    """Ticks of a robot driving 0.5 m/s and turning 1 rad/s every other second: truth, readings."""
    rng = np.random.default_rng(seed)
    truth, rows = np.zeros(3), []
    for k in range(1200):
        v, w = 0.5, (1.0 if (k // 10) % 2 else 0.0)
        m = truth[2] + 0.05 * w
        truth = truth + [0.1 * v * math.cos(m), 0.1 * v * math.sin(m), 0.1 * w]
        noise = 1 + odometry_noise * rng.normal(size=2)
        odometry = (v * odometry_scale * noise[0], w * odometry_scale * noise[1])
        gps = (truth[0] + 0.1 * rng.normal(), truth[1] + 0.1 * rng.normal())
        rows.append((truth.copy(), odometry, gps, truth[2] + 0.02 * rng.normal()))
    return rows


def _nees_xy(cfg: EstimatorConfig, rows) -> tuple[float, PoseEstimator]:
    est, nees = PoseEstimator((0.0, 0.0, 0.0), cfg), []
    for truth, odometry, gps, yaw in rows:
        est.step(gps, yaw, odometry, 0.1)
        e = est.pose[:2] - truth[:2]
        nees.append(float(e @ np.linalg.solve(est.cov[:2, :2], e)))
    return float(np.mean(nees[200:])), est


def test_slipping_wheels_checked_against_the_imu_widen_the_odometry_noise():
    cfg = EstimatorConfig.from_noise(gps_std=0.1, imu_std=0.02)
    exact, est = _nees_xy(cfg, _turning_drive(1.0, 0.0))
    assert est.odometry_std_rel < 0.05  # next to nothing to widen: the IMU noise only
    assert est.scale == pytest.approx(1.0, abs=0.01)
    slipping = _turning_drive(1.1, 0.1)  # 10 % too much motion, 10 % noise per reading
    honest, est = _nees_xy(cfg, slipping)
    # The scale in the state takes the systematic 10 %; the check measures the random 10 %.
    assert est.scale == pytest.approx(1 / 1.1, abs=0.01)
    assert 0.07 < est.odometry_std_rel < 0.13
    blind, _ = _nees_xy(replace(cfg, slip_memory=0.0), slipping)  # the check off
    assert honest < 0.6 * blind and honest < 3.0, (honest, blind)
    # Without the scale the check alone widens the noise to cover both (covariance matching on
    # second-long segments); without either the filter is far over-confident.
    unscaled, est = _nees_xy(replace(cfg, scale_std=0.0), slipping)
    assert 0.15 < est.odometry_std_rel < 0.5 and est.scale == 1.0 and unscaled < 4.0
    neither, _ = _nees_xy(replace(cfg, scale_std=0.0, slip_memory=0.0), slipping)
    assert neither > 10.0 and blind < 0.3 * neither
    assert exact < 3.0

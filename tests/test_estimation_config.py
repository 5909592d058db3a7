"""The pose estimator's settings, and properties that hold for any sequence of readings."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mwnav.estimation import EstimatorConfig, PoseEstimator

# -- settings ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "field, value",
    [
        ("gps_std", 0.0),
        ("imu_std", -0.01),
        ("init_yaw_std", math.inf),
        ("v_std_rel", math.nan),
        ("w_std_min", -1),
        ("slip_std", "0.02"),
        ("yaw_slip_std", True),
        ("gate_probability", 1.0),
        ("max_rejections", -1),
    ],
)
def test_config_errors_name_the_field_and_value(field, value):
    with pytest.raises(ValueError, match=rf"EstimatorConfig\.{field} .*got {value!r}"):
        EstimatorConfig(**{field: value})


@pytest.mark.parametrize("value", [1.5, True, "3"])
def test_max_rejections_must_be_an_int(value):
    with pytest.raises(TypeError, match="max_rejections must be an int"):
        EstimatorConfig(max_rejections=value)


def test_from_noise():
    cfg = EstimatorConfig.from_noise(gps_std=0.1, imu_std=0.02, slip_std=0.05)
    assert (cfg.gps_std, cfg.imu_std, cfg.slip_std) == (0.1, 0.02, 0.05)
    assert EstimatorConfig.from_noise(gps_std=0, imu_std=0).gps_std > 0
    with pytest.raises(ValueError, match="gps_std"):
        EstimatorConfig.from_noise(gps_std=-0.1, imu_std=0.0)
    with pytest.raises(ValueError, match="odometry_std_rel"):
        EstimatorConfig.from_noise(gps_std=0.1, imu_std=0.0, odometry_std_rel=math.nan)
    odo = EstimatorConfig.from_noise(gps_std=0.1, imu_std=0.0, odometry_std_rel=0.0)
    assert (odo.v_std_rel, odo.w_std_rel, odo.v_std_min) == (0.0, 0.0, EstimatorConfig.v_std_min)
    assert EstimatorConfig(gate_probability=0.99).gps_gate == pytest.approx(9.21, abs=0.01)


# -- properties -------------------------------------------------------------------------------

finite = st.floats(-50, 50, allow_nan=False)
gps_readings = st.one_of(
    st.none(), st.tuples(finite, finite), st.tuples(st.sampled_from([math.nan, math.inf]), finite)
)
imu_readings = st.one_of(st.none(), st.floats(-10, 10), st.just(math.nan), st.just(-math.inf))
odometry_readings = st.one_of(
    st.none(), st.tuples(st.floats(-2, 2), st.floats(-3, 3)), st.just((math.nan, 0.0))
)
ticks = st.lists(
    st.tuples(gps_readings, imu_readings, odometry_readings, st.floats(0.01, 0.5)), max_size=40
)


@settings(max_examples=150, deadline=None)
@given(ticks)
def test_covariance_stays_symmetric_positive_definite(sequence):
    est = PoseEstimator((0.0, 0.0, 0.0))
    for gps, imu, odometry, dt in sequence:
        pose = est.step(gps, imu, odometry, dt)
        p = est.cov
        assert np.all(np.isfinite(pose)) and -math.pi < pose[2] <= math.pi
        np.testing.assert_array_equal(p, p.T)
        assert np.linalg.eigvalsh(p)[0] > 0
    counts = est.counts
    assert counts["odometry"].accepted + counts["odometry"].dropped == len(sequence)
    for sensor in ("gps", "imu"):
        c = counts[sensor]
        assert c.accepted + c.gated + c.dropped == len(sequence) and c.forced <= c.accepted


@settings(max_examples=150, deadline=None)
@given(ticks, gps_readings, imu_readings)
def test_a_reading_never_adds_uncertainty_unless_forced(sequence, gps, imu):
    est = PoseEstimator((0.0, 0.0, 0.0))
    for tick in sequence:
        est.step(*tick)
    for update, reading, status in (
        (est.update_gps, gps, lambda: est.gps_status),
        (est.update_imu, imu, lambda: est.imu_status),
    ):
        pose, p = est.pose, est.cov
        update(reading)
        if status() in ("gated", "dropped"):
            np.testing.assert_array_equal(est.pose, pose)
            np.testing.assert_array_equal(est.cov, p)
        elif status() == "accepted":
            # P_before - P_after is positive semi-definite: information only adds.
            assert np.linalg.eigvalsh(p - est.cov)[0] > -1e-9 * max(1.0, np.abs(p).max())

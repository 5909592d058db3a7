"""The robot model: parameters, eq. 11, the integrators' order, wheel speeds and saturation."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from mwnav.robot import DiffDrive, body_velocity, saturate, step, unicycle, wheel_speeds


def exact_arc(x0: np.ndarray, v: float, w: float, t: float) -> np.ndarray:
    """Closed-form motion under constant (v, w): a circle of radius v / w."""
    yaw = x0[2] + w * t
    return np.array(
        [
            x0[0] + v / w * (np.sin(yaw) - np.sin(x0[2])),
            x0[1] - v / w * (np.cos(yaw) - np.cos(x0[2])),
            yaw,
        ]
    )


def integration_error(method: str, dt: float, horizon: float = 2.0) -> float:
    x0, u = np.array([0.3, -0.2, 0.4]), np.array([0.8, 1.3])
    x = x0.copy()
    for _ in range(round(horizon / dt)):
        x = step(x, u, dt, method)
    return float(np.linalg.norm(x - exact_arc(x0, *u, horizon)))


def test_defaults_are_tiago_like():
    robot = DiffDrive()
    assert (robot.diameter, robot.wheel_radius, robot.wheel_separation) == (0.54, 0.0985, 0.4044)
    assert robot.max_speed == pytest.approx(0.0985 * 10.15)
    # Turning in place each wheel's rim moves at w * L / 2; the cap of 2 rad/s is the tighter.
    assert robot.max_turn_rate == pytest.approx(2.0)
    assert DiffDrive(max_angular_speed=100).max_turn_rate == pytest.approx(
        2 * robot.max_speed / 0.4044
    )


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("wheel_radius", 0.0, "wheel_radius must be a finite real number > 0"),
        ("max_wheel_speed", float("nan"), "max_wheel_speed must be a finite real number > 0"),
        ("diameter", -1.0, "diameter must be a finite real number > 0"),
        ("wheel_separation", 0.6, "wheel_separation (0.6) must not exceed the base diameter"),
    ],
)
def test_invalid_parameters_name_the_field(field, value, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        DiffDrive(**{field: value})


def test_one_model_for_numpy_and_casadi():
    x, u = ca.SX.sym("x", 3), ca.SX.sym("u", 2)
    for method in ("rk4", "euler"):
        f = ca.Function("f", [x, u], [step(x, u, 0.15, method)])
        x0, u0 = np.array([1.0, 2.0, 0.7]), np.array([0.6, -1.1])
        np.testing.assert_allclose(f(x0, u0).full().ravel(), step(x0, u0, 0.15, method), 1e-14)
    np.testing.assert_allclose(unicycle([0, 0, np.pi / 2], [2.0, 0.5]), [0, 2.0, 0.5], atol=1e-15)


def test_rk4_error_shrinks_like_dt4_and_euler_like_dt():
    dts = np.array([0.4, 0.2, 0.1, 0.05, 0.025])
    for method, (lo, hi) in (("rk4", (3.5, 4.5)), ("euler", (0.8, 1.2))):
        errors = [integration_error(method, dt) for dt in dts]
        slope = np.polyfit(np.log(dts), np.log(errors), 1)[0]
        assert lo <= slope <= hi, (method, slope, errors)
    # Going straight both are exact.
    assert np.allclose(step([0, 0, 0], [1.0, 0.0], 0.5), [0.5, 0, 0])


def test_unknown_integrator_is_rejected():
    with pytest.raises(ValueError, match="method must be one of"):
        step(np.zeros(3), np.zeros(2), 0.1, "rk45")


def test_wheel_speeds_use_half_the_wheel_separation_and_round_trip():
    robot = DiffDrive()
    left, right = wheel_speeds(0.0, 1.0, robot)  # turning in place at 1 rad/s
    assert right == pytest.approx(robot.wheel_separation / 2 / robot.wheel_radius)
    assert left == pytest.approx(-right)
    rng = np.random.default_rng(0)
    v, w = rng.uniform(-1, 1, 50), rng.uniform(-3, 3, 50)
    v2, w2 = body_velocity(*wheel_speeds(v, w, robot), robot)
    np.testing.assert_allclose(v2, v, atol=1e-12)
    np.testing.assert_allclose(w2, w, atol=1e-12)


def test_saturation_keeps_the_turn_radius_and_the_limits():
    robot = DiffDrive()
    rng = np.random.default_rng(1)
    v, w = rng.uniform(-3, 3, 200), rng.uniform(-6, 6, 200)
    vs, ws = saturate(v, w, robot)
    np.testing.assert_allclose(vs * w, ws * v, atol=1e-12)  # same ratio v / w
    assert np.all(np.sign(vs) == np.sign(v)) and np.all(np.sign(ws) == np.sign(w))
    left, right = wheel_speeds(vs, ws, robot)
    assert np.max(np.maximum(abs(left), abs(right))) <= robot.max_wheel_speed + 1e-9
    assert np.max(abs(ws)) <= robot.max_angular_speed + 1e-12
    # A command within the limits is left alone, a stop stays a stop.
    assert saturate(0.3, 0.5, robot) == pytest.approx((0.3, 0.5))
    assert saturate(0.0, 0.0, robot) == (0.0, 0.0)
    # Clipping each wheel alone would change the radius; scaling does not.
    v1, w1 = saturate(1.5, 1.0, robot)
    assert v1 / w1 == pytest.approx(1.5)
    assert max(abs(np.array(wheel_speeds(v1, w1, robot)))) == pytest.approx(10.15)


def test_saturate_on_plain_numbers_equals_the_array_form_to_the_last_bit():
    import numpy as np

    from mwnav.robot import DiffDrive, saturate

    rng = np.random.default_rng(0)
    robot = DiffDrive()
    v = np.r_[rng.normal(0, 2, 500), 0.0, 0.0, 1.0, -3.0]
    w = np.r_[rng.normal(0, 3, 500), 0.0, 2.0, 0.0, 0.0]
    sv, sw = saturate(v, w, robot)  # arrays: the element-wise form
    for k in range(len(v)):
        scalar = saturate(float(v[k]), float(w[k]), robot)
        assert scalar == (sv[k], sw[k]) and all(type(x) is float for x in scalar)
    assert saturate(3, 0, robot)[0] < 3  # ints too

"""The MPC: transcriptions agree, bounds hold, warm starts pay, weights are parameters, the fast
solvers match IPOPT, failures are safe and bad input is rejected.

Tolerances. IPOPT and fatrop stop at a KKT tolerance of 1e-8; on these well-conditioned problems
that puts the controls within ~1e-7 of the optimum, so two full-accuracy solves of the *same* NLP
(single vs multiple shooting is the same problem in other unknowns) must agree to 1e-6. The RTI
takes one Gauss-Newton step per tick, so it lags when the problem jumps between ticks (a corner
entering the window): it is compared after 5 ticks of a tracking sequence, against 5e-3 (1 % of
the 0.5 m/s reference speed; measured 1.4e-3 at the corner with N = 12, 1e-7 on the straights),
and its median error against 1e-5.
"""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from mwnav.mpc import MPC, MPCConfig
from mwnav.robot import step

N = 12
V_REF = 0.5
FULL_ACCURACY = 1e-6
RTI_TOLERANCE = 5e-3


def l_path(spacing: float = V_REF * 0.15) -> np.ndarray:
    """3 m east, then 3 m north, points spaced one prediction step apart at V_REF."""
    east = [(s, 0.0, 0.0) for s in np.arange(0.0, 3.0, spacing)]
    north = [(3.0, s, np.pi / 2) for s in np.arange(spacing, 3.0, spacing)]
    return np.array(east + north)


PATH = l_path()


def window(pose: np.ndarray, index: int) -> tuple[np.ndarray, int]:
    """The next N path points after the nearest one (monotone progress), padded with the last."""
    d = np.hypot(*(PATH[index : index + 20, :2] - pose[:2]).T)
    index += int(np.argmin(d))
    win = PATH[index + 1 : index + 1 + N]
    return np.vstack([win, np.repeat(PATH[-1:], N - len(win), axis=0)]), index


def u_ref() -> np.ndarray:
    return np.tile([V_REF, 0.0], (N, 1))


def straight() -> np.ndarray:
    return PATH[1 : N + 1]


def corner() -> np.ndarray:
    """A window with the L's corner in the middle, seen from just before it."""
    i = int(np.argmin(np.hypot(PATH[:, 0] - 2.6, PATH[:, 1])))
    return PATH[i + 1 : i + 1 + N]


@pytest.fixture(scope="module")
def tracking():
    """A robot following the L with IPOPT; every tick's problem and IPOPT's first control."""
    mpc = MPC(MPCConfig(horizon=N, solver_options={"ipopt.tol": 1e-10}))
    pose, index, problems, controls, iterations = np.array([0.0, 0.05, 0.0]), 0, [], [], []
    for _ in range(70):
        win, index = window(pose, index)
        sol = mpc.solve(pose, win, u_ref())
        assert sol.success, sol.status
        problems.append((pose.copy(), win))
        controls.append(sol.u[0])
        iterations.append(sol.iterations)
        pose = step(pose, sol.u[0], 0.15)
    assert np.hypot(*(pose[:2] - [3.0, 2.0])) < 1.0  # it went round the corner
    return problems, np.array(controls), iterations


def replay(config: MPCConfig, problems) -> tuple[np.ndarray, list]:
    """Feed the same sequence of problems to another configuration (warm-started as it goes)."""
    mpc = MPC(config)
    sols = [mpc.solve(x0, win, u_ref()) for x0, win in problems]
    return np.array([s.u[0] for s in sols]), sols


@pytest.mark.parametrize("reference", [straight, corner], ids=["straight", "L"])
def test_single_and_multiple_shooting_agree(reference):
    x_ref = reference()
    x0 = np.array([x_ref[0, 0] - 0.1, 0.05, 0.1])
    plans = {}
    for shooting in ("single", "multiple"):
        sol = MPC(MPCConfig(horizon=N, shooting=shooting)).solve(x0, x_ref, u_ref())
        assert sol.success, sol.status
        plans[shooting] = sol
    np.testing.assert_allclose(plans["single"].u[0], plans["multiple"].u[0], atol=FULL_ACCURACY)
    np.testing.assert_allclose(plans["single"].x, plans["multiple"].x, atol=1e-5)
    # The predicted states are the model's rollout of the planned controls.
    x = plans["multiple"].x
    for k in range(N):
        np.testing.assert_allclose(x[k + 1], step(x[k], plans["multiple"].u[k], 0.15), atol=1e-7)


@pytest.mark.parametrize("solver", ["ipopt", "fatrop", "rti"])
def test_plans_respect_their_bounds(tracking, solver):
    config = MPCConfig(horizon=N, solver=solver, v_bounds=(-0.1, 0.6), w_bounds=(-0.8, 0.8))
    mpc = MPC(config)
    _, sols = replay(config, tracking[0])
    half, rim = mpc.robot.wheel_separation / 2, mpc.robot.max_speed
    for sol in sols:
        v, w = sol.u.T
        assert np.all((v >= -0.1 - 1e-7) & (v <= 0.6 + 1e-7)), sol.u
        assert np.all(np.abs(w) <= 0.8 + 1e-7), sol.u
        assert np.all(np.abs(v) + half * np.abs(w) <= rim + 1e-7)
    assert max(abs(s.u[:, 1]).max() for s in sols) > 0.75  # the turn makes a bound active


def test_bounds_are_clipped_to_the_robot():
    mpc = MPC(MPCConfig(horizon=3, v_bounds=(-5.0, 5.0), w_bounds=(-9.0, 9.0)))
    assert mpc.v_bounds == pytest.approx((-mpc.robot.max_speed, mpc.robot.max_speed))
    assert mpc.w_bounds == pytest.approx((-2.0, 2.0))


def test_warm_start_cuts_iterations(tracking):
    problems = tracking[0]
    _, warm = replay(MPCConfig(horizon=N), problems)
    _, cold = replay(MPCConfig(horizon=N, warm_start=False), problems)
    warm_iterations, cold_iterations = [s.iterations for s in warm], [s.iterations for s in cold]
    # Measured: 5-6 IPOPT iterations warm against 7-10 cold (an interior point method restarts
    # its barrier, so the gain is modest; the RTI below turns it into one step per tick).
    assert sum(warm_iterations) < 0.85 * sum(cold_iterations), (warm_iterations, cold_iterations)
    assert all(w <= c for w, c in zip(warm_iterations, cold_iterations, strict=True))
    # Single shooting can only warm-start its controls, and still gains.
    _, single_warm = replay(MPCConfig(horizon=N, shooting="single"), problems)
    _, single_cold = replay(MPCConfig(horizon=N, shooting="single", warm_start=False), problems)
    assert sum(s.iterations for s in single_warm) < sum(s.iterations for s in single_cold)


def test_weights_change_the_plan_without_a_rebuild():
    mpc = MPC(MPCConfig(horizon=N))
    builds = MPC.builds
    x0, x_ref = np.array([2.4, 0.1, 0.0]), corner()
    default = mpc.solve(x0, x_ref, u_ref())
    yaw_heavy = mpc.solve(x0, x_ref, u_ref(), weights=(1.0, 1.0, 20.0, 1.0, 0.01))
    assert default.success and yaw_heavy.success
    assert np.abs(default.u - yaw_heavy.u).max() > 0.05
    assert MPC.builds == builds and mpc.n_builds == 1
    again = mpc.solve(x0, x_ref, u_ref(), weights=mpc.config.weights)
    np.testing.assert_allclose(again.u, default.u, atol=1e-6)


def fast_configs() -> list:
    configs = [pytest.param(MPCConfig(horizon=N, solver="fatrop"), FULL_ACCURACY, 0, id="fatrop")]
    jit = MPCConfig(horizon=N, solver="fatrop", solver_options={"jit": True})
    no_cc = shutil.which("gcc") is None and shutil.which("cc") is None
    marks = [pytest.mark.skipif(no_cc, reason="needs a C compiler"), pytest.mark.slow]
    configs.append(pytest.param(jit, FULL_ACCURACY, 0, id="fatrop-jit", marks=marks))
    sqp = MPCConfig(horizon=N, solver="rti", solver_options={"max_iter": 50})
    configs.append(pytest.param(sqp, FULL_ACCURACY, 0, id="rti-to-convergence"))
    rti = MPCConfig(horizon=N, solver="rti")
    configs.append(pytest.param(rti, RTI_TOLERANCE, 5, id="rti"))
    return configs


@pytest.mark.parametrize(("config", "tolerance", "settle"), fast_configs())
def test_fast_solvers_match_ipopt(tracking, config, tolerance, settle):
    problems, ipopt, _ = tracking
    controls, sols = replay(config, problems)
    assert all(s.success for s in sols), [s.status for s in sols if not s.success]
    error = np.abs(controls - ipopt).max(axis=1)
    assert error[settle:].max() < tolerance, error
    if config.solver == "rti" and settle:
        assert np.median(error) < 1e-5, error
        assert {s.iterations for s in sols[1:]} == {1}  # one SQP step per tick


@pytest.mark.parametrize(
    ("solver", "options", "status"),
    [
        ("ipopt", {"ipopt.max_iter": 1}, "Maximum_Iterations_Exceeded"),
        ("fatrop", {"fatrop": {"max_iter": 1}}, "(1)"),
        ("rti", {"hpipm": {"iter_max": 1}}, "qp_failed"),
    ],
)
def test_a_failing_solve_stops_the_robot(solver, options, status):
    mpc = MPC(MPCConfig(horizon=N, solver=solver, solver_options=options))
    x0 = np.array([0.0, 0.1, 0.0])
    sol = mpc.solve(x0, straight(), u_ref())
    assert not sol.success and status in sol.status
    np.testing.assert_array_equal(sol.u, np.zeros((N, 2)))
    np.testing.assert_array_equal(sol.x, np.tile(x0, (N + 1, 1)))


def test_a_failing_solve_shifts_the_previous_plan():
    mpc = MPC(MPCConfig(horizon=N, solver_options={"ipopt.max_iter": 12}))
    first = mpc.solve(np.zeros(3), straight(), u_ref())
    assert first.success
    behind = np.column_stack([-0.3 * np.arange(1, N + 1), np.full(N, 2.0), np.full(N, np.pi)])
    second = mpc.solve(np.zeros(3), behind, u_ref())  # needs far more than 12 iterations
    assert not second.success and second.status == "Maximum_Iterations_Exceeded"
    np.testing.assert_allclose(second.u[:-1], first.u[1:])
    np.testing.assert_array_equal(second.u[-1], [0.0, 0.0])
    third = mpc.solve(np.zeros(3), behind, u_ref())  # failing again: one more step towards a stop
    np.testing.assert_allclose(third.u[:-2], first.u[2:])
    np.testing.assert_array_equal(third.u[-2:], np.zeros((2, 2)))


@pytest.mark.parametrize(
    ("argument", "change"),
    [
        ("x0", lambda a: a["x0"].__setitem__(2, np.nan)),
        ("x_ref", lambda a: a["x_ref"].__setitem__((3, 0), np.inf)),
        ("u_ref", lambda a: a["u_ref"].__setitem__((0, 1), np.nan)),
        ("weights", lambda a: a.__setitem__("weights", [1, 1, np.nan, 1, 1])),
    ],
)
def test_nan_input_is_rejected_before_the_solver(argument, change):
    mpc = MPC(MPCConfig(horizon=N))
    args = {"x0": np.zeros(3), "x_ref": straight().copy(), "u_ref": u_ref(), "weights": None}
    change(args)
    with pytest.raises(ValueError, match=f"{argument} contains NaN or infinite"):
        mpc.solve(**args)


def test_wrong_shapes_and_negative_weights_are_rejected():
    mpc = MPC(MPCConfig(horizon=N))
    with pytest.raises(ValueError, match=r"x_ref must have shape \(12, 3\)"):
        mpc.solve(np.zeros(3), np.zeros((N - 1, 3)), u_ref())
    with pytest.raises(ValueError, match="x0 must have shape"):
        mpc.solve(np.zeros(2), straight(), u_ref())
    with pytest.raises(ValueError, match="weights must be non-negative"):
        mpc.solve(np.zeros(3), straight(), u_ref(), weights=(1, 1, 1, -1, 1))


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        ({"x0": "abc"}, r"x0 must be an array of numbers of shape \(3,\), got a str"),
        ({"x0": None}, r"x0 must have shape \(3,\), got \(\)"),
        ({"x_ref": [[0, 0, 0], [1, 2]]}, r"x_ref must be an array of numbers of shape \(12, 3\)"),
        ({"u_ref": np.zeros((N, 3))}, r"u_ref must have shape \(12, 2\), got \(12, 3\)"),
        ({"weights": (1, 1, 1)}, r"weights must have shape \(5,\), got \(3,\)"),
        ({"x_ref": np.full((N, 3), -np.inf)}, r"x_ref contains NaN or infinite values"),
    ],
)
def test_bad_arguments_name_the_argument_and_leave_the_plan(arguments, message):
    mpc = MPC(MPCConfig(horizon=N))
    good = {"x0": np.zeros(3), "x_ref": straight(), "u_ref": u_ref(), "weights": None}
    first = mpc.solve(**good)
    with pytest.raises(ValueError, match=message):
        mpc.solve(**{**good, **arguments})
    again = mpc.solve(**good)  # the refused call changed nothing: still a warm start
    assert again.success and again.iterations <= first.iterations


def test_point_tracking_repeats_one_reference():
    mpc = MPC(MPCConfig(horizon=N))
    goal = np.array([1.0, 0.0, 0.0])
    point = mpc.solve(np.zeros(3), goal, [0.0, 0.0])
    repeated = MPC(MPCConfig(horizon=N)).solve(np.zeros(3), np.tile(goal, (N, 1)), u_ref() * 0)
    np.testing.assert_allclose(point.u, repeated.u, atol=1e-8)
    assert point.command[0] > 0.3  # drives towards the point


def test_warm_start_follows_a_wrapped_yaw():
    """The pose's yaw jumps from +pi to -pi; the shifted plan is moved by 2 pi with it."""
    mpc = MPC(MPCConfig(horizon=N, solver="rti"))
    x_ref = np.column_stack([-0.075 * np.arange(1, N + 1), np.zeros(N), np.full(N, np.pi)])
    first = mpc.solve(np.array([0.0, 0.0, np.pi - 0.01]), x_ref, u_ref())
    x1 = first.x[1].copy()
    wrapped = np.array([x1[0], x1[1], x1[2] - 2 * np.pi])
    second = mpc.solve(wrapped, x_ref - [0.075, 0, 2 * np.pi], u_ref())
    reference = MPC(MPCConfig(horizon=N)).solve(wrapped, x_ref - [0.075, 0, 2 * np.pi], u_ref())
    assert second.success and second.iterations == 1
    np.testing.assert_allclose(second.u[0], reference.u[0], atol=RTI_TOLERANCE)


@pytest.mark.parametrize("solver", ["ipopt", "fatrop", "rti"])
def test_solvers_print_nothing(capfd, solver):
    MPC(MPCConfig(horizon=N, solver=solver)).solve(np.zeros(3), straight(), u_ref())
    out, err = capfd.readouterr()
    assert out == "" and err == ""


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("horizon", 0, "MPCConfig.horizon must be an int >= 1"),
        ("horizon", 2.5, "MPCConfig.horizon must be an int"),
        ("dt", -0.1, "MPCConfig.dt must be a finite real number > 0"),
        ("shooting", "triple", "MPCConfig.shooting must be one of"),
        ("integrator", "rk45", "MPCConfig.integrator must be one of"),
        ("Q", (1.0, -1.0, 1.0), "MPCConfig.Q must be 3 finite real numbers >= 0"),
        ("R", (1.0,), "MPCConfig.R must be 2 finite real numbers >= 0"),
        ("v_bounds", (0.5, 0.5), "MPCConfig.v_bounds must be"),
        ("w_bounds", (1.0, float("nan")), r"MPCConfig.w_bounds must be \(lo, hi\) finite"),
        ("solver", "snopt", "MPCConfig.solver must be one of"),
        ("solver_options", [1], "MPCConfig.solver_options must be a dict"),
        ("warm_start", 1, "MPCConfig.warm_start must be a bool"),
    ],
)
def test_invalid_config_names_the_field(field, value, message):
    with pytest.raises(ValueError, match=message):
        MPCConfig(**{field: value})


def test_fatrop_and_rti_need_multiple_shooting():
    with pytest.raises(ValueError, match="MPCConfig.solver='rti'.*shooting='multiple'"):
        MPCConfig(solver="rti", shooting="single")


def test_solver_options_are_merged_over_the_defaults():
    options = MPCConfig(solver_options={"ipopt.max_iter": 7, "ipopt": {"tol": 1e-6}}).options()
    assert options["ipopt"] == {"print_level": 0, "sb": "yes", "max_iter": 7, "tol": 1e-6}
    assert options["print_time"] is False
    with pytest.raises(ValueError, match="unknown option"):
        MPC(MPCConfig(horizon=3, solver="rti", solver_options={"max_iters": 2}))


def test_fatrop_without_wheel_limits_matches_ipopt_on_active_bounds():
    """A reference running away at 0.93 m/s keeps v at its 0.8 m/s bound for most stages.

    (With the wheel limits on as well, fatrop 1.1.8 can stall on such problems when a wheel
    limit and a speed bound are active at once; IPOPT and the RTI do not. Documented in
    MPCConfig.)
    """
    x_ref = np.column_stack([0.14 * np.arange(1, N + 1), np.zeros(N), np.zeros(N)])
    x0, u = np.array([0.0, 0.1, 0.2]), np.tile([0.7, 0.0], (N, 1))
    plans = [
        MPC(MPCConfig(horizon=N, solver=s, wheel_limits=False)).solve(x0, x_ref, u)
        for s in ("ipopt", "fatrop")
    ]
    assert all(p.success for p in plans)
    assert np.sum(plans[0].u[:, 0] > 0.8 - 1e-6) >= N // 2
    np.testing.assert_allclose(plans[1].u[0], plans[0].u[0], atol=FULL_ACCURACY)

"""Lesson 04's exercises: the integrators, the multiple-shooting gaps and the warm start.

- ``04.euler_step``: one explicit Euler step of the unicycle;
- ``04.rk4_step``: one classical RK4 step (eq. 14 with its erratum fixed);
- ``04.defects``: the continuity constraints of multiple shooting, ``X[k+1] - F(X[k], U[k])``;
- ``04.shift``: the warm start, the previous plan shifted by one stage.

The references are :func:`mwnav.robot.step` and the shift that :class:`mwnav.mpc.MPC` applies
before each solve (``tests/test_course_lessons_b.py`` checks the thin adapters below against it).
"""

from __future__ import annotations

import math

import numpy as np

from mwnav.course.exercise import Exercise
from mwnav.robot import step, unicycle

__all__ = ["DEFECTS", "EULER_STEP", "RK4_STEP", "SHIFT"]


def _vec(a: object) -> str:
    """A short, readable vector: ``(1.2, -0.35, 3)``."""
    try:
        values = np.asarray(a, dtype=float).ravel()
    except (TypeError, ValueError):
        return repr(a)
    return "(" + ", ".join(f"{v:.4g}" for v in values) + ")"


def _as_array(got: object, shape: tuple[int, ...], what: str) -> tuple[np.ndarray | None, str]:
    """``got`` as a float array of ``shape``, or None and a sentence saying what it is."""
    try:
        arr = np.asarray(got, dtype=float)
    except (TypeError, ValueError):
        arr = None
    if arr is not None and arr.shape == shape:
        return arr, ""  # a list or tuple of the right numbers will do
    if isinstance(got, tuple):
        return None, f"returned a tuple of {len(got)}; return one numpy array of shape {shape}"
    if arr is None:
        return None, f"returned {type(got).__name__}; return a numpy array of shape {shape}"
    return None, f"returned an array of shape {arr.shape}; {what} has shape {shape}"


def _random_cases(seed: int, n: int) -> list[tuple[np.ndarray, np.ndarray, float]]:
    rng = np.random.default_rng(seed)
    cases = []
    for _ in range(n):
        x = np.array([rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-math.pi, math.pi)])
        u = np.array([rng.uniform(-0.2, 1.0), rng.uniform(-2.0, 2.0)])
        cases.append((x, u, float(rng.choice([0.05, 0.15, 0.3, 0.6]))))
    return cases


# -- 04.euler_step -----------------------------------------------------------------------------


def _euler(x, u, h):
    return step(x, u, h, "euler")


EULER_STEP = Exercise(
    "04.euler_step",
    "one explicit Euler step",
    points=1,
    reference=_euler,
    forbidden=("mwnav.robot.step",),
)


@EULER_STEP.case
def euler_random(euler_step):
    """random states and controls"""
    for x, u, h in _random_cases(41, 5):
        got, why = _as_array(euler_step(x.copy(), u.copy(), h), (3,), "the new state")
        if got is None:
            return f"your Euler step {why}."
        want = _euler(x, u, h)
        if not np.allclose(got, want, atol=1e-9, rtol=1e-9):
            hint = "multiply the derivative f(x, u) by the step h, then add it to x"
            if np.allclose(got, x + unicycle(x, u), atol=1e-9, rtol=1e-9):
                hint = "you added f(x, u) without multiplying it by h"
            elif np.allclose(got, x - h * unicycle(x, u), atol=1e-9, rtol=1e-9):
                hint = "you subtracted h f(x, u): Euler steps forwards, x + h f(x, u)"
            return (
                f"your Euler step from x={_vec(x)} with u={_vec(u)}, h={h:g} gives {_vec(got)}, "
                f"x + h f(x, u) is {_vec(want)}: {hint}."
            )
    return None


@EULER_STEP.case
def euler_zero_step(euler_step):
    """a step of zero length"""
    x, u = np.array([1.5, -2.0, 3.0]), np.array([0.7, -1.1])
    got, why = _as_array(euler_step(x.copy(), u, 0.0), (3,), "the new state")
    if got is None:
        return f"your Euler step {why}."
    if not np.allclose(got, x, atol=1e-12, rtol=1e-12):
        return (
            f"a step of h = 0 from x={_vec(x)} should return x unchanged, yours gives "
            f"{_vec(got)}: every change must be multiplied by h."
        )
    return None


# -- 04.rk4_step -------------------------------------------------------------------------------


def _rk4(x, u, h):
    return step(x, u, h, "rk4")


def _rk4_variants(x: np.ndarray, u: np.ndarray, h: float) -> dict[str, np.ndarray]:
    """What common mistakes compute, with the sentence that explains each."""
    k1 = unicycle(x, u)
    k2 = unicycle(x + h / 2 * k1, u)
    k3 = unicycle(x + h / 2 * k2, u)
    k4 = unicycle(x + h * k3, u)
    k4_half = unicycle(x + h / 2 * k3, u)
    k2_time, k3_time = unicycle(x + h / 2, u), unicycle(x + h / 2, u)
    return {
        "the weights should be 1, 2, 2, 1 over 6: eq. 14 prints 3 for k3, an erratum": x
        + h / 6 * (k1 + 2 * k2 + 3 * k3 + k4),
        "that is one Euler step, x + h k1: RK4 averages four slopes": x + h * k1,
        "the four slopes are averaged but not multiplied by h: x + h/6 (k1 + 2k2 + 2k3 + k4)": x
        + (k1 + 2 * k2 + 2 * k3 + k4) / 6,
        "k4 is the slope at x + h k3 (a full step), not x + h/2 k3": x
        + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4_half),
        "each stage shifts the state by the previous slope (x + h/2 k1), not by h/2 itself "
        "(eq. 14 adds a time to a state, an erratum)": x
        + h / 6 * (k1 + 2 * k2_time + 2 * k3_time + unicycle(x + h, u)),
    }


RK4_STEP = Exercise(
    "04.rk4_step",
    "one classical RK4 step (eq. 14 fixed)",
    points=2,
    reference=_rk4,
    forbidden=("mwnav.robot.step",),
)


def _rk4_feedback(rk4_step, x: np.ndarray, u: np.ndarray, h: float) -> str | None:
    got, why = _as_array(rk4_step(x.copy(), u.copy(), h), (3,), "the new state")
    if got is None:
        return f"your RK4 step {why}."
    want = _rk4(x, u, h)
    if np.allclose(got, want, atol=1e-9, rtol=1e-9):
        return None
    hint = (
        "compare each stage with k2 = f(x + h/2 k1, u), k3 = f(x + h/2 k2, u), k4 = f(x + h k3, u)"
    )
    # The yaw's slope is w in all four stages, so the classical yaw is exactly yaw + h w: a wrong
    # yaw points at the final combination, a right yaw with a wrong position at the stages.
    if not np.isclose(got[2], want[2], atol=1e-9, rtol=1e-9):
        hint = (
            "even the yaw is off, and every stage's yaw slope is w, so the yaw must move by "
            "exactly h w: check the final combination, x + h/6 (k1 + 2 k2 + 2 k3 + k4)"
        )
    else:
        hint = "the yaw is right, the position is not: " + hint
    for sentence, value in _rk4_variants(x, u, h).items():
        if np.allclose(got, value, atol=1e-9, rtol=1e-9):
            hint = sentence
            break
    return (
        f"your RK4 step from x={_vec(x)} with u={_vec(u)}, h={h:g} gives {_vec(got)}, the "
        f"classical method gives {_vec(want)}: {hint}."
    )


# Two cases, each a real test of the method: a wrong combination (eq. 14's 1, 2, 3, 1) must not
# collect half the points from properties any step has (h = 0 returns x; the input is kept).
@RK4_STEP.case
def rk4_random(rk4_step):
    """random states and controls, the input state left unchanged"""
    x, u = np.array([1.0, 1.0, 0.5]), np.array([0.6, -0.4])
    before = x.copy()
    rk4_step(x, u, 0.2)
    if not np.array_equal(x, before):
        return (
            f"your RK4 step changed its input x from {_vec(before)} to {_vec(x)}: write "
            "x + ... into a new array (x += ... changes the caller's state)."
        )
    for x, u, h in _random_cases(44, 6):
        verdict = _rk4_feedback(rk4_step, x, u, h)
        if verdict:
            return verdict
    return None


@RK4_STEP.case
def rk4_straight(rk4_step):
    """a straight drive (w = 0), where RK4 is exact, and a step of zero length"""
    x, u, h = np.array([-1.0, 2.0, 2.5]), np.array([0.8, 0.0]), 0.4
    verdict = _rk4_feedback(rk4_step, x, u, h)
    if verdict:
        return verdict
    x, u = np.array([0.3, 0.1, -2.9]), np.array([0.5, 1.5])
    got, why = _as_array(rk4_step(x.copy(), u, 0.0), (3,), "the new state")
    if got is None:
        return f"your RK4 step {why}."
    if not np.allclose(got, x, atol=1e-12, rtol=1e-12):
        return (
            f"a step of h = 0 from x={_vec(x)} should return x unchanged, yours gives "
            f"{_vec(got)}: every stage's shift and the final sum are multiplied by h."
        )
    return None


# -- 04.defects --------------------------------------------------------------------------------


def _defects(X, U, h):
    X, U = np.asarray(X, dtype=float), np.asarray(U, dtype=float)
    return np.array([X[k + 1] - step(X[k], U[k], h) for k in range(len(U))]).reshape(len(U), 3)


DEFECTS = Exercise(
    "04.defects", "the multiple-shooting gaps X[k+1] - F(X[k], U[k])", points=2, reference=_defects
)


def _trajectory(seed: int, n: int, h: float, noise: float) -> tuple[np.ndarray, np.ndarray]:
    """A rollout of random controls with ``noise`` (m, rad) added to the states after x0."""
    rng = np.random.default_rng(seed)
    U = np.column_stack([rng.uniform(0.0, 0.8, n), rng.uniform(-1.5, 1.5, n)])
    X = [np.array([rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-3, 3)])]
    for k in range(n):
        X.append(step(X[-1], U[k], h))
    X = np.array(X)
    X[1:] += noise * rng.standard_normal((n, 3))
    return X, U


def _defects_feedback(defects, X: np.ndarray, U: np.ndarray, h: float, what: str) -> str | None:
    n = len(U)
    got, why = _as_array(defects(X.copy(), U.copy(), h), (n, 3), "the gaps of N stages")
    if got is None:
        return f"on {what}, your function {why} (one row per control, N = {n})."
    want = _defects(X, U, h)
    if np.allclose(got, want, atol=1e-9, rtol=1e-9):
        return None
    row = int(np.argmax(np.abs(got - want).max(axis=1)))
    hint = (
        "each row is X[k+1] minus the model's step F(X[k], U[k]) = mwnav.robot.step(X[k], U[k], h)"
    )
    euler = np.array([X[k + 1] - step(X[k], U[k], h, "euler") for k in range(n)])
    if np.allclose(got, -want, atol=1e-9, rtol=1e-9):
        hint = "the sign is flipped: the gap is X[k+1] - F(X[k], U[k]), the state minus the model"
    elif np.allclose(got, euler, atol=1e-9, rtol=1e-9):
        hint = "you integrated with Euler; the MPC's model F is the RK4 step (mwnav.robot.step)"
    elif np.allclose(got, X[1:] - X[:-1], atol=1e-9, rtol=1e-9):
        hint = "you compared consecutive states; compare X[k+1] with the model's step from X[k]"
    return (
        f"on {what}, your gap {row} is {_vec(got[row])}, X[{row + 1}] - F(X[{row}], U[{row}]) is "
        f"{_vec(want[row])}: {hint}."
    )


@DEFECTS.case
def defects_random(defects):
    """random states and controls"""
    X, U = _trajectory(3, 5, 0.15, noise=0.2)
    return _defects_feedback(defects, X, U, 0.15, "random states (N = 5, h = 0.15 s)")


@DEFECTS.case
def defects_rollout(defects):
    """a rollout of the model, where every gap is closed"""
    X, U = _trajectory(8, 6, 0.3, noise=0.0)
    verdict = _defects_feedback(defects, X, U, 0.3, "a rollout of the model (N = 6, h = 0.3 s)")
    if verdict:
        return verdict + " On a rollout of the model every gap is zero."
    return None


@DEFECTS.case
def defects_one_stage(defects):
    """a horizon of one stage"""
    X, U = _trajectory(5, 1, 0.6, noise=0.5)
    return _defects_feedback(defects, X, U, 0.6, "a horizon of one stage (N = 1, h = 0.6 s)")


# -- 04.shift ----------------------------------------------------------------------------------


def reference_shift(u, x, pose):
    """The warm start of :class:`mwnav.mpc.MPC` for multiple shooting, as (controls, states)."""
    u, x, pose = (np.asarray(a, dtype=float) for a in (u, x, pose))
    u_guess = np.vstack([u[1:], u[-1:]])
    x_guess = np.vstack([x[1:], x[-1:]])
    x_guess[:, 2] += 2 * np.pi * np.round((pose[2] - x_guess[0, 2]) / (2 * np.pi))
    x_guess[0] = pose
    return u_guess, x_guess


SHIFT = Exercise(
    "04.shift", "the warm start: the last plan shifted", points=2, reference=reference_shift
)


def _plan(seed: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    u = np.column_stack([rng.uniform(0, 0.8, n), rng.uniform(-1, 1, n)])
    x = np.column_stack([rng.uniform(-3, 3, n + 1), rng.uniform(-3, 3, n + 1), np.zeros(n + 1)])
    x[:, 2] = rng.uniform(-0.5, 0.5) + np.cumsum(rng.uniform(-0.3, 0.3, n + 1))
    return u, x


def _shift_feedback(shift, u: np.ndarray, x: np.ndarray, pose: np.ndarray, what: str) -> str | None:
    n = len(u)
    result = shift(u.copy(), x.copy(), pose.copy())
    if not (isinstance(result, tuple | list) and len(result) == 2):
        return f"on {what}, return two arrays, (u_guess, x_guess); yours returned {result!r:.60}."
    gu, why_u = _as_array(result[0], (n, 2), "u_guess")
    gx, why_x = _as_array(result[1], (n + 1, 3), "x_guess")
    if gu is None or gx is None:
        return f"on {what}, your shift {why_u or why_x}."
    want_u, want_x = reference_shift(u, x, pose)
    if not np.allclose(gu, want_u, atol=1e-9, rtol=1e-9):
        row = int(np.argmax(np.abs(gu - want_u).max(axis=1)))
        return (
            f"on {what}, your u_guess[{row}] is {_vec(gu[row])}, the shifted plan has "
            f"{_vec(want_u[row])}: drop the first control (it has been applied) and repeat the "
            "last one at the end."
        )
    if not np.allclose(gx[0], pose, atol=1e-9, rtol=1e-9):
        return (
            f"on {what}, your x_guess[0] is {_vec(gx[0])}: it must be the measured pose "
            f"{_vec(pose)}, which the NLP pins X0 to."
        )
    if not np.allclose(gx[1:, :2], want_x[1:, :2], atol=1e-9, rtol=1e-9):
        row = 1 + int(np.argmax(np.abs(gx[1:, :2] - want_x[1:, :2]).max(axis=1)))
        return (
            f"on {what}, your x_guess[{row}] is {_vec(gx[row])}, the shifted plan has "
            f"{_vec(want_x[row])}: state k of the guess is state k+1 of the last plan, and the "
            "last state is repeated."
        )
    if not np.allclose(gx[1:, 2], want_x[1:, 2], atol=1e-9, rtol=1e-9):
        raw = np.vstack([x[1:], x[-1:]])  # the plan shifted, yaws untouched
        turns = (gx[1, 2] - raw[1, 2]) / (2 * np.pi)
        return (
            f"on {what} (measured yaw {pose[2]:.4g} rad, the plan's next yaw {x[1, 2]:.4g} rad), "
            f"your yaws after the first are shifted by {turns:.3g} turns, the plan needs "
            f"{np.round((pose[2] - x[1, 2]) / (2 * np.pi)):g}: add the multiple of 2 pi nearest "
            "to (measured yaw - x[1] yaw) to every yaw of the guess."
        )
    return None


@SHIFT.case
def shift_random(shift):
    """a random plan"""
    u, x = _plan(12, 6)
    pose = x[1] + np.array([0.03, -0.02, 0.01])
    return _shift_feedback(shift, u, x, pose, "a random plan of N = 6 stages")


@SHIFT.case
def shift_wrapped(shift):
    """a pose whose yaw has wrapped by 2 pi since the last plan"""
    u, x = _plan(13, 4)
    x[:, 2] += 3.0  # the plan turns through pi ...
    pose = x[1] - np.array([0.01, 0.02, 2 * np.pi - 0.02])  # ... the pose reads it wrapped
    return _shift_feedback(shift, u, x, pose, "a plan whose yaw wrapped past pi")


@SHIFT.case
def shift_wrapped_up(shift):
    """a pose whose yaw has wrapped the other way"""
    u, x = _plan(14, 5)
    x[:, 2] -= 3.0
    pose = x[1] + np.array([0.0, 0.01, 4 * np.pi + 0.03])
    return _shift_feedback(shift, u, x, pose, "a plan whose yaw wrapped twice past -pi")


@SHIFT.case
def shift_half_turn(shift):
    """a pose about half a turn off the plan"""
    u, x = _plan(16, 4)
    x[:, 2] = [0.0, 0.1, 0.4, 0.6, 0.7]
    pose = np.array([x[1, 0], x[1, 1], 0.1 + 2 * np.pi - 3.0])  # pose - x[1] yaw: 3.28 rad
    return _shift_feedback(shift, u, x, pose, "a pose whose yaw is 3.28 rad from the plan's")


@SHIFT.case
def shift_one_stage(shift):
    """a horizon of one stage"""
    u, x = _plan(15, 1)
    pose = x[1] + np.array([0.05, 0.0, -0.02])
    return _shift_feedback(shift, u, x, pose, "a plan of N = 1 stage")

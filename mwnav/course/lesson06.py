"""Lesson 06's exercises: a waypoint strategy of your own, and the EKF's predict and GPS update.

- ``06.strategy``: ``strategy(start, waypoints, goal, cost) -> list``, plugged into the navigator
  (``simulate(world, method=strategy)``). Any strategy passes that returns the waypoints in some
  order followed by the goal, deterministically, and whose tour costs no more, by the ``cost`` it
  is given, than always driving to the nearest waypoint (eq. 1);
- ``06.ekf_predict``: the EKF's prediction with odometry (:meth:`PoseEstimator.predict` without
  its slip random walk);
- ``06.gps_update``: the EKF's GPS correction with its chi-square gate (the first rejection of
  :meth:`PoseEstimator.update_gps`).

``tests/test_course_lessons_b.py`` checks the two filter references against
:class:`mwnav.estimation.PoseEstimator`.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from mwnav.course.exercise import Exercise
from mwnav.ordering import order_waypoints, tour_cost
from mwnav.ordering.greedy import greedy
from mwnav.reference.yaw import wrap_to_pi

__all__ = ["EKF_PREDICT", "GPS_UPDATE", "STRATEGY"]

Cell = tuple[int, int]


def _vec(a: object) -> str:
    return "(" + ", ".join(f"{v:.4g}" for v in np.asarray(a, dtype=float).ravel()) + ")"


# -- 06.strategy -------------------------------------------------------------------------------


def _strategy(start: Cell, waypoints: list[Cell], goal: Cell, cost: Callable) -> list[Cell]:
    return order_waypoints(start, waypoints, goal, method="auto", cost=cost)


STRATEGY = Exercise(
    "06.strategy",
    "a waypoint strategy of your own",
    points=3,
    reference=_strategy,
    forbidden=("mwnav.ordering.order_waypoints",),
)


def _instance(rng: np.random.Generator, n: int) -> tuple[Cell, list[Cell], Cell]:
    cells = set()
    while len(cells) < n + 2:
        cells.add((int(rng.integers(0, 10)), int(rng.integers(0, 10))))
    start, goal, *waypoints = list(cells)
    return start, waypoints, goal


def _door_cost(a: Cell, b: Cell) -> float:
    """Straight lines, except that a wall along y = 4.5 has one door, at (9, 4.5)."""
    if (a[1] < 4.5) == (b[1] < 4.5):
        return math.dist(a, b)
    return math.dist(a, (9.0, 4.5)) + math.dist((9.0, 4.5), b)


def _random_cost(seed: int) -> Callable[[Cell, Cell], float]:
    """An asymmetric cost: a random factor per ordered pair times the straight line."""
    rng = np.random.default_rng(seed)
    table = rng.uniform(0.5, 3.0, (10, 10, 10, 10))
    return lambda a, b: float(table[a[0], a[1], b[0], b[1]] * (1.0 + math.dist(a, b)))


def _order_problem(order: object, start, waypoints, goal) -> str | None:
    if not isinstance(order, list | tuple):
        return f"returned {type(order).__name__}; return a list of cells"
    try:
        order = [tuple(int(v) for v in c) for c in order]
    except (TypeError, ValueError):
        return "returned something that is not a list of cells (i, j)"
    if not order or order[-1] != tuple(goal):
        return f"ends with {order[-1] if order else 'nothing'}; the goal {goal} must come last"
    if start in order[:-1]:
        return f"contains the start {start}; list only the waypoints, then the goal"
    missing = [w for w in waypoints if w not in order[:-1]]
    if missing:
        return f"leaves out {missing[0]}; every waypoint must appear once"
    if len(order) != len(waypoints) + 1:
        return "lists a waypoint more than once; every waypoint must appear exactly once"
    return None


@STRATEGY.case
def strategy_permutation(strategy):
    """random waypoints, straight-line cost"""
    rng = np.random.default_rng(61)
    for n in (0, 1, 3, 5, 7):
        start, waypoints, goal = _instance(rng, n)
        given = list(waypoints)
        order = strategy(start, given, goal, math.dist)
        problem = _order_problem(order, start, waypoints, goal)
        if problem:
            return f"from {start} through {waypoints} to {goal}, your strategy {problem}."
        if given != waypoints:
            return (
                "your strategy changed the list of waypoints it was given; work on a copy "
                "(list(waypoints)), the navigator keeps using its own."
            )
    return None


@STRATEGY.case
def strategy_deterministic(strategy):
    """the same answer twice"""
    rng = np.random.default_rng(62)
    start, waypoints, goal = _instance(rng, 6)
    first = list(strategy(start, list(waypoints), goal, math.dist))
    second = list(strategy(start, list(waypoints), goal, math.dist))
    if first != second:
        return (
            f"asked twice for an order from {start} through {waypoints} to {goal}, your strategy "
            "answered differently: the navigator replans often and a strategy that changes its "
            "mind makes the robot turn back; seed any randomness (np.random.default_rng(0))."
        )
    return None


def _quality(strategy, start, waypoints, goal, cost, what: str) -> str | None:
    order = strategy(start, list(waypoints), goal, cost)
    problem = _order_problem(order, start, waypoints, goal)
    if problem:
        return f"with {what}, from {start} through {waypoints} to {goal}, your strategy {problem}."
    order = [tuple(int(v) for v in c) for c in order]
    yours = tour_cost(start, order, cost)
    nearest = greedy(start, waypoints, goal, cost=cost)
    if yours > nearest.cost + 1e-9:
        return (
            f"with {what}, from {start} through {waypoints} to {goal}, your order {order} costs "
            f"{yours:.2f}, always taking the nearest waypoint by that cost gives {nearest.order} "
            f"at {nearest.cost:.2f}: rank the waypoints by cost(a, b), the function you are "
            "given, not by the straight line."
        )
    return None


@STRATEGY.case
def strategy_uses_cost(strategy):
    """a cost with a wall and one door"""
    start, waypoints, goal = (0, 0), [(0, 6), (3, 1), (1, 9), (6, 3)], (0, 8)
    return _quality(
        strategy, start, waypoints, goal, _door_cost, "a wall along y = 4.5 whose door is at x = 9"
    )


@STRATEGY.case
def strategy_asymmetric(strategy):
    """random asymmetric costs"""
    rng = np.random.default_rng(63)
    for seed in range(4):
        start, waypoints, goal = _instance(rng, 5)
        verdict = _quality(strategy, start, waypoints, goal, _random_cost(seed), "a random cost")
        if verdict:
            return verdict
    return None


# -- 06.ekf_predict ----------------------------------------------------------------------------


def reference_ekf_predict(x, P, v, w, dt, sv, sw):
    x, P = np.asarray(x, dtype=float), np.asarray(P, dtype=float)
    mid = x[2] + 0.5 * w * dt
    c, s = math.cos(mid), math.sin(mid)
    x_new = np.array([x[0] + v * dt * c, x[1] + v * dt * s, float(wrap_to_pi(x[2] + w * dt))])
    F = np.array([[1.0, 0.0, -v * dt * s], [0.0, 1.0, v * dt * c], [0.0, 0.0, 1.0]])
    G = np.array([[dt * c, -0.5 * v * dt * dt * s], [dt * s, 0.5 * v * dt * dt * c], [0.0, dt]])
    return x_new, F @ P @ F.T + G @ np.diag([sv**2, sw**2]) @ G.T


EKF_PREDICT = Exercise(
    "06.ekf_predict",
    "the EKF's prediction with odometry",
    points=3,
    reference=reference_ekf_predict,
)


def random_belief(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    x = np.array([rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-np.pi, np.pi)])
    a = rng.normal(0, 0.2, (3, 3))
    return x, a @ a.T + 0.01 * np.eye(3)


def _pair(result: object, what: str) -> tuple[np.ndarray, np.ndarray] | str:
    if not (isinstance(result, tuple | list) and len(result) >= 2):
        return f"{what} should return (x, P); yours returned {type(result).__name__}"
    try:
        x, P = np.asarray(result[0], dtype=float), np.asarray(result[1], dtype=float)
    except (TypeError, ValueError):
        return f"{what} should return (x, P) as arrays of numbers"
    if x.shape != (3,) or P.shape != (3, 3):
        return f"{what} returned x of shape {x.shape} and P of shape {P.shape}; want (3,), (3, 3)"
    return x, P


def _predict_feedback(ekf_predict, x, P, v, w, dt, sv, sw) -> str | None:
    what = f"a prediction from x={_vec(x)} with v={v:.3g}, w={w:.3g}, dt={dt:g}"
    got = _pair(ekf_predict(x.copy(), P.copy(), v, w, dt, sv, sw), "your ekf_predict")
    if isinstance(got, str):
        return got + "."
    (gx, gP), (wx, wP) = got, reference_ekf_predict(x, P, v, w, dt, sv, sw)
    if not np.allclose(gx[:2], wx[:2], atol=1e-9, rtol=1e-9):
        hint = "move by v dt along the tick's middle yaw, yaw + w dt / 2"
        start = np.array([x[0] + v * dt * math.cos(x[2]), x[1] + v * dt * math.sin(x[2])])
        if np.allclose(gx[:2], start, atol=1e-9, rtol=1e-9):
            hint = (
                "you moved along the yaw at the start of the tick; use the middle yaw, "
                "yaw + w dt / 2"
            )
        return f"{what}, your position is {_vec(gx[:2])}, it should be {_vec(wx[:2])}: {hint}."
    if not math.isclose(float(wrap_to_pi(gx[2] - wx[2])), 0.0, abs_tol=1e-9):
        return f"{what}, your yaw is {gx[2]:.6g}, it should be {wx[2]:.6g}: yaw + w dt."
    if not math.isclose(gx[2], wx[2], abs_tol=1e-9):
        return (
            f"{what}, your yaw is {gx[2]:.6g} rad, the same angle as {wx[2]:.6g} but not in "
            "(-pi, pi]: wrap it (mwnav.wrap_to_pi)."
        )
    if not np.allclose(gP, wP, atol=1e-9, rtol=1e-7):
        i, j = np.unravel_index(np.argmax(np.abs(gP - wP)), wP.shape)
        hint = "P' = F P F^T + G diag(sv^2, sw^2) G^T with F the Jacobian in the state, G in (v, w)"
        if np.allclose(gP, P, atol=1e-9, rtol=1e-9):
            hint = "P did not change: a prediction propagates and grows the covariance"
        elif not np.allclose(gP, gP.T, atol=1e-9, rtol=1e-9):
            hint = "your P is not symmetric: F P F^T, with the transpose on the right"
        return f"{what}, your P[{i}, {j}] is {gP[i, j]:.6g}, it should be {wP[i, j]:.6g}: {hint}."
    return None


@EKF_PREDICT.case
def predict_random(ekf_predict):
    """random beliefs and odometry"""
    rng = np.random.default_rng(64)
    for _ in range(5):
        x, P = random_belief(rng)
        v, w = rng.uniform(-0.2, 1.0), rng.uniform(-2, 2)
        verdict = _predict_feedback(ekf_predict, x, P, v, w, 0.15, 0.02, 0.05)
        if verdict:
            return verdict
    return None


@EKF_PREDICT.case
def predict_across_pi(ekf_predict):
    """a turn across the +-pi seam"""
    x, P = np.array([1.0, -2.0, math.pi - 0.05]), np.diag([0.01, 0.02, 0.003])
    return _predict_feedback(ekf_predict, x, P, 0.5, 1.2, 0.2, 0.03, 0.06)


@EKF_PREDICT.case
def predict_at_rest(ekf_predict):
    """a robot at rest"""
    x, P = (
        np.array([2.0, 3.0, 0.7]),
        np.array([[0.04, 0.01, 0.0], [0.01, 0.05, 0.002], [0.0, 0.002, 0.01]]),
    )
    return _predict_feedback(ekf_predict, x, P, 0.0, 0.0, 0.1, 0.01, 0.02)


# -- 06.gps_update -----------------------------------------------------------------------------


def reference_gps_update(x, P, z, std, gate):
    x, P, z = (np.asarray(a, dtype=float) for a in (x, P, z))
    H = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    R = std**2 * np.eye(2)
    y = z - x[:2]
    S = H @ P @ H.T + R
    if float(y @ np.linalg.solve(S, y)) > gate:
        return x, P, False
    K = P @ H.T @ np.linalg.inv(S)
    x_new = x + K @ y
    x_new[2] = float(wrap_to_pi(x_new[2]))
    A = np.eye(3) - K @ H
    return x_new, A @ P @ A.T + K @ R @ K.T, True


GPS_UPDATE = Exercise(
    "06.gps_update", "the EKF's GPS update with its gate", points=3, reference=reference_gps_update
)


def _update_feedback(gps_update, x, P, z, std, gate, what) -> str | None:
    result = gps_update(x.copy(), P.copy(), z.copy(), std, gate)
    if not (isinstance(result, tuple | list) and len(result) == 3):
        kind = type(result).__name__
        return f"on {what}, gps_update should return (x, P, used); yours returned {kind}."
    got = _pair(result[:2], "your gps_update")
    if isinstance(got, str):
        return f"on {what}, {got}."
    (gx, gP), used = got, result[2]
    wx, wP, wused = reference_gps_update(x, P, z, std, gate)
    y = z - x[:2]
    d2 = float(y @ np.linalg.solve(P[:2, :2] + std**2 * np.eye(2), y))
    if bool(used) != wused:
        return (
            f"on {what}, the reading's squared Mahalanobis distance is {d2:.3g} and the gate "
            f"{gate:g}: used should be {wused}, yours says {bool(used)}. d^2 = y^T S^-1 y with "
            "y = z - x[:2] and S = H P H^T + R; gate out (no change) when d^2 > gate."
        )
    if not np.allclose(gx, wx, atol=1e-9, rtol=1e-9):
        hint = "x + K y with K = P H^T S^-1"
        if not wused:
            hint = "a gated-out reading leaves the belief unchanged"
        elif np.allclose(gx[:2], z, atol=1e-9, rtol=1e-9):
            hint = "you replaced the position by the reading; the gain K weighs it against P"
        return f"on {what}, your x is {_vec(gx)}, it should be {_vec(wx)}: {hint}."
    if not np.allclose(gP, wP, atol=1e-9, rtol=1e-7):
        i, j = np.unravel_index(np.argmax(np.abs(gP - wP)), wP.shape)
        hint = "P' = (I - K H) P (I - K H)^T + K R K^T (or (I - K H) P)"
        if not wused:
            hint = "a gated-out reading leaves P unchanged"
        return (
            f"on {what}, your P[{i}, {j}] is {gP[i, j]:.6g}, it should be {wP[i, j]:.6g}: {hint}."
        )
    return None


@GPS_UPDATE.case
def update_random(gps_update):
    """random beliefs and readings"""
    rng = np.random.default_rng(65)
    for _ in range(5):
        x, P = random_belief(rng)
        z = x[:2] + rng.normal(0, 0.1, 2)
        verdict = _update_feedback(gps_update, x, P, z, 0.05, 13.8, f"a reading z={_vec(z)}")
        if verdict:
            return verdict
    return None


@GPS_UPDATE.case
def update_gated(gps_update):
    """a reading far outside the gate"""
    x, P = np.array([1.0, 2.0, 0.3]), np.diag([0.01, 0.01, 0.02])
    z = np.array([1.9, 2.1])
    return _update_feedback(gps_update, x, P, z, 0.05, 13.8, f"a reading z={_vec(z)} 0.9 m away")


@GPS_UPDATE.case
def update_near_gate(gps_update):
    """readings just inside and just outside the gate"""
    x, P, std = np.array([0.0, 0.0, 1.0]), np.diag([0.03, 0.01, 0.01]), 0.1
    S = P[:2, :2] + std**2 * np.eye(2)
    direction = np.array([0.6, -0.8])
    unit = math.sqrt(float(direction @ np.linalg.solve(S, direction)))  # d for |y| = 1 along it
    for scale in (0.97, 1.03):  # d^2 = 0.94 and 1.06 times the gate
        z = scale * math.sqrt(9.0) / unit * direction
        verdict = _update_feedback(gps_update, x, P, z, std, 9.0, f"a reading z={_vec(z)}")
        if verdict:
            return verdict
    return None


@GPS_UPDATE.case
def update_yaw_seam(gps_update):
    """a correlated yaw near pi"""
    x = np.array([0.0, 0.0, math.pi - 0.001])
    P = np.array([[0.04, 0.0, 0.03], [0.0, 0.04, 0.0], [0.03, 0.0, 0.04]])
    z = np.array([0.1, 0.0])
    return _update_feedback(gps_update, x, P, z, 0.05, 13.8, "a reading that turns the yaw past pi")

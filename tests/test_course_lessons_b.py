"""The exercises of lessons 04-06: references, solutions, and the feedback on wrong answers.

Each exercise's reference passes its own cases; the solution in the notebook scores full marks
when its cell runs on its own (``np``, ``math``, ``mwnav`` and ``check`` only); a few answers with
the mistakes students make get the sentence that names the mistake, never a traceback; and the
thin references of :mod:`mwnav.course.lesson04`-``06`` agree with the mwnav code they stand for.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import nbformat
import numpy as np
import pytest

import mwnav
from mwnav.course import exercises, lesson04, lesson05, lesson06, run_check
from mwnav.estimation import EstimatorConfig, PoseEstimator
from mwnav.mission.metrics import jerk_paper
from mwnav.mpc import MPC, MPCConfig
from mwnav.navigation.adaptive import AdaptiveWeights, WeightSchedule
from mwnav.robot import step, unicycle

ROOT = Path(__file__).resolve().parents[1]
LESSONS = ("04", "05", "06")
NOTEBOOKS = {
    "04": ROOT / "notebooks/04_single_vs_multiple_shooting.ipynb",
    "05": ROOT / "notebooks/05_adaptive_behaviours.ipynb",
    "06": ROOT / "notebooks/06_full_mission.ipynb",
}


def _exercise_cells() -> dict[str, str]:
    cells = {}
    for path in NOTEBOOKS.values():
        for cell in nbformat.read(path, 4).cells:
            if cell.cell_type == "code" and "# BEGIN SOLUTION" in cell.source:
                exercise_id = re.search(r'check\("(\d\d\.\w+)"', cell.source).group(1)
                cells[exercise_id] = cell.source
    return cells


CELLS = _exercise_cells()


def _solution(exercise_id: str):
    """The student's function as the notebook's exercise cell defines it, run on its own."""
    source = CELLS[exercise_id]
    name = re.search(r"^(\w+) = check\(", source, re.M).group(1)
    namespace = {"np": np, "math": math, "mwnav": mwnav, "check": lambda _id, f: f}
    exec(compile(source, f"<{exercise_id}>", "exec"), namespace)
    return namespace[name]


def _feedback(exercise_id: str, answer) -> str:
    result = run_check(exercise_id, answer, own_work=False)
    assert not result.passed, f"{exercise_id}: a wrong answer passed"
    text = " ".join(result.feedback)
    assert "Traceback" not in text and text
    return text


def test_enough_exercises_in_each_lesson():
    ids = [e.id for e in exercises(list(LESSONS))]
    for lesson in LESSONS:
        assert sum(i.startswith(lesson) for i in ids) >= 3, lesson
    assert set(ids) == set(CELLS)  # every declared exercise has its cell, and only those


@pytest.mark.parametrize("exercise_id", sorted(CELLS))
def test_reference_and_notebook_solution_score_full_marks(exercise_id):
    ex = exercises([exercise_id[:2]])
    reference = next(e for e in ex if e.id == exercise_id).reference
    assert run_check(exercise_id, reference, own_work=False).passed
    result = run_check(exercise_id, _solution(exercise_id), own_work=False)
    assert result.passed, result.feedback


@pytest.mark.parametrize("exercise_id", sorted(CELLS))
def test_the_stub_scores_zero_and_says_not_done(exercise_id):
    def stub(*args):
        raise NotImplementedError("write your solution here")

    result = run_check(exercise_id, stub, own_work=False)
    assert result.score == 0 and "not done yet" in result.feedback[0]


# -- feedback on the usual mistakes ------------------------------------------------------------


def test_rk4_with_eq14_weights_is_named_an_erratum():
    def rk4(x, u, h):
        k1 = unicycle(x, u)
        k2 = unicycle(x + h / 2 * k1, u)
        k3 = unicycle(x + h / 2 * k2, u)
        k4 = unicycle(x + h * k3, u)
        return x + h / 6 * (k1 + 2 * k2 + 3 * k3 + k4)

    text = _feedback("04.rk4_step", rk4)
    assert "your RK4 step from x=(" in text and "h=" in text
    assert "weights should be 1, 2, 2, 1 over 6: eq. 14 prints 3 for k3" in text


def test_rk4_that_is_euler_and_rk4_that_changes_its_input():
    assert "that is one Euler step" in _feedback(
        "04.rk4_step", lambda x, u, h: x + h * unicycle(x, u)
    )

    def in_place_real(x, u, h):
        new = step(x, u, h)
        x[:] = new
        return new

    assert "changed its input x" in _feedback("04.rk4_step", in_place_real)


def test_euler_without_h():
    assert "without multiplying it by h" in _feedback(
        "04.euler_step", lambda x, u, h: x + unicycle(x, u)
    )


def test_defects_with_the_sign_flipped_or_euler():
    def flipped(X, U, h):
        return np.array([step(X[k], U[k], h) - X[k + 1] for k in range(len(U))])

    assert "the sign is flipped" in _feedback("04.defects", flipped)

    def euler(X, U, h):
        return np.array([X[k + 1] - step(X[k], U[k], h, "euler") for k in range(len(U))])

    assert "integrated with Euler" in _feedback("04.defects", euler)


def test_shift_without_the_yaw_wrap_or_the_pose():
    def no_wrap(u, x, pose):
        u_guess, x_guess = np.vstack([u[1:], u[-1:]]), np.vstack([x[1:], x[-1:]])
        x_guess[0] = pose
        return u_guess, x_guess

    assert "multiple of 2 pi" in _feedback("04.shift", no_wrap)

    def no_pose(u, x, pose):
        return np.vstack([u[1:], u[-1:]]), np.vstack([x[1:], x[-1:]])

    assert "must be the measured pose" in _feedback("04.shift", no_pose)


def test_cte_to_the_vertices_or_the_infinite_lines():
    from mwnav.mission.metrics import nearest_point_distance

    assert "nearest vertex" in _feedback("05.cross_track_error", nearest_point_distance)

    def lines(point, polyline):
        p, poly = np.asarray(point, float), np.asarray(polyline, float)
        if len(poly) == 1:
            return float(np.hypot(*(p - poly[0])))
        return lesson05.line_distance(p, poly)

    assert "clip the projection parameter" in _feedback("05.cross_track_error", lines)


def test_next_mode_without_hysteresis_or_with_the_wrong_precedence():
    def no_hysteresis(mode, turning, yaw_error, s):
        if s.align_enter is not None and yaw_error > s.align_enter:
            return "align"
        return "turn" if turning > s.turn_enter else "straight"

    text = _feedback("05.next_mode", no_hysteresis)
    assert "hysteresis" in text and "heading change of" in text

    def turn_first(mode, turning, yaw_error, s):
        if turning > s.turn_enter or (mode == "turn" and turning > s.turn_exit):
            return "turn"
        if s.align_enter is not None and (
            yaw_error > s.align_enter or (mode == "align" and yaw_error > s.align_exit)
        ):
            return "align"
        return "straight"

    assert "align comes first" in _feedback("05.next_mode", turn_first)


def test_jerk_as_printed_or_divided_once():
    assert "eq. 15-16 as printed" in _feedback("05.jerk_true", jerk_paper)

    def once(f, dt):
        if dt <= 0:
            raise ValueError("dt")
        f = np.asarray(f, float)
        return float(np.mean(np.abs(f[2:] - 2 * f[1:-1] + f[:-2])) / dt) if len(f) > 2 else 0.0

    assert "divided by dT once" in _feedback("05.jerk_true", once)


def test_jerk_that_crashes_inside_numpy_is_feedback_not_a_traceback():
    text = _feedback("05.jerk_true", lambda f, dt: float(np.linalg.inv(np.diff(f, n=2))) / dt**2)
    assert "your code raised LinAlgError" in text


def test_strategy_that_ignores_the_cost_or_forgets_the_goal_or_is_random():
    def euclidean(start, waypoints, goal, cost):
        order, here, left = [], start, list(waypoints)
        while left:
            nearest = min(left, key=lambda c: math.dist(here, c))
            left.remove(nearest)
            order.append(nearest)
            here = nearest
        return [*order, goal]

    assert "rank the waypoints by cost(a, b)" in _feedback("06.strategy", euclidean)
    assert "must come last" in _feedback("06.strategy", lambda s, w, g, c: list(w))
    rng = np.random.default_rng()

    def shuffled(start, waypoints, goal, cost):
        return [waypoints[i] for i in rng.permutation(len(waypoints))] + [goal]

    assert "answered differently" in _feedback("06.strategy", shuffled)


def test_ekf_predict_along_the_start_yaw_or_unwrapped():
    good = lesson06.reference_ekf_predict

    def start_yaw(x, P, v, w, dt, sv, sw):
        new, P_new = good(x, P, v, w, dt, sv, sw)
        new[:2] = x[:2] + v * dt * np.array([math.cos(x[2]), math.sin(x[2])])
        return new, P_new

    assert "use the middle yaw" in _feedback("06.ekf_predict", start_yaw)

    def unwrapped(x, P, v, w, dt, sv, sw):
        new, P_new = good(x, P, v, w, dt, sv, sw)
        new[2] = x[2] + w * dt
        return new, P_new

    assert "wrap it" in _feedback("06.ekf_predict", unwrapped)


def test_gps_update_without_its_gate_or_that_copies_the_reading():
    def no_gate(x, P, z, std, gate):
        return lesson06.reference_gps_update(x, P, z, std, math.inf)

    assert "used should be False" in _feedback("06.gps_update", no_gate)

    def copy_reading(x, P, z, std, gate):
        new, P_new, used = lesson06.reference_gps_update(x, P, z, std, gate)
        if used:
            new[:2] = z
        return new, P_new, used

    assert "replaced the position by the reading" in _feedback("06.gps_update", copy_reading)


# -- the references stand for mwnav's code -----------------------------------------------------


def test_shift_is_the_mpc_warm_start():
    N = 6
    mpc = MPC(MPCConfig(horizon=N))
    x_ref = np.column_stack([0.1 * np.arange(1, N + 1), np.zeros(N), np.zeros(N)])
    plan = mpc.solve(np.zeros(3), x_ref, np.array([0.5, 0.0]))
    assert plan.success
    for yaw_offset in (0.0, 2 * np.pi, -4 * np.pi):
        pose = plan.x[1] + np.array([0.01, -0.02, 0.03 + yaw_offset])
        guess, cold = mpc.warm_guess(pose)
        u_guess, x_guess = lesson04.reference_shift(plan.u, plan.x, pose)
        assert not cold and np.allclose(guess, mpc.pack(u_guess, x_guess))


def test_ekf_references_match_the_pose_estimator():
    # One filter driven through 40 predict / GPS steps; at each step the lesson's references,
    # given the filter's public belief, must do what the filter does.
    rng = np.random.default_rng(1)
    # The lesson's filter has three states: the odometry scale pinned at 1 (scale_std=0).
    cfg = EstimatorConfig(slip_std=0.0, yaw_slip_std=0.0, contact_slip_std=0.0, scale_std=0.0)
    x, _ = lesson06.random_belief(rng)
    est = PoseEstimator(x, cfg)
    for _ in range(40):
        x, P = est.pose.copy(), est.cov.copy()
        v, w, dt = rng.uniform(-0.2, 1.0), rng.uniform(-2, 2), 0.15
        # the odometry noise the settings describe: relative part and floor, in quadrature
        sv = math.hypot(cfg.v_std_min, cfg.v_std_rel * v)
        sw = math.hypot(cfg.w_std_min, cfg.w_std_rel * w)
        est.predict(v, w, dt)
        want_x, want_P = lesson06.reference_ekf_predict(x, P, v, w, dt, sv, sw)
        assert np.allclose(est.pose, want_x) and np.allclose(est.cov, want_P)
        z = est.pose[:2] + rng.normal(0, 0.1 if rng.random() < 0.7 else 1.0, 2)
        got_x, got_P, used = lesson06.reference_gps_update(
            est.pose, est.cov, z, cfg.gps_std, cfg.gps_gate
        )
        assert est.update_gps(z) == used  # the first rejection is a plain gate
        assert np.allclose(est.pose, got_x) and np.allclose(est.cov, got_P)


def test_next_mode_reference_is_adaptive_weights_on_windows():
    rng = np.random.default_rng(2)
    schedule = WeightSchedule()
    weights = AdaptiveWeights(schedule)
    mode = weights.mode
    for _ in range(200):
        window = np.column_stack([np.zeros(5), np.zeros(5), np.cumsum(rng.normal(0, 0.25, 5))])
        pose = np.array([0.0, 0.0, window[0, 2] + rng.normal(0, 1.0)])
        turning = float(np.abs(np.diff(window[:, 2])).sum())
        yaw_error = abs(float(mwnav.wrap_to_pi(window[0, 2] - pose[2])))
        mode = lesson05.reference_next_mode(mode, turning, yaw_error, schedule)
        weights.update(window, pose)
        assert mode == weights.mode

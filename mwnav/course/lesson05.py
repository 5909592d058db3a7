"""Lesson 05's exercises: the cross-track error, the adaptive weight rule and jerk in true units.

- ``05.cross_track_error``: the distance from a point to a polyline (to its segments);
- ``05.next_mode``: the weight mode from the heading change and the yaw error, with hysteresis,
  as :class:`mwnav.navigation.adaptive.AdaptiveWeights` switches it;
- ``05.jerk_true``: the mean absolute second derivative of a velocity (eq. 15-16 fixed).

The references are :func:`mwnav.mission.metrics.cross_track_error`,
:func:`mwnav.mission.metrics.jerk_true` and
an adapter that feeds :class:`~mwnav.navigation.adaptive.AdaptiveWeights` a window and a pose with
the given
heading change and yaw error.
"""

from __future__ import annotations

import numpy as np

from mwnav.course.exercise import Exercise, close
from mwnav.mission.metrics import cross_track_error, jerk_paper, jerk_true, nearest_point_distance
from mwnav.navigation.adaptive import MODES, AdaptiveWeights, WeightSchedule

__all__ = ["CROSS_TRACK_ERROR", "JERK_TRUE", "NEXT_MODE"]


def _pt(p) -> str:
    return "(" + ", ".join(f"{float(v):.4g}" for v in np.ravel(p)) + ")"


# -- 05.cross_track_error ----------------------------------------------------------------------

CROSS_TRACK_ERROR = Exercise(
    "05.cross_track_error",
    "the distance from a point to a polyline",
    points=2,
    reference=cross_track_error,
    forbidden=("mwnav.mission.metrics.cross_track_error",),
)


def line_distance(point: np.ndarray, poly: np.ndarray) -> float:
    """The distance to the segments' infinite lines (no clipping): a common mistake."""
    a, b = poly[:-1], poly[1:]
    ab = b - a
    cross = np.abs(ab[:, 0] * (point[1] - a[:, 1]) - ab[:, 1] * (point[0] - a[:, 0]))
    return float(np.min(cross / np.maximum(np.hypot(ab[:, 0], ab[:, 1]), 1e-300)))


def _cte_feedback(cte, point, poly, what: str) -> str | None:
    point, poly = np.asarray(point, dtype=float), np.asarray(poly, dtype=float)
    got = cte(point.copy(), poly.copy())
    want = cross_track_error(point, poly)
    if close(got, want, tol=1e-9):
        return None
    hint = (
        "project the point onto each segment, clip the projection to the segment's ends, "
        "and take the smallest distance"
    )
    if close(got, nearest_point_distance(point, poly), tol=1e-9):
        hint = (
            "that is the distance to the nearest vertex; the cross-track error measures to the "
            "segments between them"
        )
    elif len(poly) > 1 and close(got, line_distance(point, poly), tol=1e-9):
        hint = (
            "that is the distance to the segment's infinite line: clip the projection parameter "
            "to [0, 1] so the closest point stays on the segment"
        )
    elif isinstance(got, float | int | np.floating) and got < 0:
        hint = "a distance is never negative"
    return (
        f"for {what}, the point {_pt(point)}: yours is {got!r:.12}, it should be {want:.6g} m: "
        f"{hint}."
    )


@CROSS_TRACK_ERROR.case
def cte_random(cte):
    """random points and an L-shaped polyline"""
    rng = np.random.default_rng(51)
    poly = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [3.5, 1.0]])
    for point in [*rng.uniform(-1.0, 4.5, (8, 2)), (2.3, 0.5)]:
        verdict = _cte_feedback(cte, point, poly, "the polyline (0,0)-(2,0)-(2,1)-(3.5,1)")
        if verdict:
            return verdict
    return None


@CROSS_TRACK_ERROR.case
def cte_beyond_the_end(cte):
    """a point beyond the end of a segment"""
    poly = np.array([[1.0, 1.0], [3.0, 1.0]])
    for point in ([4.0, 2.0], [-0.5, 0.0], [2.0, -1.25]):
        verdict = _cte_feedback(cte, point, poly, "the segment (1,1)-(3,1)")
        if verdict:
            return verdict
    return None


@CROSS_TRACK_ERROR.case
def cte_oblique(cte):
    """an oblique segment"""
    poly = np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 4.0], [6.0, 0.0]])  # a repeated vertex too
    for point in ([3.0, 0.0], [1.0, 3.0], [6.5, -1.0]):
        verdict = _cte_feedback(cte, point, poly, "the polyline (0,0)-(3,4)-(3,4)-(6,0)")
        if verdict:
            return verdict
    return None


@CROSS_TRACK_ERROR.case
def cte_single_point(cte):
    """a path of one point"""
    return _cte_feedback(cte, [2.0, -1.0], [[-1.0, 3.0]], "a path of the one point (-1,3)")


# -- 05.next_mode ------------------------------------------------------------------------------


def reference_next_mode(
    mode: str, turning: float, yaw_error: float, schedule: WeightSchedule
) -> str:
    """What :class:`AdaptiveWeights` switches to from ``mode`` (an adapter over its update)."""
    weights = AdaptiveWeights(schedule)
    weights.mode = mode
    window = np.array([[0.0, 0.0, 0.0], [0.2, 0.0, float(turning)]])  # heading change: turning
    weights.update(window, np.array([0.0, 0.0, -float(yaw_error)]))  # yaw error: yaw_error
    return weights.mode


NEXT_MODE = Exercise(
    "05.next_mode",
    "the adaptive weight rule, with hysteresis",
    points=3,
    reference=reference_next_mode,
)

_SCHEDULES = (
    WeightSchedule(),
    WeightSchedule(turn_enter=0.9, turn_exit=0.2, align_enter=1.5, align_exit=0.4),
    WeightSchedule(turn_enter=0.5, turn_exit=0.5, align_enter=None),
)


def _describe(s: WeightSchedule) -> str:
    align = "align off" if s.align_enter is None else f"align {s.align_enter}/{s.align_exit}"
    return f"turn {s.turn_enter}/{s.turn_exit}, {align}"


def _mode_feedback(next_mode, mode, turning, yaw_error, schedule) -> str | None:
    got = next_mode(mode, turning, yaw_error, schedule)
    want = reference_next_mode(mode, turning, yaw_error, schedule)
    if got == want:
        return None
    if got not in MODES:
        return f"next_mode returned {got!r}: return one of 'straight', 'turn', 'align'."
    s = schedule
    if want == "align" and got == "turn":
        hint = "align comes first: a large yaw error wins over a turn ahead"
    elif mode == want and mode != "straight":
        measure = "yaw error" if mode == "align" else "heading change"
        leave = s.align_exit if mode == "align" else s.turn_exit
        hint = (
            f"hysteresis: once in '{mode}', stay there until the {measure} falls below "
            f"{leave} (the *_exit threshold), not the *_enter one"
        )
    elif got == mode and mode != "straight":
        hint = f"'{mode}' is left once its measure is at or below its *_exit threshold"
    elif want == "straight":
        hint = (
            "a measure must rise strictly above *_enter to enter a mode (and the align mode is "
            "off when align_enter is None)"
        )
    else:
        hint = "enter a mode when its measure is strictly above its *_enter threshold"
    return (
        f"from mode '{mode}' with a heading change of {turning:g} rad and a yaw error of "
        f"{yaw_error:g} rad ({_describe(s)}), yours gives '{got}', the rule gives '{want}': "
        f"{hint}."
    )


@NEXT_MODE.case
def mode_random(next_mode):
    """random modes, heading changes and yaw errors"""
    rng = np.random.default_rng(55)
    for schedule in _SCHEDULES:
        for _ in range(40):
            mode = str(rng.choice(MODES if schedule.align_enter is not None else MODES[:2]))
            verdict = _mode_feedback(
                next_mode, mode, float(rng.uniform(0, 1.2)), float(rng.uniform(0, 2)), schedule
            )
            if verdict:
                return verdict
    return None


@NEXT_MODE.case
def mode_hysteresis(next_mode):
    """inside the hysteresis bands"""
    s = _SCHEDULES[0]
    for mode, turning, yaw_error in (
        ("turn", 0.45, 0.1),  # between turn_exit and turn_enter: stays
        ("straight", 0.45, 0.1),  # ... and does not enter
        ("align", 0.1, 0.8),  # between align_exit and align_enter: stays
        ("straight", 0.1, 0.8),
        ("turn", 0.1, 0.8),
        ("align", 0.45, 0.3),  # align left: the turn band applies, entered from align
        ("align", 0.7, 0.3),
    ):
        verdict = _mode_feedback(next_mode, mode, turning, yaw_error, s)
        if verdict:
            return verdict
    return None


@NEXT_MODE.case
def mode_thresholds(next_mode):
    """exactly at a threshold"""
    s = _SCHEDULES[1]
    for mode, turning, yaw_error in (
        ("straight", 0.9, 0.0),  # equal to turn_enter: not above, stays straight
        ("turn", 0.2, 0.0),  # equal to turn_exit: not above, leaves
        ("straight", 0.0, 1.5),
        ("align", 0.0, 0.4),
        ("straight", 0.95, 1.55),  # both above: align wins
    ):
        verdict = _mode_feedback(next_mode, mode, turning, yaw_error, s)
        if verdict:
            return verdict
    return None


@NEXT_MODE.case
def mode_align_off(next_mode):
    """the align mode disabled (align_enter None)"""
    s = _SCHEDULES[2]
    for mode, turning, yaw_error in (
        ("straight", 0.1, 3.0),
        ("turn", 0.6, 3.0),
        ("turn", 0.4, 3.0),
    ):
        verdict = _mode_feedback(next_mode, mode, turning, yaw_error, s)
        if verdict:
            return verdict
    return None


# -- 05.jerk_true ------------------------------------------------------------------------------

JERK_TRUE = Exercise(
    "05.jerk_true",
    "jerk in true units (eq. 15-16 fixed)",
    points=2,
    reference=jerk_true,
    forbidden=("mwnav.mission.metrics.jerk_true",),
)


def _jerk_feedback(jerk, f: np.ndarray, dt: float, what: str) -> str | None:
    got = jerk(f.copy(), dt)
    want = jerk_true(f, dt)
    if close(got, want, tol=1e-9):
        return None
    d2 = f[2:] - 2 * f[1:-1] + f[:-2]
    hint = "take the second difference f[t+1] - 2 f[t] + f[t-1], divide by dT**2, average |.|"
    if close(got, jerk_paper(f, dt), tol=1e-9):
        hint = (
            "that is eq. 15-16 as printed, where dT cancels; a second derivative divides the "
            "second difference by dT**2"
        )
    elif close(got, want * dt, tol=1e-9):
        hint = "you divided by dT once; a second derivative divides by dT**2"
    elif d2.size and close(got, np.mean(d2) / dt**2, tol=1e-9):
        hint = "average the absolute values: a positive and a negative kick must not cancel"
    elif d2.size and close(got, np.sum(np.abs(d2)) / dt**2 / len(f), tol=1e-9):
        hint = "average over the N - 2 interior samples that have a second difference, not all N"
    elif d2.size and close(got, np.sum(np.abs(d2)) / dt**2, tol=1e-9):
        hint = "that is the sum; the metric is the mean over the N - 2 interior samples"
    return f"for {what} (dT = {dt:g} s), yours is {got!r:.12}, the true jerk is {want:.6g}: {hint}."


@JERK_TRUE.case
def jerk_random(jerk):
    """a random velocity signal"""
    rng = np.random.default_rng(57)
    f = np.cumsum(rng.normal(0, 0.05, 40))
    return _jerk_feedback(jerk, f, 0.15, "a random velocity of 40 samples")


@JERK_TRUE.case
def jerk_kicks(jerk):
    """kicks of both signs"""
    f = np.array([0.0, 0.0, 0.5, 0.0, -0.5, 0.0, 0.0, 0.2])
    return _jerk_feedback(jerk, f, 0.2, "the velocity (0, 0, 0.5, 0, -0.5, 0, 0, 0.2) m/s")


@JERK_TRUE.case
def jerk_ramp(jerk):
    """a ramp sampled fast"""
    f = 0.3 * np.arange(12) ** 2 * 0.01  # constant acceleration: constant second difference
    return _jerk_feedback(jerk, f, 0.05, "a velocity growing as 0.003 t^2 per sample")


@JERK_TRUE.case
def jerk_short(jerk):
    """three samples or fewer"""
    for f in (np.array([0.4, 0.7]), np.array([1.0])):
        got = jerk(f.copy(), 0.1)
        if not close(got, 0.0):
            return (
                f"a signal of {len(f)} sample(s) has no second difference: return 0.0, yours "
                f"returned {got!r:.12}."
            )
    return _jerk_feedback(jerk, np.array([0.0, 1.0, 0.0]), 0.1, "three samples (0, 1, 0) m/s")


@JERK_TRUE.case
def jerk_bad_dt(jerk):
    """a step dT that is not positive"""
    for dt in (0.0, -0.1):
        try:
            got = jerk(np.array([0.0, 1.0, 0.0]), dt)
        except ValueError:
            continue
        return (
            f"with dT = {dt:g} s yours returned {got!r:.12}: raise ValueError for dT <= 0 (a "
            "sampling step must be positive; dividing by it gives nonsense)."
        )
    return None

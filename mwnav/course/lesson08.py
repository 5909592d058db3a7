"""Lesson 08's exercises: how sure is the robot of where it is, and is it honest about it?

``08.position_std``: the std in the most uncertain horizontal direction of a 2x2 position
covariance (what the navigator compares with its thresholds). ``08.nees``: the normalised
estimation error squared of a position error under its covariance (the filter's honesty check).
"""

from __future__ import annotations

import math

from mwnav.course.exercise import Exercise, close

__all__ = ["NEES", "POSITION_STD"]


def reference_position_std(cov) -> float:
    a, b, d = float(cov[0][0]), float(cov[0][1]), float(cov[1][1])
    top = 0.5 * (a + d) + math.sqrt(0.25 * (a - d) ** 2 + b * b)
    return math.sqrt(max(top, 0.0))


def reference_nees(error, cov) -> float:
    ex, ey = float(error[0]), float(error[1])
    a, b, d = float(cov[0][0]), float(cov[0][1]), float(cov[1][1])
    det = a * d - b * b
    return (ex * ex * d - 2 * ex * ey * b + ey * ey * a) / det


POSITION_STD = Exercise(
    "08.position_std",
    "the std in the most uncertain direction of a 2x2 covariance",
    points=2,
    reference=reference_position_std,
)


@POSITION_STD.case
def round_uncertainty(position_std):
    """diag(0.04, 0.04)"""
    got = position_std([[0.04, 0.0], [0.0, 0.04]])
    if not close(got, 0.2):
        return (
            f"for [[0.04, 0], [0, 0.04]] the std is 0.2 m in every direction, yours is {got}: "
            "a std is the square root of a variance."
        )
    return None


@POSITION_STD.case
def long_ellipse(position_std):
    """diag(0.09, 0.01)"""
    got = position_std([[0.09, 0.0], [0.0, 0.01]])
    if not close(got, 0.3):
        hint = (
            "that is the smaller axis: take the largest eigenvalue"
            if close(got, 0.1)
            else "the most uncertain direction is x here, with variance 0.09"
        )
        return f"for [[0.09, 0], [0, 0.01]] the answer is 0.3 m, yours is {got}: {hint}."
    return None


@POSITION_STD.case
def correlated(position_std):
    """a correlated covariance, both signs of the correlation"""
    for b in (0.04, -0.04):
        got = position_std([[0.05, b], [b, 0.05]])
        if not close(got, 0.3):
            return (
                f"for [[0.05, {b}], [{b}, 0.05]] the ellipse's long axis has variance "
                f"0.05 + |{b}| = 0.09, so 0.3 m; yours is {got}: the off-diagonal terms matter "
                "(eigenvalues of [[a, b], [b, d]]: (a+d)/2 +- sqrt(((a-d)/2)^2 + b^2))."
            )
    return None


NEES = Exercise(
    "08.nees",
    "the normalised estimation error squared of a position error",
    points=2,
    reference=reference_nees,
)


@NEES.case
def independent_axes(nees):
    """an error of (0.1, 0.2) under diag(0.01, 0.04)"""
    got = nees((0.1, 0.2), [[0.01, 0.0], [0.0, 0.04]])
    if not close(got, 2.0):
        return (
            f"an error of (0.1, 0.2) m with stds 0.1 and 0.2 m is one std on each axis, so the "
            f"NEES is 1 + 1 = 2; yours is {got}: e^T P^-1 e divides by the covariance."
        )
    return None


@NEES.case
def correlated_error(nees):
    """an error along and across a correlated ellipse"""
    cov = [[0.05, 0.04], [0.04, 0.05]]
    along, across = nees((0.1, 0.1), cov), nees((0.1, -0.1), cov)
    if not (close(along, 0.02 / 0.09) and close(across, 0.02 / 0.01)):
        return (
            f"with P = [[0.05, 0.04], [0.04, 0.05]], an error (0.1, 0.1) lies along the long "
            f"axis (NEES 0.222) and (0.1, -0.1) across it (NEES 2.0); yours are {along} and "
            f"{across}: invert the 2x2 matrix with its off-diagonal term, "
            "[[d, -b], [-b, a]] / (ad - b^2)."
        )
    return None

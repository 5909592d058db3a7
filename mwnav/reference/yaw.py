"""Yaw angles: wrapping, the paper's Algorithm 2, and unwrapping a reference towards the robot.

A yaw is an angle counter-clockwise from +x, in radians. Sensors report it wrapped to (-pi, pi],
but a controller that compares the robot's yaw with a reference yaw must not see the 2*pi jump at
+-pi: a robot at yaw = pi asked for yaw = -pi/2 would otherwise turn three quarters of a circle
clockwise (pi -> 0 -> -pi/2) instead of a quarter counter-clockwise (pi -> 3*pi/2). Section IV-C of
the paper fixes this with Algorithm 2 (:func:`fix_yaw`); :func:`unwrap_towards` is the general
version that the reference window uses (it works for any angles and on arrays).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["fix_yaw", "shift_turns_towards", "unwrap_towards", "wrap_to_pi"]

_TWO_PI = 2.0 * math.pi


def wrap_to_pi(angle: ArrayLike) -> float | np.ndarray:
    """Wrap angles to the interval (-pi, pi], the range of ``atan2``.

    Parameters
    ----------
    angle : float or array_like
        Angles in radians.

    Returns
    -------
    float or numpy.ndarray
        A float for a scalar input, else an array of the input's shape.

    Examples
    --------
    >>> wrap_to_pi(3 * np.pi / 2)
    -1.5707963...
    >>> wrap_to_pi(-np.pi)  # -pi and pi are the same heading; atan2 calls it pi
    3.14159...
    >>> wrap_to_pi(np.array([0.0, 2 * np.pi, 7.0]))
    array([0.        , 0.        , 0.71681469])
    """
    if isinstance(angle, float):  # a float or numpy float64, many times a tick: plain floats
        # Python's float % is numpy's np.mod to the bit (both fmod, then the divisor's sign).
        return -(((-float(angle) + math.pi) % _TWO_PI) - math.pi)
    a = np.asarray(angle, dtype=float)
    # Negate, wrap to [-pi, pi), negate back: the result lies in (-pi, pi] like atan2's.
    wrapped = -(np.mod(-a + math.pi, _TWO_PI) - math.pi)
    return float(wrapped) if wrapped.ndim == 0 else wrapped


def fix_yaw(yaw_cur: float, yaw_ref: float) -> tuple[float, float]:
    """Algorithm 2 of the paper, exactly as printed: fix yaw at +-pi and take the shorter turn.

    ::

        if yaw_ref == pi and yaw_cur < 0:     yaw_cur += 2*pi
        elif yaw_ref == -pi and yaw_cur > 0:  yaw_cur -= 2*pi
        if yaw_cur * yaw_ref < 0 and |yaw_cur - yaw_ref| > pi:
            if yaw_cur < 0: yaw_ref -= 2*pi
            else:           yaw_ref += 2*pi

    What it does: for inputs already wrapped to [-pi, pi] it returns a pair equal to the inputs
    modulo 2*pi whose difference is at most pi, so a controller minimising
    ``(yaw_cur - yaw_ref)**2`` turns the short way. The first branch handles a reference exactly
    at the discontinuity (a grid path heading -x has ``atan2(0, -1) == pi`` exactly); the second
    handles opposite signs more than pi apart by moving the reference a full turn towards the
    robot.

    What it does not do: the ``== pi`` tests are exact float comparisons, so a reference a hair
    off pi (after arithmetic) is left to the second branch, which still gives the short turn; it
    may move ``yaw_cur`` out of [-pi, pi] (the caller must then use the returned ``yaw_cur`` as the
    controller's state, not the sensor's); it assumes wrapped inputs and gives no guarantee for
    angles outside [-pi, pi]; it treats one reference, not a sequence, so consecutive references
    of a path can still differ by 2*pi from each other. :func:`unwrap_towards` covers those cases.

    Parameters
    ----------
    yaw_cur : float
        The robot's yaw (rad), expected in [-pi, pi].
    yaw_ref : float
        The reference yaw (rad), expected in [-pi, pi].

    Returns
    -------
    (float, float)
        ``(yaw_cur, yaw_ref)`` after the fix.

    Examples
    --------
    The paper's example: at yaw = pi, asked for -pi/2, the reference becomes 3*pi/2, a quarter
    turn counter-clockwise (the short way) instead of three quarters clockwise.

    >>> fix_yaw(np.pi, -np.pi / 2)
    (3.14159..., 4.71238...)

    A reference exactly at pi and the robot at -3 rad (just past -pi): the robot's yaw moves a
    turn up instead of the reference:

    >>> fix_yaw(-3.0, np.pi)
    (3.28318..., 3.14159...)

    Same signs: nothing to fix.

    >>> fix_yaw(0.5, 1.0)
    (0.5, 1.0)
    """
    yaw_cur = float(yaw_cur)
    yaw_ref = float(yaw_ref)
    pi = math.pi
    # Lines 1-4: a reference at the discontinuity itself.
    if yaw_ref == pi and yaw_cur < 0:
        yaw_cur = yaw_cur + 2 * pi
    elif yaw_ref == -pi and yaw_cur > 0:
        yaw_cur = yaw_cur - 2 * pi
    # Lines 5-10: opposite signs more than half a turn apart: take the shorter way round.
    if yaw_cur * yaw_ref < 0:
        if abs(yaw_cur - yaw_ref) > pi:
            if yaw_cur < 0:
                yaw_ref = yaw_ref - 2 * pi
            else:
                yaw_ref = yaw_ref + 2 * pi
    return yaw_cur, yaw_ref


def unwrap_towards(yaw_ref: ArrayLike, yaw_cur: ArrayLike) -> float | np.ndarray:
    """Shift reference yaws by whole turns (2*pi*k) so each lies within pi of ``yaw_cur``.

    Unlike :func:`fix_yaw` it accepts any angles (wrapped or not) and arrays, and it never moves
    the robot's yaw, only the reference.

    Parameters
    ----------
    yaw_ref : float or array_like
        Reference yaw(s), rad.
    yaw_cur : float or array_like
        The yaw(s) to come close to; broadcast against ``yaw_ref``.

    Returns
    -------
    float or numpy.ndarray
        ``yaw_ref + 2*pi*k`` with ``|result - yaw_cur| <= pi``.

    Examples
    --------
    >>> unwrap_towards(-np.pi / 2, np.pi)
    4.71238...
    >>> unwrap_towards(np.array([0.1, 6.4, -12.5]), 0.0)
    array([0.1       , 0.11681469, 0.06637061])
    """
    ref = np.asarray(yaw_ref, dtype=float)
    cur = np.asarray(yaw_cur, dtype=float)
    out = ref + _TWO_PI * np.round((cur - ref) / _TWO_PI)
    return float(out) if out.ndim == 0 else out


def shift_turns_towards(yaw: np.ndarray, yaw_robot: float) -> np.ndarray:
    """``yaw`` shifted as a whole by the number of turns that puts its first value within pi of
    ``yaw_robot``.

    Unlike :func:`unwrap_towards`, which moves each angle on its own, one shift for all keeps a
    continuous window continuous.

    Examples
    --------
    >>> shift_turns_towards(np.array([0.1, 0.5, 7.0]), 2 * np.pi)
    array([ 6.38318531,  6.78318531, 13.28318531])
    """
    return yaw + 2.0 * math.pi * round((yaw_robot - yaw[0]) / (2.0 * math.pi))

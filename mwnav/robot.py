"""The differential-drive robot: its parameters, the kinematic model of eq. 11 and its integrators.

One model serves both worlds: :func:`unicycle` and :func:`step` are written once and work on numpy
arrays (the simulator, tests) and on CasADi symbols (the MPC builds its NLP from the very same
lines), so the controller predicts exactly the motion the simulator integrates.

Two errata of the paper are fixed here (notebook 04 measures both; the README lists them all):

- eq. 14 prints RK4 as ``(k1 + 2 k2 + 3 k3 + k4) / 6`` with the *state* shifted by ``h/2`` and the
  *control* by ``k/2``; :func:`step` uses the classical method, ``(k1 + 2 k2 + 2 k3 + k4) / 6`` with
  ``x + h k1 / 2``, ``x + h k2 / 2``, ``x + h k3`` and the control held over the step;
- eq. 12 multiplies the angular speed by the *base diameter*; a wheel sits half the *wheel
  separation* from the centre, so :func:`wheel_speeds` uses ``wheel_separation / 2``.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from typing import Any

import numpy as np

from mwnav import checks

__all__ = ["DiffDrive", "unicycle", "step", "wheel_speeds", "body_velocity", "saturate"]

INTEGRATORS = ("rk4", "euler")


@dataclass(frozen=True)
class DiffDrive:
    """Parameters of a TIAGo Base-like differential-drive robot.

    Parameters
    ----------
    diameter : float
        Base diameter (m); the robot is a disc of this size for collisions.
    wheel_radius : float
        Wheel radius (m).
    wheel_separation : float
        Distance between the two wheel contact points (m).
    max_wheel_speed : float
        Largest wheel speed (rad/s) either wheel can turn, forwards or backwards.
    max_angular_speed : float
        Largest yaw rate (rad/s) the base is allowed, on top of the wheel limit.

    Examples
    --------
    >>> robot = mwnav.DiffDrive()
    >>> round(robot.max_speed, 3)
    1.0
    >>> mwnav.DiffDrive(wheel_radius=0)
    Traceback (most recent call last):
    ...
    mwnav.checks.InvalidSetting: DiffDrive.wheel_radius must be a finite real number > 0, got 0
    """

    diameter: float = 0.54
    wheel_radius: float = 0.0985
    wheel_separation: float = 0.4044
    max_wheel_speed: float = 10.15
    max_angular_speed: float = 2.0

    def __post_init__(self) -> None:
        for name in (
            "diameter",
            "wheel_radius",
            "wheel_separation",
            "max_wheel_speed",
            "max_angular_speed",
        ):
            checks.positive(getattr(self, name), f"DiffDrive.{name}")
        if self.wheel_separation > self.diameter:
            raise ValueError(
                f"DiffDrive.wheel_separation ({self.wheel_separation}) must not exceed the base "
                f"diameter ({self.diameter}): the wheels sit inside the base"
            )

    @property
    def max_speed(self) -> float:
        """Top linear speed (m/s): both wheels at ``max_wheel_speed``."""
        return self.wheel_radius * self.max_wheel_speed

    @property
    def max_turn_rate(self) -> float:
        """Top yaw rate (rad/s): the smaller of the wheel limit (turning in place) and the cap."""
        in_place = 2.0 * self.max_speed / self.wheel_separation
        return min(in_place, self.max_angular_speed)


def _is_symbolic(*values: Any) -> bool:
    # Without CasADi loaded there is no CasADi expression: the model then needs only numpy, and
    # the settings that name its integrators (the command line's choices) load no solver.
    ca = sys.modules.get("casadi")
    return ca is not None and any(isinstance(v, ca.SX | ca.MX | ca.DM) for v in values)


def unicycle(x: Any, u: Any) -> Any:
    """Kinematic model of eq. 11: ``(dx, dy, dyaw) = (v cos yaw, v sin yaw, w)``.

    Parameters
    ----------
    x : array_like or casadi.SX/MX, shape (3,)
        State ``(x, y, yaw)``.
    u : array_like or casadi.SX/MX, shape (2,)
        Control ``(v, w)``: linear (m/s) and angular (rad/s) speed.

    Returns
    -------
    numpy.ndarray or casadi expression, shape (3,)
        The state derivative, of the same kind as the inputs.

    Examples
    --------
    >>> mwnav.robot.unicycle(np.array([0.0, 0.0, np.pi / 2]), np.array([1.0, 0.5])).round(6)
    array([0. , 1. , 0.5])
    """
    if _is_symbolic(x, u):
        import casadi as ca

        return ca.vertcat(u[0] * ca.cos(x[2]), u[0] * ca.sin(x[2]), u[1])
    x, u = np.asarray(x, dtype=float), np.asarray(u, dtype=float)
    return np.array([u[0] * np.cos(x[2]), u[0] * np.sin(x[2]), u[1]])


def step(x: Any, u: Any, dt: float, method: str = "rk4") -> Any:
    """Advance the state by ``dt`` seconds with the control held constant.

    The same lines build the MPC's symbolic prediction and the numerical simulation.

    Parameters
    ----------
    x, u : array_like or casadi.SX/MX
        State ``(x, y, yaw)`` and control ``(v, w)``.
    dt : float
        Step length (s).
    method : {"rk4", "euler"}
        Classical fourth-order Runge-Kutta (not eq. 14 as printed) or explicit Euler.

    Returns
    -------
    numpy.ndarray or casadi expression, shape (3,)

    Examples
    --------
    A quarter turn on a circle of radius 1 m, in 10 steps:

    >>> x = np.zeros(3)
    >>> for _ in range(10):
    ...     x = mwnav.robot.step(x, [1.0, 1.0], np.pi / 20)
    >>> x.round(4)
    array([1.    , 1.    , 1.5708])
    """
    if method not in INTEGRATORS:
        raise ValueError(f"method must be one of {INTEGRATORS}, got {method!r}")
    if not _is_symbolic(x, u):
        x, u = np.asarray(x, dtype=float), np.asarray(u, dtype=float)
    k1 = unicycle(x, u)
    if method == "euler":
        return x + dt * k1
    k2 = unicycle(x + dt / 2 * k1, u)
    k3 = unicycle(x + dt / 2 * k2, u)
    k4 = unicycle(x + dt * k3, u)
    return x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def wheel_speeds(v: Any, w: Any, robot: DiffDrive | None = None) -> tuple[Any, Any]:
    """Wheel angular speeds (rad/s) that realise body speeds ``(v, w)`` (eq. 12, corrected).

    Each wheel sits ``wheel_separation / 2`` from the centre, not the base diameter of eq. 12.

    Examples
    --------
    >>> robot = mwnav.DiffDrive()
    >>> left, right = mwnav.robot.wheel_speeds(0.5, 1.0, robot)
    >>> round(float(left), 4), round(float(right), 4)
    (3.0234, 7.1289)
    """
    robot = DiffDrive() if robot is None else robot
    half = robot.wheel_separation / 2
    return (v - w * half) / robot.wheel_radius, (v + w * half) / robot.wheel_radius


def body_velocity(omega_left: Any, omega_right: Any, robot: DiffDrive | None = None) -> tuple:
    """Body speeds ``(v, w)`` from wheel angular speeds (rad/s); inverse of :func:`wheel_speeds`.

    Examples
    --------
    >>> robot = mwnav.DiffDrive()
    >>> v, w = mwnav.robot.body_velocity(*mwnav.robot.wheel_speeds(0.5, 1.0, robot), robot)
    >>> round(float(v), 6), round(float(w), 6)
    (0.5, 1.0)
    """
    robot = DiffDrive() if robot is None else robot
    r = robot.wheel_radius
    v = r * (omega_right + omega_left) / 2
    return v, r * (omega_right - omega_left) / robot.wheel_separation


def saturate(v: Any, w: Any, robot: DiffDrive | None = None) -> tuple[Any, Any]:
    """Scale ``(v, w)`` into the robot's limits, keeping the turn radius ``v / w``.

    Clipping each wheel alone would change the ratio of the wheel speeds and so the curvature of
    the motion; scaling both by one factor only slows the robot down along the same arc. The
    factor honours both ``max_wheel_speed`` and ``max_angular_speed``. Works on scalars and on
    numpy arrays (element-wise).

    Examples
    --------
    >>> robot = mwnav.DiffDrive()
    >>> v, w = mwnav.robot.saturate(2.0, 1.0, robot)
    >>> round(float(v / w), 6)
    2.0
    >>> left, right = mwnav.robot.wheel_speeds(v, w, robot)
    >>> round(float(max(abs(left), abs(right))), 2)
    10.15
    """
    robot = DiffDrive() if robot is None else robot
    if isinstance(v, float | int) and isinstance(w, float | int):
        # The simulator's case, every tick: plain numbers, the same arithmetic without arrays.
        left, right = wheel_speeds(float(v), float(w), robot)
        fastest = max(abs(left), abs(right))
        scale = min(1.0, robot.max_wheel_speed / fastest) if fastest > 0 else 1.0
        scale = min(scale, robot.max_angular_speed / abs(w)) if w != 0 else scale
        return scale * v, scale * w
    v, w = np.asarray(v, dtype=float), np.asarray(w, dtype=float)
    left, right = wheel_speeds(v, w, robot)
    fastest = np.maximum(np.abs(left), np.abs(right))
    with np.errstate(divide="ignore"):
        scale = np.minimum(1.0, robot.max_wheel_speed / fastest)
        scale = np.minimum(scale, robot.max_angular_speed / np.abs(w))
    scale = np.where(np.isfinite(scale), scale, 1.0)
    v, w = scale * v, scale * w
    return (float(v), float(w)) if v.ndim == 0 else (v, w)

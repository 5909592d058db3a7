"""Adaptive behaviour (paper Section IV-E): the feature switches of Table I and adaptive weights.

The paper's point about adaptive weights (IV-E1, and its criticism of schemes that retune at every
iteration): change the MPC's weights only when the situation really changes, so that the warm
start, the previous plan shifted by one step, stays close to the new solution. The schedule below
has three modes, each with its own weight set, and switches between them with hysteresis:

- ``"straight"``: no sharp turn ahead; a lower ``R11`` (linear-speed weight) lets the robot speed
  up along the path, as the paper suggests;
- ``"turn"``: the reference window turns sharply; a higher ``Q33`` (yaw) and a lower ``R22``
  (angular speed) make the robot turn decisively instead of cutting the corner;
- ``"align"``: the robot faces far from the path's direction (after a replan, at the start); the
  yaw dominates so it turns towards the path before driving on.

:class:`YawHoldSchedule` is the authors' own scheme (their code, not the paper's text): one weight
set while the yaw error is large, another once it is small, and a third, nearly free in speed,
once the yaw error has stayed small for ``hold_ticks`` ticks. :func:`paper_weights` converts that
code's weights, written for a model in its own units, to this package's SI units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import TYPE_CHECKING

import numpy as np

from mwnav import checks
from mwnav.reference.windows import heading_change
from mwnav.reference.yaw import wrap_to_pi

if TYPE_CHECKING:
    from mwnav.robot import DiffDrive

__all__ = [
    "Features",
    "WeightSchedule",
    "YawHoldSchedule",
    "AdaptiveWeights",
    "paper_weights",
    "PAPER_WEIGHTS",
]

Weights = tuple[float, float, float, float, float]
MODES = ("straight", "turn", "align")


@dataclass(frozen=True)
class Features:
    """The three switches of Table I.

    Examples
    --------
    >>> mwnav.Features(turn_correction=False).label
    'AR+AW'
    >>> len(mwnav.Features.combinations())
    8
    """

    adaptive_resolution: bool = True
    turn_correction: bool = True
    adaptive_weights: bool = True

    def __post_init__(self) -> None:
        for f in fields(self):
            checks.boolean(getattr(self, f.name), f"Features.{f.name}")

    @property
    def label(self) -> str:
        """Short name: the initials of the features that are on (``"none"`` when none is)."""
        parts = [
            tag
            for tag, on in (
                ("AR", self.adaptive_resolution),
                ("TC", self.turn_correction),
                ("AW", self.adaptive_weights),
            )
            if on
        ]
        return "+".join(parts) or "none"

    @classmethod
    def combinations(cls) -> list[Features]:
        """All eight combinations, in the row order of the paper's Table I."""
        # (adaptive resolution, turn correction, adaptive weights), as Table I lists them
        order = [(0, 0, 0), (0, 0, 1), (0, 1, 0), (1, 0, 0), (0, 1, 1), (1, 0, 1), (1, 1, 0)]
        return [cls(bool(a), bool(t), bool(w)) for a, t, w in [*order, (1, 1, 1)]]


def _weights(value: object, name: str, owner: str = "WeightSchedule") -> Weights:
    # (qx, qy, qyaw, rv, rw)
    return checks.reals(value, f"{owner}.{name}", size=5, lo=0)  # type: ignore[return-value]


@dataclass(frozen=True)
class WeightSchedule:
    """Weight sets ``(qx, qy, qyaw, rv, rw)`` per mode and the thresholds that switch them.

    A mode is entered when its measure rises above ``*_enter`` and left when it falls below
    ``*_exit`` (hysteresis: a measure hovering near one threshold does not make the weights
    chatter). ``turn`` measures the heading change along the reference window (rad), ``align``
    the yaw error between the robot and the window's first point (rad). ``align_enter=None``
    disables the align mode.
    """

    straight: Weights = (10.0, 10.0, 1.0, 0.3, 0.1)
    turn: Weights = (10.0, 10.0, 4.0, 1.0, 0.02)
    align: Weights = (2.0, 2.0, 8.0, 1.0, 0.02)
    turn_enter: float = 0.6
    turn_exit: float = 0.3
    align_enter: float | None = 1.2
    align_exit: float = 0.5

    def __post_init__(self) -> None:
        for name in MODES:
            object.__setattr__(self, name, _weights(getattr(self, name), name))
        pairs = [("turn_enter", "turn_exit")]
        if self.align_enter is not None:
            pairs.append(("align_enter", "align_exit"))
        for enter, leave in pairs:
            hi = checks.non_negative(getattr(self, enter), f"WeightSchedule.{enter}", unit="rad")
            lo = checks.non_negative(getattr(self, leave), f"WeightSchedule.{leave}", unit="rad")
            if not lo <= hi:
                raise checks.InvalidSetting(
                    f"WeightSchedule.{leave} must satisfy 0 <= {leave} <= {enter}, "
                    f"got {lo} and {hi}"
                )


# The authors' code (model units): fixed weights, and the adaptive ones by yaw error.
PAPER_WEIGHTS: dict[str, Weights] = {
    "fixed": (8190.0, 8190.0, 9990.0, 20.0, 190.0),
    "turning": (9190.0, 9190.0, 11990.0, 70.0, 600.0),
    "holding": (9190.0, 9190.0, 11990.0, 70.0, 1100.0),
    "settled": (7190.0, 7190.0, 9990.0, 0.001, 40.0),
    "fixed_no_resolution": (8190.0, 8190.0, 9990.0, 7.0, 190.0),  # AW and AR off: R1 = 7
    "no_turn_correction": (56190.0, 56190.0, 19990.0, 500.0, 30.0),  # TC off
}

_PAPER_SCALE = 10.0 / 8190.0  # a common factor: qx = 10 as in MPCConfig; it moves no minimum


def paper_weights(name: str, *, robot: DiffDrive | None = None) -> Weights:
    """One of the authors' weight sets (:data:`PAPER_WEIGHTS`) in SI: ``(qx, qy, qyaw, rv, rw)``.

    The authors' controller models the robot with ``wheel_rad = 1`` and ``rob_diam = 1`` and
    sends its (v, w) to the wheels through eq. 12 as printed, ``wheel = (v +- w * rob_diam) /
    wheel_rad``. So its v is the real one divided by the wheel radius r (about 10x), and its w the
    real one times ``L / (2 r)`` with L the wheel separation (about 2x): ``v_model = k_v v``,
    ``w_model = k_w w``. A control weight on ``(u_model - u_ref)^2`` is then ``R k^2`` on the SI
    speed: ``rv = R1 / r^2``, ``rw = R2 (L / 2r)^2``. Positions are metres and yaws radians in
    both, so Q is unchanged. Finally every weight is multiplied by one common factor (qx of the
    fixed set becomes 10, as in :class:`~mwnav.mpc.MPCConfig`), which changes no minimiser.

    Parameters
    ----------
    name : {"fixed", "turning", "holding", "settled", "fixed_no_resolution", "no_turn_correction"}
    robot : DiffDrive, optional
        Its ``wheel_radius`` and ``wheel_separation`` give ``k_v`` and ``k_w``.

    Examples
    --------
    >>> [round(w, 3) for w in mwnav.navigation.adaptive.paper_weights("fixed")]
    [10.0, 10.0, 12.198, 2.517, 0.978]
    """
    from mwnav.robot import DiffDrive

    if name not in PAPER_WEIGHTS:
        raise ValueError(f"unknown weight set {name!r}: choose one of {sorted(PAPER_WEIGHTS)}")
    robot = robot or DiffDrive()
    k_v = 1.0 / robot.wheel_radius
    k_w = robot.wheel_separation / (2.0 * robot.wheel_radius)
    qx, qy, qyaw, r1, r2 = PAPER_WEIGHTS[name]
    si = (qx, qy, qyaw, r1 * k_v**2, r2 * k_w**2)
    return tuple(_PAPER_SCALE * w for w in si)  # type: ignore[return-value]


@dataclass(frozen=True)
class YawHoldSchedule:
    """The authors' adaptive weights: switch on how long the yaw error has stayed small.

    Each tick the yaw error is the wrapped difference between the window's first reference yaw
    and the robot's. While it is at least ``tolerance`` the weights are ``turning`` (and the
    count restarts); below it they are ``holding`` until the error has stayed small for more
    than ``hold_ticks`` ticks, then ``settled`` (nearly no speed penalty: the robot runs).

    Examples
    --------
    >>> s = mwnav.navigation.adaptive.YawHoldSchedule.paper()
    >>> s.hold_ticks, s.tolerance, round(s.settled[3], 5)
    (90, 0.06, 0.00013)
    """

    turning: Weights = (10.0, 10.0, 4.0, 1.0, 0.02)
    holding: Weights = (10.0, 10.0, 4.0, 1.0, 0.1)
    settled: Weights = (10.0, 10.0, 1.0, 0.1, 0.05)
    tolerance: float = 0.06
    hold_ticks: int = 90

    def __post_init__(self) -> None:
        for name in ("turning", "holding", "settled"):
            object.__setattr__(self, name, _weights(getattr(self, name), name, "YawHoldSchedule"))
        checks.positive(self.tolerance, "YawHoldSchedule.tolerance", unit="rad")
        checks.integer(self.hold_ticks, "YawHoldSchedule.hold_ticks", lo=0)

    @classmethod
    def paper(cls, *, robot: DiffDrive | None = None) -> YawHoldSchedule:
        """The authors' sets and thresholds (0.06 rad, 90 ticks), in SI (:func:`paper_weights`)."""
        return cls(
            turning=paper_weights("turning", robot=robot),
            holding=paper_weights("holding", robot=robot),
            settled=paper_weights("settled", robot=robot),
        )


class AdaptiveWeights:
    """Pick the weights for each control tick from the reference window, with hysteresis.

    Parameters
    ----------
    schedule : WeightSchedule, optional

    Attributes
    ----------
    mode : str
        ``"straight"``, ``"turn"`` or ``"align"``.
    switches : int
        Mode changes so far; the weights change only then.

    Examples
    --------
    >>> aw = mwnav.AdaptiveWeights()
    >>> straight = np.column_stack([np.arange(10) * 0.2, np.zeros(10), np.zeros(10)])
    >>> aw.update(straight, np.zeros(3)) == aw.schedule.straight, aw.mode
    (True, 'straight')
    >>> corner = straight.copy(); corner[5:, 2] = np.pi / 2
    >>> aw.update(corner, np.zeros(3)) == aw.schedule.turn, aw.switches
    (True, 1)
    """

    def __init__(self, schedule: WeightSchedule | YawHoldSchedule | None = None) -> None:
        self.schedule = WeightSchedule() if schedule is None else schedule
        self.reset()

    def reset(self) -> None:
        """Back to the first mode (``"straight"``, or ``"holding"``) with no switch counted."""
        self.mode = "holding" if isinstance(self.schedule, YawHoldSchedule) else "straight"
        self.switches = 0
        self.small_yaw_ticks = 0

    @property
    def weights(self) -> Weights:
        """The weights of the current mode."""
        return getattr(self.schedule, self.mode)

    def update(self, x_ref_window: np.ndarray, pose: np.ndarray) -> Weights:
        """Update the mode from the reference window (N, 3) and the pose; return the weights."""
        window = np.asarray(x_ref_window, dtype=float)
        pose = np.asarray(pose, dtype=float)
        if window.ndim != 2 or window.shape[1] != 3 or len(window) == 0:
            raise ValueError(f"x_ref_window must have shape (N, 3), got {window.shape}")
        if pose.shape != (3,):
            raise ValueError(f"pose must have shape (3,), got {pose.shape}")
        # One sum for the window: a finite sum means finite entries (the check runs every tick).
        finite = math.isfinite(window.sum()) or np.isfinite(window).all()
        px, py, pose_yaw = pose.tolist()
        if not (finite and math.isfinite(px) and math.isfinite(py) and math.isfinite(pose_yaw)):
            raise ValueError("x_ref_window and pose must be finite")
        s = self.schedule
        yaw_error = abs(wrap_to_pi(float(window[0, 2]) - pose_yaw))
        if isinstance(s, YawHoldSchedule):
            return self._switch(self._yaw_hold_mode(s, yaw_error))
        turning = heading_change(window[:, 2])
        mode = self.mode
        if s.align_enter is not None and (
            yaw_error > s.align_enter or (mode == "align" and yaw_error > s.align_exit)
        ):
            mode = "align"
        elif turning > s.turn_enter or (mode == "turn" and turning > s.turn_exit):
            mode = "turn"
        else:
            mode = "straight"
        return self._switch(mode)

    def _yaw_hold_mode(self, s: YawHoldSchedule, yaw_error: float) -> str:
        if yaw_error >= s.tolerance:
            self.small_yaw_ticks = 0
            return "turning"
        self.small_yaw_ticks += 1
        return "settled" if self.small_yaw_ticks > s.hold_ticks else "holding"

    def _switch(self, mode: str) -> Weights:
        if mode != self.mode:
            self.mode = mode
            self.switches += 1
        return self.weights

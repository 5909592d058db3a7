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
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from mwnav.paths import heading_change

__all__ = ["Features", "WeightSchedule", "AdaptiveWeights"]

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
            if not isinstance(getattr(self, f.name), bool):
                raise ValueError(f"Features.{f.name} must be a bool, got {getattr(self, f.name)!r}")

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


def _weights(value: object, name: str) -> Weights:
    try:
        out = tuple(float(v) for v in value)  # type: ignore[attr-defined]
    except (TypeError, ValueError):
        raise ValueError(f"WeightSchedule.{name} must be 5 numbers, got {value!r}") from None
    if len(out) != 5 or not all(np.isfinite(out)) or min(out) < 0:
        raise ValueError(
            f"WeightSchedule.{name} must be 5 non-negative numbers (qx, qy, qyaw, rv, rw), "
            f"got {value!r}"
        )
    return out  # type: ignore[return-value]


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
            hi, lo = getattr(self, enter), getattr(self, leave)
            if not (np.isfinite(hi) and np.isfinite(lo) and 0 <= lo <= hi):
                raise ValueError(
                    f"WeightSchedule.{leave} must satisfy 0 <= {leave} <= {enter}, "
                    f"got {lo} and {hi}"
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

    def __init__(self, schedule: WeightSchedule | None = None) -> None:
        self.schedule = WeightSchedule() if schedule is None else schedule
        self.reset()

    def reset(self) -> None:
        """Back to ``"straight"`` with no switch counted."""
        self.mode = "straight"
        self.switches = 0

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
        if not (np.all(np.isfinite(window)) and np.all(np.isfinite(pose))):
            raise ValueError("x_ref_window and pose must be finite")
        s = self.schedule
        turning = heading_change(window[:, 2])
        yaw_error = abs((window[0, 2] - pose[2] + np.pi) % (2 * np.pi) - np.pi)
        mode = self.mode
        if s.align_enter is not None and (
            yaw_error > s.align_enter or (mode == "align" and yaw_error > s.align_exit)
        ):
            mode = "align"
        elif turning > s.turn_enter or (mode == "turn" and turning > s.turn_exit):
            mode = "turn"
        else:
            mode = "straight"
        if mode != self.mode:
            self.mode = mode
            self.switches += 1
        return self.weights

"""What crosses between the layers: cells, sensor readings, commands and the per-tick record.

This is the bottom module of the package: the simulator (:mod:`mwnav.sim`) produces
:class:`Observation` objects, the navigator consumes them and returns a :class:`Tick`, and
:func:`mwnav.simulate` appends the ticks. Neither side imports the other, only this module, so the
navigator cannot reach into the simulator's ground truth.

Examples
--------
>>> as_cell((3, 4))
(3, 4)
>>> as_cell((0.9, 0), name="start")
Traceback (most recent call last):
...
TypeError: start must be a pair of ints (i, j), got (0.9, 0): 0.9 is a float
>>> scan = LidarScan(np.array([0.0]), np.array([2.0]))
>>> obs = Observation(t=0.0, gps=(1.0, 1.0), imu_yaw=0.0, lidar=scan)
>>> obs.odometry is None
True
>>> Command(0.5, -0.1).v
0.5
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from mwnav.events import Event

__all__ = [
    "Cell",
    "Command",
    "LidarScan",
    "Observation",
    "StageClock",
    "StageTimes",
    "Tick",
    "TickLog",
    "as_cell",
    "finite_reading",
]

Cell = tuple[int, int]
"""A grid cell ``(i, j)``: column ``i`` (x), row ``j`` (y), both ints."""


def as_cell(value: object, *, name: str = "cell") -> Cell:
    """``value`` as a cell ``(i, j)`` of Python ints; the one rule for cells in mwnav.

    Ints (and numpy integers) only: a float, even ``1.0``, is refused rather than truncated, as
    are bools and anything that is not a pair.

    Parameters
    ----------
    value : object
        The candidate cell.
    name : str
        What the caller calls it, for the error message (``"start"``, ``"waypoints[3]"``).

    Raises
    ------
    TypeError
        Not a pair, or an element that is not an int.

    Examples
    --------
    >>> as_cell(np.array([2, 5]))
    (2, 5)
    >>> as_cell((True, 0), name="goal")
    Traceback (most recent call last):
    ...
    TypeError: goal must be a pair of ints (i, j), got (True, 0): True is a bool
    >>> as_cell((1, 2, 3))
    Traceback (most recent call last):
    ...
    TypeError: cell must be a pair of ints (i, j), got (1, 2, 3): 3 elements
    """
    if type(value) is tuple and len(value) == 2 and type(value[0]) is type(value[1]) is int:
        return value  # already a cell (the tick loop's case): nothing to convert
    if isinstance(value, str | bytes) or not isinstance(value, Sequence | np.ndarray):
        raise TypeError(f"{name} must be a pair of ints (i, j), got {value!r}")
    items = list(value)
    if len(items) != 2:
        raise TypeError(
            f"{name} must be a pair of ints (i, j), got {_short(value)}: {len(items)} elements"
        )
    for item in items:
        if isinstance(item, bool | np.bool_):
            raise TypeError(
                f"{name} must be a pair of ints (i, j), got {_short(value)}: {item} is a bool"
            )
        if not isinstance(item, int | np.integer):
            kind = type(item).__name__
            if isinstance(item, float | np.floating) and math.isnan(item):
                kind = "NaN"
            raise TypeError(
                f"{name} must be a pair of ints (i, j), got {_short(value)}: {item!r} is a {kind}"
            )
    return (int(items[0]), int(items[1]))


def _short(value: object, limit: int = 60) -> str:
    text = repr(tuple(value) if isinstance(value, np.ndarray) else value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


@dataclass(frozen=True, eq=False)
class LidarScan:
    """One scan: ray angles in the robot frame and the measured ranges (``inf`` = no return).

    Examples
    --------
    >>> scan = LidarScan(np.array([0.0, np.pi / 2]), np.array([2.0, np.inf]))
    >>> xs, ys = scan.points((1.0, 1.0, np.pi / 2))
    >>> xs.round(6), ys.round(6)
    (array([ 1., inf]), array([ 3., inf]))
    """

    angles: np.ndarray
    ranges: np.ndarray

    def __post_init__(self) -> None:
        if np.shape(self.angles) != np.shape(self.ranges) or np.ndim(self.angles) != 1:
            raise ValueError(
                f"LidarScan.angles and .ranges must be 1-D arrays of one length, got shapes "
                f"{np.shape(self.angles)} and {np.shape(self.ranges)}"
            )

    def points(self, pose: Iterable[float]) -> tuple[np.ndarray, np.ndarray]:
        """Hit points ``(xs, ys)`` in the world frame seen from ``pose = (x, y, yaw)``.

        Nothing is dropped: a ray without a return (``inf`` or NaN range) gives the point
        ``(inf, inf)``, so index ``k`` of the result always belongs to ray ``k``.
        """
        x, y, yaw = (float(p) for p in pose)
        theta = yaw + self.angles
        finite = np.isfinite(self.ranges)
        if finite.all():  # every ray returned: the same sums without the masks
            return x + self.ranges * np.cos(theta), y + self.ranges * np.sin(theta)
        r = np.where(finite, self.ranges, 0.0)
        xs = np.where(finite, x + r * np.cos(theta), np.inf)
        ys = np.where(finite, y + r * np.sin(theta), np.inf)
        return xs, ys


@dataclass(frozen=True, eq=False)
class Observation:
    """What the robot's sensors report at time ``t``.

    Any reading may be missing (``None``, a dropout); the navigator also treats NaN and inf
    values as dropouts.

    Attributes
    ----------
    t : float
        Simulated time (s).
    gps : (x, y) or None
        Measured position (m).
    imu_yaw : float or None
        Measured yaw (rad), wrapped to ``(-pi, pi]``.
    lidar : LidarScan
        The laser scan (``inf`` = no return).
    odometry : (v, w) or None
        The wheel motion measured over the last tick: linear (m/s) and angular (rad/s) velocity.
        ``None`` when the robot has no wheel encoders; the navigator then uses its last command.
    bumper : bool
        True when the base's bumper is pressed: a contact now or since the previous reading.
    """

    t: float
    gps: tuple[float, float] | None
    imu_yaw: float | None
    lidar: LidarScan
    odometry: tuple[float, float] | None = None
    bumper: bool = False


def finite_reading(value: object, size: int) -> tuple[float, ...] | None:
    """A sensor reading as ``size`` floats, or None for a dropout: None, NaN, inf, wrong shape.

    Examples
    --------
    >>> finite_reading((1, 2.5), 2), finite_reading((np.nan, 0.0), 2), finite_reading(None, 1)
    ((1.0, 2.5), None, None)
    """
    if value is None:
        return None
    # What the simulator sends, once per sensor per tick (floats, numpy's too): no array needed.
    if type(value) is tuple and len(value) == size and all(isinstance(v, float) for v in value):
        return tuple(float(v) for v in value) if all(map(math.isfinite, value)) else None
    if size == 1 and isinstance(value, float):
        return (float(value),) if math.isfinite(value) else None
    try:
        arr = np.asarray(value, dtype=float).reshape(size)
    except (TypeError, ValueError):
        return None
    return tuple(float(v) for v in arr) if np.isfinite(arr).all() else None


class Command(NamedTuple):
    """A velocity command: linear ``v`` (m/s) and angular ``w`` (rad/s)."""

    v: float
    w: float


@dataclass(frozen=True)
class StageTimes:
    """Wall-clock seconds one tick spent in each stage of the navigator."""

    estimation: float = 0.0
    mapping: float = 0.0
    planning: float = 0.0
    control: float = 0.0


class StageClock:
    """Wall-clock laps of one tick: each :meth:`lap` charges the time since the last to a stage.

    Examples
    --------
    >>> clock = StageClock()
    >>> clock.lap("mapping")
    >>> clock.times().mapping >= 0.0 and clock.times().control == 0.0
    True
    """

    def __init__(self) -> None:
        self._last = time.perf_counter()
        self._times = dict.fromkeys(("estimation", "mapping", "planning", "control"), 0.0)

    def lap(self, stage: str) -> None:
        now = time.perf_counter()
        self._times[stage] += now - self._last
        self._last = now

    def times(self) -> StageTimes:
        return StageTimes(**self._times)


@dataclass(frozen=True, eq=False)
class Tick:
    """What one navigator tick decided, returned by :meth:`mwnav.Navigator.step`.

    Attributes
    ----------
    t : float
        The observation's time (s).
    command : Command
        The velocity command for the next control period.
    pose, pose_std : ndarray, (float, float)
        The estimated pose ``(x, y, yaw)`` and its uncertainty: position std (m, the larger
        axis of the covariance ellipse) and yaw std (rad).
    target : Cell or None
        The waypoint (or goal) being driven to.
    path : ndarray, shape (M, 2), or None
        The reference path being tracked (the same object across ticks until a replan).
    window : ndarray, shape (N, 3), or None
        The references ``(x, y, yaw)`` given to the controller, None when it was not called.
    events : tuple of Event
        What this tick logged.
    solver_status : str or None
        The controller's status, None when it was not called (stopped, backing off, done).
    solver_success : bool or None
        Whether the solve succeeded; None when the controller was not called.
    solve_time : float
        Wall-clock seconds of the solve (0 without a solve).
    stages : StageTimes
        Wall-clock seconds per stage.
    done : bool
        True once the mission is over (goal reached, or given up: see the events).
    """

    t: float
    command: Command
    pose: np.ndarray
    pose_std: tuple[float, float] = (0.0, 0.0)
    target: Cell | None = None
    path: np.ndarray | None = None
    window: np.ndarray | None = None
    events: tuple[Event, ...] = ()
    solver_status: str | None = None
    solver_success: bool | None = None
    solve_time: float = 0.0
    stages: StageTimes = field(default_factory=StageTimes)
    done: bool = False


@dataclass(frozen=True, eq=False)
class TickLog:
    """A mission's ticks as arrays, one row per tick: ``log.solve_time`` plots in one line.

    Examples
    --------
    >>> ticks = [Tick(0.1 * k, Command(0.5, 0.0), np.zeros(3), solve_time=0.01) for k in range(3)]
    >>> log = TickLog.from_ticks(ticks)
    >>> log.t.round(2), log.v.tolist(), log.solved.tolist()
    (array([0. , 0.1, 0.2]), [0.5, 0.5, 0.5], [False, False, False])
    """

    t: np.ndarray
    v: np.ndarray
    w: np.ndarray
    pose: np.ndarray
    position_std: np.ndarray
    yaw_std: np.ndarray
    solved: np.ndarray
    solver_success: np.ndarray
    solve_time: np.ndarray
    estimation_time: np.ndarray
    mapping_time: np.ndarray
    planning_time: np.ndarray
    control_time: np.ndarray

    @classmethod
    def from_ticks(cls, ticks: Sequence[Tick]) -> TickLog:
        """Stack the ticks' scalar fields (the windows and events stay on the ticks)."""

        def column(get, dtype=float) -> np.ndarray:
            return np.array([get(tick) for tick in ticks], dtype=dtype)

        return cls(
            t=column(lambda k: k.t),
            v=column(lambda k: k.command.v),
            w=column(lambda k: k.command.w),
            pose=column(lambda k: k.pose).reshape(-1, 3),
            position_std=column(lambda k: k.pose_std[0]),
            yaw_std=column(lambda k: k.pose_std[1]),
            solved=column(lambda k: k.solver_status is not None, bool),
            solver_success=column(lambda k: bool(k.solver_success), bool),
            solve_time=column(lambda k: k.solve_time),
            estimation_time=column(lambda k: k.stages.estimation),
            mapping_time=column(lambda k: k.stages.mapping),
            planning_time=column(lambda k: k.stages.planning),
            control_time=column(lambda k: k.stages.control),
        )

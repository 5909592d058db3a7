"""What a mission leaves behind: the true trajectory, every tick's record, events and metrics.

:func:`mwnav.simulate` returns a :class:`MissionResult`; everything in it was recorded from the
simulator's truth (the trajectory, contacts) and the navigator's :class:`~mwnav.interfaces.Tick`
records, and it serialises to JSON for ``mwnav run --json``. :class:`TickRecorder`, the built-in
:class:`mwnav.MissionRecorder`, is what turns the ticks into it.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from mwnav.events import Event, EventKind
from mwnav.interfaces import Cell, Tick, TickLog
from mwnav.mission.metrics import (
    Metrics,
    cross_track_errors,
    jerk_paper,
    jerk_true,
    nearest_point_distances,
    rms,
)
from mwnav.world.grid import GridWorld

__all__ = ["MissionResult", "TickRecorder", "Trajectory"]


@dataclass(frozen=True)
class Trajectory:
    """The true pose and the executed velocities at every control tick."""

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray
    v: np.ndarray
    w: np.ndarray

    def to_dict(self) -> dict:
        return {k: np.round(getattr(self, k), 6).tolist() for k in ("t", "x", "y", "yaw", "v", "w")}


@dataclass
class MissionResult:
    """Everything a mission produced.

    Attributes
    ----------
    world : GridWorld
        The ground truth the simulator ran (for plots; the navigator never saw its obstacles).
    trajectory : Trajectory
        True pose and executed (v, w) per tick.
    references : ndarray, shape (K, 3)
        The first reference point (x, y, yaw) the MPC was given at each tick.
    cte : ndarray, shape (K,)
        Cross-track error per tick: the distance to the reference path active at that tick.
    paths : list of ndarray
        Every planned reference path, (M, 2) points each, in planning order.
    events : list of Event
        The typed log, simulator collisions included, sorted by time.
    order : list of tuple
        Cells reached in visit order.
    discovered : frozenset
        The cells the known map blocked from the LiDAR.
    metrics : Metrics
        The paper's metrics for this mission.
    times : dict
        Wall-clock seconds summed over the mission: ``estimation``, ``mapping``, ``planning``,
        ``mpc`` (the control stage), ``lidar`` (the simulator's sensors: the LiDAR cast and the
        GPS, IMU and odometry readings), ``physics``, ``loop`` (what the tick took besides those:
        the recorder, the Tick record) and ``wall``, and the number of ``ticks``.
    stage_log : dict of ndarray
        The same stages tick by tick (seconds, one entry per tick): ``estimation``, ``mapping``,
        ``planning``, ``control``, ``lidar``, ``physics`` and ``loop``; they add up to each tick's
        wall time. ``mwnav bench mission --stages`` takes medians and p95 of these.
    ticks : list of Tick
        The navigator's record of every tick; :attr:`log` has their scalar fields as arrays.
    """

    world: GridWorld
    trajectory: Trajectory
    references: np.ndarray
    cte: np.ndarray
    paths: list[np.ndarray]
    events: list[Event]
    order: list[Cell]
    discovered: frozenset
    metrics: Metrics
    times: dict[str, float] = field(default_factory=dict)
    stage_log: dict[str, np.ndarray] = field(default_factory=dict, repr=False)
    ticks: list[Tick] = field(default_factory=list, repr=False)

    @property
    def log(self) -> TickLog:
        """The ticks as arrays: ``plt.plot(r.log.t, r.log.solve_time)`` plots the solve times."""
        return TickLog.from_ticks(self.ticks)

    def events_of(self, kind: EventKind) -> list[Event]:
        """The events of one kind, in time order."""
        return [e for e in self.events if e.kind == kind]

    def to_dict(self, *, trajectory: bool = False) -> dict:
        """JSON-ready metrics and events (and the trajectory when asked)."""
        d = {
            "world": json.loads(self.world.to_json()),
            "metrics": self.metrics.to_dict(),
            "order": [list(c) for c in self.order],
            "discovered": sorted([list(c) for c in self.discovered]),
            "events": [e.to_dict() for e in self.events],
            "times": {k: round(v, 6) for k, v in self.times.items()},
        }
        if trajectory:
            d["trajectory"] = self.trajectory.to_dict()
        return d

    def to_json(self, *, trajectory: bool = False, indent: int | None = 2) -> str:
        """The result as JSON text (see :meth:`to_dict`)."""
        return json.dumps(self.to_dict(trajectory=trajectory), indent=indent)


_NAVIGATOR_STAGES = ("estimation", "mapping", "planning", "control")
_CHUNK = 512  # points per batch: (points x path segments x 2) floats stay a few MB


def _errors_to_paths(tracked: list[tuple[float, float, np.ndarray]]) -> tuple[np.ndarray, ...]:
    """Cross-track errors (to the segments, and to the points only) of each tracked position,
    the positions of one path in runs computed together."""
    cte, cte_points, start = [], [], 0
    while start < len(tracked):
        path, end = tracked[start][2], start + 1
        while end < len(tracked) and tracked[end][2] is path and end - start < _CHUNK:
            end += 1
        xy = np.array([row[:2] for row in tracked[start:end]], dtype=float)
        cte.append(cross_track_errors(xy, path))
        cte_points.append(nearest_point_distances(xy, path))
        start = end
    if not cte:
        return np.zeros(0), np.zeros(0)
    return np.concatenate(cte), np.concatenate(cte_points)


class TickRecorder:
    """The built-in :class:`mwnav.MissionRecorder`: the ticks and the truth into a result.

    Per tick it keeps the navigator's :class:`~mwnav.interfaces.Tick`, the true pose and
    velocities, the first reference and the cross-track error to the path then tracked; at the
    end it judges the mission against the world and computes the paper's metrics. One recorder
    records one mission.

    Examples
    --------
    >>> world = mwnav.GridWorld(3, (0, 0), (2, 0), [], [])
    >>> recorder = TickRecorder()
    >>> result = mwnav.simulate(world, recorder=recorder)
    >>> result.ticks is recorder.ticks, result.metrics.success
    (True, True)
    """

    def __init__(self) -> None:
        self.ticks: list[Tick] = []
        self._rows: list[tuple[float, ...]] = []
        self._laps: list[tuple[float, ...]] = []
        self._references: list[np.ndarray] = []
        # Where the robot truly was while tracking each path: the cross-track errors are
        # computed at the end, a path's ticks at once (the same floats as tick by tick).
        self._tracked: list[tuple[float, float, np.ndarray]] = []
        self._cte = self._cte_points = np.zeros(0)
        self._finished = False

    def record(self, tick: Tick, truth: Sequence[float], laps: Sequence[float]) -> None:
        """Keep one tick (see :meth:`mwnav.MissionRecorder.record`)."""
        if self._finished:
            raise RuntimeError("this TickRecorder has recorded a whole mission: use a new one")
        x, y = truth[1], truth[2]
        self._rows.append(tuple(truth))
        self._laps.append(tuple(laps))
        self.ticks.append(tick)
        if tick.window is not None and tick.path is not None:
            self._references.append(tick.window[0])
            self._tracked.append((x, y, tick.path))

    def result(
        self,
        world: GridWorld,
        *,
        dt: float,
        wall: float,
        collisions: Sequence[Event],
        timeout: Event | None = None,
    ) -> MissionResult:
        """The :class:`MissionResult` of the ticks recorded (see
        :meth:`mwnav.MissionRecorder.result`); a timeout is logged with the last tick."""
        ticks, self._finished = self.ticks, True
        self._cte, self._cte_points = _errors_to_paths(self._tracked)
        if timeout is not None and ticks:
            ticks[-1] = replace(ticks[-1], events=(*ticks[-1].events, timeout))
        end = self._laps[0][0] + wall if self._laps else 0.0
        result = self._result(world, list(collisions), dt, wall, self._stage_log(end))
        # The metrics as the paper most likely computed them (see mwnav.mission.metrics).
        commands = np.array([tuple(t.command) for t in ticks], dtype=float).reshape(-1, 2)
        metrics = replace(
            result.metrics,
            cte_rms_points=rms(np.asarray(self._cte_points)),
            jerk_linear_cmd=jerk_paper(commands[:, 0], dt),
            jerk_angular_cmd=jerk_paper(commands[:, 1], dt),
        )
        return replace(result, metrics=metrics)

    def _stage_log(self, end: float) -> dict[str, np.ndarray]:
        """Seconds per tick of every stage; ``loop`` is the tick's wall time that no stage took."""
        t = np.array(self._laps, dtype=float).reshape(-1, 4)
        # A tick lasts until the next one starts (the last until the loop ended).
        tick_wall = np.append(t[1:, 0], end) - t[:, 0] if len(t) else np.zeros(0)
        log = {
            name: np.array([getattr(tick.stages, name) for tick in self.ticks], dtype=float)
            for name in _NAVIGATOR_STAGES
        }
        log["lidar"] = t[:, 1] - t[:, 0]
        log["physics"] = t[:, 3] - t[:, 2]
        log["loop"] = tick_wall - sum(log.values())
        return log

    def _result(self, world, collisions, dt, wall, stage_log) -> MissionResult:
        ticks = self.ticks
        data = np.array(self._rows, dtype=float).reshape(-1, 6)
        trajectory = Trajectory(*(data[:, k] for k in range(6)))
        nav_events = [e for tick in ticks for e in tick.events]
        events = sorted(nav_events + collisions, key=lambda e: e.t)
        order = [e.cell for e in nav_events if e.kind == EventKind.WAYPOINT_REACHED]
        unreachable = [
            e.cell
            for e in nav_events
            if e.kind == EventKind.WAYPOINT_UNREACHABLE and e.cell not in order
        ]
        discovered: set[Cell] = set()
        for e in nav_events:
            if e.kind == EventKind.OBSTACLE_FOUND:
                discovered.add(e.cell)
            elif e.kind == EventKind.OBSTACLE_CLEARED:
                discovered.discard(e.cell)
        paths, seen = [], set()
        for tick in ticks:
            if tick.path is not None and id(tick.path) not in seen:
                seen.add(id(tick.path))
                paths.append(tick.path)
        goal_reached = bool(order) and order[-1] == world.goal
        # Judged against the ground truth: a waypoint skipped as "unreachable" that was in fact
        # reachable (a falsely blocked cell) is a failure, not an excuse.
        missed = set(world.waypoints) - set(world.unreachable()) - set(order)
        n = len(data)
        metrics = Metrics(
            cte_rms=rms(np.asarray(self._cte)),
            jerk_linear=jerk_paper(trajectory.v, dt),
            jerk_angular=jerk_paper(trajectory.w, dt),
            jerk_linear_true=jerk_true(trajectory.v, dt),
            jerk_angular_true=jerk_true(trajectory.w, dt),
            traversal_time=float(trajectory.t[-1]) if n else 0.0,
            control_hz=n / wall if wall > 0 else float("nan"),
            realtime_factor=float(trajectory.t[-1]) / wall if n and wall > 0 else float("nan"),
            collisions=len(collisions),
            reached=order,
            unreachable=unreachable,
            success=goal_reached and not collisions and not missed,
        )
        stage = {name: float(seconds.sum()) for name, seconds in stage_log.items()}
        times = {
            "estimation": stage["estimation"],
            "mapping": stage["mapping"],
            "planning": stage["planning"],
            "mpc": stage["control"],
            "lidar": stage["lidar"],
            "physics": stage["physics"],
            "loop": stage["loop"],
            "wall": wall,
            "ticks": float(n),
        }
        return MissionResult(
            world=world,
            trajectory=trajectory,
            references=np.array(self._references, dtype=float).reshape(-1, 3),
            cte=np.asarray(self._cte, dtype=float),
            paths=paths,
            events=events,
            order=order,
            discovered=frozenset(discovered),
            metrics=metrics,
            times=times,
            stage_log=stage_log,
            ticks=ticks,
        )

"""What a mission leaves behind: the true trajectory, every tick's record, events and metrics.

:func:`mwnav.simulate` returns a :class:`MissionResult`; everything in it was recorded from the
simulator's truth (the trajectory, contacts) and the navigator's :class:`~mwnav.interfaces.Tick`
records, and it serialises to JSON for ``mwnav run --json``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np

from mwnav.events import Event, EventKind
from mwnav.interfaces import Cell, Tick, TickLog
from mwnav.mission.metrics import Metrics
from mwnav.world.grid import GridWorld

__all__ = ["MissionResult", "Trajectory"]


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

"""The navigator: one control tick of the paper's stack, from sensor readings to a command.

The navigator is told the task (grid size, start, waypoints, goal) and sees only its sensors'
readings; it never touches the simulator or the world's obstacles. Each tick it runs the data flow
of ``DESIGN.md``:

1. mapping: LiDAR hits -> votes per cell -> newly blocked cells -> graph vertices removed;
2. if the map changed or a waypoint was reached: choose the next waypoint and plan a path to it;
3. the reference window (nearest path point, corrective-turn filter, yaw unwrapped near the robot);
4. the weights (fixed, or the adaptive schedule);
5. the MPC solve, with a safe fallback when the solver fails.

Stuck detection and recovery sit around step 5: when the robot makes no progress for a while it
stops, backs off and replans.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from mwnav.adaptive import AdaptiveWeights, Features, WeightSchedule
from mwnav.events import Event, EventKind
from mwnav.interfaces import Cell, Command, Observation, StageTimes, Tick
from mwnav.mapping import KnownMap, MapConfig, NoPath
from mwnav.mpc import MPC, MPCConfig
from mwnav.ordering import order_waypoints
from mwnav.paths import (
    PathConfig,
    ReferencePath,
    build_reference_path,
    nearest_index,
    point_window,
    reference_window,
    resample_window,
)
from mwnav.robot import DiffDrive
from mwnav.world import Task
from mwnav.yaw import wrap_to_pi

__all__ = ["Navigator", "NavigatorConfig"]


@dataclass(frozen=True)
class NavigatorConfig:
    """Settings of the navigator; every threshold of the loop lives here.

    Attributes
    ----------
    reach_tolerance : float
        A waypoint counts as reached when the robot's estimated position is this close to its
        cell centre, m.
    cruise_speed : float
        The reference linear velocity ``u_ref`` given to the MPC along the path, m/s.
    ordering_cost : {"euclidean", "path"}
        Cost between waypoints for the next-waypoint choice: straight-line distance (the paper)
        or the shortest-path length on the current known map.
    path, map : PathConfig, MapConfig
        Reference-path and known-map settings.
    schedule : WeightSchedule
        The adaptive weight schedule (used when ``Features.adaptive_weights`` is on).
    stuck_time, stuck_distance : float
        The robot is stuck when, for ``stuck_time`` seconds, it got no closer than
        ``stuck_distance`` to its target and its path progress did not advance.
    backoff_time, backoff_speed : float
        Recovery: drive backwards at ``backoff_speed`` (m/s, negative) for ``backoff_time`` s.
    max_fallbacks : int
        Consecutive solver failures served from the shifted previous plan before stopping.
    resample_window : bool
        Beyond the paper: space the MPC's reference points at ``cruise_speed * dt`` along the
        path instead of using consecutive path points (see :func:`mwnav.paths.resample_window`).
        Off by default, so that adaptive resolution has the paper's effect on the references.
    tracking : {"path", "point"}
        Path tracking (the paper's choice, default): the MPC tracks the next ``horizon`` path
        points. Point tracking (Section IV-D5, the alternative the paper argues against): only
        the next path point, held over the horizon (:func:`mwnav.paths.point_window`), so the
        reference speed is zero after the first stage and the robot slows at every point.
    point_radius : float
        Point tracking: a path point closer than this to the robot (m) is taken as passed.
    gps_gain, imu_gain : float
        Complementary filter of the pose estimate: each tick the pose is predicted from the last
        command (dead reckoning), then moved this fraction of the way towards the GPS position
        and the IMU yaw. 1 trusts the sensors fully (right for noise-free readings); with noisy
        ones, about 0.3 averages the noise down at the price of a small lag.
    """

    reach_tolerance: float = 0.25
    cruise_speed: float = 0.7
    ordering_cost: str = "euclidean"
    path: PathConfig = field(default_factory=PathConfig)
    map: MapConfig = field(default_factory=MapConfig)
    schedule: WeightSchedule = field(default_factory=WeightSchedule)
    stuck_time: float = 6.0
    stuck_distance: float = 0.05
    backoff_time: float = 1.0
    backoff_speed: float = -0.2
    max_fallbacks: int = 3
    resample_window: bool = False
    tracking: str = "path"
    point_radius: float = 0.1
    gps_gain: float = 1.0
    imu_gain: float = 1.0

    def __post_init__(self) -> None:
        for name in ("gps_gain", "imu_gain"):
            if not 0 < getattr(self, name) <= 1:
                raise ValueError(
                    f"NavigatorConfig.{name} must be in (0, 1], got {getattr(self, name)}"
                )
        positive = ("reach_tolerance", "cruise_speed", "stuck_time", "stuck_distance")
        for name in positive + ("backoff_time",):
            if not getattr(self, name) > 0:
                raise ValueError(
                    f"NavigatorConfig.{name} must be positive, got {getattr(self, name)}"
                )
        if self.tracking not in ("path", "point"):
            raise ValueError(
                f"NavigatorConfig.tracking must be 'path' or 'point', got {self.tracking!r}"
            )
        if not (math.isfinite(self.point_radius) and self.point_radius >= 0):
            raise ValueError(
                f"NavigatorConfig.point_radius must be >= 0 metres, got {self.point_radius!r}"
            )
        if self.ordering_cost not in ("euclidean", "path"):
            raise ValueError(
                f"NavigatorConfig.ordering_cost must be 'euclidean' or 'path', "
                f"got {self.ordering_cost!r}"
            )
        if self.backoff_speed >= 0:
            raise ValueError(
                f"NavigatorConfig.backoff_speed must be negative, got {self.backoff_speed}"
            )
        if self.max_fallbacks < 0:
            raise ValueError(
                f"NavigatorConfig.max_fallbacks must be >= 0, got {self.max_fallbacks}"
            )


class Navigator:
    """Drives the robot through ``task`` from its sensor readings alone.

    Parameters
    ----------
    task : Task
        What the robot is told: grid size, start, waypoints and goal (no obstacles).
    features : Features
        Table I's switches: adaptive resolution, turn correction, adaptive weights.
    method : str or callable
        Next-waypoint method for :func:`mwnav.order_waypoints`, or your own strategy: a callable
        ``strategy(start, waypoints, goal, cost) -> list`` returning the remaining waypoints in
        visiting order followed by the goal (only its first element is used).
    gamma : float
        Search-space limiting factor of the probabilistic method.
    mpc : MPCConfig
        The controller's settings.
    config : NavigatorConfig
        Thresholds of the loop.
    robot : DiffDrive
        The robot's parameters.
    seed : int
        Seeds the probabilistic method.
    controller : object, optional
        Replaces the MPC: anything with ``config.horizon``, ``solve(x0, x_ref, u_ref, weights)``
        returning an object with ``u``, ``success`` and ``status``, and ``reset()``.
    """

    def __init__(
        self,
        task: Task,
        *,
        features: Features | None = None,
        method: str | Callable = "exact",
        gamma: float = 2.0,
        mpc: MPCConfig | None = None,
        config: NavigatorConfig | None = None,
        robot: DiffDrive | None = None,
        seed: int = 0,
        controller=None,
    ) -> None:
        self.task = task
        self.features = features or Features()
        self.method = method
        self.gamma = gamma
        self.config = config or NavigatorConfig()
        self.robot = robot or DiffDrive()
        self.mpc = controller if controller is not None else MPC(mpc or MPCConfig(), self.robot)
        self.rng = np.random.default_rng(seed)
        protected = (task.start, task.goal, *task.waypoints)
        self.known_map = KnownMap(
            task.size, cell_size=task.cell_size, config=self.config.map, protected=protected
        )
        self.weights = AdaptiveWeights(self.config.schedule)
        self.remaining: list[Cell] = list(task.waypoints)
        self.reached: list[Cell] = []
        self.unreachable: list[Cell] = []
        self.events: list[Event] = []
        self.target: Cell | None = None
        self.path: ReferencePath | None = None
        self.paths: list[np.ndarray] = []
        self.progress = 0
        self.done = False
        self.window: np.ndarray | None = None
        self._pose = np.array([*task.center(task.start), 0.0])
        self._last_command = Command(0.0, 0.0)
        self._tick_events: list[Event] = []
        self._solve: tuple[str | None, bool | None, float] = (None, None, 0.0)
        self._window_this_tick: np.ndarray | None = None
        self._t = 0.0
        self._fallbacks = 0
        self._backoff_until = -1.0
        self._best = (math.inf, -1, 0.0)  # (distance to target, progress, time of last progress)

    # --- estimation ---------------------------------------------------------------------------
    def estimate_pose(self, observation, dt: float) -> np.ndarray:
        """Pose from GPS and IMU, fused with dead reckoning on the last command.

        A missing reading (a dropout) leaves the dead-reckoned value; see ``gps_gain``.
        """
        x, y, yaw = self._pose
        v, w = self._last_command
        yaw = yaw + w * dt
        x, y = x + v * dt * math.cos(yaw - w * dt / 2), y + v * dt * math.sin(yaw - w * dt / 2)
        if observation.imu_yaw is not None:
            yaw += self.config.imu_gain * float(wrap_to_pi(observation.imu_yaw - yaw))
        if observation.gps is not None:
            gx, gy = map(float, observation.gps)
            x, y = x + self.config.gps_gain * (gx - x), y + self.config.gps_gain * (gy - y)
        self._pose = np.array([x, y, float(wrap_to_pi(yaw))])
        return self._pose

    # --- one tick ---------------------------------------------------------------------------
    def step(self, observation: Observation, dt: float) -> Tick:
        """Run one control tick on ``observation`` and return what it decided.

        ``dt`` is the time since the previous tick, used only for dead reckoning and stuck timing.
        """
        self._t = float(observation.t)
        self._tick_events = []
        self._solve = (None, None, 0.0)
        clock = _StageClock()
        pose = self.estimate_pose(observation, dt)
        clock.lap("estimation")
        command = self._decide(observation, pose, clock)
        self._last_command = command
        return Tick(
            t=self._t,
            command=command,
            pose=pose.copy(),
            target=self.target,
            path=None if self.path is None else self.path.points,
            window=self._window_this_tick,
            events=tuple(self._tick_events),
            solver_status=self._solve[0],
            solver_success=self._solve[1],
            solve_time=self._solve[2],
            stages=clock.times(),
            done=self.done,
        )

    def _decide(self, observation: Observation, pose: np.ndarray, clock: _StageClock) -> Command:
        self._window_this_tick = None
        if self.done:
            return Command(0.0, 0.0)
        robot_cell = self._robot_cell(pose)

        xs, ys = observation.lidar.points(pose)
        newly_blocked = self.known_map.add_scan(pose[:2], xs, ys, robot_cell=robot_cell)
        for cell in sorted(newly_blocked):
            self._log(EventKind.OBSTACLE_FOUND, cell, "blocked on the known map")
        clock.lap("mapping")

        reached_now = self._check_reached(pose)
        if self.done:
            clock.lap("planning")
            return Command(0.0, 0.0)
        if self.path is None or reached_now or self._path_blocked(newly_blocked):
            self._replan(robot_cell, pose, reason="waypoint reached" if reached_now else "map")
        clock.lap("planning")
        if self.done or self.path is None:
            return Command(0.0, 0.0)

        if self._t < self._backoff_until:
            return Command(self.config.backoff_speed, 0.0)
        if self._is_stuck(pose):
            return self._recover(robot_cell, pose)

        command = self._control(pose)
        clock.lap("control")
        return command

    # --- pieces of the tick --------------------------------------------------------------
    def _robot_cell(self, pose: np.ndarray) -> Cell:
        i, j = self.task.cell_of(pose[0], pose[1])
        n = self.task.size - 1
        return (min(max(i, 0), n), min(max(j, 0), n))

    def _check_reached(self, pose: np.ndarray) -> bool:
        """Mark every remaining waypoint (the goal only when it is the last) within tolerance."""
        reached = False
        tol = self.config.reach_tolerance
        for cell in list(self.remaining):
            if math.dist(pose[:2], self.task.center(cell)) < tol:
                self.remaining.remove(cell)
                self.reached.append(cell)
                self._log(EventKind.WAYPOINT_REACHED, cell, f"{len(self.reached)} reached")
                reached = True
        if not self.remaining and math.dist(pose[:2], self.task.center(self.task.goal)) < tol:
            self.reached.append(self.task.goal)
            self._log(EventKind.WAYPOINT_REACHED, self.task.goal, "goal reached")
            self.done = True
            reached = True
        return reached

    def _path_blocked(self, newly_blocked: set[Cell]) -> bool:
        # The paper replans whenever the map changes. With straight-line ordering costs we keep
        # the target until it is reached or a new obstacle cuts its path (re-choosing from
        # wherever the robot happens to be would only make it switch targets mid-way);
        # path-length costs depend on the whole map, so with them every change replans.
        if not newly_blocked or self.path is None or self.config.ordering_cost == "path":
            return bool(newly_blocked)
        return any(cell in newly_blocked for cell in self.path.cells)

    def _drop_unreachable(self, robot_cell: Cell) -> None:
        for cell in list(self.remaining):
            if not self.known_map.is_reachable(robot_cell, cell):
                self.remaining.remove(cell)
                self.unreachable.append(cell)
                self._log(EventKind.WAYPOINT_UNREACHABLE, cell, "walled in on the known map")

    def _replan(self, robot_cell: Cell, pose: np.ndarray, reason: str) -> None:
        self._drop_unreachable(robot_cell)
        goal = self.task.goal
        if not self.known_map.is_reachable(robot_cell, goal):
            self._log(EventKind.WAYPOINT_UNREACHABLE, goal, "the goal is walled in: mission ends")
            self.unreachable.append(goal)
            self.done = True
            self.path = None
            return
        cost = self.known_map.path_cost() if self.config.ordering_cost == "path" else "euclidean"
        if callable(self.method):
            order = list(self.method(robot_cell, list(self.remaining), goal, cost))
        else:
            order = order_waypoints(
                robot_cell, self.remaining, goal, method=self.method, cost=cost,
                gamma=self.gamma, rng=self.rng,
            )  # fmt: skip
        self.target = order[0]
        try:
            cells = self.known_map.shortest_path(robot_cell, self.target)
        except NoPath as err:  # cannot happen after _drop_unreachable; kept as a safe guard
            self._log(EventKind.WAYPOINT_UNREACHABLE, self.target, str(err))
            self.remaining.remove(self.target)
            self.unreachable.append(self.target)
            return self._replan(robot_cell, pose, reason)
        self.path = build_reference_path(
            cells,
            cell_size=self.task.cell_size,
            config=self.config.path,
            adaptive=self.features.adaptive_resolution,
            start_yaw=float(pose[2]),
        )
        self.paths.append(self.path.points)
        self.progress = 0
        self._best = (math.inf, -1, self._t)
        self._log(EventKind.REPLANNED, self.target, f"{reason}: {len(cells)} cells to target")

    def _control(self, pose: np.ndarray) -> Command:
        horizon = self.mpc.config.horizon
        self.progress = nearest_index(self.path, pose[:2], min_index=self.progress)
        if self.config.tracking == "point":  # Section IV-D5: only the next point, held
            window = point_window(
                self.path,
                pose,
                horizon,
                start_index=self._first_point_ahead(pose),
                advance_within=self.config.point_radius,
            )
        else:
            window = reference_window(
                self.path,
                pose,
                4 * horizon if self.config.resample_window else horizon,
                start_index=self._first_point_ahead(pose),
                turn_correction=self.features.turn_correction,
                threshold=self.config.path.turn_threshold,
            )
        if self.config.resample_window and self.config.tracking == "path":
            spacing = self.config.cruise_speed * self.mpc.config.dt
            window = resample_window(window, spacing, horizon)
        self.window = self._window_this_tick = window
        # Reference speed along distinct points, zero where the window is padded with its end,
        # and scaled down while the robot faces away from the path: asking for cruise speed
        # while it still has to turn makes it swing wide through the corner into the obstacles.
        moving = np.r_[True, np.any(np.diff(window[:, :2], axis=0) != 0, axis=1)]
        facing = max(0.0, math.cos(float(wrap_to_pi(window[0, 2] - pose[2]))))
        u_ref = np.zeros((horizon, 2))
        u_ref[:, 0] = np.where(moving, self.config.cruise_speed * facing, 0.0)
        weights = self.weights.update(window, pose) if self.features.adaptive_weights else None
        tic = time.perf_counter()
        solution = self.mpc.solve(pose, window, u_ref, weights=weights)
        self._solve = (str(solution.status), bool(solution.success), time.perf_counter() - tic)
        if solution.success:
            self._fallbacks = 0
            return Command(float(solution.u[0, 0]), float(solution.u[0, 1]))
        self._fallbacks += 1
        if self._fallbacks > self.config.max_fallbacks:
            self._log(EventKind.SOLVER_FALLBACK, None, f"{solution.status}: stopping")
            return Command(0.0, 0.0)
        self._log(EventKind.SOLVER_FALLBACK, None, f"{solution.status}: shifted previous plan")
        return Command(float(solution.u[0, 0]), float(solution.u[0, 1]))

    def _first_point_ahead(self, pose: np.ndarray) -> int:
        """The nearest path point, or the one after it once the robot has passed it.

        The window's first point is the reference for the *next* predicted state; a point behind
        the robot would ask the MPC to back up, and the nearest point flipping between just
        behind and just ahead makes the speed oscillate from tick to tick.
        """
        points, k = self.path.points, self.progress
        if k + 1 < len(points) and np.dot(points[k + 1] - points[k], pose[:2] - points[k]) > 0:
            return k + 1
        return k

    def _is_stuck(self, pose: np.ndarray) -> bool:
        distance = math.dist(pose[:2], self.task.center(self.target))
        best_distance, best_progress, since = self._best
        if distance < best_distance - self.config.stuck_distance or self.progress > best_progress:
            self._best = (min(distance, best_distance), self.progress, self._t)
            return False
        return self._t - since > self.config.stuck_time

    def _recover(self, robot_cell: Cell, pose: np.ndarray) -> Command:
        self._log(EventKind.STUCK, robot_cell, f"no progress for {self.config.stuck_time:.1f} s")
        self._log(EventKind.RECOVERY, robot_cell, "stop, back off, replan")
        self._backoff_until = self._t + self.config.backoff_time
        self.mpc.reset()
        self._replan(robot_cell, pose, reason="recovery")
        return Command(0.0, 0.0)

    def _log(self, kind: EventKind, cell: Cell | None, detail: str) -> None:
        event = Event(self._t, kind, cell, detail)
        self.events.append(event)
        self._tick_events.append(event)


class _StageClock:
    """Wall-clock laps of one tick: each :meth:`lap` charges the time since the last to a stage."""

    def __init__(self) -> None:
        self._last = time.perf_counter()
        self._times = dict.fromkeys(("estimation", "mapping", "planning", "control"), 0.0)

    def lap(self, stage: str) -> None:
        now = time.perf_counter()
        self._times[stage] += now - self._last
        self._last = now

    def times(self) -> StageTimes:
        return StageTimes(**self._times)

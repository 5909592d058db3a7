"""The navigator: one control tick of the paper's stack, from sensor readings to a command.

The navigator is told the task (grid size, start, waypoints, goal) and sees only its sensors'
readings; it never touches the simulator or the world's obstacles. Each tick:

0. estimation: odometry, GPS and IMU -> the pose and its uncertainty (an EKF, outliers gated);
1. mapping: the LiDAR scan from that pose -> occupancy evidence -> cells blocked or freed;
2. if the map changed or a waypoint was reached: choose the next waypoint and plan a path to it;
   a target that looks walled in is given up only once the walls are confirmed, else the robot
   goes to look at the suspect cell first (:mod:`mwnav.mapping.reachability`);
3. the reference window (nearest path point, corrective-turn filter, yaw unwrapped near the robot);
4. the weights (fixed, or the adaptive schedule);
5. the MPC solve; a failed or raising solve falls back to the previous plan, then stops.

Around step 5 sit the safeguards: stuck detection with a recovery that backs off only into free
space (:mod:`mwnav.navigation.recovery`), and bounded numbers of recoveries and failed solves,
after which
the mission ends with an event that says why. :meth:`Navigator.step` returns a ``Tick``.
"""

from __future__ import annotations

import math
import time

import numpy as np

from mwnav.contracts import (
    Controller,
    Estimator,
    OrderingStrategy,
    check_contract,
    check_controller,
)
from mwnav.estimation import FilterEstimator, PassThrough, position_std
from mwnav.events import Event, EventKind
from mwnav.interfaces import Cell, Command, Observation, StageClock, Tick
from mwnav.mapping.known_map import KnownMap
from mwnav.mpc import MPC, MPCConfig
from mwnav.navigation.adaptive import AdaptiveWeights, Features
from mwnav.navigation.authors import authors_references, known_map_options, tied_mpc
from mwnav.navigation.config import NavigatorConfig
from mwnav.navigation.recovery import backoff_is_free
from mwnav.navigation.safety import FaultGuard
from mwnav.navigation.targets import TargetPlanner, rejoin_point
from mwnav.reference.windows import (
    nearest_index,
    point_window,
    project_onto_path,
    reference_window,
    resample_window,
)
from mwnav.reference.yaw import wrap_to_pi
from mwnav.robot import DiffDrive
from mwnav.world.grid import Task

__all__ = ["Navigator", "NavigatorConfig", "navigation_mpc"]


def navigation_mpc() -> MPCConfig:
    """The navigator's default controller: multiple shooting solved by real-time iteration.

    One Gauss-Newton step per tick from the shifted previous solution (RTI, :mod:`mwnav.mpc.rti`)
    instead of IPOPT to convergence: on random worlds nobody tuned on it was as safe (no
    contact) and as accurate (CTE RMS about 0.04 m with the resampled reference window), at
    several times the speed, so missions run well above real time.

    Examples
    --------
    >>> navigation_mpc().solver
    'rti'
    """
    return MPCConfig(solver="rti")


class Navigator:
    """Drives the robot through ``task`` from its sensor readings alone.

    Parameters
    ----------
    task : Task
        What the robot is told: grid size, start, waypoints and goal (no obstacles).
    features : Features
        Table I's switches: adaptive resolution, turn correction, adaptive weights.
    method : str or OrderingStrategy
        Next-waypoint method for :func:`mwnav.order_waypoints`, or your own strategy
        (:class:`mwnav.OrderingStrategy`): a callable ``strategy(start, waypoints, goal, cost)``
        returning the remaining waypoints in visiting order followed by the goal (only its first
        element is used); ``cost`` is always a function of two cells.
    gamma : float, optional
        Search-space limiting factor of the probabilistic method (default 2); a strategy
        callable takes no options, so it is refused with one.
    mpc : MPCConfig
        The controller's settings (default :func:`navigation_mpc`).
    config : NavigatorConfig
        Thresholds of the loop.
    robot : DiffDrive
        The robot's parameters.
    seed : int, optional
        Seeds the probabilistic method and the heuristic's restarts (default 0); refused with a
        strategy callable, like ``gamma``.
    controller : Controller, optional
        Replaces the MPC (:class:`mwnav.Controller`: ``horizon``, ``dt``, ``reset()`` and
        ``solve(x0, x_ref, u_ref, weights=None)``); giving ``mpc`` too is a ValueError.
    estimator : Estimator, optional
        Replaces the pose estimator that ``config.estimation`` names (:class:`mwnav.Estimator`:
        ``step(observation, dt) -> (pose, cov)``). If it has a method ``commanded(command)``,
        it is told every command sent to the wheels.
    """

    def __init__(
        self,
        task: Task,
        *,
        features: Features | None = None,
        method: str | OrderingStrategy = "auto",
        gamma: float | None = None,
        mpc: MPCConfig | None = None,
        config: NavigatorConfig | None = None,
        robot: DiffDrive | None = None,
        seed: int | None = None,
        controller: Controller | None = None,
        estimator: Estimator | None = None,
    ) -> None:
        self.task = task
        self.features = features or Features()
        self.config = config or NavigatorConfig()
        self.robot = robot or DiffDrive()
        if controller is not None:
            self.mpc = check_controller(controller)
            if mpc is not None:
                raise ValueError("give controller= (yours) or mpc= (the MPC's settings), not both")
        else:  # the authors' ties of the settings to Table I's switches, then the MPC
            settings = tied_mpc(self.config, self.features, mpc or navigation_mpc())
            self.mpc = MPC(settings, self.robot)
        if estimator is not None:
            check_contract(estimator, Estimator, "estimator")
        self.known_map = KnownMap(task.size, **known_map_options(task, self.config))
        self.planner = TargetPlanner(
            task, self.known_map, self.config, method=method, gamma=gamma, seed=seed, log=self._log
        )
        self.planner.adaptive_resolution = self.features.adaptive_resolution
        self.weights = AdaptiveWeights(self.config.schedule)
        self.events: list[Event] = []
        self.progress = 0
        self.window: np.ndarray | None = None
        self._pose = np.array([*task.center(task.start), 0.0])
        self._t = 0.0
        self._tick_events: list[Event] = []
        self._solve: tuple[str | None, bool | None, float] = (None, None, 0.0)
        self._failing_since: float | None = None
        self._fallbacks = self._recoveries = 0
        self._plan: tuple[np.ndarray, int] | None = None  # last good controls and their age
        self._manoeuvre: tuple[float, Command] | None = None  # (until, command): back-off, turn
        self._best = (math.inf, -1, 0.0)  # (distance to target, progress, time of last progress)
        self._radius = self.robot.diameter / 2
        self.safety = FaultGuard(task, self.config, self.robot, log=self._log, reset=self.mpc.reset)
        self.estimator: Estimator = estimator if estimator is not None else self._estimator()
        self._commanded = getattr(self.estimator, "commanded", None)

    # --- the planner's state, for lessons and plots -------------------------------------------
    @property
    def target(self) -> Cell | None:
        """The cell being driven to (a waypoint, the goal, or a look-out cell)."""
        return self.planner.target

    @property
    def path(self):
        """The :class:`~mwnav.reference.paths.ReferencePath` being tracked, or None."""
        return self.planner.path

    @property
    def reached(self) -> list[Cell]:
        return self.planner.reached

    @property
    def unreachable(self) -> list[Cell]:
        return self.planner.unreachable

    @property
    def remaining(self) -> list[Cell]:
        return self.planner.remaining

    @property
    def paths(self) -> list[np.ndarray]:
        return self.planner.paths

    @property
    def done(self) -> bool:
        return self.planner.done

    # --- one tick ---------------------------------------------------------------------------
    def step(self, observation: Observation, dt: float) -> Tick:
        """Run one control tick on ``observation`` and return what it decided.

        ``dt`` is the time since the previous tick, used for the prediction and stuck timing.
        """
        self._t = float(observation.t)
        self._tick_events = []
        self._solve = (None, None, 0.0)
        self.window = None
        clock = StageClock()
        pose, pose_std = self.estimate_pose(observation, dt)
        clock.lap("estimation")
        command = Command(0.0, 0.0) if self.done else self._guard(observation, pose, pose_std)
        if command is None:
            command = self.safety.limit_speed(self._decide(observation, pose, pose_std, clock))
        if self._commanded is not None:
            self._commanded(command)
        return Tick(
            t=self._t,
            command=command,
            pose=pose.copy(),
            pose_std=pose_std,
            target=self.target,
            path=None if self.path is None else self.path.points,
            window=self.window,
            events=tuple(self._tick_events),
            solver_status=self._solve[0],
            solver_success=self._solve[1],
            solve_time=self._solve[2],
            stages=clock.times(),
            done=self.done,
        )

    def estimate_pose(self, observation: Observation, dt: float) -> tuple[np.ndarray, tuple]:
        """The pose estimate and its ``(position std, yaw std)`` after this observation."""
        out = self.estimator.step(observation, dt)
        try:
            pose, cov = out
            pose = np.asarray(pose, dtype=float).reshape(3)
            cov = np.asarray(cov, dtype=float).reshape(3, 3)
        except (TypeError, ValueError):
            raise TypeError(
                f"estimator {type(self.estimator).__name__}.step must return (pose [x, y, yaw], "
                f"3x3 covariance), got {type(out).__name__}"
            ) from None
        self._pose = pose
        p00, p01, p11, p22 = (float(cov[i, j]) for i, j in ((0, 0), (0, 1), (1, 1), (2, 2)))
        return pose, (position_std(p00, p01, p11), math.sqrt(max(p22, 0.0)))

    def _estimator(self) -> Estimator:
        """The estimator ``config.estimation`` names, from the known start."""
        if self.config.estimation == "raw":
            return PassThrough(start=tuple(self._pose))
        monitor = self.safety.integrity  # with it on: trust the known start, check the GPS bias
        return FilterEstimator(
            self.config.estimator,
            start=tuple(self._pose[:2]),
            start_std=None if monitor is None else monitor.config.start_std,
            gps_check=None if monitor is None else monitor.correct_gps,
            log=self._log,
            gps_floor=None if monitor is None else (lambda: monitor.bias_std),
        )

    def _decide(
        self, observation: Observation, pose: np.ndarray, pose_std: tuple, clock: StageClock
    ) -> Command:
        robot_cell = self._robot_cell(pose)
        xs, ys = observation.lidar.points(pose)
        change = self.known_map.update(pose[:2], xs, ys, robot_cell=robot_cell, pose_std=pose_std)
        for cell in sorted(change.blocked):
            self._log(EventKind.OBSTACLE_FOUND, cell, "blocked on the known map")
        for cell in sorted(change.freed):
            self._log(EventKind.OBSTACLE_CLEARED, cell, "seen through: freed on the known map")
        clock.lap("mapping")

        replanned = self.planner.update(robot_cell, pose, self._t, change)
        clock.lap("planning")
        if replanned:
            self._best, self._recoveries = (math.inf, -1, self._t), 0
            self.progress = 0
        if self.done:
            return Command(0.0, 0.0)
        look = self.planner.look_turn(pose, self._t)
        if look is not None:
            return Command(0.0, look)
        if self.path is None:
            return Command(0.0, 0.0)
        if self._manoeuvre is not None and self._t < self._manoeuvre[0]:
            return self._manoeuvre[1]
        self._manoeuvre = None
        if self._failing_since is None and self._is_stuck(pose):
            return self._recover(robot_cell, pose, xs, ys)
        command = self._control(pose)
        clock.lap("control")
        return command

    def _guard(self, observation: Observation, pose: np.ndarray, pose_std: tuple) -> Command | None:
        """The fault guard's command (stop, move away; :mod:`mwnav.navigation.safety`) or None."""
        verdict = self.safety.check(self._t, observation, pose, pose_std[0], target=self.target,
                                    planner=self.planner, known_map=self.known_map)  # fmt: skip
        if verdict.reset is not None:  # a contact's way out or a wait is no lack of progress
            self._best, self._plan = (math.inf, -1, verdict.reset), None
        return verdict.command

    # --- pieces of the tick --------------------------------------------------------------
    def _robot_cell(self, pose: np.ndarray) -> Cell:
        n, c = self.task.size - 1, self.task.cell_size
        return (min(max(int(pose[0] // c), 0), n), min(max(int(pose[1] // c), 0), n))

    def _control(self, pose: np.ndarray) -> Command:
        horizon = self.mpc.horizon
        yaw = float(pose[2]) if self.config.nearest_by == "xyyaw" else None
        self.progress = nearest_index(self.path, pose[:2], min_index=self.progress, yaw=yaw)
        start = self._first_point_ahead(pose)
        if self.config.tracking == "point":  # Section IV-D5: only the next point, held
            window = point_window(
                self.path, pose, horizon, start_index=start, advance_within=self.config.point_radius
            )
        else:
            window = reference_window(
                self.path,
                pose,
                4 * horizon if self.config.resample_window else horizon,
                start_index=start,
                turn_correction=self.features.turn_correction,
                threshold=self.config.path.turn_threshold,
            )
            if self.config.resample_window:
                # Measured from the robot's own place on the path, not from the next path point:
                # that point jumps as the robot passes it, and the speed asked for with it.
                spacing = self.config.cruise_speed * self.mpc.dt
                here = project_onto_path(self.path.points, self.progress, pose[:2])
                heading = float(window[0, 2])
                lead = rejoin_point(pose, here, heading, self.known_map, radius=self._radius)
                # Resampled from [lead-in (off the centre line: back to it first, targets.py),
                # here, the window], filled in place (np.vstack costs more on a few rows).
                first = 1 if lead is None else 2
                rows = np.empty((len(window) + first, 3))
                rows[first:] = window
                rows[first - 1] = (here[0], here[1], heading)
                if lead is not None:
                    rows[0] = lead
                window = resample_window(rows, spacing, horizon, start=spacing)
        self.window = window
        # Reference speed along distinct points, zero where the window is padded with its end,
        # and scaled down while the robot faces away from the path: asking for cruise speed
        # while it still has to turn makes it swing wide through the corner into the obstacles.
        # Plain floats on the window's few rows (speed), the same differences as np.diff's.
        points = window.tolist()
        moving = [True]
        for (x0, y0, _), (x1, y1, _) in zip(points, points[1:], strict=False):
            moving.append(x1 - x0 != 0 or y1 - y0 != 0)
        facing = max(0.0, math.cos(wrap_to_pi(points[0][2] - float(pose[2]))))
        speed = self.config.cruise_speed * facing
        u_ref = np.zeros((horizon, 2))
        u_ref[:, 0] = [speed if m else 0.0 for m in moving]
        staged = authors_references(u_ref, moving, self.config, self.robot.max_speed)
        if self.config.tracking == "point":
            u_ref[:] = 0.0  # a point held over the horizon is a state to stop in
        weights = self.weights.update(window, pose) if self.features.adaptive_weights else None
        return self._solve_safely(pose, window, u_ref, weights, staged)

    def _solve_safely(self, pose, window, u_ref, weights, staged=None) -> Command:
        """The MPC's first control, or a safe substitute when the solve fails or raises."""
        tic = time.perf_counter()
        try:
            solution = self.mpc.solve(pose, window, u_ref, weights=weights, **(staged or {}))
            status, success = str(solution.status), bool(solution.success)
            u = np.asarray(solution.u, dtype=float)
        except Exception as err:  # a controller's bug must not crash the robot: stop safely
            status, success, u = f"raised {type(err).__name__}: {err}", False, None
        self._solve = (status, success, time.perf_counter() - tic)
        # A finite sum means finite entries (one call, not two); only an overflow checks each.
        finite = (
            u is not None
            and u.ndim == 2
            and len(u) > 0
            and (math.isfinite(u[0].sum()) or bool(np.isfinite(u[0]).all()))
        )
        if success and finite:
            self._fallbacks, self._failing_since = 0, None
            self._plan = (u, 0)
            return Command(float(u[0, 0]), float(u[0, 1]))
        self._fallbacks += 1
        if self._failing_since is None:
            self._failing_since = self._t
        if self._t - self._failing_since >= self.config.solver_abort_time:
            self.planner.abort(
                f"the controller failed for {self._t - self._failing_since:.1f} s ({status})"
            )
            return Command(0.0, 0.0)
        if self._fallbacks > self.config.max_fallbacks:
            self._log(EventKind.SOLVER_FALLBACK, None, f"{status}: stopping")
            return Command(0.0, 0.0)
        # The solver's own shifted guess if it gave one, else our last good plan shifted.
        if finite and u.shape[1] == 2:
            self._log(EventKind.SOLVER_FALLBACK, None, f"{status}: shifted previous plan")
            return Command(float(u[0, 0]), float(u[0, 1]))
        if self._plan is not None and self._plan[1] + 1 < len(self._plan[0]):
            plan, age = self._plan[0], self._plan[1] + 1
            self._plan = (plan, age)
            self._log(EventKind.SOLVER_FALLBACK, None, f"{status}: shifted previous plan")
            return Command(float(plan[age, 0]), float(plan[age, 1]))
        self._log(EventKind.SOLVER_FALLBACK, None, f"{status}: stopping")
        return Command(0.0, 0.0)

    def _first_point_ahead(self, pose: np.ndarray) -> int:
        """The nearest path point, or the one after it once the robot has passed it.

        The window's first point is the reference for the *next* predicted state; a point behind
        the robot would ask the MPC to back up, and the nearest point flipping between just
        behind and just ahead makes the speed oscillate from tick to tick.
        """
        points, k = self.path.points, self.progress
        if k + 1 >= len(points):
            return k
        (ax, ay), (bx, by) = points[k : k + 2].tolist()
        dx, dy = float(pose[0]) - ax, float(pose[1]) - ay
        # np.dot of the two-vectors, in plain floats (speed): the same products and sum.
        return k + 1 if (bx - ax) * dx + (by - ay) * dy > 0 else k

    def _is_stuck(self, pose: np.ndarray) -> bool:
        distance = math.dist(pose[:2], self.task.center(self.target))
        best_distance, best_progress, since = self._best
        if distance < best_distance - self.config.stuck_distance or self.progress > best_progress:
            self._best = (min(distance, best_distance), self.progress, self._t)
            return False
        return self._t - since > self.config.stuck_time

    def _recover(self, robot_cell: Cell, pose: np.ndarray, xs, ys) -> Command:
        cfg = self.config
        self._log(EventKind.STUCK, robot_cell, f"no progress for {cfg.stuck_time:.1f} s")
        self._recoveries += 1
        if self._recoveries > cfg.max_recoveries:
            self.planner.abort(
                f"stuck {self._recoveries} times on the way to {self.target}: giving up"
            )
            return Command(0.0, 0.0)
        distance = -cfg.backoff_speed * cfg.backoff_time
        if backoff_is_free(self.known_map, pose, distance, self.robot.diameter / 2, xs, ys):
            move, detail = Command(cfg.backoff_speed, 0.0), "back off (free behind), replan"
        else:
            heading = float(self.path.yaw[min(self.progress, len(self.path.yaw) - 1)])
            turn = float(wrap_to_pi(heading - pose[2]))
            w = math.copysign(min(0.8, self.robot.max_angular_speed), turn or 1.0)
            move, detail = Command(0.0, w), "turn in place (blocked behind), replan"
        self._log(EventKind.RECOVERY, robot_cell, detail)
        self._manoeuvre = (self._t + cfg.backoff_time, move)
        self._best = (math.inf, -1, self._t + cfg.backoff_time)
        try:
            self.mpc.reset()
        except Exception as err:  # a controller's bug: the next solves show whether it recovers
            self._log(EventKind.SOLVER_FALLBACK, None, f"reset raised {type(err).__name__}: {err}")
        self._plan = None
        self.planner.replan(robot_cell, pose, self._t, reason="recovery")
        return move

    def _log(self, kind: EventKind, cell: Cell | None, detail: str) -> None:
        event = Event(self._t, kind, cell, detail)
        self.events.append(event)
        self._tick_events.append(event)

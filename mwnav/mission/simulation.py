"""A mission: where the simulator (the ground truth) and the navigator (the robot's belief) meet.

:func:`simulate` runs the three-line loop of the closed system::

    observation = simulator.observe()
    tick = navigator.step(observation, dt)
    simulator.step(*tick.command, dt)

and records what happened into a :class:`MissionResult`: the true trajectory, every tick's record
(command, references, events, solver status and time), the planned paths, and the paper's metrics.
Everything it knows of the navigator comes from the :class:`~mwnav.interfaces.Tick` records.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from mwnav import checks
from mwnav.estimation import EstimatorConfig
from mwnav.events import Event, EventKind
from mwnav.interfaces import Cell, Tick
from mwnav.mission.metrics import (
    Metrics,
    cross_track_error,
    jerk_paper,
    jerk_true,
    nearest_point_distance,
    rms,
)
from mwnav.mission.result import MissionResult, Trajectory
from mwnav.mission.time_limit import default_max_time
from mwnav.mpc import MPCConfig
from mwnav.navigation.adaptive import Features
from mwnav.navigation.navigator import Navigator, NavigatorConfig, navigation_mpc
from mwnav.robot import DiffDrive
from mwnav.sim import SimConfig, Simulator
from mwnav.world.grid import GridWorld, check_fits, check_seed

__all__ = [
    "MissionConfig",
    "MissionResult",
    "Trajectory",
    "default_max_time",
    "simulate",
    "with_sensor_specs",
]


@dataclass(frozen=True)
class MissionConfig:
    """Settings of a mission beyond the controller's.

    Attributes
    ----------
    control_period : float or None
        Seconds between control ticks; None uses the MPC's ``dt`` so that the warm start's
        one-step shift matches the time that really passed.
    navigator : NavigatorConfig
        Thresholds of the navigation loop.
    sim : SimConfig
        Physics step and sensor models (noise and dropouts are off by default).
    robot : DiffDrive
        The robot, shared by the simulator and the controller's model.
    mpc : MPCConfig or None
        The controller's settings; None: :func:`~mwnav.navigation.navigator.navigation_mpc`. An
        ``mpc``
        given to :func:`simulate` takes precedence.
    """

    control_period: float | None = None
    navigator: NavigatorConfig = field(default_factory=NavigatorConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    robot: DiffDrive = field(default_factory=DiffDrive)
    mpc: MPCConfig | None = None

    def __post_init__(self) -> None:
        checks.positive(
            self.control_period, "MissionConfig.control_period", unit="s", optional=True
        )
        if self.mpc is not None and not isinstance(self.mpc, MPCConfig):
            raise TypeError(
                f"MissionConfig.mpc must be an MPCConfig or None, got {type(self.mpc).__name__}"
            )

    @classmethod
    def paper(cls, **overrides) -> MissionConfig:
        """The authors' controller as their code has it, for Table I and its lessons.

        ``MissionConfig()`` is mwnav's best navigator; this preset is the paper's navigator
        (:meth:`NavigatorConfig.paper`: map, raw sensors, consecutive path points) with every
        setting of ``participant_controller.py`` (thisisjaskaran/multi-waypoint-indoor-navigation)
        that has a physical meaning (:meth:`NavigatorConfig.authors`), and its controller
        (:func:`mwnav.navigation.authors.authors_mpc`). Use it with ``method="greedy"``.
        ``overrides``
        replace any field.

        Examples
        --------
        >>> paper = MissionConfig.paper()
        >>> paper.navigator.estimation, paper.mpc.dt, paper.navigator.adaptive_horizon
        ('raw', 0.15, True)
        """
        from mwnav.navigation.authors import authors_mpc

        robot = overrides.get("robot") or DiffDrive()
        navigator = NavigatorConfig.authors(robot=robot)
        return cls(**{"navigator": navigator, "mpc": authors_mpc(robot=robot), **overrides})


def with_sensor_specs(navigator: NavigatorConfig, sim: SimConfig) -> NavigatorConfig:
    """The filter's noise model from the sensors' specifications, unless one was given.

    A robot's designer knows its sensors' data sheets (not their readings' errors): that is all
    the estimator is told.
    """
    if navigator.estimation != "ekf" or navigator.estimator is not None:
        return navigator
    spec = EstimatorConfig.from_noise(gps_std=sim.gps.noise_std, imu_std=sim.imu.noise_std)
    return replace(navigator, estimator=spec)


def simulate(
    world: GridWorld,
    *,
    features: Features | None = None,
    method: str | Callable = "auto",
    gamma: float = 2.0,
    mpc: MPCConfig | None = None,
    seed: int = 0,
    max_time: float | None = None,
    config: MissionConfig | None = None,
    progress: Callable[[float, int, int], None] | None = None,
    controller=None,
) -> MissionResult:
    """Drive the robot through ``world``, which it does not know, and measure how it went.

    Parameters
    ----------
    world : GridWorld
        The ground truth, seen only by the simulator.
    features : Features, optional
        Table I's switches (all on by default).
    method, gamma : str or callable, float
        Next-waypoint method (or your own strategy, see
        :class:`~mwnav.navigation.navigator.Navigator`) and
        the probabilistic method's gamma.
    mpc : MPCConfig, optional
        Controller settings; default ``config.mpc``, else
        :func:`~mwnav.navigation.navigator.navigation_mpc`
        (real-time iteration). The paper solved every tick to convergence:
        ``MPCConfig(solver="ipopt")``.
    seed : int
        Seeds the sensors' noise and the probabilistic method.
    max_time : float, optional
        Simulated seconds after which the mission stops unfinished, with a
        ``MISSION_TIMEOUT`` event; None scales it with the task (:func:`default_max_time`).
    config : MissionConfig, optional
        Control period, navigator, simulator and robot settings.
    progress : callable, optional
        Called as ``progress(t, reached, total)`` after every tick (the CLI's progress bar).
    controller : object, optional
        Replaces the MPC (see :class:`~mwnav.navigation.navigator.Navigator`); ``mpc`` then only
        sets the
        control period when ``config.control_period`` is None.

    Returns
    -------
    MissionResult
    """
    if not isinstance(world, GridWorld):
        raise TypeError(f"simulate() needs a GridWorld, got {type(world).__name__}")
    if max_time is None:
        cruise = config.navigator if isinstance(config, MissionConfig) else NavigatorConfig()
        max_time = default_max_time(world, cruise_speed=cruise.cruise_speed)
    if isinstance(max_time, bool) or not isinstance(max_time, int | float | np.number):
        raise TypeError(f"max_time must be a number of seconds, got {type(max_time).__name__}")
    if not 0 < max_time < float("inf"):  # NaN fails this too
        raise ValueError(f"max_time must be finite and > 0 seconds, got {max_time}")
    kinds = {"config": (config, MissionConfig), "features": (features, Features),
             "mpc": (mpc, MPCConfig)}  # fmt: skip
    for name, (value, kind) in kinds.items():
        if value is not None and not isinstance(value, kind):
            raise TypeError(f"{name} must be a {kind.__name__} or None, got {type(value).__name__}")
    check_seed(seed)
    config = config or MissionConfig()
    check_fits(world, config.robot)  # cells narrower than the robot: contacts on every corridor
    mpc = mpc or config.mpc or navigation_mpc()
    dt = config.control_period or mpc.dt
    sim = Simulator(world, robot=config.robot, config=config.sim, seed=seed)
    nav = Navigator(
        world.task(), features=features, method=method, gamma=gamma, mpc=mpc,
        config=with_sensor_specs(config.navigator, config.sim), robot=config.robot, seed=seed,
        controller=controller,
    )  # fmt: skip
    total = len(world.waypoints) + 1
    ticks: list[Tick] = []
    rows, references, cte, cte_points = [], [], [], []
    reached = 0
    # Per tick: [start, after the sensors, after the navigator, after the physics]; the rest of
    # the tick (recording) is the loop's own time. Four clock reads cost about a microsecond.
    clock = time.perf_counter
    laps: list[tuple[float, float, float, float]] = []
    wall_start = clock()
    while sim.t < max_time:
        tic = clock()
        observation = sim.observe()
        sensed = clock()
        tick = nav.step(observation, dt)
        decided = clock()
        sim.step(*tick.command, dt)
        laps.append((tic, sensed, decided, clock()))
        x, y, yaw = sim.true_pose
        rows.append((sim.t, x, y, yaw, *sim.true_velocity))
        ticks.append(tick)
        if tick.window is not None and tick.path is not None:
            references.append(tick.window[0])
            cte.append(cross_track_error((x, y), tick.path))
            cte_points.append(nearest_point_distance((x, y), tick.path))
        if progress is not None:
            reached += sum(e.kind == EventKind.WAYPOINT_REACHED for e in tick.events)
            progress(sim.t, reached, total)
        if tick.done:
            break
    wall = clock() - wall_start
    if ticks and not ticks[-1].done:
        left = total - sum(e.kind == EventKind.WAYPOINT_REACHED for t in ticks for e in t.events)
        ticks[-1] = replace(ticks[-1], events=(*ticks[-1].events, Event(
            sim.t, EventKind.MISSION_TIMEOUT, None,
            f"out of time after {sim.t:.1f} s (max_time {max_time:g} s): {left} targets left",
        )))  # fmt: skip
    stage_log = _stage_log(ticks, laps, wall_start + wall)
    result = _result(world, sim, ticks, rows, references, cte, dt, wall, stage_log)
    return _with_paper_metrics(result, ticks, cte_points, dt)


def _with_paper_metrics(result: MissionResult, ticks, cte_points, dt: float) -> MissionResult:
    """Add the metrics as the paper most likely computed them (see :mod:`mwnav.mission.metrics`)."""
    commands = np.array([tuple(t.command) for t in ticks], dtype=float).reshape(-1, 2)
    metrics = replace(
        result.metrics,
        cte_rms_points=rms(np.asarray(cte_points)),
        jerk_linear_cmd=jerk_paper(commands[:, 0], dt),
        jerk_angular_cmd=jerk_paper(commands[:, 1], dt),
    )
    return replace(result, metrics=metrics)


_NAVIGATOR_STAGES = ("estimation", "mapping", "planning", "control")


def _stage_log(ticks: list[Tick], laps: list, end: float) -> dict[str, np.ndarray]:
    """Seconds per tick of every stage; ``loop`` is the tick's wall time that no stage took."""
    t = np.array(laps, dtype=float).reshape(-1, 4)
    # A tick lasts until the next one starts (the last until the loop ended).
    tick_wall = np.append(t[1:, 0], end) - t[:, 0] if len(t) else np.zeros(0)
    log = {
        name: np.array([getattr(tick.stages, name) for tick in ticks], dtype=float)
        for name in _NAVIGATOR_STAGES
    }
    log["lidar"] = t[:, 1] - t[:, 0]
    log["physics"] = t[:, 3] - t[:, 2]
    log["loop"] = tick_wall - sum(log.values())
    return log


def _result(world, sim, ticks, rows, references, cte, dt, wall, stage_log) -> MissionResult:
    data = np.array(rows, dtype=float).reshape(-1, 6)
    trajectory = Trajectory(*(data[:, k] for k in range(6)))
    collisions = [
        Event(c.t, EventKind.COLLISION, c.cell, f"contact at ({c.x:.2f}, {c.y:.2f})")
        for c in sim.collisions
    ]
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
        cte_rms=rms(np.asarray(cte)),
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
        references=np.array(references, dtype=float).reshape(-1, 3),
        cte=np.asarray(cte, dtype=float),
        paths=paths,
        events=events,
        order=order,
        discovered=frozenset(discovered),
        metrics=metrics,
        times=times,
        stage_log=stage_log,
        ticks=ticks,
    )

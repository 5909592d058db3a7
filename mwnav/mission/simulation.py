"""A mission: where the simulator (the ground truth) and the navigator (the robot's belief) meet.

:func:`simulate` runs the three-line loop of the closed system::

    observation = simulator.observe()
    tick = navigator.step(observation, dt)
    simulator.step(*tick.command, dt)

and records what happened into a :class:`MissionResult`: the true trajectory, every tick's record
(command, references, events, solver status and time), the planned paths, and the paper's metrics.
Everything it knows of the navigator comes from the :class:`~mwnav.interfaces.Tick` records.

Each swap point is one argument (:mod:`mwnav.contracts`): ``controller=`` (a
:class:`~mwnav.contracts.Controller`), ``method=`` (a name or an
:class:`~mwnav.contracts.OrderingStrategy`), ``estimator=`` (an
:class:`~mwnav.contracts.Estimator`) and ``recorder=`` (a
:class:`~mwnav.contracts.MissionRecorder`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from mwnav import checks
from mwnav.contracts import (
    Controller,
    Estimator,
    MissionRecorder,
    OrderingStrategy,
    check_contract,
    check_controller,
)
from mwnav.estimation import EstimatorConfig
from mwnav.events import Event, EventKind
from mwnav.mission.result import MissionResult, TickRecorder, Trajectory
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
        The built-in controller's settings; None:
        :func:`~mwnav.navigation.navigator.navigation_mpc`. See :func:`simulate` for who decides
        the controller.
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
    method: str | OrderingStrategy = "auto",
    gamma: float | None = None,
    mpc: MPCConfig | None = None,
    seed: int = 0,
    max_time: float | None = None,
    config: MissionConfig | None = None,
    progress: Callable[[float, int, int], None] | None = None,
    controller: Controller | None = None,
    estimator: Estimator | None = None,
    recorder: MissionRecorder | None = None,
) -> MissionResult:
    """Drive the robot through ``world``, which it does not know, and measure how it went.

    Who decides the controller, one rule: ``controller=`` replaces the built-in MPC (and its
    ``dt`` is the control period unless ``config.control_period`` is set); otherwise the
    built-in MPC runs with ``config.mpc``, and ``mpc=`` is a shorthand that overrides those
    settings. Giving both ``controller`` and ``mpc`` is an error.

    Parameters
    ----------
    world : GridWorld
        The ground truth, seen only by the simulator.
    features : Features, optional
        Table I's switches (all on by default).
    method : str or OrderingStrategy
        Next-waypoint method of :func:`mwnav.order_waypoints`, or your own strategy
        (:class:`~mwnav.contracts.OrderingStrategy`), handed ``cost`` as a function of two
        cells whatever ``config.navigator.ordering_cost`` is.
    gamma : float, optional
        The probabilistic method's gamma (default 2); refused with a strategy callable.
    mpc : MPCConfig, optional
        The built-in MPC's settings, overriding ``config.mpc``; default
        :func:`~mwnav.navigation.navigator.navigation_mpc` (real-time iteration). The paper
        solved every tick to convergence: ``MPCConfig(solver="ipopt")``.
    seed : int
        Seeds the sensors' noise and the named ordering methods (a strategy callable is not
        seeded: it owns its randomness; ``Navigator`` refuses a seed given with one).
    max_time : float, optional
        Simulated seconds after which the mission stops unfinished, with a
        ``MISSION_TIMEOUT`` event; None scales it with the task (:func:`default_max_time`).
    config : MissionConfig, optional
        Control period, navigator, simulator and robot settings.
    progress : callable, optional
        Called as ``progress(t, reached, total)`` after every tick (the CLI's progress bar).
    controller : Controller, optional
        Replaces the built-in MPC (:class:`~mwnav.contracts.Controller`: ``horizon``, ``dt``,
        ``reset()``, ``solve(x0, x_ref, u_ref, weights=None)``).
    estimator : Estimator, optional
        Replaces the estimator ``config.navigator.estimation`` names
        (:class:`~mwnav.contracts.Estimator`: ``step(observation, dt) -> (pose, cov)``).
    recorder : MissionRecorder, optional
        Turns the ticks into the result (:class:`~mwnav.contracts.MissionRecorder`); default a
        new :class:`~mwnav.mission.result.TickRecorder`.

    Returns
    -------
    MissionResult
        What ``recorder.result`` returns.

    Raises
    ------
    TypeError
        A swap-point argument that lacks a member of its contract (the message names it), or a
        setting of the wrong type.
    ValueError
        ``controller`` and ``mpc`` both given, or a bad value.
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
    if controller is not None:
        check_controller(controller)
        if mpc is not None:
            raise ValueError("give controller= (yours) or mpc= (the built-in's settings), not both")
    recorder = TickRecorder() if recorder is None else recorder
    check_contract(recorder, MissionRecorder, "recorder")
    config = config or MissionConfig()
    check_fits(world, config.robot)  # cells narrower than the robot: contacts on every corridor
    mpc = mpc or config.mpc or navigation_mpc()
    dt = config.control_period or (mpc.dt if controller is None else controller.dt)
    sim = Simulator(world, robot=config.robot, config=config.sim, seed=seed)
    nav = Navigator(
        world.task(), features=features, method=method, gamma=gamma,
        mpc=mpc if controller is None else None,
        config=with_sensor_specs(config.navigator, config.sim), robot=config.robot,
        seed=None if callable(method) else seed, controller=controller, estimator=estimator,
    )  # fmt: skip
    total = len(world.waypoints) + 1
    reached = 0
    # Per tick: [start, after the sensors, after the navigator, after the physics]; the rest of
    # the tick (recording) is the loop's own time. Four clock reads cost about a microsecond.
    clock = time.perf_counter
    tick, wall_start = None, clock()
    while sim.t < max_time:
        tic = clock()
        observation = sim.observe()
        sensed = clock()
        tick = nav.step(observation, dt)
        decided = clock()
        sim.step(*tick.command, dt)
        laps = (tic, sensed, decided, clock())
        recorder.record(tick, (sim.t, *sim.true_pose, *sim.true_velocity), laps)
        reached += sum(e.kind == EventKind.WAYPOINT_REACHED for e in tick.events)
        if progress is not None:
            progress(sim.t, reached, total)
        if tick.done:
            break
    wall = clock() - wall_start
    timeout = None
    if tick is not None and not tick.done:
        timeout = Event(sim.t, EventKind.MISSION_TIMEOUT, None, f"out of time after {sim.t:.1f} "
                        f"s (max_time {max_time:g} s): {total - reached} targets left")  # fmt: skip
    collisions = [
        Event(c.t, EventKind.COLLISION, c.cell, f"contact at ({c.x:.2f}, {c.y:.2f})")
        for c in sim.collisions
    ]
    return recorder.result(world, dt=dt, wall=wall, collisions=collisions, timeout=timeout)

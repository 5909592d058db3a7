"""The navigator's settings: every threshold of the loop, and the paper's preset beside mwnav's.

Examples
--------
>>> NavigatorConfig().estimation, NavigatorConfig.paper().estimation
('ekf', 'raw')
>>> NavigatorConfig(max_recoveries=-1)
Traceback (most recent call last):
...
mwnav.checks.InvalidSetting: NavigatorConfig.max_recoveries must be an int >= 0, got -1
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

from mwnav import checks
from mwnav.estimation import EstimatorConfig
from mwnav.mapping.known_map import MapConfig
from mwnav.navigation.adaptive import WeightSchedule, YawHoldSchedule
from mwnav.navigation.authors import ScanVoteRule, StoppedReach, SwitchTiedWeights
from mwnav.navigation.contact import ContactConfig
from mwnav.navigation.localization import LocalizationConfig
from mwnav.ordering.problem import COSTS
from mwnav.reference.paths import PathConfig

if TYPE_CHECKING:
    from mwnav.robot import DiffDrive

__all__ = ["ORDERING_COSTS", "NavigatorConfig"]

# The ordering's own costs, and two on the known map: its path length (m) and its grid steps.
ORDERING_COSTS = (*COSTS, "path", "hops")


@dataclass(frozen=True)
class NavigatorConfig:
    """Settings of the navigator. The defaults are mwnav's best; :meth:`paper` is the paper's.

    Attributes
    ----------
    reach_tolerance : float
        A waypoint counts as reached when the estimated position is this close to its centre, m.
    cruise_speed : float
        The reference linear velocity ``u_ref`` given to the MPC along the path, m/s.
    ordering_cost : {"euclidean", "manhattan", "path", "hops"}
        Cost between waypoints for the next-waypoint choice: straight-line or Manhattan distance
        between cell centres (the paper's Eq. 1-2), or the shortest path on the current known map
        in metres ("path") or in grid steps ("hops", the paper's Section IV reading). The last two
        follow the map, so every map change re-chooses the target; measured on random worlds,
        the switching this brings costs more cross-track error (0.066 against 0.031 m on one
        world) than the better order saves, hence the straight-line default.
    path, map : PathConfig, MapConfig
        Reference-path and known-map settings.
    schedule : WeightSchedule or YawHoldSchedule
        The adaptive weight schedule (used when ``Features.adaptive_weights`` is on);
        :class:`~mwnav.navigation.adaptive.YawHoldSchedule` is the authors' scheme.
    estimation : {"ekf", "raw"}
        "ekf": an extended Kalman filter over odometry, GPS and IMU (:mod:`mwnav.estimation`).
        "raw": the paper's use of the sensors, the GPS position and IMU yaw as they come
        (dead reckoning on the last command while a reading is missing).
    estimator : EstimatorConfig or None
        The filter's noise model; None takes it from the sensors' specifications when
        :func:`mwnav.simulate` knows them, else :class:`~mwnav.estimation.EstimatorConfig`'s
        defaults.
    stuck_time, stuck_distance : float
        The robot is stuck when, for ``stuck_time`` seconds, it got no closer than
        ``stuck_distance`` to its target and its path progress did not advance.
    backoff_time, backoff_speed : float
        Recovery: drive backwards at ``backoff_speed`` (m/s, negative) for ``backoff_time`` s,
        when the known map and the last scan say the space behind is free; else turn in place.
    max_recoveries : int
        Recoveries allowed on the way to one target; one more ends the mission (an event says
        why) instead of repeating forever.
    max_fallbacks : int
        Consecutive solver failures served from the shifted previous plan before stopping.
    solver_abort_time : float
        Seconds of consecutive solver failures (stopped) after which the mission ends.
    max_inspections : int
        Looks at one suspect cell (an unconfirmed blocked cell that walls a target in) before
        its blockage is taken as confirmed.
    look_turn_time : float
        Seconds the robot may turn in place, at a look-out cell, to face the suspect cell.
    resample_window : bool
        Space the MPC's reference points at ``cruise_speed * dt`` along the path instead of
        using consecutive path points (:func:`mwnav.reference.paths.resample_window`): the
        references then
        ask for the speed the robot can drive, which halves the cross-track error at corners.
        The paper's preset turns it off, so that adaptive resolution has the paper's effect.
    tracking : {"path", "point"}
        Path tracking (default): the MPC tracks the next ``horizon`` references. Point tracking
        (Section IV-D5, the alternative the paper argues against): only the next path point,
        held over the horizon (:func:`mwnav.reference.paths.point_window`) with a zero reference
        speed
        (a state to stop in), so the robot slows at every point.
    point_radius : float
        Point tracking: a path point closer than this to the robot (m) is taken as passed.
    replan : {"on_change", "every_tick"}
        When to choose the target and plan its path again: when a waypoint is reached or the
        map changes what matters (default), or on every tick as the authors' code does (the
        current reference path is kept while the new plan is the route it is already on).
    reach_yaw_tolerance : float or None
        With a value, a waypoint also needs the robot's yaw within this many radians of the
        path's yaw where it is (the authors' code: 0.16 in x, y and yaw); None: position only.
    reach_rule : {"separate", "norm"}
        "separate": position within ``reach_tolerance`` (and the yaw within
        ``reach_yaw_tolerance`` when set). "norm": the combined norm of the (x, y, yaw) error
        below ``reach_tolerance``, as ``participant_controller.py`` of
        thisisjaskaran/multi-waypoint-indoor-navigation has it (``error < 0.16``).
    reach_stopped : StoppedReach or None
        With ``reach_rule="norm"``: a robot stopped for a few ticks reaches with the wider
        tolerances of :class:`~mwnav.navigation.authors.StoppedReach` (the authors' stuck branch).
    adaptive_horizon : bool
        Zero the MPC's stage weights beyond the window's distinct references plus
        ``horizon_margin`` (the authors' ``ADAPTIVE_HORIZON``: weight 1 for the first
        ``len(target_list) + 3`` stages); needs ``MPCConfig(stage_weights=True)``.
    horizon_margin : int
        The stages weighted past the last distinct reference (the authors' + 3).
    switch_tied : SwitchTiedWeights or None
        Fixed weights and speed bounds that follow Table I's switches (the authors' code,
        :class:`~mwnav.navigation.adaptive.SwitchTiedWeights`); None: the MPC's own.
    speed_reference : {"cruise", "top"}
        "cruise": ``cruise_speed`` along the path, scaled down while the robot faces away.
        "top": the robot's top speed on every stage whose reference lies before the window's
        last distinct point and ``end_speed`` from there on, as the authors' code does
        (``u_ref = 10.15`` in its units, ``-1.5`` past the path's end).
    end_speed : float
        With ``speed_reference="top"``: the reference speed past the path's end, m/s.
    nearest_by : {"xy", "xyyaw"}
        The nearest path point by position, or by (x, y, yaw) as the authors' KD-tree query
        ``spatial.KDTree(data_new).query((x_cur, y_cur, theta_cur))`` (yaw difference wrapped).
    scan_votes : ScanVoteRule or None
        The authors' map rule on top of ``map`` (:class:`~mwnav.mapping.scan_votes.ScanVoteRule`:
        more than
        65 hits in one scan block a cell; waypoint cells are protected only near the robot).
    """

    reach_tolerance: float = 0.25
    cruise_speed: float = 0.7
    ordering_cost: str = "euclidean"
    path: PathConfig = field(default_factory=PathConfig)
    map: MapConfig = field(default_factory=MapConfig)
    schedule: WeightSchedule | YawHoldSchedule = field(default_factory=WeightSchedule)
    estimation: str = "ekf"
    estimator: EstimatorConfig | None = None
    stuck_time: float = 6.0
    stuck_distance: float = 0.05
    backoff_time: float = 1.0
    backoff_speed: float = -0.2
    max_recoveries: int = 4
    max_fallbacks: int = 3
    solver_abort_time: float = 15.0
    max_inspections: int = 2
    look_turn_time: float = 4.0
    resample_window: bool = True
    tracking: str = "path"
    point_radius: float = 0.05
    replan: str = "on_change"
    reach_yaw_tolerance: float | None = None
    reach_rule: str = "separate"
    reach_stopped: StoppedReach | None = None
    adaptive_horizon: bool = False
    horizon_margin: int = 3
    switch_tied: SwitchTiedWeights | None = None
    speed_reference: str = "cruise"
    end_speed: float = 0.0
    nearest_by: str = "xy"
    scan_votes: ScanVoteRule | None = None
    # --- sensor faults: localisation integrity and contact safety -----------------------------
    # localization : LocalizationConfig, the ok / degraded / lost thresholds, the reach rule's
    #     certainty, the GPS bias check at the known start, the blind-LiDAR check
    #     (:mod:`mwnav.navigation.localization`); None turns all of it off (the paper's preset).
    # contact : ContactConfig, stop and back off on a bumper contact, at most max_contacts per
    #     target (:mod:`mwnav.navigation.contact`); None ignores the bumper.
    localization: LocalizationConfig | None = field(default_factory=LocalizationConfig)
    contact: ContactConfig | None = field(default_factory=ContactConfig)

    def __post_init__(self) -> None:
        positive = (
            "reach_tolerance", "cruise_speed", "stuck_time", "stuck_distance", "backoff_time",
            "solver_abort_time", "look_turn_time",
        )  # fmt: skip
        for name in positive:
            checks.positive(getattr(self, name), f"NavigatorConfig.{name}")
        for name in ("max_recoveries", "max_fallbacks", "max_inspections", "horizon_margin"):
            checks.integer(getattr(self, name), f"NavigatorConfig.{name}", lo=0)
        choices = {
            "ordering_cost": ORDERING_COSTS,
            "estimation": ("ekf", "raw"),
            "tracking": ("path", "point"),
            "replan": ("on_change", "every_tick"),
            "reach_rule": ("separate", "norm"),
            "speed_reference": ("cruise", "top"),
            "nearest_by": ("xy", "xyyaw"),
        }
        for name, allowed in choices.items():
            checks.one_of(getattr(self, name), f"NavigatorConfig.{name}", allowed)
        checks.real(self.backoff_speed, "NavigatorConfig.backoff_speed", hi=0, hi_open=True)
        checks.non_negative(self.point_radius, "NavigatorConfig.point_radius", unit="m")
        checks.positive(
            self.reach_yaw_tolerance, "NavigatorConfig.reach_yaw_tolerance", optional=True
        )
        kinds = {
            "path": (PathConfig,),
            "map": (MapConfig,),
            "schedule": (WeightSchedule, YawHoldSchedule),
        }
        for name, kind in kinds.items():
            if not isinstance(getattr(self, name), kind):
                names = " or ".join(k.__name__ for k in kind)
                raise TypeError(f"NavigatorConfig.{name} must be a {names}")
        checks.boolean(self.adaptive_horizon, "NavigatorConfig.adaptive_horizon")
        checks.real(self.end_speed, "NavigatorConfig.end_speed")
        optional = {
            "switch_tied": SwitchTiedWeights,
            "scan_votes": ScanVoteRule,
            "reach_stopped": StoppedReach,
        }
        for name, kind in optional.items():
            if getattr(self, name) is not None and not isinstance(getattr(self, name), kind):
                raise TypeError(f"NavigatorConfig.{name} must be a {kind.__name__} or None")
        if self.estimator is not None and not isinstance(self.estimator, EstimatorConfig):
            raise TypeError("NavigatorConfig.estimator must be an EstimatorConfig or None")
        for name, kind in (("localization", LocalizationConfig), ("contact", ContactConfig)):
            if getattr(self, name) is not None and not isinstance(getattr(self, name), kind):
                raise TypeError(f"NavigatorConfig.{name} must be a {kind.__name__} or None")

    @classmethod
    def paper(cls, **overrides) -> NavigatorConfig:
        """The paper's navigator: its map rule, raw sensors, consecutive path points as references.

        Straight-line ordering costs (Eq. 1-2), the known map that counts hits only and never
        frees a cell, the GPS and IMU readings used as they come, and the MPC's references taken
        at consecutive path points (so adaptive resolution changes the speed asked for).
        ``overrides`` replace any field.
        """
        settings = dict(map=MapConfig.paper(), estimation="raw", resample_window=False)
        settings.update(localization=None, contact=None)  # the paper's robot has neither guard
        settings.update(overrides)
        return cls(**settings)

    @classmethod
    def authors(cls, *, robot: DiffDrive | None = None, **overrides) -> NavigatorConfig:
        """:meth:`paper` with the settings of the authors' code, ``participant_controller.py``.

        From thisisjaskaran/multi-waypoint-indoor-navigation: greedy by A* grid steps on the
        known map (``ordering_cost="hops"``, with ``method="greedy"``), replanning every tick,
        reached when the norm of the (x, y, yaw) error is below 0.16 (0.2 once stopped), their
        resolution and
        adaptive weights in SI, the adaptive horizon, the switch-tied weights and bounds, the
        top-speed reference with -1.5 (their units) past the path's end, the nearest point by
        (x, y, yaw), and their map rule (65 votes per scan; log-odds blocking off).

        Examples
        --------
        >>> c = NavigatorConfig.authors()
        >>> c.adaptive_horizon, c.reach_rule, c.nearest_by, c.scan_votes.block_over
        (True, 'norm', 'xyyaw', 65)
        """
        from mwnav.navigation.authors import AUTHORS_END_SPEED
        from mwnav.robot import DiffDrive

        robot = robot or DiffDrive()
        settings = dict(
            map=replace(MapConfig.paper(), block_at=math.inf),  # only the votes block
            ordering_cost="hops",
            replan="every_tick",
            reach_tolerance=0.16,
            reach_rule="norm",
            reach_stopped=StoppedReach(),
            path=PathConfig.paper(),
            schedule=YawHoldSchedule.paper(robot=robot),
            adaptive_horizon=True,
            switch_tied=SwitchTiedWeights.paper(robot=robot),
            speed_reference="top",
            end_speed=AUTHORS_END_SPEED * robot.wheel_radius,  # model units to m/s
            nearest_by="xyyaw",
            scan_votes=ScanVoteRule(),
        )
        return cls.paper(**{**settings, **overrides})

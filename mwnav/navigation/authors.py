"""The authors' controller: the settings of their code that mwnav's navigator does not have.

Everything here copies ``participant_controller.py`` (and ``param.py``) of the authors'
repository, thisisjaskaran/multi-waypoint-indoor-navigation, where a setting has a physical
meaning, converted to SI (:func:`mwnav.navigation.adaptive.paper_weights` explains the conversion):

- :class:`ScanVoteRule`: more than 65 LiDAR points in one scan block a cell for good, and the
  waypoint cells within 0.85 m of the robot are protected (their ``votes`` block);
- :class:`SwitchTiedWeights`: the fixed weights and speed bounds their code ties to Table I's
  switches;
- :func:`authors_mpc`: their MPC: horizon 20, ``step_horizon = 0.15`` s, IPOPT to convergence,
  per-stage weights for their adaptive horizon.

:meth:`mwnav.navigation.config.NavigatorConfig.authors` gathers the navigator's side and
:meth:`mwnav.mission.MissionConfig.paper` the whole profile.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from mwnav import checks
from mwnav.mapping.scan_votes import ScanVoteRule
from mwnav.navigation.adaptive import Features, paper_weights

if TYPE_CHECKING:
    from mwnav.mpc import MPCConfig
    from mwnav.robot import DiffDrive

__all__ = [
    "AUTHORS_DT",
    "AUTHORS_END_SPEED",
    "ScanVoteRule",
    "StoppedReach",
    "SwitchTiedWeights",
    "authors_mpc",
    "authors_references",
    "known_map_options",
    "tied_mpc",
]

AUTHORS_DT = 0.15  # s: their step_horizon, the RK4 step of the MPC's prediction
AUTHORS_END_SPEED = -1.5  # their u_ref past the path's end (model units: wheel rad/s)
PAPER_BOUND = 10.15  # their v_max, v_min = 10.15, -10.15 (model units: wheel rad/s)
PAPER_BOUND_NO_TC = 2.0  # and 2, -2 with turn correction off
Weights = tuple[float, float, float, float, float]


def _five(value: object, name: str) -> Weights:
    return checks.reals(value, f"SwitchTiedWeights.{name}", size=5, lo=0)  # type: ignore[return-value]


@dataclass(frozen=True)
class StoppedReach:
    """The authors' second reached rule: a robot that has stopped close enough has arrived.

    Their MPC asks for -1.5 (their units) past the path's end, so the robot settles a little
    short of the last point; their stuck branch (``counter_stuck == 10``: both wheels below
    0.1 rad/s for 10 ticks) then takes an error norm below 0.2 with a yaw error below 0.07 as
    reached (``error = 0.14``). Here "stopped" is moving less than ``still_distance`` per tick
    (1.5 mm: 0.1 rad/s of wheel speed over one 0.15 s tick) for ``ticks`` ticks in a row.

    Examples
    --------
    >>> StoppedReach().tolerance, StoppedReach().ticks
    (0.2, 10)
    """

    tolerance: float = 0.2
    yaw_tolerance: float = 0.07
    ticks: int = 10
    still_distance: float = 0.0015

    def __post_init__(self) -> None:
        for name in ("tolerance", "yaw_tolerance", "still_distance"):
            checks.positive(getattr(self, name), f"StoppedReach.{name}")
        checks.integer(self.ticks, "StoppedReach.ticks", lo=1)


@dataclass(frozen=True)
class SwitchTiedWeights:
    """Fixed weights and speed bounds that follow Table I's switches, as the authors' code has it.

    ``participant_controller.py`` of thisisjaskaran/multi-waypoint-indoor-navigation picks its
    MPC's fixed weights and bounds from the switches: ``fixed`` with adaptive weights off,
    ``fixed_no_resolution`` (R1 = 7) when adaptive resolution is off too, and, with turn
    correction off, ``no_turn_correction`` and bounds of +-2 instead of +-10.15 on both controls
    of its model. :meth:`mpc_for` applies that to an :class:`~mwnav.mpc.MPCConfig`; the weights
    only matter while adaptive weights are off (the schedule's replace them each tick).

    Parameters
    ----------
    fixed, fixed_no_resolution, no_turn_correction : 5 floats
        ``(qx, qy, qyaw, rv, rw)`` in SI.
    v_bounds, w_bounds, v_bounds_no_tc, w_bounds_no_tc : (lo, hi)
        Speed bounds (m/s, rad/s) with turn correction on and off.

    Examples
    --------
    >>> from mwnav.navigation.adaptive import Features
    >>> from mwnav.mpc import MPCConfig
    >>> tied = SwitchTiedWeights.paper()
    >>> mpc = tied.mpc_for(Features(turn_correction=False), MPCConfig())
    >>> [round(b, 3) for b in mpc.v_bounds], round(mpc.R[0] / mpc.Q[0], 5)
    ([-0.197, 0.197], 0.91715)
    >>> tied.mpc_for(Features(), MPCConfig()).v_bounds
    (-1.0, 1.0)
    """

    fixed: Weights
    fixed_no_resolution: Weights
    no_turn_correction: Weights
    v_bounds: tuple[float, float]
    w_bounds: tuple[float, float]
    v_bounds_no_tc: tuple[float, float]
    w_bounds_no_tc: tuple[float, float]

    def __post_init__(self) -> None:
        for name in ("fixed", "fixed_no_resolution", "no_turn_correction"):
            object.__setattr__(self, name, _five(getattr(self, name), name))
        for name in ("v_bounds", "w_bounds", "v_bounds_no_tc", "w_bounds_no_tc"):
            bounds = checks.interval(getattr(self, name), f"SwitchTiedWeights.{name}")
            object.__setattr__(self, name, bounds)

    @classmethod
    def paper(cls, *, robot: DiffDrive | None = None) -> SwitchTiedWeights:
        """The authors' sets (:func:`paper_weights`) and bounds converted to SI.

        Their bound ``b`` applies to both of their model's controls: ``v = b r`` m/s and
        ``w = 2 b r / L`` rad/s (the conversion of :func:`paper_weights`).
        """
        from mwnav.robot import DiffDrive

        robot = robot or DiffDrive()
        r, half = robot.wheel_radius, robot.wheel_separation / 2.0
        bounds = {b: ((-b * r, b * r), (-b * r / half, b * r / half))
                  for b in (PAPER_BOUND, PAPER_BOUND_NO_TC)}  # fmt: skip
        return cls(
            fixed=paper_weights("fixed", robot=robot),
            fixed_no_resolution=paper_weights("fixed_no_resolution", robot=robot),
            no_turn_correction=paper_weights("no_turn_correction", robot=robot),
            v_bounds=bounds[PAPER_BOUND][0],
            w_bounds=bounds[PAPER_BOUND][1],
            v_bounds_no_tc=bounds[PAPER_BOUND_NO_TC][0],
            w_bounds_no_tc=bounds[PAPER_BOUND_NO_TC][1],
        )

    def weights_for(self, features: Features) -> Weights:
        """The fixed weights of a switch combination (the authors' order of overrides)."""
        if not features.turn_correction:
            return self.no_turn_correction
        if not features.adaptive_resolution and not features.adaptive_weights:
            return self.fixed_no_resolution
        return self.fixed

    def mpc_for(self, features: Features, mpc: MPCConfig) -> MPCConfig:
        """``mpc`` (an :class:`~mwnav.mpc.MPCConfig`) with the weights, bounds of ``features``."""
        q = self.weights_for(features)
        tc = features.turn_correction
        return replace(
            mpc,
            Q=q[:3],
            R=q[3:],
            v_bounds=self.v_bounds if tc else self.v_bounds_no_tc,
            w_bounds=self.w_bounds if tc else self.w_bounds_no_tc,
        )


def authors_mpc(*, robot: DiffDrive | None = None, solver: str = "ipopt") -> MPCConfig:
    """Their MPC: N = 20, dt = 0.15 s, the fixed weights, bounds +-10.15 (model units), IPOPT.

    Their prediction model takes wheel units for speeds (``MPCConfig.model_scale``): it
    believes the robot 1/r (about 10) times faster in line and L/(2r) (about 2) times faster in
    turn than it is. Stage weights are on (the adaptive horizon); the navigator replaces weights
    and bounds per switch combination (:class:`SwitchTiedWeights`).

    Examples
    --------
    >>> mpc = authors_mpc()
    >>> mpc.dt, mpc.horizon, mpc.stage_weights, mpc.solver
    (0.15, 20, True, 'ipopt')
    """
    from mwnav.mpc import MPCConfig
    from mwnav.robot import DiffDrive

    robot = robot or DiffDrive()
    tied = SwitchTiedWeights.paper(robot=robot)
    scale = (1.0 / robot.wheel_radius, robot.wheel_separation / (2.0 * robot.wheel_radius))
    return MPCConfig(
        model_scale=scale,
        horizon=20, dt=AUTHORS_DT, solver=solver, Q=tied.fixed[:3], R=tied.fixed[3:],
        v_bounds=tied.v_bounds, w_bounds=tied.w_bounds, stage_weights=True,
    )  # fmt: skip


def tied_mpc(config: Any, features: Features, mpc: MPCConfig) -> MPCConfig:
    """``mpc`` with what a :class:`~mwnav.navigation.config.NavigatorConfig` implies for it.

    Its ``switch_tied`` weights and bounds for ``features``, and stage weights when its
    ``adaptive_horizon`` is on; unchanged otherwise (mwnav's default).
    """
    if config.switch_tied is not None:
        mpc = config.switch_tied.mpc_for(features, mpc)
    if config.adaptive_horizon and not mpc.stage_weights:
        mpc = replace(mpc, stage_weights=True)
    return mpc


def known_map_options(task: Any, config: Any) -> dict:
    """:class:`~mwnav.mapping.KnownMap`'s keywords for a task and a navigator config.

    The cell size, ``config.map``, and the protected cells: mwnav protects the start, the goal
    and every waypoint for good (the task says they are free); with the authors' rule
    (``config.scan_votes``) only the start is, and the goal and the waypoints are ``guarded``,
    kept free only while the robot is near them.
    """
    cells = (task.start, task.goal, *task.waypoints)
    options = {"cell_size": task.cell_size, "config": config.map}
    if config.scan_votes is None:
        return {**options, "protected": cells}
    return {
        **options,
        "protected": cells[:1],
        "scan_votes": config.scan_votes,
        "guarded": cells[1:],
    }


def authors_references(
    u_ref: np.ndarray, moving: np.ndarray | list[bool], config: Any, top_speed: float
) -> dict:
    """Set the authors' reference speeds in ``u_ref``; the stage weights as ``solve`` keywords.

    ``moving[k]`` is True where stage k's reference differs from the one before (the window is
    padded with its last point). With ``speed_reference="top"`` the speed ``u_ref[:, 0]`` is
    ``top_speed`` before the last distinct reference and ``end_speed`` from it on (their
    ``(index + 1) < len(target_list)`` test); with ``adaptive_horizon`` the stages beyond the
    distinct references plus ``horizon_margin`` weigh 0 (their ``N_matrix``). With mwnav's
    defaults ``u_ref`` is left alone and the result is empty.

    Examples
    --------
    >>> from mwnav.navigation.config import NavigatorConfig
    >>> moving = np.array([True, True, True, False, False, False, False])
    >>> config = NavigatorConfig(speed_reference="top", end_speed=-0.15, adaptive_horizon=True,
    ...                          horizon_margin=2)
    >>> u_ref = np.zeros((7, 2))
    >>> staged = authors_references(u_ref, moving, config, 1.0)
    >>> u_ref[:, 0].tolist(), staged["stage_weights"].tolist()
    ([1.0, 1.0, -0.15, -0.15, -0.15, -0.15, -0.15], [1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0])
    >>> authors_references(u_ref, moving, NavigatorConfig(), 1.0)
    {}
    """
    if config.speed_reference != "top" and not config.adaptive_horizon:
        return {}  # mwnav's navigator: nothing to compute on its every tick
    moving = np.asarray(moving, dtype=bool)
    distinct, stage = int(np.count_nonzero(moving)), np.arange(len(moving))
    if config.speed_reference == "top":
        u_ref[:, 0] = np.where(stage < distinct - 1, top_speed, config.end_speed)
    if not config.adaptive_horizon:
        return {}
    return {"stage_weights": (stage < distinct + config.horizon_margin).astype(float)}

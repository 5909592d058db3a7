"""Settings profiles for Table I: mwnav's default navigator, or the authors' controller.

``mwnav table1 --profile paper`` drives the same worlds with :meth:`mwnav.MissionConfig.paper`:
the settings of the authors' ``participant_controller.py`` (and ``param.py``), from
thisisjaskaran/multi-waypoint-indoor-navigation, wherever they have a physical meaning,
converted to this package's SI units. Each is a named setting whose default keeps mwnav's
navigator as it is:

- the next waypoint: greedy by A* grid steps on the known map (``give_best_path``:
  ``NavigatorConfig.ordering_cost="hops"``, method ``"greedy"``), replanned every tick
  (``replan="every_tick"``);
- reached when the norm of the (x, y, yaw) error is below 0.16 (``reach_rule="norm"``);
- the map: more than 65 LiDAR points in one scan block a cell for good, and the waypoint cells
  within 0.85 m of the robot are protected (``scan_votes``,
  :class:`mwnav.navigation.authors.ScanVoteRule`);
- the reference path: 4 points per cell, every second dropped on straight runs
  (:meth:`mwnav.reference.paths.PathConfig.paper`); the MPC's references at consecutive path
  points; the
  nearest point by a KD-tree query on (x, y, yaw) (``nearest_by="xyyaw"``);
- the reference speed: the top speed on every stage, -1.5 (their units: -0.15 m/s) past the
  path's end (``speed_reference="top"``, ``end_speed``);
- the adaptive horizon: stage weights zeroed beyond the references + 3 (``adaptive_horizon``,
  ``MPCConfig.stage_weights``);
- weights: their adaptive yaw-hold schedule (:class:`mwnav.navigation.adaptive.YawHoldSchedule`),
  and the
  fixed weights and speed bounds tied to the switches (``switch_tied``,
  :class:`mwnav.navigation.authors.SwitchTiedWeights`: with turn correction off Q = (56190, 56190,
  19990),
  R = (500, 30) and bounds of +-2 of their units; with adaptive weights and adaptive resolution
  both off R1 = 7);
- the controller: N = 20 and their ``step_horizon = 0.15`` s as the MPC's dt and the control
  period (``MissionConfig.paper().mpc``, :func:`mwnav.navigation.authors.authors_mpc`), IPOPT.

What their code has that has no counterpart here is left at mwnav's values: the simulator and
its tick (Webots' basic time step is not in their code), the sensors' frames and the recovery
moves tied to their Webots robot.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from mwnav.mission import MissionConfig
    from mwnav.mpc import MPCConfig

__all__ = ["PROFILES", "mission_setup"]

PROFILES = ("default", "paper")


def mission_setup(profile: str, *, solver: str = "ipopt") -> tuple[MissionConfig, MPCConfig, str]:
    """The mission settings, the controller's and the next-waypoint method of a profile.

    ``"paper"`` is :meth:`MissionConfig.paper` (its ``mpc`` with ``solver``) and greedy;
    ``"default"`` is ``MissionConfig()`` with an ``MPCConfig(solver=solver)`` and ``"auto"``.

    Examples
    --------
    >>> from mwnav.experiments.profiles import mission_setup
    >>> config, mpc, method = mission_setup("paper")
    >>> method, config.navigator.reach_tolerance, mpc.dt, mpc is config.mpc
    ('greedy', 0.16, 0.15, True)
    >>> mission_setup("default")[2]  # mwnav.simulate's default
    'auto'
    """
    from dataclasses import replace

    from mwnav.mission import MissionConfig
    from mwnav.mpc import MPCConfig

    if profile == "default":
        return MissionConfig(), MPCConfig(solver=solver), "auto"
    if profile != "paper":
        raise ValueError(f"unknown profile {profile!r}: choose one of {PROFILES}")
    base = MissionConfig.paper()
    config = replace(base, mpc=replace(base.mpc, solver=solver))
    return config, config.mpc, "greedy"

"""Settings profiles for Table I: mwnav's default navigator, or the authors' choices.

``mwnav table1 --profile paper`` drives the same worlds with the choices of the authors' code
where they have a physical meaning, converted to this package's SI units:

- the next waypoint: greedy by path length on the known map (their code ranks by A* hops);
- replanning: every tick (order and A* path), not only when the map cuts the path;
- a waypoint is reached within 0.16 m, with the yaw within 0.16 rad of the path's;
- weights: their fixed Q = (8190, 8190, 9990), R = (20, 190) and their adaptive yaw-hold
  schedule, scaled to SI (:func:`mwnav.adaptive.paper_weights` explains how);
- the reference path: 4 points per cell, every second dropped on straight runs
  (:meth:`mwnav.paths.PathConfig.paper`), and the MPC's references at consecutive path points,
  as in their code (the paper's navigator, :meth:`mwnav.navigator.NavigatorConfig.paper`: its
  map rule and raw sensors too).

One setting is ours, chosen to give theirs a physical meaning: the control period. Their
references are consecutive points 0.25 m apart, one per MPC stage, so the period fixes the speed
they ask for; their period is not in the code we read. 0.3 s makes one 0.25 m step per stage the
robot's top speed (0.8 m/s); at mwnav's 0.15 s the references ask for twice that, and on worlds
0-2 the missions collide 3-10 times each. What has no counterpart is left at mwnav's values:
the simulator, the speed limits (their bounds are in their model's units) and the horizon (20,
theirs too).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from mwnav.mission import MissionConfig
    from mwnav.mpc import MPCConfig

__all__ = ["PROFILES", "PAPER_CONTROL_PERIOD", "mission_setup", "paper_navigator_settings"]

PROFILES = ("default", "paper")
PAPER_CONTROL_PERIOD = 0.3  # s: one 0.25 m reference step per stage at the top speed, 0.8 m/s


def paper_navigator_settings() -> dict:
    """The :class:`~mwnav.navigator.NavigatorConfig` fields of the authors' choices.

    Examples
    --------
    >>> from mwnav.experiments.profiles import paper_navigator_settings
    >>> sorted(paper_navigator_settings())  # doctest: +NORMALIZE_WHITESPACE
    ['ordering_cost', 'path', 'reach_tolerance', 'reach_yaw_tolerance', 'replan',
     'schedule']
    """
    from mwnav.adaptive import YawHoldSchedule
    from mwnav.paths import PathConfig

    return {
        "ordering_cost": "hops",  # with method="greedy": the nearest waypoint by A* hops
        "replan": "every_tick",
        "reach_tolerance": 0.16,
        "reach_yaw_tolerance": 0.16,
        "path": PathConfig.paper(),
        "schedule": YawHoldSchedule.paper(),
    }


def mission_setup(profile: str, *, solver: str = "ipopt") -> tuple[MissionConfig, MPCConfig, str]:
    """The mission settings, the controller's and the next-waypoint method of a profile.

    ``"paper"`` starts from :meth:`MissionConfig.paper` (the paper's navigator: its map rule,
    raw sensors) and sets :func:`paper_navigator_settings` on its navigator; the MPC gets the
    authors' fixed weights in SI (:func:`mwnav.adaptive.paper_weights`), used by the rows
    without adaptive weights, and the control period :data:`PAPER_CONTROL_PERIOD`.

    Examples
    --------
    >>> from mwnav.experiments.profiles import mission_setup
    >>> config, mpc, method = mission_setup("paper")
    >>> method, config.navigator.reach_tolerance, round(mpc.Q[2], 2)
    ('greedy', 0.16, 12.2)
    >>> mission_setup("default")[2]  # mwnav.simulate's default
    'auto'
    """
    from dataclasses import replace

    from mwnav.adaptive import paper_weights
    from mwnav.mission import MissionConfig
    from mwnav.mpc import MPCConfig

    if profile == "default":
        return MissionConfig(), MPCConfig(solver=solver), "auto"
    if profile != "paper":
        raise ValueError(f"unknown profile {profile!r}: choose one of {PROFILES}")
    fixed = paper_weights("fixed")
    mpc = MPCConfig(solver=solver, Q=fixed[:3], R=fixed[3:], dt=PAPER_CONTROL_PERIOD)
    base = MissionConfig.paper()
    config = replace(base, navigator=replace(base.navigator, **paper_navigator_settings()))
    return config, mpc, "greedy"

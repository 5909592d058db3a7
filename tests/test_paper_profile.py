"""The authors' choices as settings: every-tick replanning, the yaw in the reached rule."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

import mwnav
from mwnav.events import EventKind
from mwnav.mpc import MPCConfig
from mwnav.navigation.adaptive import YawHoldSchedule, paper_weights
from mwnav.navigation.navigator import NavigatorConfig
from mwnav.reference.paths import PathConfig


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"replan": "always"}, "NavigatorConfig.replan must be one of .*'always'"),
        (
            {"reach_yaw_tolerance": 0.0},
            "reach_yaw_tolerance must be a finite real number > 0 or None",
        ),
        ({"reach_yaw_tolerance": math.nan}, "reach_yaw_tolerance must be a finite real number > 0"),
    ],
)
def test_new_settings_are_checked(kwargs, match):
    with pytest.raises(ValueError, match=match):
        NavigatorConfig(**kwargs)


def test_a_yaw_hold_schedule_is_a_schedule_and_others_are_not():
    assert isinstance(NavigatorConfig(schedule=YawHoldSchedule.paper()).schedule, YawHoldSchedule)
    with pytest.raises(TypeError, match="WeightSchedule or YawHoldSchedule"):
        NavigatorConfig(schedule=(1, 2, 3, 4, 5))


def _mission(**overrides):
    # The replanning and reached rules on their own, with an MPC that drives this world well
    # (the whole authors' controller is tested in test_authors.py).
    world = mwnav.GridWorld.random(1, n_waypoints=3)
    navigator = NavigatorConfig.paper(
        ordering_cost="hops", replan="every_tick", reach_tolerance=0.16,
        reach_yaw_tolerance=0.16, path=PathConfig.paper(), schedule=YawHoldSchedule.paper(),
    )  # fmt: skip
    fixed = paper_weights("fixed")
    mpc = MPCConfig(solver="ipopt", Q=fixed[:3], R=fixed[3:], dt=0.3)
    config = mwnav.MissionConfig(navigator=replace(navigator, **overrides))
    return world, mwnav.simulate(world, config=config, mpc=mpc, method="greedy", max_time=120.0)


def test_every_tick_replanning_keeps_the_path_while_the_route_is_unchanged():
    world, result = _mission()
    assert result.metrics.reached[-1] == world.goal
    replans = sum(e.kind == EventKind.REPLANNED for e in result.events)
    ticks = len(result.trajectory.t)
    assert 0 < replans < ticks / 4  # planned every tick, but a new path only when it differs
    assert len(result.paths) == len({id(p) for p in result.paths})


def test_the_yaw_rule_can_only_delay_reaching():
    # Up to the first waypoint both runs are the same (the rule only decides "reached"), so
    # requiring the yaw too reaches it at the same tick or later, never earlier.
    def first_reach(result):
        times = [e.t for e in result.events if e.kind == EventKind.WAYPOINT_REACHED]
        return min(times, default=math.inf)

    _, with_yaw = _mission()
    _, position_only = _mission(reach_yaw_tolerance=None)
    _, strict = _mission(reach_yaw_tolerance=1e-4)
    assert first_reach(with_yaw) >= first_reach(position_only)
    assert first_reach(strict) > first_reach(position_only)

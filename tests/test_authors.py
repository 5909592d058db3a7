"""The authors' controller as named settings: each one, and that the defaults change nothing."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

import mwnav
from mwnav.mapping import KnownMap, MapConfig
from mwnav.mpc import MPC, MPCConfig
from mwnav.navigation.adaptive import Features, paper_weights
from mwnav.navigation.authors import (
    ScanVoteRule,
    StoppedReach,
    SwitchTiedWeights,
    authors_references,
    known_map_options,
)
from mwnav.navigation.config import NavigatorConfig
from mwnav.navigation.targets import TargetPlanner
from mwnav.reference.paths import build_reference_path

N = 10
X_REF = np.column_stack([0.08 * np.arange(1, N + 1), np.zeros(N), np.zeros(N)])
U_REF = np.tile([0.5, 0.0], (N, 1))


def test_the_paper_profile_is_one_object_with_the_authors_controller():
    paper = mwnav.MissionConfig.paper()
    assert paper.mpc.dt == 0.15 and paper.mpc.horizon == 20 and paper.mpc.stage_weights
    nav = paper.navigator
    assert nav.adaptive_horizon and nav.reach_rule == "norm" and nav.reach_tolerance == 0.16
    assert nav.nearest_by == "xyyaw" and nav.speed_reference == "top"
    assert nav.scan_votes == ScanVoteRule(65, 0.85) and nav.ordering_cost == "hops"
    assert nav.end_speed == pytest.approx(-1.5 * mwnav.DiffDrive().wheel_radius)
    assert mwnav.MissionConfig().mpc is None  # the default keeps navigation_mpc()
    with pytest.raises(TypeError, match="MissionConfig.mpc must be an MPCConfig"):
        mwnav.MissionConfig(mpc="ipopt")


def test_the_defaults_are_mwnavs_navigator():
    nav = NavigatorConfig()
    assert (nav.reach_rule, nav.speed_reference, nav.nearest_by) == ("separate", "cruise", "xy")
    assert not nav.adaptive_horizon and nav.switch_tied is None and nav.scan_votes is None
    assert MPCConfig().model_scale == (1.0, 1.0) and not MPCConfig().stage_weights


def test_stage_weights_of_one_solve_the_same_problem_and_zeros_drop_stages():
    plain = MPC(MPCConfig(horizon=N)).solve(np.zeros(3), X_REF, U_REF)
    staged = MPC(MPCConfig(horizon=N, stage_weights=True))
    ones = staged.solve(np.zeros(3), X_REF, U_REF)
    assert np.allclose(ones.u, plain.u, atol=1e-6)
    # Only the first stage counts: its state reference is 0.08 m ahead, so the robot is asked
    # for 0.08 / 0.15 m/s instead of tracking the 0.5 m/s of every stage.
    first = np.zeros(N)
    first[0] = 1.0
    staged.reset()
    cut = staged.solve(np.zeros(3), X_REF, np.tile([0.0, 0.0], (N, 1)), stage_weights=first)
    staged.reset()
    full = staged.solve(np.zeros(3), X_REF, np.tile([0.0, 0.0], (N, 1)))
    assert not np.allclose(cut.u[0], full.u[0], atol=1e-3)


def test_stage_weights_are_checked():
    with pytest.raises(ValueError, match="needs MPCConfig\\(stage_weights=True\\)"):
        MPC(MPCConfig(horizon=N)).solve(np.zeros(3), X_REF, U_REF, stage_weights=np.ones(N))
    staged = MPC(MPCConfig(horizon=N, stage_weights=True))
    with pytest.raises(ValueError, match="stage_weights must be 10 finite numbers >= 0"):
        staged.solve(np.zeros(3), X_REF, U_REF, stage_weights=-np.ones(N))
    with pytest.raises(ValueError, match="MPCConfig.stage_weights must be a bool"):
        MPCConfig(stage_weights=1)


def test_model_scale_makes_the_prediction_faster_than_the_robot():
    mpc = MPC(MPCConfig(horizon=N, model_scale=(2.0, 1.0)))
    sol = mpc.solve(np.zeros(3), X_REF, U_REF)
    # The model believes v moves the robot twice as far: the plan's states run ahead of v * t.
    t = 0.15 * np.arange(1, N + 1)
    assert np.allclose(sol.x[1:, 0], 2.0 * np.cumsum(sol.u[:, 0]) * 0.15, atol=1e-6)
    assert sol.x[-1, 0] > np.sum(sol.u[:, 0]) * 0.15 * 1.5 and t[-1] > 0


def test_switch_tied_weights_follow_the_authors_overrides():
    tied = SwitchTiedWeights.paper()
    assert tied.weights_for(Features()) == paper_weights("fixed")
    assert tied.weights_for(Features(False, True, False)) == paper_weights("fixed_no_resolution")
    assert tied.weights_for(Features(True, True, False)) == paper_weights("fixed")
    for ar, aw in ((True, True), (False, False)):
        f = Features(adaptive_resolution=ar, turn_correction=False, adaptive_weights=aw)
        assert tied.weights_for(f) == paper_weights("no_turn_correction")
    r = mwnav.DiffDrive().wheel_radius
    slow = tied.mpc_for(Features(turn_correction=False), MPCConfig())
    assert slow.v_bounds == pytest.approx((-2 * r, 2 * r))
    assert tied.mpc_for(Features(), MPCConfig()).v_bounds == pytest.approx((-10.15 * r, 10.15 * r))
    with pytest.raises(
        ValueError, match=r"SwitchTiedWeights.v_bounds must be \(lo, hi\) finite with lo < hi"
    ):
        replace(tied, v_bounds=(1.0, -1.0))


def test_the_navigator_builds_its_mpc_from_the_switches_and_passes_stage_weights():
    task = mwnav.GridWorld.random(1, n_waypoints=2).task()
    config = mwnav.MissionConfig.paper()
    nav = mwnav.Navigator(task, features=Features(turn_correction=False), mpc=config.mpc,
                          config=config.navigator)  # fmt: skip
    assert nav.mpc.config.v_bounds[1] == pytest.approx(2 * mwnav.DiffDrive().wheel_radius)
    assert nav.mpc.config.stage_weights
    plain = mwnav.Navigator(task, mpc=MPCConfig())
    assert plain.mpc.config == MPCConfig()


def test_authors_references_set_speeds_and_stage_weights():
    moving = np.array([True, True, False, False, False, False])
    config = NavigatorConfig(speed_reference="top", end_speed=-0.1, adaptive_horizon=True)
    u_ref = np.zeros((6, 2))
    staged = authors_references(u_ref, moving, config, 0.9)
    assert u_ref[:, 0].tolist() == [0.9, -0.1, -0.1, -0.1, -0.1, -0.1]
    assert staged["stage_weights"].tolist() == [1, 1, 1, 1, 1, 0]  # 2 references + 3
    u_ref[:] = 7.0
    assert authors_references(u_ref, moving, NavigatorConfig(), 0.9) == {}
    assert (u_ref == 7.0).all()


def test_authors_references_take_a_list_of_moving_stages():
    """The navigator hands ``moving`` over as a list of bools: the same as an array."""
    config = NavigatorConfig(speed_reference="top", end_speed=-0.1, adaptive_horizon=True)
    moving = [True, True, True, False, False]
    a, b = np.zeros((5, 2)), np.zeros((5, 2))
    from_list = authors_references(a, moving, config, 0.9)
    from_array = authors_references(b, np.array(moving), config, 0.9)
    assert a.tolist() == b.tolist() == [[0.9, 0], [0.9, 0], [-0.1, 0], [-0.1, 0], [-0.1, 0]]
    assert from_list["stage_weights"].tolist() == from_array["stage_weights"].tolist()


def _face_hits(n: int) -> tuple[np.ndarray, np.ndarray]:
    """``n`` hits on the face x = 2 m of cell (2, 1), seen from (0.5, 1.5)."""
    return np.full(n, 2.0), np.linspace(1.05, 1.95, n)


def test_the_vote_rule_blocks_on_more_than_65_hits_of_one_scan():
    config = replace(MapConfig.paper(), block_at=math.inf)  # only the votes block
    for n, blocked in ((65, set()), (66, {(2, 1)})):
        m = KnownMap(4, config=config, scan_votes=ScanVoteRule())
        assert m.add_scan((0.5, 1.5), *_face_hits(n), robot_cell=(0, 1)) == blocked
    m = KnownMap(4, config=config, scan_votes=ScanVoteRule())
    for _ in range(3):  # 3 x 40 hits: votes count one scan at a time
        assert m.add_scan((0.5, 1.5), *_face_hits(40), robot_cell=(0, 1)) == set()


def test_guarded_cells_are_kept_free_only_near_the_robot():
    config = replace(MapConfig.paper(), block_at=math.inf)
    rule = ScanVoteRule(block_over=65, protect_radius=0.85)
    near = KnownMap(4, config=config, scan_votes=rule, guarded=[(2, 1)])
    assert near.add_scan((1.8, 1.5), *_face_hits(80), robot_cell=(1, 1)) == set()  # 0.7 m away
    far = KnownMap(4, config=config, scan_votes=rule, guarded=[(2, 1)])
    assert far.add_scan((0.5, 1.5), *_face_hits(80), robot_cell=(0, 1)) == {(2, 1)}
    with pytest.raises(
        ValueError, match="ScanVoteRule.protect_radius must be a finite real number >= 0 m"
    ):
        ScanVoteRule(protect_radius=-1.0)


def test_known_map_options_protect_waypoints_for_good_unless_the_rule_is_on():
    task = mwnav.GridWorld.random(2, n_waypoints=3).task()
    mine = known_map_options(task, NavigatorConfig())
    assert set(mine["protected"]) == {task.start, task.goal, *task.waypoints}
    theirs = known_map_options(task, NavigatorConfig(scan_votes=ScanVoteRule()))
    assert theirs["protected"] == (task.start,)
    assert set(theirs["guarded"]) == {task.goal, *task.waypoints}


def _planner(**settings) -> TargetPlanner:
    task = mwnav.GridWorld(4, start=(0, 0), goal=(3, 3), waypoints=((2, 0),)).task()
    config = NavigatorConfig(reach_tolerance=0.16, **settings)
    planner = TargetPlanner(task, KnownMap(4), config, method="greedy", log=lambda *a: None)
    planner.path = build_reference_path([(0, 0), (1, 0), (2, 0)], adaptive=False)
    return planner


def test_the_norm_rule_counts_the_yaw_error_with_the_distance():
    # 0.1 m from the waypoint's centre (2.5, 0.5) with a yaw error of 0.1 rad: |e| = 0.141.
    planner = _planner(reach_rule="norm")
    assert planner.check_reached(np.array([2.4, 0.5, 0.1]))
    # 0.1 m and 0.13 rad: |e| = 0.164 > 0.16, while position alone would reach.
    assert not _planner(reach_rule="norm").check_reached(np.array([2.4, 0.5, 0.13]))
    assert _planner().check_reached(np.array([2.4, 0.5, 0.13]))


def test_a_stopped_robot_reaches_within_the_wider_tolerance():
    rule = StoppedReach(tolerance=0.2, yaw_tolerance=0.07, ticks=3)
    planner = _planner(reach_rule="norm", reach_stopped=rule)
    pose = np.array([2.32, 0.5, 0.0])  # 0.18 m short, as the -1.5 end speed leaves the robot
    assert [planner.check_reached(pose) for _ in range(5)] == [False, False, False, True, False]
    moving = _planner(reach_rule="norm", reach_stopped=rule)
    assert not any(moving.check_reached(pose - [0.01 * k, 0, 0]) for k in range(5))
    with pytest.raises(ValueError, match="StoppedReach.ticks must be an int >= 1"):
        StoppedReach(ticks=0)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"reach_rule": "both"}, "NavigatorConfig.reach_rule must be one of"),
        ({"speed_reference": "fast"}, "NavigatorConfig.speed_reference must be one of"),
        ({"nearest_by": "xyz"}, "NavigatorConfig.nearest_by must be one of"),
        ({"adaptive_horizon": 1}, "NavigatorConfig.adaptive_horizon must be a bool"),
        ({"end_speed": math.nan}, "NavigatorConfig.end_speed must be a finite real number"),
        ({"horizon_margin": -1}, "NavigatorConfig.horizon_margin must be an int >= 0"),
    ],
)
def test_the_new_settings_are_checked(kwargs, match):
    with pytest.raises(ValueError, match=match):
        NavigatorConfig(**kwargs)
    with pytest.raises(TypeError, match="NavigatorConfig.scan_votes must be a ScanVoteRule"):
        NavigatorConfig(scan_votes=65)


def test_a_paper_profile_mission_ticks_at_the_authors_step_with_their_solver():
    world = mwnav.GridWorld.random(3, n_waypoints=2)
    result = mwnav.simulate(
        world, config=mwnav.MissionConfig.paper(), method="greedy", max_time=6.0
    )
    assert np.allclose(np.diff(result.trajectory.t), 0.15)  # config.mpc's dt is the period
    statuses = {t.solver_status for t in result.ticks if t.solver_status is not None}
    assert statuses and all(s.startswith("Solve_Succeeded") for s in statuses)  # IPOPT's words
    assert result.trajectory.v.max() > 0.1

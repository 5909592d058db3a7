"""Holding up where nobody tuned: confirmed "unreachable", safe recoveries, failing controllers,
noisy sensors and dropped readings."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mwnav import GridWorld, MPCConfig, under_test
from mwnav.benchmarks.judge import false_reaches
from mwnav.events import EventKind
from mwnav.interfaces import LidarScan, Observation
from mwnav.mapping import KnownMap
from mwnav.mapping.reachability import check_reachability
from mwnav.mission import MissionConfig, simulate
from mwnav.navigation.navigator import Navigator
from mwnav.navigation.recovery import backoff_is_free
from mwnav.sim import fault_preset, noise_preset


def _corridor_world() -> GridWorld:
    # A wall along j = 2 with a gap at i = 5; waypoints on both sides.
    return GridWorld(6, (0, 0), (0, 5), [(4, 0), (3, 4)], [(i, 2) for i in range(5)])


# --- "unreachable" is a claim to check ----------------------------------------------------------
def test_an_unconfirmed_wall_is_a_suspect_with_a_place_to_look_from():
    m = KnownMap(5, protected=[(0, 0), (4, 4)])
    m.block([(2, j) for j in range(5)])  # a wall from afar: no close views
    verdict = check_reachability(m, (0, 0), (4, 4))
    assert not verdict.reachable and not verdict.confirmed
    assert verdict.suspect[0] == 2 and verdict.look_from == (1, verdict.suspect[1])
    for j in range(5):
        m.confirm((2, j))
    assert check_reachability(m, (0, 0), (4, 4)) == (False, True, None, None)


def _drive_with_gap_blocked(config=None):
    from mwnav.sim import Simulator

    world = _corridor_world()
    sim = Simulator(world)
    nav = Navigator(world.task(), config=config)
    nav.known_map.block([(5, 2)])  # the corridor's only gap, wrongly blocked on the map
    ticks = []
    while sim.t < 300.0 and not nav.done:
        ticks.append(nav.step(sim.observe(), 0.15))
        sim.step(*ticks[-1].command, 0.15)
    events = [e for t in ticks for e in t.events]
    return world, nav, sim, events


def test_a_falsely_blocked_gap_is_freed_and_the_mission_completes():
    world, nav, sim, events = _drive_with_gap_blocked()
    assert (EventKind.OBSTACLE_CLEARED, (5, 2)) in [(e.kind, e.cell) for e in events]
    assert not [e for e in events if e.kind == EventKind.WAYPOINT_UNREACHABLE]
    assert nav.reached[-1] == world.goal and set(nav.reached) == {(4, 0), (3, 4), (0, 5)}
    assert not sim.collisions


def test_unreachable_is_withheld_until_the_walls_are_confirmed():
    # A map that cannot free cells (no pass-through evidence): the gap stays blocked, so the
    # waypoint beyond it really is cut off on the map. The navigator must look at the suspect
    # before giving the waypoint up, and say so.
    from mwnav.mapping import MapConfig
    from mwnav.navigation.navigator import NavigatorConfig

    config = NavigatorConfig(map=MapConfig.paper())
    _, nav, sim, events = _drive_with_gap_blocked(config)
    kinds = [(e.kind, e.cell) for e in events]
    first_gave_up = kinds.index((EventKind.WAYPOINT_UNREACHABLE, (3, 4)))
    looks = [k for k, (kind, cell) in enumerate(kinds) if kind == EventKind.INSPECTING]
    assert looks and looks[0] < first_gave_up
    assert "confirmed" in events[first_gave_up].detail
    assert not sim.collisions


def test_a_truly_walled_in_waypoint_is_given_up_only_after_confirmation():
    walls = [(3, 4), (5, 4), (4, 3), (4, 5)]
    world = GridWorld(7, (0, 0), (6, 6), [(2, 1), (4, 4), (1, 5)], walls)
    result = simulate(world, max_time=300.0)
    gave_up = result.events_of(EventKind.WAYPOINT_UNREACHABLE)
    assert [e.cell for e in gave_up] == [(4, 4)] and "confirmed" in gave_up[0].detail
    assert result.metrics.success  # every reachable waypoint and the goal, no contact


# --- recoveries that look first ---------------------------------------------------------------
def test_backoff_refuses_to_drive_into_a_wall_or_a_scanned_obstacle():
    m = KnownMap(5)
    none = np.array([])
    facing_away = np.array([0.5, 2.5, 0.0])  # backing up goes -x, towards the grid's edge
    assert not backoff_is_free(m, facing_away, 0.3, 0.27, none, none)
    inside = np.array([2.5, 2.5, 0.0])
    assert backoff_is_free(m, inside, 0.2, 0.27, none, none)
    m.block([(1, 2)])
    assert not backoff_is_free(m, inside, 0.3, 0.27, none, none)
    fresh = KnownMap(5)
    assert not backoff_is_free(fresh, inside, 0.3, 0.27, np.array([2.0]), np.array([2.5]))


class _StandStill:
    """Reports success but never moves the robot: the stuck recovery must act, safely."""

    def __init__(self) -> None:
        self.horizon, self.dt = 10, MPCConfig().dt

    def solve(self, x0, x_ref, u_ref, weights=None):
        return _Solution(np.zeros((10, 2)), True, "Solve_Succeeded")

    def reset(self) -> None:
        pass


class _Solution:
    def __init__(self, u, success, status) -> None:
        self.u, self.success, self.status = u, success, status


def test_repeated_stuck_recoveries_end_the_mission_without_contact():
    result = simulate(_corridor_world(), controller=_StandStill(), max_time=300.0)
    aborted = result.events_of(EventKind.MISSION_ABORTED)
    assert len(aborted) == 1 and "stuck" in aborted[0].detail
    assert result.metrics.collisions == 0 and not result.metrics.success
    assert result.trajectory.t[-1] < 100.0  # ended by itself, long before max_time
    assert len(result.events_of(EventKind.RECOVERY)) <= MissionConfig().navigator.max_recoveries


# --- failing controllers ----------------------------------------------------------------------
class _Flaky:
    """An MPC that fails (or raises) on the ticks ``fails(k)`` says."""

    def __init__(self, fails, *, raises: bool = False) -> None:
        from mwnav.mpc import MPC

        self._mpc = MPC(MPCConfig())
        self.horizon, self.dt = self._mpc.horizon, self._mpc.dt
        self.fails, self.raises, self.k = fails, raises, 0

    def solve(self, x0, x_ref, u_ref, weights=None):
        self.k += 1
        if self.fails(self.k):
            if self.raises:
                raise RuntimeError("solver exploded")
            return _Solution(np.full((self.horizon, 2), np.nan), False, "Infeasible")
        return self._mpc.solve(x0, x_ref, u_ref, weights=weights)

    def reset(self) -> None:
        self._mpc.reset()


@pytest.mark.parametrize("raises", [False, True], ids=["fails", "raises"])
def test_a_controller_that_always_fails_stops_safely_and_ends_the_mission(raises):
    result = simulate(_corridor_world(), controller=_Flaky(lambda k: True, raises=raises))
    aborted = result.events_of(EventKind.MISSION_ABORTED)
    assert len(aborted) == 1 and "controller failed" in aborted[0].detail
    assert ("RuntimeError" in aborted[0].detail) == raises
    assert result.metrics.collisions == 0
    assert aborted[0].t <= 60.0 and result.trajectory.t[-1] <= 60.0 + 1.0
    assert np.all(result.log.v[result.log.t > 1.0] == 0.0)  # stopped, never backed off blindly


def test_a_controller_that_fails_every_third_tick_still_succeeds():
    result = simulate(_corridor_world(), controller=_Flaky(lambda k: k % 3 == 0), max_time=200.0)
    assert result.metrics.success, result.metrics.table()
    fallbacks = result.events_of(EventKind.SOLVER_FALLBACK)
    assert fallbacks and all("shifted previous plan" in e.detail for e in fallbacks)
    assert not result.log.solver_success[result.log.solved].all()


# --- sensors: dropouts and noise --------------------------------------------------------------
def test_nan_inf_and_missing_readings_are_dropouts_not_crashes():
    world = _corridor_world()
    nav = Navigator(world.task())
    scan = LidarScan(np.linspace(-1.5, 1.5, 50), np.full(50, np.nan))
    readings = [(np.nan, np.nan), (np.inf, 0.0), None, (0.5, 0.5)]
    yaws = [np.nan, None, np.inf, 0.0]
    odometry = [None, (np.nan, 0.0), (0.1, np.inf), (0.0, 0.0)]
    for k, (gps, yaw, odo) in enumerate(zip(readings, yaws, odometry, strict=True)):
        tick = nav.step(Observation(0.15 * k, gps, yaw, scan, odo), 0.15)
        assert np.isfinite(tick.pose).all() and all(map(math.isfinite, tick.command))
    assert math.dist(tick.pose[:2], (0.5, 0.5)) < 0.2


def test_an_outlier_gps_reading_is_gated_and_logged():
    world = _corridor_world()
    nav = Navigator(world.task())
    scan = LidarScan(np.zeros(1), np.full(1, np.inf))
    for k in range(5):
        nav.step(Observation(0.15 * k, (0.5, 0.5), 0.0, scan, (0.0, 0.0)), 0.15)
    tick = nav.step(Observation(0.75, (3.5, 0.5), 0.0, scan, (0.0, 0.0)), 0.15)
    assert [e.kind for e in tick.events if e.kind == EventKind.READING_REJECTED]
    assert math.dist(tick.pose[:2], (0.5, 0.5)) < 0.05


NOISY_SEEDS = [2, 5] if under_test() else [2, 5, 8, 11]


@pytest.mark.slow
@pytest.mark.parametrize("noise", ["realistic", "harsh"])
def test_noisy_missions_succeed_on_several_worlds(noise):
    config = MissionConfig(sim=noise_preset(noise))
    for seed in NOISY_SEEDS:
        world = GridWorld.random(seed, size=6, n_waypoints=4, n_obstacles=(6, 9))
        result = simulate(world, config=config, seed=seed, max_time=300.0)
        assert result.metrics.success, (seed, result.metrics.table())
        assert result.discovered <= world.obstacles, seed


def test_a_controller_that_starts_failing_mid_mission_stops_and_ends_within_a_minute():
    ok_ticks = 60  # about 9 s of good solves, then nothing but failures
    result = simulate(_corridor_world(), controller=_Flaky(lambda k: k > ok_ticks), max_time=300.0)
    aborted = result.events_of(EventKind.MISSION_ABORTED)
    first_failure = result.log.t[result.log.solved & ~result.log.solver_success][0]
    assert len(aborted) == 1 and aborted[0].t - first_failure <= 60.0
    assert result.metrics.collisions == 0


# --- mis-scaled wheels under harsh noise --------------------------------------------------------
@pytest.mark.parametrize("seed", [7_840_007, 7_840_013])
def test_slipping_wheels_under_harsh_noise_neither_fake_a_bias_nor_wall_targets_in(seed):
    # Wheels reading 10 % too much motion (and 10 % noise): dead reckoned from the known start,
    # the pose runs ahead of the GPS by more than the bias check's 0.15 m within 2 s. A filter
    # without the odometry scale in its state stayed sure of that pose (std 0.02 m, error
    # 0.2 m), and a bias check without its covariance subtracted a bias that is not there: both
    # built the map from a shifted pose and gave every target up within 4 s.
    world = GridWorld.random(seed)
    sim = fault_preset("odometry-slip", base=noise_preset("harsh"))
    result = simulate(world, config=MissionConfig(sim=sim), seed=seed)
    assert result.metrics.success and result.metrics.collisions == 0
    assert false_reaches(result) == 0
    assert not [e for e in result.events if "GPS biased" in e.detail]

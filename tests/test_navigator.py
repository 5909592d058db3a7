"""The navigator on its own: it knows only what its LiDAR saw, skips walled-in waypoints, replans
only when it must, and degrades safely when the controller fails or the robot gets stuck."""

from dataclasses import dataclass

import numpy as np
import pytest

from mwnav import Features, GridWorld, MPCConfig
from mwnav.events import EventKind
from mwnav.mission import simulate
from mwnav.navigation.navigator import Navigator, NavigatorConfig
from mwnav.sim import Simulator


def _drive(sim: Simulator, nav: Navigator, ticks: int, dt: float = 0.15) -> None:
    for _ in range(ticks):
        v, w = nav.step(sim.observe(), dt).command
        sim.step(v, w, dt)
        if nav.done:
            break


def _corridor_world() -> GridWorld:
    # A 6x6 world: a wall of obstacles along j = 2 with a gap at i = 5.
    wall = [(i, 2) for i in range(5)]
    return GridWorld(6, (0, 0), (0, 5), [(4, 0), (3, 4)], wall)


def test_navigator_knows_only_what_its_lidar_saw():
    world = _corridor_world()
    sim = Simulator(world)
    nav = Navigator(world.task())
    assert nav.known_map.blocked == frozenset()  # unknown environment: starts empty
    # Swap the ground truth after the navigator exists: it must map the new world, not the old.
    new_obstacles = {(2, 1), (5, 3)}
    sim.replace_obstacles(new_obstacles)
    _drive(sim, nav, 10)
    assert nav.known_map.blocked, "the LiDAR saw nothing"
    assert nav.known_map.blocked <= new_obstacles
    assert not nav.known_map.blocked & set(world.obstacles)


def test_walled_in_waypoint_is_reported_and_the_others_are_visited():
    # Waypoint (4, 4) is enclosed by obstacles on all four sides.
    walls = [(3, 4), (5, 4), (4, 3), (4, 5)]
    world = GridWorld(7, (0, 0), (6, 6), [(2, 1), (4, 4), (1, 5)], walls)
    assert world.unreachable() == [(4, 4)]
    result = simulate(world, max_time=200.0)
    unreachable = result.events_of(EventKind.WAYPOINT_UNREACHABLE)
    assert [e.cell for e in unreachable] == [(4, 4)]
    assert set(result.metrics.reached) == {(2, 1), (1, 5), (6, 6)}
    assert result.metrics.reached[-1] == (6, 6)
    assert result.metrics.unreachable == [(4, 4)]
    assert result.metrics.success  # every reachable waypoint and the goal, no collision


def test_replans_only_when_the_map_changes_on_the_path_or_a_waypoint_is_reached():
    result = simulate(_corridor_world(), max_time=120.0)
    replans = result.events_of(EventKind.REPLANNED)
    reached = result.events_of(EventKind.WAYPOINT_REACHED)
    found = result.events_of(EventKind.OBSTACLE_FOUND)
    # The first plan, one per reached waypoint (not after the goal), and map-driven ones.
    assert len(replans) >= 1 + len(reached) - 1
    assert len(replans) <= 1 + len(reached) + len(found)
    for e in replans[1:]:
        assert any(abs(e.t - other.t) < 1e-9 for other in found + reached)


@dataclass
class _FailingSolution:
    u: np.ndarray
    success: bool = False
    status: str = "Maximum_Iterations_Exceeded"


class _FailingController:
    """A controller whose every solve fails, returning a shifted plan of 0.3 m/s."""

    def __init__(self, horizon: int = 10) -> None:
        self.horizon, self.dt = horizon, MPCConfig().dt
        self.resets = 0

    def solve(self, x0, x_ref, u_ref, weights=None):
        return _FailingSolution(u=np.tile([0.3, 0.0], (self.horizon, 1)))

    def reset(self):
        self.resets += 1


def test_solver_failure_falls_back_to_the_shifted_plan_then_stops():
    world = _corridor_world()
    sim = Simulator(world)
    nav = Navigator(world.task(), controller=_FailingController(), config=NavigatorConfig())
    commands = []
    for _ in range(6):
        v, w = nav.step(sim.observe(), 0.15).command
        commands.append((v, w))
        sim.step(v, w, 0.15)
    fallbacks = [e for e in nav.events if e.kind == EventKind.SOLVER_FALLBACK]
    assert len(fallbacks) == 6
    limit = nav.config.max_fallbacks
    assert all(c == (0.3, 0.0) for c in commands[:limit])  # the shifted previous plan
    assert all(c == (0.0, 0.0) for c in commands[limit:])  # then a stop
    assert "stopping" in fallbacks[-1].detail and "Maximum_Iterations" in fallbacks[0].detail


class _StandStill:
    def __init__(self) -> None:
        self.horizon, self.dt = 10, MPCConfig().dt
        self.resets = 0

    def solve(self, x0, x_ref, u_ref, weights=None):
        return _FailingSolution(u=np.zeros((10, 2)), success=True, status="Solve_Succeeded")

    def reset(self):
        self.resets += 1


def test_no_progress_triggers_stuck_then_recovery_with_backing_off():
    world = _corridor_world()
    sim = Simulator(world)
    controller = _StandStill()
    config = NavigatorConfig(stuck_time=1.0, backoff_time=0.6)
    nav = Navigator(world.task(), controller=controller, config=config)
    commands = []
    for _ in range(20):
        v, w = nav.step(sim.observe(), 0.15).command
        commands.append(v)
        sim.step(v, w, 0.15)
    kinds = [e.kind for e in nav.events]
    assert EventKind.STUCK in kinds and EventKind.RECOVERY in kinds
    assert kinds.index(EventKind.STUCK) < kinds.index(EventKind.RECOVERY)
    assert config.backoff_speed in commands  # it backed off
    assert controller.resets >= 1  # the warm start was dropped


def test_navigator_config_is_validated():
    with pytest.raises(ValueError, match="reach_tolerance"):
        NavigatorConfig(reach_tolerance=0.0)
    with pytest.raises(ValueError, match="ordering_cost"):
        NavigatorConfig(ordering_cost="manhattan-ish")
    with pytest.raises(ValueError, match="backoff_speed"):
        NavigatorConfig(backoff_speed=0.2)


def test_path_length_ordering_cost_also_completes_the_mission():
    config_world = _corridor_world()
    from mwnav.mission import MissionConfig

    config = MissionConfig(navigator=NavigatorConfig(ordering_cost="path"))
    result = simulate(config_world, config=config, features=Features(), max_time=120.0)
    assert result.metrics.success


def test_the_speed_asked_for_does_not_chatter_on_a_straight_run():
    # The resampled references start from the robot's own place on the path: measured from the
    # next path point instead, they jump as the robot passes each point, and v with them.
    world = GridWorld(8, (0, 0), (7, 0), [], [])
    result = simulate(world, max_time=60.0)
    assert result.metrics.success
    v, t = result.log.v, result.log.t
    cruise = (t > 3.0) & (t < t[-1] - 3.0)
    assert cruise.sum() > 10
    assert np.abs(np.diff(v[cruise])).max() < 0.05

"""The swap points' contracts: duck-typed controllers, strategies, estimators and recorders.

Each swap is one argument of ``simulate``; a class that merely has the members qualifies, and one
that lacks a member is refused with a one-line TypeError that names it.
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

import mwnav
from mwnav import GridWorld, MPCConfig
from mwnav.contracts import check_contract
from mwnav.estimation import FilterEstimator, PassThrough, PoseEstimator, odometry_or_command
from mwnav.events import EventKind
from mwnav.interfaces import LidarScan, Observation
from mwnav.mission import MissionConfig, simulate
from mwnav.mission.result import TickRecorder
from mwnav.mpc import MPC
from mwnav.navigation.config import ORDERING_COSTS, NavigatorConfig
from mwnav.navigation.navigator import Navigator, navigation_mpc
from mwnav.sim.faults import fault_preset
from mwnav.sim.noise import noise_preset


def _world() -> GridWorld:
    # Small: two waypoints around an L of obstacles, so a mission has turns, a discovery and a
    # replan, and ends in about 140 ticks.
    return GridWorld(5, (0, 0), (4, 4), [(4, 0), (2, 2)], [(1, 1), (2, 1), (3, 1), (3, 2), (1, 3)])


def _open_world() -> GridWorld:
    # Three waypoints in the open, far apart, so that the visiting order is the strategy's.
    return GridWorld(6, (0, 0), (5, 5), [(5, 0), (0, 5), (2, 2)], [(4, 3)])


# --- Controller ---------------------------------------------------------------------------------
class WrappedMPC:
    """The built-in MPC behind a class of its own: no inheritance, only the members."""

    def __init__(self) -> None:
        self._mpc = MPC(navigation_mpc())
        self.horizon, self.dt = self._mpc.horizon, self._mpc.dt
        self.solves = self.resets = 0

    def reset(self) -> None:
        self.resets += 1
        self._mpc.reset()

    def solve(self, x0, x_ref, u_ref, weights=None):
        self.solves += 1
        return self._mpc.solve(x0, x_ref, u_ref, weights)


class NoPeriod:
    horizon = 10

    def reset(self) -> None:
        pass

    def solve(self, x0, x_ref, u_ref, weights=None):
        raise AssertionError("never called")


def test_the_built_in_mpc_is_a_controller():
    mpc = MPC(MPCConfig(horizon=7, dt=0.1))
    assert isinstance(mpc, mwnav.Controller)
    assert (mpc.horizon, mpc.dt) == (7, 0.1)


def test_a_wrapped_mpc_is_a_controller_and_drives_the_same_mission():
    wrapped = WrappedMPC()
    assert isinstance(wrapped, mwnav.Controller) and not isinstance(wrapped, MPC)
    result = simulate(_world(), controller=wrapped, max_time=120.0)
    assert result.metrics.success, result.metrics.table()
    assert wrapped.solves == int(result.log.solved.sum()) > 50
    built_in = simulate(_world(), max_time=120.0)
    np.testing.assert_array_equal(result.trajectory.x, built_in.trajectory.x)
    np.testing.assert_array_equal(result.trajectory.yaw, built_in.trajectory.yaw)


def test_a_class_without_dt_is_not_a_controller_and_simulate_says_so():
    assert not isinstance(NoPeriod(), mwnav.Controller)
    with pytest.raises(
        TypeError, match=r"controller NoPeriod is not a Controller: it lacks dt \("
    ) as err:
        simulate(_world(), controller=NoPeriod())
    assert "\n" not in str(err.value) and "solve(x0, x_ref, u_ref, weights=None)" in str(err.value)
    with pytest.raises(TypeError, match="it lacks dt"):
        Navigator(_world().task(), controller=NoPeriod())


@pytest.mark.parametrize(
    "horizon, dt, field", [(0, 0.1, "horizon"), ("10", 0.1, "horizon"), (10, 0.0, "dt"),
                           (10, math.nan, "dt"), (10, True, "dt")],
)  # fmt: skip
def test_a_controller_with_a_bad_horizon_or_dt_is_refused_before_any_work(horizon, dt, field):
    bad = WrappedMPC()
    bad.horizon, bad.dt = horizon, dt
    with pytest.raises(ValueError, match=rf"^controller\.{field} must be"):
        simulate(_world(), controller=bad)
    with pytest.raises(ValueError, match=rf"^controller\.{field} must be"):
        Navigator(_world().task(), controller=bad)


def test_the_controllers_dt_is_the_control_period_unless_the_config_sets_one():
    class Slow(WrappedMPC):
        def __init__(self) -> None:
            super().__init__()
            self.dt = 0.2

    fast = simulate(_world(), controller=Slow(), max_time=2.0)
    np.testing.assert_allclose(np.diff(fast.trajectory.t), 0.2)
    fixed = simulate(_world(), controller=Slow(), max_time=2.0,
                     config=MissionConfig(control_period=0.05))  # fmt: skip
    np.testing.assert_allclose(np.diff(fixed.trajectory.t), 0.05)


def test_who_decides_the_controller():
    def horizon(result) -> int:
        return next(len(t.window) for t in result.ticks if t.window is not None)

    config = MissionConfig(mpc=MPCConfig(solver="rti", horizon=8, dt=0.1))
    from_config = simulate(_world(), config=config, max_time=3.0)
    assert horizon(from_config) == 8 and np.allclose(np.diff(from_config.trajectory.t), 0.1)
    shorthand = simulate(_world(), config=config, mpc=MPCConfig(solver="rti", horizon=12),
                         max_time=3.0)  # fmt: skip
    assert horizon(shorthand) == 12
    assert np.allclose(np.diff(shorthand.trajectory.t), MPCConfig().dt)
    with pytest.raises(ValueError, match="not both"):
        simulate(_world(), controller=WrappedMPC(), mpc=MPCConfig())
    with pytest.raises(ValueError, match="not both"):
        Navigator(_world().task(), controller=WrappedMPC(), mpc=MPCConfig())


# --- OrderingStrategy ---------------------------------------------------------------------------
def test_a_plain_function_is_an_ordering_strategy():
    def nearest(start, waypoints, goal, cost):
        return [*sorted(waypoints, key=lambda w: cost(start, w)), goal]

    assert isinstance(nearest, mwnav.OrderingStrategy)
    assert not isinstance("greedy", mwnav.OrderingStrategy)


@pytest.mark.parametrize("ordering_cost", ORDERING_COSTS)
def test_a_plain_function_strategy_runs_under_every_ordering_cost(ordering_cost):
    seen = []

    def farthest_first(start, waypoints, goal, cost):
        for a, b in [(start, w) for w in waypoints] + [(w, goal) for w in waypoints]:
            seen.append((a, b, cost(a, b)))
        return [*sorted(waypoints, key=lambda w: (-cost(start, w), w)), goal]

    world = _open_world()
    config = MissionConfig(navigator=NavigatorConfig(ordering_cost=ordering_cost))
    result = simulate(world, method=farthest_first, config=config, max_time=200.0)
    assert result.metrics.success, result.metrics.table()
    assert result.order[0] in {(5, 0), (0, 5)}  # a far corner first, never the near (2, 2)
    assert seen and all(isinstance(c, float) and math.isfinite(c) for _, _, c in seen)
    for a, b, c in seen:
        steps = abs(a[0] - b[0]) + abs(a[1] - b[1])
        if ordering_cost == "euclidean":
            assert c == pytest.approx(math.dist(a, b))
        elif ordering_cost == "manhattan":
            assert c == steps
        else:  # the known map's shortest path: at least the grid steps between the cells
            assert c >= (steps if ordering_cost == "hops" else steps * world.cell_size) - 1e-9


@pytest.mark.parametrize("option", [{"gamma": 0.5}, {"gamma": 2.0}, {"seed": 3}])
def test_options_a_strategy_cannot_take_are_refused(option):
    def mine(start, waypoints, goal, cost):
        return [*waypoints, goal]

    name = next(iter(option))
    if name == "gamma":
        with pytest.raises(TypeError, match=rf"^gamma={option[name]!r} .* strategy mine") as err:
            simulate(_world(), method=mine, **option)
        assert "\n" not in str(err.value)
    with pytest.raises(TypeError, match=rf"{name}=.*drop {name}="):
        Navigator(_world().task(), method=mine, **option)


def test_the_named_methods_keep_their_options_and_simulate_seeds_the_noise_for_a_strategy():
    Navigator(_world().task(), method="probabilistic", gamma=1.5, seed=3)

    def mine(start, waypoints, goal, cost):
        return [*waypoints, goal]

    noisy = MissionConfig(sim=noise_preset("realistic"))
    one = simulate(_world(), method=mine, seed=1, config=noisy, max_time=3.0)
    two = simulate(_world(), method=mine, seed=2, config=noisy, max_time=3.0)
    assert not np.array_equal(one.log.pose, two.log.pose)


def test_a_strategy_may_return_numpy_cells_and_the_result_still_serialises():
    def as_arrays(start, waypoints, goal, cost):
        return np.array([*sorted(waypoints, key=lambda w: cost(start, w)), goal])

    result = simulate(_world(), method=as_arrays, max_time=120.0)
    assert result.metrics.success and all(type(i) is int for c in result.order for i in c)
    assert '"reached"' in result.to_json()


def test_a_strategy_that_returns_no_known_cell_is_a_clear_error():
    def lost(start, waypoints, goal, cost):
        return [(9, 9)]

    with pytest.raises(ValueError, match=r"the strategy lost must return the waypoints"):
        simulate(_world(), method=lost, max_time=5.0)


@pytest.mark.parametrize(
    "answer",
    [
        lambda s, w, g, c: list(w),  # no goal
        lambda s, w, g, c: [w[0], *w, g],  # a waypoint twice
        lambda s, w, g, c: [*w[1:], g],  # a waypoint left out
        lambda s, w, g, c: [*w, (9, 9), g],  # a cell that is no waypoint
        lambda s, w, g, c: [g, *w],  # the goal first
        lambda s, w, g, c: None,
        lambda s, w, g, c: [(0.5, 1), g],
    ],
    ids=["no-goal", "twice", "missing", "foreign", "goal-first", "none", "half-cell"],
)
def test_a_strategy_must_return_every_waypoint_once_then_the_goal(answer):
    with pytest.raises(ValueError, match=r"in visiting order, each once, then the goal"):
        simulate(_world(), method=answer, max_time=5.0)


def test_a_controller_class_or_members_set_to_none_are_named():
    class Unset:
        horizon, dt, solve, reset = 10, 0.15, None, None

    with pytest.raises(
        TypeError, match=r"controller Unset is not a Controller: it lacks reset, solve \("
    ):
        simulate(_world(), controller=Unset(), max_time=1.0)

    class Whole:
        horizon, dt = 10, 0.15

        def reset(self): ...

        def solve(self, x0, x_ref, u_ref, weights=None): ...

    with pytest.raises(
        TypeError,
        match=r"controller is the class Whole, not an instance of it: pass controller=Whole\(...\)",
    ):
        simulate(_world(), controller=Whole, max_time=1.0)


# --- Estimator ----------------------------------------------------------------------------------
class GpsCompass:
    """A duck-typed estimator: the GPS and IMU as read, held through dropouts; told commands."""

    def __init__(self) -> None:
        self.pose, self.steps, self.commands = np.array([0.5, 0.5, 0.0]), 0, []

    def step(self, observation, dt):
        self.steps += 1
        if observation.gps is not None:
            self.pose[:2] = observation.gps
        if observation.imu_yaw is not None:
            self.pose[2] = observation.imu_yaw
        return self.pose.copy(), np.diag([1e-4, 1e-4, 1e-4])

    def commanded(self, command):
        self.commands.append(tuple(command))


def test_a_duck_typed_estimator_drives_a_mission():
    mine = GpsCompass()
    assert isinstance(mine, mwnav.Estimator)
    result = simulate(_world(), estimator=mine, max_time=120.0)
    assert result.metrics.success, result.metrics.table()
    assert mine.steps == len(result.ticks)
    assert mine.commands == [tuple(t.command) for t in result.ticks]
    assert all(t.pose_std == pytest.approx((0.01, 0.01)) for t in result.ticks)


def test_an_estimator_without_step_or_with_a_bad_answer_is_refused():
    class Blind:
        def update(self, observation, dt): ...

    with pytest.raises(TypeError, match="estimator Blind is not an Estimator: it lacks step"):
        simulate(_world(), estimator=Blind())

    class Flat:
        def step(self, observation, dt):
            return (0.5, 0.5)

    with pytest.raises(TypeError, match=r"Flat.step must return \(pose"):
        simulate(_world(), estimator=Flat(), max_time=1.0)


def test_both_built_in_estimators_are_estimators():
    assert isinstance(PassThrough(), mwnav.Estimator)
    assert isinstance(FilterEstimator(), mwnav.Estimator)


def _no_odometry(t: float) -> Observation:
    return Observation(t, None, None, LidarScan(np.zeros(1), np.full(1, np.inf)), None)


def test_one_policy_for_a_missing_odometry_reading_the_last_command():
    assert odometry_or_command(None, (0.4, 0.1)) == (0.4, 0.1, False)
    assert odometry_or_command((0.2, 0.0), (0.4, 0.1)) == (0.2, 0.0, True)
    ekf = FilterEstimator(start=(0.0, 0.0))
    ekf.step(Observation(0.0, (0.0, 0.0), 0.0, _no_odometry(0).lidar, (0.0, 0.0)), 0.1)
    raw, bare = PassThrough(start=(0.0, 0.0, 0.0)), PoseEstimator((0.0, 0.0, 0.0))
    for estimator in (ekf, raw):
        estimator.commanded((0.5, 0.0))
    for k in range(1, 5):
        ekf_pose, _ = ekf.step(_no_odometry(0.1 * k), 0.1)
        raw_pose, _ = raw.step(_no_odometry(0.1 * k), 0.1)
        bare_pose = bare.step(None, None, None, 0.1, command=(0.5, 0.0))
    np.testing.assert_allclose(ekf_pose, [0.2, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(raw_pose, ekf_pose, atol=1e-12)
    np.testing.assert_allclose(bare_pose, ekf_pose, atol=1e-12)
    assert bare.counts["odometry"].dropped == 4


@pytest.mark.parametrize("estimation", ["ekf", "raw"])
def test_without_wheel_encoders_the_robot_still_gets_there(estimation):
    # The last command stands in for the odometry; holding the last reading (zero) instead
    # leaves the filter believing the robot never moved.
    sim = fault_preset("odometry-gone", base=noise_preset("realistic"))
    config = MissionConfig(sim=sim, navigator=NavigatorConfig(estimation=estimation))
    result = simulate(_world(), config=config, seed=1, max_time=120.0)
    assert result.metrics.success, result.metrics.table()
    pose = result.log.pose
    error = np.hypot(pose[:, 0] - result.trajectory.x, pose[:, 1] - result.trajectory.y)
    assert error.mean() < 0.15


# --- MissionRecorder ----------------------------------------------------------------------------
class CountingRecorder:
    """A duck-typed recorder: the built-in one inside, plus a count of what it was given."""

    def __init__(self) -> None:
        self._inner, self.ticks, self.collisions = TickRecorder(), 0, None

    def record(self, tick, truth, laps):
        assert len(truth) == 6 and len(laps) == 4 and laps[0] <= laps[3]
        self.ticks += 1
        self._inner.record(tick, truth, laps)

    def result(self, world, *, dt, wall, collisions, timeout=None):
        self.collisions, self.timeout = list(collisions), timeout
        return self._inner.result(world, dt=dt, wall=wall, collisions=collisions, timeout=timeout)


def test_a_duck_typed_recorder_turns_the_ticks_into_the_result():
    mine = CountingRecorder()
    assert isinstance(mine, mwnav.MissionRecorder)
    result = simulate(_world(), recorder=mine, max_time=3.0)
    assert mine.ticks == len(result.ticks) == len(result.trajectory.t)
    assert mine.timeout is not None and mine.timeout.kind == EventKind.MISSION_TIMEOUT
    assert result.events_of(EventKind.MISSION_TIMEOUT) == [mine.timeout]
    with pytest.raises(TypeError, match="recorder dict is not a MissionRecorder: it lacks record"):
        simulate(_world(), recorder={})


def test_a_recorder_records_one_mission():
    recorder = TickRecorder()
    simulate(_world(), recorder=recorder, max_time=1.0)
    with pytest.raises(RuntimeError, match="use a new one"):
        simulate(_world(), recorder=recorder, max_time=1.0)


# --- the package's face -------------------------------------------------------------------------
def test_check_contract_returns_what_qualifies():
    wrapped = WrappedMPC()
    assert check_contract(wrapped, mwnav.Controller, "controller") is wrapped


def test_import_mwnav_keeps_the_heavy_names_reachable_and_lazy():
    code = (
        "import sys, mwnav\n"
        "assert isinstance(mwnav.Controller, type) and mwnav.OrderingStrategy\n"
        "assert 'casadi' not in sys.modules, 'the contracts loaded CasADi'\n"
        "assert mwnav.MPC.__name__ == 'MPC' and mwnav.MPCConfig().horizon > 0\n"
        "assert mwnav.mpc.MPC is mwnav.MPC and mwnav.estimation.PassThrough\n"
        "names = {'Controller', 'Estimator', 'MissionRecorder', 'OrderingStrategy'}\n"
        "assert names <= set(mwnav.__all__)\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)

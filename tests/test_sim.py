"""The simulator: driving through the diff-drive model, contacts, walls, GPS/IMU, settings."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mwnav import GridWorld
from mwnav.robot import DiffDrive, saturate, wheel_speeds
from mwnav.sim import GpsConfig, ImuConfig, Observation, SimConfig, Simulator
from mwnav.sim.sensors import read_gps, read_imu

EMPTY = GridWorld(10, (0, 0), (9, 9), [], [])
RADIUS = DiffDrive().diameter / 2
SLOP = SimConfig().contact_slop
# Contacts are found once shapes overlap, so on first touch the robot may be up to one substep of
# travel inside (1 cm at 1 m/s with dt = 0.01 s); pymunk then pushes it back out to the slop.
FIRST_TOUCH = DiffDrive().max_speed * SimConfig().physics_dt + SLOP


def box_gap(pose, cell):
    """Distance from the robot's centre to the box of ``cell`` minus the robot's radius."""
    x, y = pose[:2]
    i, j = cell
    dx, dy = x - np.clip(x, i, i + 1), y - np.clip(y, j, j + 1)
    return math.hypot(dx, dy) - RADIUS


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"physics_dt": 0.0}, "physics_dt"),
        ({"physics_dt": 0.5}, "physics_dt"),
        ({"physics_dt": math.nan}, "physics_dt"),
        ({"mass": 0}, "mass"),
        ({"friction": -1}, "friction"),
        ({"contact_slop": 0.2}, "contact_slop"),
        ({"lidar": None}, "lidar"),
        ({"gps": ImuConfig()}, "gps"),
    ],
)
def test_sim_config_rejects_bad_fields(kwargs, field):
    with pytest.raises(ValueError, match=f"SimConfig.{field}"):
        SimConfig(**kwargs)


@pytest.mark.parametrize("cls", [GpsConfig, ImuConfig])
def test_sensor_configs_reject_bad_fields(cls):
    with pytest.raises(ValueError, match=f"{cls.__name__}.noise_std"):
        cls(noise_std=math.inf)
    with pytest.raises(ValueError, match=f"{cls.__name__}.dropout"):
        cls(dropout=-0.1)


def test_straight_at_half_a_metre_per_second_for_two_seconds_ends_one_metre_ahead():
    sim = Simulator(EMPTY)
    assert sim.true_pose == pytest.approx((0.5, 0.5, 0.0))
    sim.step(0.5, 0.0, 2.0)
    assert sim.t == pytest.approx(2.0)
    assert sim.true_pose == pytest.approx((1.5, 0.5, 0.0), abs=1e-9)
    assert sim.true_velocity == pytest.approx((0.5, 0.0))
    assert sim.collisions == []


def test_turn_in_place_changes_yaw_by_w_times_t():
    sim = Simulator(EMPTY.with_obstacles([]), start_yaw=0.3)
    sim.step(0.0, 0.8, 1.5)
    x, y, yaw = sim.true_pose
    assert (x, y) == pytest.approx((0.5, 0.5), abs=1e-9)
    assert yaw == pytest.approx(0.3 + 0.8 * 1.5, abs=1e-9)


def test_an_arc_follows_the_unicycle_model():
    sim = Simulator(GridWorld(10, (4, 4), (9, 9), [], []))
    sim.step(0.5, 0.5, 1.0)  # an arc of radius 1 m, counter-clockwise, 0.5 rad
    x, y, yaw = sim.true_pose
    # Each substep moves along the chord of its arc: the end is exact up to rounding.
    assert (x, y) == pytest.approx((4.5 + math.sin(0.5), 5.5 - math.cos(0.5)), abs=1e-5)
    assert yaw == pytest.approx(0.5, abs=1e-9)


def test_saturation_gives_top_speed_and_keeps_the_turn_radius():
    robot = DiffDrive()
    sim = Simulator(EMPTY, robot=robot)
    sim.step(5.0, 0.0, 1.0)
    assert sim.command[0] == pytest.approx(robot.max_speed)
    assert sim.true_pose[0] == pytest.approx(0.5 + robot.max_speed, abs=1e-9)
    assert max(abs(s) for s in sim.wheel_speeds) == pytest.approx(robot.max_wheel_speed)

    sim = Simulator(GridWorld(10, (4, 4), (9, 9), [], []), robot=robot)
    sim.step(3.0, 1.5, 0.5)
    v, w = sim.command
    assert v / w == pytest.approx(2.0)  # the ratio (turn radius) is kept
    assert (v, w) == pytest.approx(saturate(3.0, 1.5, robot))
    left, right = wheel_speeds(v, w, robot)
    assert max(abs(left), abs(right)) <= robot.max_wheel_speed + 1e-9
    assert sim.true_pose[2] == pytest.approx(w * 0.5, abs=1e-9)

    sim.step(0.0, 50.0, 0.1)
    assert abs(sim.command[1]) == pytest.approx(robot.max_turn_rate)


def test_free_motion_is_semi_implicit_euler_on_the_mid_substep_heading_to_the_last_bit():
    # Away from contacts the wheels set the velocity of every substep from the heading at its
    # middle; pymunk then moves the body by it (x += v dt, yaw += w dt). The same sums in plain
    # Python give the same floats, so a wrong heading or a stale velocity shows in the last bit.
    sim = Simulator(EMPTY, start_yaw=0.3)
    dt = SimConfig().physics_dt
    x, y = EMPTY.center(EMPTY.start)
    yaw, vx, vy, wz = 0.3, 0.0, 0.0, 0.0
    for v, w in ((0.4, 0.7), (0.4, 0.7), (0.25, -1.1), (0.0, 0.5), (0.3, 0.0)):
        sim.step(v, w, 0.15)
        v, w = sim.command  # after the wheels' round trip (saturation, wheel speeds, body speeds)
        for _ in range(round(0.15 / dt)):
            x, y, yaw = x + (vx + 0.0) * dt, y + (vy + 0.0) * dt, yaw + (wz + 0.0) * dt
            a = yaw + 0.5 * w * dt
            vx, vy, wz = v * math.cos(a), v * math.sin(a), w
        (body,) = sim.space.bodies
        assert (body.position.x, body.position.y, body.angle) == (x, y, yaw)
        assert (body.velocity.x, body.velocity.y, body.angular_velocity) == (vx, vy, wz)
    assert sim.collisions == []


def test_driving_into_an_obstacle_records_its_cell_and_does_not_pass_through():
    world = EMPTY.with_obstacles([(3, 0)])
    sim = Simulator(world)
    for _ in range(60):
        sim.step(0.8, 0.0, 0.1)
        assert box_gap(sim.true_pose, (3, 0)) > -FIRST_TOUCH
    assert len(sim.collisions) == 1
    contact = sim.collisions[0]
    assert contact.cell == (3, 0)
    assert (contact.x, contact.y) == pytest.approx((3.0, 0.5), abs=0.01)
    assert contact.t == pytest.approx((3.0 - RADIUS - 0.5) / 0.8, abs=0.02)
    assert sim.true_pose[0] == pytest.approx(3.0 - RADIUS, abs=SLOP + 1e-6)
    assert sim.true_velocity[0] == pytest.approx(0.0, abs=1e-6)  # pushing, not moving


def test_a_lasting_contact_counts_once_and_a_new_touch_again():
    sim = Simulator(EMPTY.with_obstacles([(3, 0)]))
    sim.step(0.8, 0.0, 5.0)
    sim.step(0.8, 0.0, 3.0)  # keeps pushing: the same contact
    sim.step(0.0, 0.5, 1.0)  # turns while touching: still the same contact
    sim.step(0.0, -0.5, 1.0)
    assert len(sim.collisions) == 1
    sim.step(-0.5, 0.0, 1.0)  # backs off
    assert len(sim.collisions) == 1
    sim.step(0.5, 0.0, 2.0)  # and touches again
    assert [c.cell for c in sim.collisions] == [(3, 0), (3, 0)]
    assert sim.collisions[1].t > sim.collisions[0].t


@pytest.mark.parametrize(
    "start_yaw, axis, limit", [(math.pi, 0, RADIUS), (-math.pi / 2, 1, RADIUS)]
)
def test_walls_stop_the_robot(start_yaw, axis, limit):
    sim = Simulator(EMPTY, start_yaw=start_yaw)
    sim.step(1.0, 0.0, 3.0)
    assert sim.true_pose[axis] == pytest.approx(limit, abs=SLOP + 1e-6)
    assert len(sim.collisions) == 1 and sim.collisions[0].cell is None
    point = (sim.collisions[0].x, sim.collisions[0].y)
    assert point[axis] == pytest.approx(0.0, abs=0.01)


@pytest.mark.parametrize("seed", [0, 1])
def test_wandering_in_a_random_world_never_enters_a_box_nor_jumps(seed):
    world = GridWorld.random(seed)
    sim = Simulator(world, seed=seed)
    rng = np.random.default_rng(seed)
    pose = sim.true_pose
    near = sorted(world.obstacles)
    for _ in range(300):
        sim.step(rng.uniform(-0.3, 1.0), rng.uniform(-1.5, 1.5), 0.1)
        new = sim.true_pose
        # Contacts push the robot out a little; they never teleport it.
        assert math.dist(pose[:2], new[:2]) <= DiffDrive().max_speed * 0.1 + 0.01
        assert min(box_gap(new, c) for c in near) > -FIRST_TOUCH
        lo, hi = RADIUS - FIRST_TOUCH, world.extent - RADIUS + FIRST_TOUCH
        assert lo < new[0] < hi and lo < new[1] < hi
        pose = new
    assert sim.collisions, "a 30 s random walk among 25-35 boxes should touch something"
    assert all(c.cell is None or c.cell in world.obstacles for c in sim.collisions)


def test_observe_reports_truth_without_noise_and_wraps_the_yaw():
    sim = Simulator(EMPTY, start_yaw=3 * math.pi / 2)
    obs = sim.observe()
    assert isinstance(obs, Observation)
    assert obs.t == 0.0 and obs.gps == (0.5, 0.5)
    assert obs.imu_yaw == pytest.approx(-math.pi / 2)
    assert Simulator(EMPTY, start_yaw=-math.pi).observe().imu_yaw == pytest.approx(math.pi)
    sim.step(0.0, 1.0, 2 * math.pi)
    assert -math.pi < sim.observe().imu_yaw <= math.pi


def test_gps_and_imu_noise_and_dropouts_are_seeded():
    config = SimConfig(gps=GpsConfig(0.05, 0.2), imu=ImuConfig(0.01, 0.1))

    def readings(seed):
        sim = Simulator(EMPTY, config=config, seed=seed)
        return [(o.gps, o.imu_yaw) for o in (sim.observe() for _ in range(20))]

    assert readings(3) == readings(3)
    assert readings(3) != readings(4)

    rng = np.random.default_rng(0)
    gps = [read_gps((1.0, 2.0), GpsConfig(0.05, 0.2), rng) for _ in range(4000)]
    kept = np.array([g for g in gps if g is not None])
    assert 1 - len(kept) / len(gps) == pytest.approx(0.2, abs=0.03)
    assert kept.std(axis=0) == pytest.approx([0.05, 0.05], rel=0.1)
    yaws = [read_imu(0.5, ImuConfig(0.01, 0.1), rng) for _ in range(4000)]
    kept_yaw = np.array([y for y in yaws if y is not None])
    assert 1 - len(kept_yaw) / len(yaws) == pytest.approx(0.1, abs=0.03)
    assert kept_yaw.std() == pytest.approx(0.01, rel=0.1)


def test_replace_obstacles_validates_and_the_new_set_is_what_the_robot_hits():
    sim = Simulator(EMPTY)
    with pytest.raises(ValueError, match="outside"):
        sim.replace_obstacles([(10, 0)])
    with pytest.raises(ValueError, match="overlaps the robot"):
        sim.replace_obstacles([(0, 0)])
    sim.replace_obstacles([(2, 0)])
    with pytest.raises(ValueError, match="overlaps the robot"):
        sim.replace_obstacles([(5, 5), (0, 0)])
    # A rejected set leaves the previous one in place.
    assert sim.obstacles == {(2, 0)} and EMPTY.obstacles == frozenset()
    sim.step(0.5, 0.0, 4.0)
    assert [c.cell for c in sim.collisions] == [(2, 0)]


def test_step_rejects_bad_commands_and_durations():
    sim = Simulator(EMPTY)
    with pytest.raises(ValueError, match="finite"):
        sim.step(math.nan, 0.0, 0.1)
    with pytest.raises(ValueError, match="duration"):
        sim.step(0.1, 0.0, -1.0)
    with pytest.raises(ValueError, match="shorter than half a physics step"):
        sim.step(0.1, 0.0, 0.001)
    sim.step(0.1, 0.0, 0.0)
    assert sim.t == 0.0
    with pytest.raises(TypeError, match="GridWorld"):
        Simulator(EMPTY.task())

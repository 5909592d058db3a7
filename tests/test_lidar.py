"""The LiDAR: settings, the vectorised slab caster against pymunk's segment queries, noise."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mwnav import GridWorld
from mwnav.sim import LidarConfig, LidarScan, SimConfig, Simulator, cast_boxes
from mwnav.sim.lidar import cast_boxes_all, corrupt_ranges

EMPTY = GridWorld(10, (0, 0), (9, 9), [], [])


def test_lidar_defaults_are_tiagos_scanner():
    config = LidarConfig()
    assert config.n_rays == 667
    assert config.fov == pytest.approx(math.radians(190))
    assert config.max_range == 5.6
    assert config.noise_std == 0.0 and config.dropout == 0.0


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"n_rays": 0}, "n_rays"),
        ({"n_rays": 2.5}, "n_rays"),
        ({"fov": 0.0}, "fov"),
        ({"fov": 7.0}, "fov"),
        ({"max_range": math.inf}, "max_range"),
        ({"max_range": -1.0}, "max_range"),
        ({"noise_std": -0.1}, "noise_std"),
        ({"dropout": 1.1}, "dropout"),
    ],
)
def test_lidar_config_rejects_bad_fields(kwargs, field):
    with pytest.raises(ValueError, match=f"LidarConfig.{field}"):
        LidarConfig(**kwargs)


def test_angles_run_from_minus_to_plus_half_fov():
    angles = LidarConfig().angles()
    assert angles.shape == (667,)
    assert angles[0] == pytest.approx(-math.radians(95))
    assert angles[-1] == pytest.approx(math.radians(95))
    assert np.all(np.diff(angles) > 0)
    full = LidarConfig(n_rays=8, fov=2 * math.pi).angles()
    # A full circle does not repeat its first ray.
    assert (full[-1] - full[0]) == pytest.approx(2 * math.pi * 7 / 8)


def test_slab_caster_on_hand_computed_rays():
    boxes = np.array([[2.0, -1.0, 3.0, 1.0]])
    angles = np.array([0.0, math.atan2(0.5, 2.0), math.pi, math.pi / 2])
    ranges = cast_boxes((0.0, 0.0), 0.0, angles, boxes, 10.0)
    assert ranges[0] == pytest.approx(2.0, abs=1e-12)
    assert ranges[1] == pytest.approx(math.hypot(2.0, 0.5), abs=1e-12)
    assert np.isinf(ranges[2]) and np.isinf(ranges[3])  # pointing away / passing beside
    inside = cast_boxes((2.5, 0.0), 1.0, angles, boxes, 10.0)
    assert np.all(inside == 0.0)  # an origin inside a box sees it at range 0
    # A ray along an axis (dy exactly 0) must not turn into NaN.
    assert np.isfinite(cast_boxes((0.0, 0.5), 0.0, np.zeros(1), boxes, 10.0)).all()


def test_inf_beyond_max_range():
    sim = Simulator(EMPTY, config=SimConfig(lidar=LidarConfig(n_rays=3, fov=math.pi)))
    # From (0.5, 0.5) heading +x: the south wall is 0.5 m right of the heading, the east wall
    # 9.5 m ahead (beyond 5.6 m), the north wall 9.5 m to the left.
    ranges = sim.observe().lidar.ranges
    assert ranges[0] == pytest.approx(0.5, abs=1e-12)
    assert np.isinf(ranges[1]) and np.isinf(ranges[2])
    short = Simulator(EMPTY, config=SimConfig(lidar=LidarConfig(max_range=0.4)))
    assert np.isinf(short.observe().lidar.ranges).all()


@pytest.mark.parametrize("seed", range(4))
def test_vectorised_caster_equals_pymunk_segment_queries(seed):
    rng = np.random.default_rng(100 + seed)
    world = GridWorld.random(seed)
    # A shorter range than TIAGo's, so that many rays also see nothing.
    config = SimConfig(lidar=LidarConfig(n_rays=361, fov=2 * math.pi, max_range=2.5))
    sim = Simulator(world, config=config)
    free = sorted(
        (i, j)
        for i in range(world.size)
        for j in range(world.size)
        if (i, j) not in world.obstacles
    )
    hits = misses = 0
    for _ in range(12):
        i, j = free[rng.integers(len(free))]
        origin = (i + rng.uniform(0.01, 0.99), j + rng.uniform(0.01, 0.99))
        yaw = rng.uniform(-math.pi, math.pi)
        fast = sim.cast(origin, yaw, method="boxes")
        ref = sim.cast(origin, yaw, method="pymunk")
        np.testing.assert_array_equal(np.isinf(fast), np.isinf(ref))
        finite = np.isfinite(ref)
        assert np.max(np.abs(fast[finite] - ref[finite]), initial=0.0) < 1e-6
        hits, misses = hits + finite.sum(), misses + (~finite).sum()
    assert hits > 1000 and misses > 100  # both kinds of reading were compared


def test_scan_points_lie_on_the_faces_they_hit():
    world = EMPTY.with_obstacles([(3, 0)])
    sim = Simulator(world, config=SimConfig(lidar=LidarConfig(n_rays=5, fov=math.radians(20))))
    scan = sim.observe().lidar
    xs, ys = scan.points(sim.true_pose)
    np.testing.assert_allclose(xs, 3.0, atol=1e-12)  # the west face of cell (3, 0)
    assert np.all((ys > 0) & (ys < 1))
    xs, ys = LidarScan(np.zeros(2), np.array([1.0, np.inf])).points((0.0, 0.0, 0.0))
    assert xs[0] == 1.0 and np.isinf(xs[1]) and np.isinf(ys[1])  # nothing dropped


def test_lidar_scan_rejects_mismatched_arrays():
    with pytest.raises(ValueError, match="LidarScan"):
        LidarScan(np.zeros(3), np.zeros(2))


def test_replace_obstacles_changes_what_the_lidar_sees():
    config = SimConfig(lidar=LidarConfig(n_rays=1, max_range=20.0))
    sim = Simulator(EMPTY, config=config)
    assert sim.observe().lidar.ranges[0] == pytest.approx(9.5)  # the east wall
    sim.replace_obstacles([(3, 0)])
    assert sim.observe().lidar.ranges[0] == pytest.approx(2.5)
    assert sim.cast((0.5, 0.5), 0.0, method="pymunk")[0] == pytest.approx(2.5)
    sim.replace_obstacles([])
    assert sim.observe().lidar.ranges[0] == pytest.approx(9.5)


def test_noise_and_dropout_are_off_by_default_and_leave_the_stream_untouched():
    sim = Simulator(GridWorld.random(1))
    truth = sim.cast(sim.true_pose[:2], sim.true_pose[2])
    np.testing.assert_array_equal(sim.observe().lidar.ranges, truth)
    rng = np.random.default_rng(3)
    before = rng.bit_generator.state
    out = corrupt_ranges(truth, LidarConfig(), rng)
    np.testing.assert_array_equal(out, truth)
    assert rng.bit_generator.state == before


def test_noise_and_dropout_are_seeded_and_have_the_configured_size():
    lidar = LidarConfig(noise_std=0.02, dropout=0.25, max_range=20.0)
    config = SimConfig(lidar=lidar)

    def ranges(seed):
        return Simulator(EMPTY, config=config, seed=seed).observe().lidar.ranges

    np.testing.assert_array_equal(ranges(7), ranges(7))
    assert not np.array_equal(ranges(7), ranges(8))

    sim = Simulator(EMPTY, config=config, seed=7)
    truth = sim.cast(sim.true_pose[:2], sim.true_pose[2])  # every ray hits a wall (20 m range)
    assert np.isfinite(truth).all()
    scans = np.array([sim.observe().lidar.ranges for _ in range(6)])
    dropped = np.isinf(scans)
    assert dropped.mean() == pytest.approx(0.25, abs=0.03)
    errors = (scans - truth)[~dropped]
    assert errors.std() == pytest.approx(0.02, rel=0.1)
    assert abs(errors.mean()) < 0.002


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and np.array_equal(a.view(np.int64), b.view(np.int64))


@pytest.mark.parametrize("size", [10, 40])
def test_caster_equals_the_reference_slab_method_to_the_last_bit(size):
    """Every box or only those the grid lookup finds in range: the same ranges, bit for bit."""
    from mwnav.sim.lidar import boxes_near, cell_boxes, wall_boxes

    rng = np.random.default_rng(size)
    config = LidarConfig()
    angles = config.angles()
    compared = hits = 0
    for seed in range(6):
        n = size * size
        world = GridWorld.random(seed, size=size, n_obstacles=(n // 4, n // 3), n_waypoints=3)
        occupied = np.zeros((size, size), dtype=bool)
        occupied[tuple(np.array(sorted(world.obstacles)).T)] = True
        every_box = np.vstack([cell_boxes(world.obstacles, 1.0), wall_boxes(size, 1.0)])
        for k in range(10):
            # Random poses, some exactly on grid lines and with axis-parallel rays.
            origin = rng.uniform(0.0, size, 2)
            if k % 3 == 0:
                origin = np.floor(origin) + (0.5, 0.0)
            yaw = float(rng.choice([0.0, math.pi / 2, rng.uniform(-math.pi, math.pi)]))
            ref = cast_boxes_all(origin, yaw, angles, every_box, config.max_range)
            near = np.vstack([boxes_near(occupied, 1.0, origin, config.max_range),
                              wall_boxes(size, 1.0)])  # fmt: skip
            assert _same_bits(cast_boxes(origin, yaw, angles, every_box, config.max_range), ref)
            assert _same_bits(cast_boxes(origin, yaw, angles, near, config.max_range), ref)
            compared, hits = compared + 1, hits + np.isfinite(ref).sum()
    assert compared == 60 and hits > 10_000


@pytest.mark.parametrize("fov", [2 * np.pi, np.pi, 0.3])
def test_caster_equals_the_reference_near_edges_and_corners_to_the_last_bit(fov):
    """Boxes close by and far, origins on box edges and corners, yaws a whole turn away."""
    rng = np.random.default_rng(11)
    angles = LidarConfig(n_rays=361, fov=fov).angles()
    for k in range(200):
        lo = rng.integers(-4, 4, (12, 2)).astype(float)
        boxes = np.column_stack([lo, lo + rng.choice([0.5, 1.0, 2.0], (12, 2))])
        origin = rng.uniform(-3, 3, 2)
        if k % 4 == 0:
            origin = boxes[k % 12, [0, 1]]  # on a corner
        elif k % 4 == 1:
            origin = np.array([boxes[k % 12, 0], origin[1]])  # on an edge's line
        yaw = float(rng.choice([0.0, np.pi / 2, -np.pi, 7.0, rng.uniform(-10, 10)]))
        ref = cast_boxes_all(origin, yaw, angles, boxes, 6.0)
        assert _same_bits(cast_boxes(origin, yaw, angles, boxes, 6.0), ref), k
    # rays in any order: the same answer
    shuffled = rng.permutation(angles)
    ref = cast_boxes_all((0.3, 0.2), 0.5, shuffled, boxes, 6.0)
    assert _same_bits(cast_boxes((0.3, 0.2), 0.5, shuffled, boxes, 6.0), ref)


def test_the_simulator_casts_with_the_boxes_in_range_only():
    world = GridWorld.random(3, size=40, n_obstacles=(400, 500), n_waypoints=3)
    sim = Simulator(world)
    x, y, yaw = sim.true_pose
    from mwnav.sim.lidar import cell_boxes, wall_boxes

    every_box = np.vstack([cell_boxes(world.obstacles, 1.0), wall_boxes(40, 1.0)])
    ref = cast_boxes_all((x, y), yaw, sim.config.lidar.angles(), every_box, 5.6)
    assert _same_bits(sim.observe().lidar.ranges, ref)

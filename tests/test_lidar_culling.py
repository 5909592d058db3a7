"""The culled caster: the same ranges as the all-pairs slab test, to the last bit.

:func:`cast_boxes` runs the slab test only on the (box, ray) pairs :func:`ray_spans` keeps (the
rays between a box's corner bearings). Two kinds of check: the ranges equal
:func:`cast_boxes_all`'s bit for bit (random worlds, hypothesis, the awkward cases), and no pair
the slab test calls a hit is ever culled (a stronger statement: a culled hit behind a nearer box
would not show in the ranges).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mwnav import GridWorld
from mwnav.sim import LidarConfig, SimConfig, Simulator
from mwnav.sim.lidar import (
    boxes_near,
    cast_boxes,
    cast_boxes_all,
    cell_boxes,
    ray_spans,
    wall_boxes,
)


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and np.array_equal(a.view(np.int64), b.view(np.int64))


def _hits(rel: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """(B, R) mask of the pairs the slab test calls a hit (any range): cast_boxes_all's test."""
    dx, dy = np.cos(theta), np.sin(theta)
    inv_dx = 1.0 / np.where(dx == 0.0, 1e-300, dx)
    inv_dy = 1.0 / np.where(dy == 0.0, 1e-300, dy)
    x0, y0, x1, y1 = rel.T[:, :, None]
    with np.errstate(over="ignore", invalid="ignore"):
        tx1, tx2, ty1, ty2 = x0 * inv_dx, x1 * inv_dx, y0 * inv_dy, y1 * inv_dy
    t_enter = np.maximum(np.minimum(tx1, tx2), np.minimum(ty1, ty2))
    t_leave = np.minimum(np.maximum(tx1, tx2), np.maximum(ty1, ty2))
    return (t_enter <= t_leave) & (t_leave >= 0.0)


def _kept(rel: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """(B, R) mask of the pairs ray_spans keeps."""
    count, ray = ray_spans(rel, theta)
    kept = np.zeros((len(rel), len(theta)), dtype=bool)
    kept[np.repeat(np.arange(len(rel)), count), ray] = True
    return kept


def _random_boxes(rng: np.random.Generator, n: int, spread: float) -> np.ndarray:
    lo = rng.uniform(-spread, spread, (n, 2))
    return np.column_stack([lo, lo + rng.uniform(0.05, 2.0, (n, 2))])


def _grid_worlds(size: int, seeds: range):
    for seed in seeds:
        n = size * size
        world = GridWorld.random(seed, size=size, n_obstacles=(n // 4, n // 3), n_waypoints=3)
        occupied = np.zeros((size, size), dtype=bool)
        occupied[tuple(np.array(sorted(world.obstacles)).T)] = True
        yield world, occupied


@pytest.mark.parametrize("size", [10, 40])
def test_culled_caster_equals_all_pairs_on_many_random_worlds(size):
    """Random poses in random grid worlds (TIAGo's scanner), from the grid lookup's boxes."""
    rng = np.random.default_rng(7000 + size)
    angles = LidarConfig().angles()
    culled = compared = 0
    for _, occupied in _grid_worlds(size, range(20)):
        walls = wall_boxes(size, 1.0)
        for k in range(15):
            origin = rng.uniform(0.0, size, 2)
            if k % 5 == 0:  # on a grid line: faces seen edge-on
                origin[k % 2] = math.floor(origin[k % 2])
            yaw = float(rng.choice([0.0, math.pi / 2, -math.pi, rng.uniform(-4, 4)]))
            boxes = np.vstack([boxes_near(occupied, 1.0, origin, 5.6), walls])
            ref = cast_boxes_all(origin, yaw, angles, boxes, 5.6)
            assert _same_bits(cast_boxes(origin, yaw, angles, boxes, 5.6), ref), (k, origin)
            compared += 1
            culled += bool(np.any(np.clip(origin, boxes[:, :2], boxes[:, 2:]) != origin, 1).all())
    assert compared == 300 and culled > 150  # most went through the culled path (not inside)


@pytest.mark.parametrize("fov", [2 * math.pi, math.radians(190), math.pi, 0.05])
@pytest.mark.parametrize("n_rays", [1, 2, 7, 360, 667])
def test_culled_caster_equals_all_pairs_for_any_scanner(fov, n_rays):
    rng = np.random.default_rng(n_rays)
    angles = LidarConfig(n_rays=n_rays, fov=fov).angles()
    for k in range(40):
        boxes = _random_boxes(rng, 15, 6.0)
        origin = rng.uniform(-5, 5, 2)
        yaw = float(rng.choice([0.0, math.pi / 2, math.pi, -math.pi / 2, rng.uniform(-20, 20)]))
        ref = cast_boxes_all(origin, yaw, angles, boxes, 6.0)
        assert _same_bits(cast_boxes(origin, yaw, angles, boxes, 6.0), ref), k


def test_awkward_cases_equal_all_pairs():
    """Rays along axes, boxes touching the origin, the origin on a face, a hair off a face."""
    angles = LidarConfig(n_rays=721, fov=2 * math.pi).angles()  # 0, +-pi/2, pi among the rays
    unit = np.array([[1.0, -0.5, 2.0, 0.5], [-2.0, 1.0, -1.0, 2.0], [-0.5, -3.0, 0.5, -2.0]])
    cases = [
        ((0.0, 0.0), 0.0, unit),  # axis-parallel rays at face level
        ((1.0, 0.0), 0.0, unit),  # on the west face of box 0
        ((1.0, 0.5), 0.3, unit),  # on a corner of box 0
        ((1.5, 0.0), 1.0, unit),  # inside box 0
        ((1.0 - 1e-12, 0.5), 0.0, unit),  # a hair off a corner
        ((1.0 - 1e-300, 0.0), math.pi / 2, unit),  # closer than any bearing can tell
        ((0.0, 1.0), 0.0, unit),  # on the line of box 1's south face
        ((-3.0, 0.0), 0.0, np.array([[-2.0, -1.0, -1.0, 0.0], [-2.0, 0.0, -1.0, 1.0]])),
        ((2.0, 0.0), 0.0, np.array([[-1.0, -1.0, 1.0, 1.0]])),  # a box behind, across +-pi
        ((0.0, 0.0), 123456.789, unit),  # a yaw many turns away
        ((0.3, 0.1), 1e12 + 0.25, unit),  # so many that a bearing's round-off is large
    ]
    for k, (origin, yaw, boxes) in enumerate(cases):
        for a in (angles, angles[:361], np.array([0.0]), np.array([-math.pi, 0.0, math.pi])):
            ref = cast_boxes_all(origin, yaw, a, boxes, 6.0)
            assert _same_bits(cast_boxes(origin, yaw, a, boxes, 6.0), ref), (k, len(a))
    inside = cast_boxes((1.5, 0.0), 1.0, angles, unit, 6.0)
    assert np.all(inside == 0.0)


@pytest.mark.parametrize("decades", [(0, 6), (6, 16)])
def test_yaws_many_turns_away_equal_all_pairs(decades):
    """Up to 1e6 rad the culling holds; beyond, round-off would reach its margin: all pairs."""
    rng = np.random.default_rng(decades[0])
    angles = LidarConfig().angles()
    for k in range(300):
        boxes = _random_boxes(rng, 10, 4.0)
        origin = rng.uniform(-3, 3, 2)
        yaw = float(10 ** rng.uniform(*decades) * rng.choice([-1, 1]))
        ref = cast_boxes_all(origin, yaw, angles, boxes, 6.0)
        assert _same_bits(cast_boxes(origin, yaw, angles, boxes, 6.0), ref), (k, yaw)


@pytest.mark.filterwarnings("error")  # no overflow or 0 * inf on the way
@pytest.mark.parametrize("yaw", [0.0, -0.0, 5e-324, -1e-310, 1e-200, 1e-100, math.pi / 2])
def test_directions_at_or_next_to_an_axis_equal_all_pairs(yaw):
    angles = LidarConfig(n_rays=667).angles()
    boxes = np.array([[1.0, 0.0, 2.0, 1.0], [1.0, -1.0, 2.0, 0.0], [-2.0, 0.5, -1.0, 1.5]])
    for origin in ((0.0, 0.0), (0.0, 0.5), (0.5, 1.0), (3.0, 0.0)):
        for shift in (0.0, -angles[333], -angles[0]):  # a ray at exactly 0 or the first one
            ref = cast_boxes_all(origin, yaw + shift, angles, boxes, 6.0)
            got = cast_boxes(origin, yaw + shift, angles, boxes, 6.0)
            assert _same_bits(got, ref), (origin, shift)


def test_rays_out_of_order_or_over_a_turn_fall_back_to_all_pairs():
    rng = np.random.default_rng(5)
    for k in range(30):
        boxes = _random_boxes(rng, 20, 5.0)
        origin, yaw = rng.uniform(-3, 3, 2), rng.uniform(-4, 4)
        for angles in (rng.permutation(np.linspace(-2, 2, 200)), np.linspace(-7, 7, 500)):
            ref = cast_boxes_all(origin, yaw, angles, boxes, 6.0)
            assert _same_bits(cast_boxes(origin, yaw, angles, boxes, 6.0), ref), k
    assert cast_boxes((0.1, 0.2), 0.4, np.zeros(0), boxes, 6.0).shape == (0,)


@settings(max_examples=200, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n_boxes=st.integers(1, 25),
    n_rays=st.integers(1, 400),
    fov=st.floats(0.01, 2 * math.pi),
    yaw=st.floats(-50.0, 50.0),
    snap=st.booleans(),
)
def test_culled_caster_equals_all_pairs_hypothesis(seed, n_boxes, n_rays, fov, yaw, snap):
    rng = np.random.default_rng(seed)
    boxes = _random_boxes(rng, n_boxes, 4.0)
    origin = rng.uniform(-4, 4, 2)
    if snap:  # onto a grid of half metres, where corners and faces line up with the origin
        boxes, origin = np.round(boxes * 2) / 2, np.round(origin * 2) / 2
    angles = LidarConfig(n_rays=n_rays, fov=fov).angles()
    ref = cast_boxes_all(origin, yaw, angles, boxes, 5.0)
    assert _same_bits(cast_boxes(origin, yaw, angles, boxes, 5.0), ref)


@pytest.mark.parametrize("fov", [2 * math.pi, math.radians(190), 1.0])
def test_ray_spans_never_drops_a_pair_the_slab_test_calls_a_hit(fov):
    """Stronger than equal ranges: also the hits hidden behind nearer boxes are kept."""
    rng = np.random.default_rng(17)
    angles = LidarConfig(n_rays=667, fov=fov).angles()
    hits = kept = 0
    for k in range(150):
        rel = _random_boxes(rng, 12, 5.0)
        if k % 3 == 0:
            rel = np.round(rel * 4) / 4  # faces and corners in line with the origin
        if k % 7 == 0:  # a hair away from the origin
            rel[0] = (1e-12, -0.5, 1.0, 0.5)
        rel = rel[~((rel[:, 0] <= 0) & (rel[:, 2] >= 0) & (rel[:, 1] <= 0) & (rel[:, 3] >= 0))]
        theta = float(rng.choice([0.0, math.pi / 2, rng.uniform(-10, 10)])) + angles
        hit, keep = _hits(rel, theta), _kept(rel, theta)
        assert not (hit & ~keep).any(), k
        hits, kept = hits + hit.sum(), kept + keep.sum()
    # and the culling is tight: few kept pairs miss (the margin's rays, grazing ones)
    assert hits > 20_000 and kept < 1.02 * hits + 150 * 12 * 2


def test_ray_spans_of_a_box_behind_the_scanner_wrap_around():
    theta = np.linspace(-math.pi, math.pi, 9)[:-1]  # -pi .. 3/4 pi, no ray repeated
    count, ray = ray_spans(np.array([[-3.0, -0.5, -2.0, 0.5]]), theta)
    assert count.tolist() == [1] and ray.tolist() == [0]  # the ray at -pi (= pi)
    count, ray = ray_spans(np.array([[-3.0, 0.01, -2.0, 1.0]]), theta)
    assert count.tolist() == [0] and len(ray) == 0  # only rays between pi/4 steps: none
    count, ray = ray_spans(np.array([[-1.0, -3.0, 1.0, -2.0]]), theta)
    assert ray.tolist() == [2]  # straight down: -pi/2


def test_boxes_near_returns_cell_boxes_floats_for_any_cell_size():
    world, occupied = next(_grid_worlds(12, range(3, 4)))
    for cell_size in (1, 0.5, 1.3):
        every = cell_boxes(world.obstacles, cell_size)
        near = boxes_near(occupied, cell_size, (4.2 * cell_size, 5.7 * cell_size), 2.0 * cell_size)
        assert near.dtype == np.float64 and near.shape[1] == 4
        # the very same numbers, in the same (row-major) order, for every cell near enough
        got = [tuple(b) for b in near]
        assert got == [tuple(b) for b in every if tuple(b) in set(got)]
        centre = (every[:, :2] + every[:, 2:]) / 2 - (4.2 * cell_size, 5.7 * cell_size)
        within = np.abs(centre).max(axis=1) < 3 * cell_size
        assert within.sum() > 5 and all(tuple(b) in set(got) for b in every[within])
        centre = (near[:, :2] + near[:, 2:]) / 2
        assert np.all(np.abs(centre - (4.2 * cell_size, 5.7 * cell_size)) < 4 * cell_size)
    empty = np.zeros((5, 5), dtype=bool)
    assert boxes_near(empty, 1.0, (2.0, 2.0), 1.0).shape == (0, 4)


def test_the_simulator_scan_is_the_all_pairs_scan_along_a_mission_path():
    world = GridWorld.random(11, size=20, n_obstacles=(100, 130), n_waypoints=3)
    sim = Simulator(world, config=SimConfig())
    every_box = np.vstack([cell_boxes(world.obstacles, 1.0), wall_boxes(20, 1.0)])
    angles = sim.config.lidar.angles()
    for _ in range(20):
        sim.step(0.3, 0.4, 0.15)
        x, y, yaw = sim.true_pose
        ref = cast_boxes_all((x, y), yaw, angles, every_box, 5.6)
        assert _same_bits(sim.observe().lidar.ranges, ref)

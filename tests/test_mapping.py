"""The known map: log-odds evidence, blocking and freeing, confirmation, paths and NoPath."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest

from mwnav.mapping import KnownMap, MapConfig, NoPath
from mwnav.world import GridWorld


def face_hits(n: int, x: float = 3.0, y0: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    """``n`` points exactly on the face x = ``x`` of the cell column at x, spread over y0..y0+1."""
    ys = y0 + (np.arange(n) + 0.5) / n
    return np.full(n, x), ys


ORIGIN = (1.5, 2.5)  # the sensor, in cell (1, 2), looking +x at cell (3, 2)'s face x = 3


def test_starts_empty():
    m = KnownMap(10)
    assert m.blocked == frozenset()
    assert m.version == 0 and m.dropped == 0
    assert m.graph.number_of_nodes() == 100
    assert m.graph.number_of_edges() == 2 * 10 * 9
    assert m.votes.shape == (10, 10) and m.votes.sum() == 0
    assert m.shortest_path((0, 0), (9, 9))[-1] == (9, 9)


def test_blocks_only_cells_with_enough_evidence():
    m = KnownMap(10, config=MapConfig(block_at=3.0))
    hx, hy = face_hits(2)
    assert m.add_scan(ORIGIN, hx, hy, robot_cell=(1, 2)) == set()
    # The face points were pushed into the obstacle cell (3, 2), not the free cell (2, 2).
    assert m.votes[3, 2] == 2 and m.votes[2, 2] == 0
    assert m.version == 0 and (3, 2) in m.graph
    hx, hy = face_hits(1)
    assert m.add_scan(ORIGIN, hx, hy, robot_cell=(1, 2)) == {(3, 2)}  # 2 + 1 votes: blocked
    assert m.blocked == {(3, 2)} and (3, 2) not in m.graph
    assert m.version == 1
    assert m.log_odds[3, 2] == 3.0
    # More hits on a cell already blocked change nothing.
    assert m.add_scan(ORIGIN, *face_hits(5), robot_cell=(1, 2)) == set()
    assert m.version == 1


def test_without_push_face_hits_land_in_the_free_cell():
    # Why hit_push exists: points on x = 3 - 1e-12 (a ray caster's rounding) floor into cell 2.
    m = KnownMap(10, config=MapConfig(hit_push=0.0, l_free=0.0))
    hx, hy = face_hits(5, x=3.0 - 1e-12)
    assert m.add_scan(ORIGIN, hx, hy, robot_cell=(1, 2)) == {(2, 2)}
    pushed = KnownMap(10)
    assert pushed.add_scan(ORIGIN, hx, hy, robot_cell=(1, 2)) == {(3, 2)}


def test_one_scan_changes_a_cell_by_at_most_scan_cap():
    m = KnownMap(10, config=MapConfig(scan_cap=2.0))
    assert m.add_scan(ORIGIN, *face_hits(50), robot_cell=(1, 2)) == set()
    assert m.log_odds[3, 2] == 2.0
    assert m.add_scan(ORIGIN, *face_hits(50), robot_cell=(1, 2)) == {(3, 2)}
    for _ in range(10):
        m.add_scan(ORIGIN, *face_hits(50), robot_cell=(1, 2))
    assert m.log_odds[3, 2] == m.config.l_max  # clamped


def test_a_falsely_blocked_cell_is_freed_when_rays_pass_through_it():
    m = KnownMap(10)
    stray_x, stray_y = np.full(8, 2.5), np.linspace(2.2, 2.8, 8)
    assert m.update(ORIGIN, stray_x, stray_y, robot_cell=(1, 2)).blocked == {(2, 2)}
    assert (2, 2) not in m.graph and m.version == 1
    # The robot now sees through (2, 2) to the face of (4, 2), scan after scan.
    freed = set()
    for _ in range(5):
        freed |= m.update(ORIGIN, *face_hits(40, x=4.0), robot_cell=(1, 2)).freed
    assert freed == {(2, 2)} and not m.is_blocked((2, 2))
    assert (2, 2) in m.graph and m.graph.degree((2, 2)) == 4  # the vertex and its edges are back
    assert m.shortest_path((2, 1), (2, 3)) == [(2, 1), (2, 2), (2, 3)]
    assert (4, 2) in m.blocked and m.version == 3


def test_the_paper_rule_never_frees_a_cell():
    m = KnownMap(10, config=MapConfig.paper())
    m.add_scan(ORIGIN, np.full(8, 2.5), np.linspace(2.2, 2.8, 8), robot_cell=(1, 2))
    for _ in range(5):
        assert not m.update(ORIGIN, *face_hits(40, x=4.0), robot_cell=(1, 2)).freed
    assert m.is_blocked((2, 2))


def test_a_cell_is_confirmed_only_from_close_by_several_poses():
    m = KnownMap(10)
    m.add_scan(ORIGIN, *face_hits(40), robot_cell=(1, 2))
    assert m.is_blocked((3, 2)) and not m.is_confirmed((3, 2))  # one pose
    m.add_scan(ORIGIN, *face_hits(40), robot_cell=(1, 2))
    assert not m.is_confirmed((3, 2))  # the same pose again does not count
    m.add_scan((1.5, 2.0), *face_hits(40), robot_cell=(1, 2))
    assert m.is_confirmed((3, 2))
    far = KnownMap(20, config=MapConfig(max_range=None))
    for y in (2.5, 2.0, 3.0):  # 6 m away: beyond confirm_range
        far.add_scan((-3.0 + 0.01, y), *face_hits(40), robot_cell=(0, 2))
    assert far.is_blocked((3, 2)) and not far.is_confirmed((3, 2))
    assert m.is_confirmed((-1, 0))  # the walls are known


def test_uncertain_poses_count_less_or_not_at_all():
    m = KnownMap(10)
    hits = face_hits(40)
    assert m.add_scan(ORIGIN, *hits, robot_cell=(1, 2), pose_std=(0.5, 0.0)) == set()
    assert m.log_odds[3, 2] == 0.0 and m.votes[3, 2] == 0  # not counted at all
    assert m.add_scan(ORIGIN, *hits, robot_cell=(1, 2), pose_std=(0.13, 0.0)) == {(3, 2)}
    assert 0 < m.log_odds[3, 2] <= m.config.scan_cap


def test_never_blocks_robot_cell_or_protected_cells():
    m = KnownMap(10, protected=[(3, 2)])
    assert m.add_scan(ORIGIN, *face_hits(50), robot_cell=(1, 2)) == set()
    assert m.log_odds[3, 2] <= 0
    # Hits inside the robot's own cell (e.g. its own body or a grazing ray) never block it ...
    hx, hy = np.full(20, 1.2), np.linspace(2.1, 2.9, 20)
    assert m.add_scan((1.0, 2.5), hx, hy, robot_cell=(1, 2)) == set()
    # ... and once visited it stays free, even after the robot has left.
    assert m.add_scan((0.5, 2.5), hx, hy, robot_cell=(0, 2)) == set()
    assert m.blocked == frozenset() and m.version == 0
    with pytest.raises(ValueError, match="protected"):
        m.block([(3, 2)])


def test_points_outside_the_grid_are_ignored():
    m = KnownMap(4)
    hx = np.array([-0.01, 4.0, 2.0, 2.0, 100.0])
    hy = np.array([1.0, 1.0, -0.5, 4.2, 100.0])
    assert m.add_scan((2.0, 2.0), hx, hy, robot_cell=(2, 2)) == set()
    assert m.votes.sum() == 0


def test_wall_faces_are_pushed_off_the_grid():
    # The walls' faces are the grid's edges x = 0 and x = 4: floor(0.0) would put those hits in
    # the border cells; the push along the ray moves them outside, where they are ignored.
    m = KnownMap(4)
    ys = np.linspace(0.1, 3.9, 40)
    hx = np.concatenate([np.zeros(40), np.full(40, 4.0)])
    hy = np.concatenate([ys, ys])
    assert m.add_scan((2.0, 2.0), hx, hy, robot_cell=(2, 2)) == set()
    assert m.votes.sum() == 0


def test_inf_and_nan_are_dropped_and_counted():
    m = KnownMap(10)
    hx, hy = face_hits(6)
    hx[0], hy[1], hx[2] = np.inf, np.nan, -np.inf
    assert m.add_scan(ORIGIN, hx, hy, robot_cell=(1, 2)) == {(3, 2)}
    assert m.dropped == 3 and m.votes[3, 2] == 3
    m.add_scan(ORIGIN, np.full(4, np.inf), np.full(4, np.inf), robot_cell=(1, 2))
    assert m.dropped == 7


def test_votes_are_read_only():
    m = KnownMap(3)
    with pytest.raises(ValueError):
        m.votes[0, 0] = 5


def test_shortest_paths_avoid_blocked_cells():
    m = KnownMap(5)
    wall = {(2, 0), (2, 1), (2, 2), (2, 3)}
    assert m.block(wall) == wall
    path = m.shortest_path((0, 0), (4, 0))
    assert not set(path) & wall
    assert path[0] == (0, 0) and path[-1] == (4, 0)
    steps = np.abs(np.diff(np.array(path), axis=0)).sum(axis=1)
    assert np.all(steps == 1)
    assert len(path) - 1 == 12  # up to row 4, across, back down
    assert m.path_length((0, 0), (4, 0)) == 12.0
    assert KnownMap(5, cell_size=0.5).path_length((0, 0), (4, 0)) == 2.0


def test_no_path_for_walled_in_target_names_both_cells():
    m = KnownMap(6, protected=[(5, 5)])
    m.block([(4, 5), (5, 4)])
    with pytest.raises(NoPath) as info:
        m.shortest_path((0, 0), (5, 5))
    err = info.value
    assert isinstance(err, nx.NetworkXNoPath)
    assert err.source == (0, 0) and err.target == (5, 5)
    assert "(0, 0)" in str(err) and "(5, 5)" in str(err) and "walled in" in str(err)
    assert not m.is_reachable((0, 0), (5, 5))
    with pytest.raises(NoPath):
        m.path_length((0, 0), (5, 5))


@pytest.mark.parametrize(
    ("source", "target", "words"),
    [((4, 5), (0, 0), "source (4, 5) is blocked"), ((0, 0), (9, 9), "target (9, 9) is outside")],
)
def test_no_path_for_blocked_or_missing_end(source, target, words):
    m = KnownMap(6)
    m.block([(4, 5)])
    with pytest.raises(NoPath, match=words.replace("(", r"\(").replace(")", r"\)")):
        m.shortest_path(source, target)


def test_path_cost_values_and_inf():
    m = KnownMap(5)
    cost = m.path_cost()
    assert cost((0, 0), (0, 0)) == 0.0
    assert cost((0, 0), (3, 4)) == 7.0 == cost((3, 4), (0, 0))
    m.block([(0, 1), (1, 0)])
    assert math.isinf(cost((0, 0), (3, 4)))
    assert math.isinf(cost((1, 0), (3, 4)))  # a blocked cell
    assert cost((4, 4), (1, 1)) == 6.0


def test_path_cost_is_cached_per_version():
    m = KnownMap(10)
    cost = m.path_cost()
    cells = [(0, 0), (9, 9), (4, 4), (2, 7)]
    for _ in range(3):
        for a in cells:
            for b in cells:
                cost(a, b)
    assert 0 < m.path_searches <= len(cells)  # one search per source, not one per call
    n_before = m.path_searches
    m.is_reachable((0, 0), (9, 9))
    assert m.path_searches == n_before
    m.add_scan(ORIGIN, *face_hits(5), robot_cell=(1, 2))  # version changes
    assert m.version == 1
    assert cost((0, 0), (9, 9)) == 18.0
    assert m.path_searches == n_before + 1  # recomputed once after the change


def test_config_and_constructor_validation():
    with pytest.raises(ValueError, match="clear_at < block_at"):
        MapConfig(block_at=0.0)
    with pytest.raises(ValueError, match="confirm_views"):
        MapConfig(confirm_views=2.5)
    with pytest.raises(ValueError, match="l_free"):
        MapConfig(l_free=float("nan"))
    with pytest.raises(ValueError, match="hit_push"):
        KnownMap(4, config=MapConfig(hit_push=0.6))
    with pytest.raises(ValueError, match="size"):
        KnownMap(0)
    with pytest.raises(ValueError, match="outside"):
        KnownMap(4, protected=[(4, 0)])


def test_scan_of_a_real_obstacle_from_a_ray_fan():
    # A fan of 667 rays over 190 degrees, cast by hand against one obstacle cell (5, 5):
    # every hit lies on a face; exactly that cell is blocked.
    origin = np.array([2.5, 5.5])
    ang = np.linspace(-np.radians(95), np.radians(95), 667)
    d = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    with np.errstate(divide="ignore"):
        t = (5.0 - origin[0]) / d[:, 0]  # distance to the plane x = 5
    y = origin[1] + t * d[:, 1]
    hit = (t > 0) & (y >= 5.0) & (y <= 6.0)
    xs = np.where(hit, 5.0, np.inf)
    ys = np.where(hit, y, np.inf)
    m = KnownMap(10)
    assert m.add_scan(origin, xs, ys, robot_cell=(2, 5)) == {(5, 5)}
    assert m.dropped == int((~hit).sum())


def test_free_space_evidence_keeps_a_crossed_cell_free():
    # Many rays cross cell (2, 2) on their way to the face of (3, 2); a few misplaced hits in
    # (2, 2) (a pose error shifts every hit) must not block it.
    m = KnownMap(10)
    assert m.add_scan(ORIGIN, *face_hits(40), robot_cell=(1, 2)) == {(3, 2)}
    stray_x, stray_y = np.full(5, 2.5), np.linspace(2.2, 2.8, 5)
    assert m.add_scan(ORIGIN, stray_x, stray_y, robot_cell=(1, 2)) == set()
    assert m.votes[2, 2] == 5 and not m.is_blocked((2, 2))
    # The paper's rule (hits only) blocks it.
    paper = KnownMap(10, config=MapConfig.paper())
    paper.add_scan(ORIGIN, *face_hits(40), robot_cell=(1, 2))
    assert paper.add_scan(ORIGIN, stray_x, stray_y, robot_cell=(1, 2)) == {(2, 2)}


def test_hits_at_corners_and_beyond_max_range_do_not_vote():
    m = KnownMap(10, config=MapConfig(max_range=3.0))
    corner = (np.full(5, 3.0 + 1e-3), np.full(5, 3.0 - 1e-3))  # where two faces meet
    assert m.add_scan((1.5, 1.5), *corner, robot_cell=(1, 1)) == set()
    far = (np.full(5, 6.0), np.linspace(1.2, 1.8, 5))  # 4.5 m away
    assert m.add_scan((1.5, 1.5), *far, robot_cell=(1, 1)) == set()
    assert m.votes.sum() == 0
    with pytest.raises(ValueError, match="l_hit"):
        MapConfig(l_hit=-1)
    with pytest.raises(ValueError, match="max_range"):
        MapConfig(max_range=0.0)


def _pass_throughs_reference(grid, ox, oy, dx, dy, r, weight):
    """Pass-through samples as a (rays x samples) table, masked: the oracle of the flat form."""
    if grid.config.l_free == 0 or r.size == 0:
        return np.zeros_like(grid.log_odds)
    weight = np.ones_like(r) if weight is None else weight  # None: every ray weighs 1
    step = grid.cell_size / 10
    reach = r - 2 * grid.config.hit_push
    t = (np.arange(int(np.ceil(r.max() / step))) + 0.5) * step
    along = t[None, :] < reach[:, None]
    scale = np.divide(1.0, r, out=np.zeros_like(r), where=r > 0)[:, None] * t[None, :]
    i = np.floor((ox + dx[:, None] * scale)[along] / grid.cell_size).astype(np.intp)
    j = np.floor((oy + dy[:, None] * scale)[along] / grid.cell_size).astype(np.intp)
    w = np.broadcast_to(weight[:, None], along.shape)[along]
    ok = (i >= 0) & (i < grid.size) & (j >= 0) & (j < grid.size)
    flat = i[ok] * grid.size + j[ok]
    n = grid.size * grid.size
    return np.bincount(flat, weights=w[ok], minlength=n).reshape(grid.size, -1)


@pytest.mark.parametrize("cell_size", [1.0, 0.7])
def test_flat_pass_throughs_evolve_the_same_log_odds_to_the_last_bit(cell_size):
    """Noisy scans from noisy poses, some sensors off the grid: the same map after every scan."""
    from mwnav.mapping.occupancy import OccupancyGrid
    from mwnav.sim import LidarConfig, SimConfig, Simulator, noise_preset

    class Reference(OccupancyGrid):
        def pass_throughs(self, ox, oy, dx, dy, r, weight):
            return _pass_throughs_reference(self, ox, oy, dx, dy, r, weight)

        def count_views(self, ox, oy, flat):  # cell by cell
            if not flat.size:
                return
            counts = np.bincount(flat, minlength=self.size * self.size)
            for cell in np.flatnonzero(counts >= self.config.confirm_hits):
                i, j = divmod(int(cell), self.size)
                last = self.view_xy[i, j]
                far = np.hypot(ox - last[0], oy - last[1]) >= self.config.confirm_spacing
                if np.isnan(last[0]) or far:
                    self.views[i, j] += 1
                    self.view_xy[i, j] = (ox, oy)

    w = GridWorld.random(5, size=20, n_obstacles=(100, 130), n_waypoints=3)
    world = GridWorld(w.size, w.start, w.goal, w.waypoints, w.obstacles, cell_size=cell_size)
    noisy = noise_preset("realistic")
    sim = Simulator(world, config=SimConfig(lidar=LidarConfig(noise_std=0.02, dropout=0.05),
                                            gps=noisy.gps, imu=noisy.imu))  # fmt: skip
    rng = np.random.default_rng(7)
    maps = [cls(world.size, cell_size, MapConfig()) for cls in (OccupancyGrid, Reference)]
    extent = world.size * cell_size
    for k in range(40):
        if k % 2 == 0:
            x, y = rng.uniform(-0.5, extent + 0.5, 2)  # a few sensors just off the grid
        else:
            x += 0.05  # close to the last pose: cells seen from both count one view
        yaw = rng.uniform(-np.pi, np.pi)
        ranges = sim.cast((x, y), yaw) + rng.normal(0, 0.02, 667)
        if k % 4 == 0:  # rays through no walls: some samples fall off the grid
            ranges = rng.uniform(0.0, 4.0, 667)
        theta = yaw + sim.config.lidar.angles()
        hx, hy = x + ranges * np.cos(theta), y + ranges * np.sin(theta)
        std = (float(rng.uniform(0, 0.1)), float(rng.uniform(0, 0.02)))
        if k % 3 == 1:  # a sure pose: every weight 1 (the unweighted counts)
            std = (0.0, 0.0)
        for m in maps:
            m.integrate((x, y), hx, hy, pose_std=std)
        # The per-cell samples themselves (the clamps above can hide a sample's difference),
        # with unit weights (None) and with uneven ones.
        finite = np.isfinite(hx) & np.isfinite(hy)
        dx, dy = hx[finite] - x, hy[finite] - y
        r = np.hypot(dx, dy)
        for weight in (None, np.linspace(0.1, 1.0, r.size)):
            a = maps[0].pass_throughs(x, y, dx, dy, r, weight)
            b = _pass_throughs_reference(maps[0], x, y, dx, dy, r, weight)
            assert np.array_equal(a.view(np.int64), b.view(np.int64)), f"scan {k}"
        a, b = (m.log_odds for m in maps)
        assert np.array_equal(a.view(np.int64), b.view(np.int64)), f"scan {k}"
        assert np.array_equal(maps[0].views, maps[1].views), f"scan {k}"
        assert np.array_equal(maps[0].view_xy, maps[1].view_xy, equal_nan=True), f"scan {k}"
    assert np.count_nonzero(maps[0].log_odds < 0) > 20 and np.count_nonzero(maps[0].hits) > 20
    assert maps[0].views.max() >= 2  # cells seen well from several places


def _plain_integrate(grid, origin, hit_x, hit_y, pose_std):
    """One scan into ``grid`` the plain way (a mask per step, a table of ray samples, a cell at a
    time for the views): the oracle of :meth:`OccupancyGrid.integrate`."""
    from mwnav.mapping.occupancy import hit_weights

    cfg, size = grid.config, grid.size
    ox, oy = (float(v) for v in origin)
    hx, hy = np.asarray(hit_x, dtype=float), np.asarray(hit_y, dtype=float)
    finite = np.isfinite(hx) & np.isfinite(hy)
    grid.dropped += hx.size - int(np.count_nonzero(finite))
    hx, hy = hx[finite], hy[finite]
    if not hx.size:
        return
    dx, dy = hx - ox, hy - oy
    r = np.hypot(dx, dy)
    error = float(pose_std[0]) + r * float(pose_std[1])
    weight = hit_weights(r, pose_std, cfg.full_weight_error, cfg.max_hit_error)
    usable = weight > 0
    if cfg.max_range is not None:
        usable &= r <= cfg.max_range
    # The hit cells: pushed across the nearest grid line, corners dropped.
    inv = 1.0 / grid.cell_size
    u, v = hx * inv, hy * inv
    du, dv = np.abs(u - np.round(u)), np.abs(v - np.round(v))
    on_vertical = du <= dv
    spread = cfg.error_push * error
    push = np.minimum(cfg.hit_push + spread, 0.4 * grid.cell_size) * inv
    i = np.floor(u + np.where(on_vertical, np.sign(dx) * push, 0.0))
    j = np.floor(v + np.where(on_vertical, 0.0, np.sign(dy) * push))
    margin = (cfg.corner_margin + spread) * inv
    ok = ((du > margin) | (dv > margin)) & (i >= 0) & (i < size) & (j >= 0) & (j < size)
    counted = usable & ok
    flat = (np.where(counted, i, 0) * size + np.where(counted, j, 0)).astype(np.intp)[counted]
    n = size * size
    grid.hits += np.bincount(flat, minlength=n).reshape(size, size)
    scan_hits = np.bincount(flat, weights=weight[counted], minlength=n).reshape(size, size)
    free = _pass_throughs_reference(grid, ox, oy, dx[usable], dy[usable], r[usable], weight[usable])
    delta = np.clip(cfg.l_hit * scan_hits - cfg.l_free * free, -cfg.scan_cap, cfg.scan_cap)
    grid.log_odds[:] = np.clip(grid.log_odds + delta, cfg.l_min, cfg.l_max)
    close = counted & (r <= cfg.confirm_range) & (weight >= 0.5)
    counts = np.bincount(flat[close[counted]], minlength=n)
    for cell in np.flatnonzero(counts >= cfg.confirm_hits):
        a, b = divmod(int(cell), size)
        last = grid.view_xy[a, b]
        if np.isnan(last[0]) or np.hypot(ox - last[0], oy - last[1]) >= cfg.confirm_spacing:
            grid.views[a, b] += 1
            grid.view_xy[a, b] = (ox, oy)


@pytest.mark.parametrize(
    ("config", "cell_size"),
    [
        (MapConfig(), 1.0),
        (MapConfig(), 0.7),
        (MapConfig.paper(), 1.0),  # hits only, no clamps, every weight 1
        (MapConfig(max_range=None, max_hit_error=0.05, l_min=-2.0), 0.7),  # 0/1 weights
    ],
)
def test_integrate_gives_the_plain_evidence_to_the_last_bit(config, cell_size):
    """Noisy scans from noisy poses (sure and unsure, some sensors off the grid, dropouts): the
    fast integrate leaves every array as the plain oracle does, bit for bit, after every scan."""
    from mwnav.mapping.occupancy import OccupancyGrid
    from mwnav.sim import LidarConfig, SimConfig, Simulator

    w = GridWorld.random(11, size=16, n_obstacles=(60, 80), n_waypoints=3)
    world = GridWorld(w.size, w.start, w.goal, w.waypoints, w.obstacles, cell_size=cell_size)
    sim = Simulator(world, config=SimConfig(lidar=LidarConfig(noise_std=0.01, dropout=0.1)))
    rng = np.random.default_rng(3)
    fast, plain = (OccupancyGrid(world.size, cell_size, config) for _ in range(2))
    extent = world.size * cell_size
    weighted = 0
    for k in range(36):
        x, y = rng.uniform(-0.5, extent + 0.5, 2)
        yaw = rng.uniform(-np.pi, np.pi)
        ranges = sim.cast((x, y), yaw) + rng.normal(0, 0.01, 667)
        if k % 6 == 5:
            ranges[:] = np.inf  # a scan with no return at all
        theta = yaw + sim.config.lidar.angles()
        hx, hy = x + ranges * np.cos(theta), y + ranges * np.sin(theta)
        std = [(0.0, 0.0), (0.001, 0.0001), (0.03, 0.01), (0.3, 0.0)][k % 4]
        weighted += std[0] > 0.02
        fast.integrate((x, y), hx, hy, pose_std=std)
        _plain_integrate(plain, (x, y), hx, hy, std)
        for name in ("log_odds", "hits", "views", "view_xy"):
            a, b = getattr(fast, name), getattr(plain, name)
            assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), f"{name}, scan {k}"
            if a.dtype.kind == "f":  # the same bits, signed zeros included
                assert np.array_equal(a.view(np.int64), b.view(np.int64)), f"{name}, scan {k}"
        assert fast.dropped == plain.dropped
    assert weighted and np.count_nonzero(fast.hits) > 20 and fast.dropped > 0
    if config.l_free > 0:
        assert np.count_nonzero(fast.log_odds < 0) > 10
    assert fast.views.max() >= 1


def test_forget_clears_only_the_masked_cells():
    from mwnav.mapping.occupancy import OccupancyGrid

    grid = OccupancyGrid(4, 1.0, MapConfig())
    grid.log_odds[:] = np.arange(16.0).reshape(4, 4) - 5
    grid.views[:] = 3
    grid.view_xy[:] = 1.5
    mask = np.zeros((4, 4), dtype=bool)
    mask[1, 2] = mask[3, 0] = mask[0, 0] = True
    grid.forget(mask)
    expected = np.arange(16.0).reshape(4, 4) - 5
    expected[mask] = np.minimum(expected[mask], 0.0)
    assert np.array_equal(grid.log_odds, expected)
    assert np.array_equal(grid.views == 0, mask)
    assert np.array_equal(np.isnan(grid.view_xy[..., 0]), mask)
    assert np.isnan(grid.view_xy[mask]).all() and (grid.view_xy[~mask] == 1.5).all()


def test_without_remember_visited_the_robots_cell_is_free_only_while_it_is_there():
    m = KnownMap(10, config=MapConfig(remember_visited=False))
    hx, hy = face_hits(30)  # on the face x = 3 of cell (3, 2)
    assert m.add_scan(ORIGIN, hx, hy, robot_cell=(3, 2)) == set()  # the robot is in it
    assert m.add_scan(ORIGIN, hx, hy, robot_cell=(1, 2)) == {(3, 2)}  # it left: blocked
    remembered = KnownMap(10)
    remembered.add_scan(ORIGIN, hx, hy, robot_cell=(3, 2))
    assert remembered.add_scan(ORIGIN, hx, hy, robot_cell=(1, 2)) == set()

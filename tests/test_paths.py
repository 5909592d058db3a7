"""Reference paths: resolution, adaptive resolution, yaw, corrective turns, windows, progress."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mwnav.reference import (
    PathConfig,
    build_reference_path,
    heading_change,
    nearest_index,
    point_window,
    reference_window,
)

PI = math.pi
MOVES = [(1, 0), (0, 1), (-1, 0), (0, -1)]
L_PATH = [(i, 0) for i in range(6)] + [(5, j) for j in range(1, 6)]  # east 5 cells, north 5


def walk(start: tuple[int, int], moves: list[int]) -> list[tuple[int, int]]:
    cells = [start]
    for m in moves:
        dx, dy = MOVES[m]
        cells.append((cells[-1][0] + dx, cells[-1][1] + dy))
    return cells


@st.composite
def walks(draw, max_len=25):
    """Random walks on the grid without an immediate reversal (A* never makes one)."""
    n = draw(st.integers(0, max_len))
    moves = [draw(st.integers(0, 3))]
    for _ in range(n):
        options = [m for m in range(4) if m != (moves[-1] + 2) % 4]
        moves.append(draw(st.sampled_from(options)))
    return walk((draw(st.integers(0, 9)), draw(st.integers(0, 9))), moves)


@pytest.mark.parametrize("resolution", [0, 1, 4, 7])
@pytest.mark.parametrize("cells", [L_PATH, L_PATH[:2], walk((3, 3), [0, 1, 1, 2, 1, 0, 0])])
def test_fixed_resolution_point_count(cells, resolution):
    p = build_reference_path(cells, config=PathConfig(resolution=resolution), adaptive=False)
    assert len(p) == (len(cells) - 1) * (resolution + 1) + 1
    assert p.points.shape == (len(p), 2) and p.yaw.shape == (len(p),)
    # Every cell centre is a point, at cell_indices.
    assert np.allclose(p.points[p.cell_indices], np.asarray(cells) + 0.5)
    # Points are evenly spaced on every segment.
    step = np.hypot(*np.diff(p.points, axis=0).T)
    assert np.allclose(step, 1.0 / (resolution + 1))
    assert p.length == pytest.approx(len(cells) - 1)


def test_cell_size_scales_points():
    p = build_reference_path([(0, 0), (1, 0)], cell_size=0.5, adaptive=False)
    assert np.allclose(p.points[[0, -1]], [[0.25, 0.25], [0.75, 0.25]])


def test_adaptive_resolution_denser_on_turns_than_straights():
    cfg = PathConfig(turn_resolution=6, straight_resolution=1)
    p = build_reference_path(L_PATH, config=cfg, adaptive=True)
    assert p.turn_indices.size == 1
    corner = p.points[p.turn_indices[0]]
    straight = np.array([2.5, 0.5])  # centre of cell (2, 0), two cells from the corner
    near_corner = np.sum(np.hypot(*(p.points - corner).T) < 0.99)
    near_straight = np.sum(np.hypot(*(p.points - straight).T) < 0.99)
    assert near_corner == 2 * 6 + 1  # 6 points on each of the two turn segments + the corner
    assert near_straight == 2 * 1 + 1
    # 10 segments: 2 touch the turning cell (5, 0), 8 do not.
    assert len(p) == 2 * (6 + 1) + 8 * (1 + 1) + 1
    fixed = build_reference_path(L_PATH, config=cfg, adaptive=False)
    assert len(fixed) == 10 * (cfg.resolution + 1) + 1


def test_yaw_from_direction_of_travel_and_turn_indices():
    cells = [(0, 0), (1, 0), (1, 1), (1, 2), (0, 2)]  # east, north, north, west
    p = build_reference_path(cells, config=PathConfig(resolution=1), adaptive=False)
    assert p.turn_indices.tolist() == [2, 6]  # cells (1, 0) and (1, 2)
    assert np.allclose(p.yaw, [0, 0, PI / 2, PI / 2, PI / 2, PI / 2, PI, PI, PI])
    # Last point keeps the previous point's yaw.
    assert p.yaw[-1] == p.yaw[-2]


def test_yaw_is_continuous_along_a_spiral():
    # Turning left four times: the yaw climbs past 2*pi instead of jumping back to 0.
    cells = walk((0, 0), [0, 0, 1, 1, 2, 2, 3, 3, 0, 0])
    p = build_reference_path(cells, adaptive=False)
    assert np.all(np.abs(np.diff(p.yaw)) <= PI / 2 + 1e-12)
    assert p.yaw[-1] == pytest.approx(2 * PI)


def test_pi_to_minus_half_pi_turns_counter_clockwise():
    # Section IV-C: heading -x (yaw pi), then -y (yaw -pi/2). The short way is a left turn,
    # +pi/2 (counter-clockwise, yaw increasing), so the reference goes on to 3*pi/2.
    p = build_reference_path([(2, 2), (1, 2), (1, 1)], adaptive=False)
    assert p.yaw[0] == pytest.approx(PI)
    assert p.yaw[-1] - p.yaw[0] == pytest.approx(PI / 2)


def test_single_cell_and_start_yaw():
    p = build_reference_path([(3, 4)], start_yaw=1.2)
    assert len(p) == 1 and p.yaw.tolist() == [1.2] and p.turn_indices.size == 0
    assert build_reference_path([(3, 4)]).yaw.tolist() == [0.0]
    shifted = build_reference_path([(0, 0), (1, 0)], start_yaw=2 * PI + 0.2)
    assert shifted.yaw[0] == pytest.approx(2 * PI)


def test_arrays_are_read_only():
    p = build_reference_path(L_PATH)
    with pytest.raises(ValueError):
        p.points[0, 0] = 9.0


@pytest.mark.parametrize(
    ("cells", "words"),
    [([], "non-empty"), ([(0, 0), (0, 0)], "same cell"), ([(0.5, 0)], "int pairs")],
)
def test_bad_cells_raise(cells, words):
    with pytest.raises(ValueError, match=words):
        build_reference_path(cells)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"resolution": -1}, "resolution"),
        ({"straight_resolution": 1.5}, "straight_resolution"),
        ({"turn_threshold": 0.0}, "turn_threshold"),
    ],
)
def test_path_config_validation(kwargs, field):
    with pytest.raises(ValueError, match=field):
        PathConfig(**kwargs)


# --- reference window -------------------------------------------------------------------------
def l_path():
    return build_reference_path(L_PATH, config=PathConfig(resolution=4), adaptive=False)


def test_corrective_turn_drops_points_after_turn_when_far():
    p = l_path()
    t = int(p.turn_indices[0])  # corner (5.5, 0.5)
    w = reference_window(p, (3.5, 0.5, 0.0), 20, start_index=t - 10, threshold=0.43)
    assert np.allclose(w[10:, :2], p.points[t])  # everything after the corner: the corner
    assert np.all(w[:, 1] == 0.5)  # nothing of the northbound leg
    off = reference_window(p, (3.5, 0.5, 0.0), 20, start_index=t - 10, turn_correction=False)
    assert np.allclose(off[:, :2], p.points[t - 10 : t + 10])


def test_corrective_turn_keeps_points_when_near():
    p = l_path()
    t = int(p.turn_indices[0])
    w = reference_window(p, (5.2, 0.5, 0.0), 10, start_index=t - 1, threshold=0.43)
    assert np.allclose(w[:, :2], p.points[t - 1 : t + 9])
    assert w[-1, 1] > 0.5  # round the corner


def test_window_pads_with_last_point_at_path_end():
    p = l_path()
    m = len(p)
    w = reference_window(p, (5.5, 5.0, PI / 2), 8, start_index=m - 3)
    assert np.allclose(w[:3, :2], p.points[-3:])
    assert np.allclose(w[3:, :2], p.points[-1]) and np.allclose(w[3:, 2], p.yaw[-1])
    w = reference_window(p, (5.5, 5.0, PI / 2), 4, start_index=m + 10)  # clamped, not an error
    assert np.allclose(w[:, :2], p.points[-1])


def test_window_yaw_follows_robot_turns():
    p = l_path()
    for k in (-2, 0, 3):
        w = reference_window(p, (1.0, 0.5, 2 * PI * k + 0.3), 5, start_index=2)
        assert np.allclose(w[:, 2], 2 * PI * k)
    with pytest.raises(ValueError, match="horizon"):
        reference_window(p, (0, 0, 0), 0, start_index=0)


@settings(max_examples=150, deadline=None)
@given(
    walks(),
    st.floats(-PI, PI),
    st.integers(1, 30),
    st.integers(0, 200),
    st.booleans(),
    st.booleans(),
    st.floats(-0.4, 0.4),
)
def test_window_yaw_property(cells, robot_yaw, horizon, start, adaptive, correct, offset):
    p = build_reference_path(cells, adaptive=adaptive)
    start = start % len(p)
    xy = p.points[start] + offset
    w = reference_window(p, (*xy, robot_yaw), horizon, start_index=start, turn_correction=correct)
    assert w.shape == (horizon, 3)
    assert np.all(np.abs(np.diff(w[:, 2])) < PI)
    assert abs(w[0, 2] - robot_yaw) <= PI + 1e-9
    # Rows are path points in order, repeated only as padding at the end.
    assert np.allclose(w[0, :2], p.points[start])


# --- nearest index ------------------------------------------------------------------------------
def u_path():
    # Out east along row 0, up, and back west along row 1: the legs are 1 m apart.
    cells = [(i, 0) for i in range(5)] + [(4, 1)] + [(i, 1) for i in range(3, -1, -1)]
    return build_reference_path(cells, adaptive=False)


def test_nearest_index_is_monotone_along_a_drive():
    p = u_path()
    rng = np.random.default_rng(0)
    idx = 0
    seen = []
    for i in range(len(p)):
        xy = p.points[i] + rng.normal(0, 0.1, 2) + np.array([0.0, 0.3])  # drifting to the left
        idx = nearest_index(p, xy, min_index=idx)
        seen.append(idx)
    assert seen == sorted(seen)
    assert abs(seen[-1] - (len(p) - 1)) <= 2
    # At the start, a robot drifted 0.55 m north is still matched to the outbound leg, though
    # the return leg's point (1.5, 1.5) is nearer.
    assert p.points[int(p.tree.query((1.5, 1.05))[1]), 1] == 1.5
    assert p.points[nearest_index(p, (1.5, 1.05), min_index=0), 1] == 0.5


def test_nearest_index_never_behind_min_index():
    p = u_path()
    assert nearest_index(p, p.points[0], min_index=7) == 7
    assert nearest_index(p, (0, 0), min_index=len(p) + 5) == len(p) - 1
    with pytest.raises(ValueError, match="min_index"):
        nearest_index(p, (0, 0), min_index=-1)


@settings(max_examples=100, deadline=None)
@given(walks(), st.integers(0, 300), st.floats(-1, 11), st.floats(-1, 11))
def test_nearest_index_is_window_argmin(cells, min_index, x, y):
    p = build_reference_path(cells)
    min_index = min_index % len(p)
    got = nearest_index(p, (x, y), min_index=min_index, lookahead=1.5)
    assert got >= min_index
    window = np.flatnonzero((np.arange(len(p)) >= min_index) & (p.arc <= p.arc[min_index] + 1.5))
    if min_index < len(p) - 1:
        d = np.hypot(*(p.points[window] - (x, y)).T)
        assert math.hypot(*(p.points[got] - (x, y))) == pytest.approx(d.min())


def _nearest_by_tree(p, xy, min_index, lookahead):
    """The KD-tree query alone (the nearest 8, the first among the candidates)."""
    end = int(np.searchsorted(p.arc, p.arc[min_index] + lookahead, side="right"))
    end = max(end, min_index + 1)
    _, idx = p.tree.query(np.asarray(xy, float), k=min(len(p), 8))
    inside = [int(i) for i in idx if min_index <= i < end]
    if inside:
        return inside[0]
    return min_index + int(np.argmin(np.sum((p.points[min_index:end] - xy) ** 2, axis=1)))


def test_nearest_index_is_the_kd_tree_answer_ties_included():
    """The direct search answers as the tree does, also where two candidates are equally near."""
    p = build_reference_path([(0, 0), (1, 0), (2, 0), (2, 1), (1, 1)], adaptive=False)
    rng = np.random.default_rng(5)
    mids = (p.points[:-1] + p.points[1:]) / 2  # equidistant from two neighbours: exact ties
    probes = np.vstack([rng.uniform(-0.5, 3.0, (300, 2)), mids, p.points])
    ties = 0
    for xy in probes:
        for min_index in (0, 3, 9, len(p) - 3):
            d2 = np.sum((p.points - xy) ** 2, axis=1)
            ties += np.count_nonzero(d2 == d2.min()) > 1
            got = nearest_index(p, xy, min_index=min_index, lookahead=1.0)
            assert got == _nearest_by_tree(p, xy, min_index, 1.0), (xy, min_index)
    assert ties > 10


def test_heading_change():
    p = l_path()
    t = int(p.turn_indices[0])
    w = reference_window(p, (5.3, 0.5, 0.0), 6, start_index=t - 2)
    assert heading_change(w) == pytest.approx(PI / 2)
    assert heading_change(w[:2]) == 0.0


def test_resample_window_spaces_points_evenly_along_the_path():
    from mwnav.reference import resample_window

    cells = [(0, 0), (1, 0), (2, 0), (2, 1), (2, 2)]
    path = build_reference_path(cells, config=PathConfig(), adaptive=True)
    raw = reference_window(path, np.array([0.5, 0.5, 0.0]), 40, start_index=0)
    window = resample_window(raw, 0.1, 20)
    steps = np.hypot(*np.diff(window[:, :2], axis=0).T)
    # Equal spacing along the path; a step that cuts the corner is shorter than its arc.
    assert np.all(steps <= 0.1 + 1e-9) and np.sum(steps > 0.1 - 1e-9) >= 17
    assert np.all(np.abs(np.diff(window[:, 2])) < np.pi)
    with pytest.raises(ValueError, match="spacing"):
        resample_window(raw, 0.0, 20)


# --- point tracking ------------------------------------------------------------------------
def test_point_window_holds_the_next_point_over_the_horizon():
    p = build_reference_path(L_PATH, adaptive=False)
    w = point_window(p, (0.5, 0.5, 0.0), 7, start_index=0, advance_within=0.1)
    assert w.shape == (7, 3) and np.all(w == w[0])
    assert w[0].tolist() == pytest.approx([0.7, 0.5, 0.0])  # point 1: point 0 is under the robot


def test_point_window_ends_on_the_last_point_and_unwraps_yaw():
    p = build_reference_path(L_PATH, adaptive=False)
    end = p.points[-1]
    pose = (end[0], end[1] - 0.01, 2 * PI + PI / 2)
    w = point_window(p, pose, 3, start_index=len(p) - 2, advance_within=0.25)  # all are near
    assert w[0, :2].tolist() == pytest.approx(end.tolist())
    assert w[0, 2] == pytest.approx(2 * PI + PI / 2)  # the path's pi/2, one turn up


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"horizon": 0}, "horizon must be an int >= 1"),
        ({"start_index": -1}, "start_index must be >= 0"),
        ({"advance_within": -0.1}, "advance_within must be >= 0"),
        ({"advance_within": math.nan}, "advance_within must be >= 0"),
    ],
)
def test_point_window_rejects_bad_arguments(kwargs, match):
    p = build_reference_path(L_PATH, adaptive=False)
    args = {"horizon": 3, "start_index": 0, "advance_within": 0.1, **kwargs}
    horizon = args.pop("horizon")
    with pytest.raises(ValueError, match=match):
        point_window(p, (0.5, 0.5, 0.0), horizon, **args)


@settings(max_examples=60, deadline=None)
@given(
    moves=st.lists(st.integers(0, 3), min_size=1, max_size=12),
    start=st.integers(0, 200),
    x=st.floats(-2, 8),
    y=st.floats(-2, 8),
    yaw=st.floats(-20, 20),
    radius=st.floats(0, 1),
)
def test_point_window_target_is_the_first_point_beyond_the_radius(moves, start, x, y, yaw, radius):
    p = build_reference_path(walk((0, 0), moves), adaptive=False)
    w = point_window(p, (x, y, yaw), 4, start_index=start, advance_within=radius)
    assert np.all(w == w[0])
    first = min(start, len(p) - 1)
    far = [k for k in range(first, len(p)) if math.dist(p.points[k], (x, y)) > radius]
    k = far[0] if far else len(p) - 1
    assert w[0, :2].tolist() == p.points[k].tolist()
    assert abs(w[0, 2] - yaw) <= PI + 1e-9
    assert math.remainder(w[0, 2] - p.yaw[k], 2 * PI) == pytest.approx(0.0, abs=1e-9)

"""Lesson 03's exercises: the points of a path, adaptive resolution's choice, a continuous yaw.

- ``03.path_points``: cell centres and ``resolution`` evenly spaced points between consecutive
  centres, ``M = (C - 1)(r + 1) + 1`` points;
- ``03.segment_resolutions``: adaptive resolution (Fig. 3), ``turn_resolution`` on a segment
  that enters or leaves a turning cell, ``straight_resolution`` elsewhere;
- ``03.unwrap_yaw``: a yaw sequence made continuous, each step brought within pi by whole turns
  (the sequence form of Algorithm 2; what ``numpy.unwrap`` does for the path's yaw).

The references are :func:`mwnav.reference.paths.build_reference_path` (its points and the number of
points
it puts on each segment) and ``numpy.unwrap``, which mwnav applies to the path's yaw.
"""

from __future__ import annotations

import math

import numpy as np

from mwnav.course.exercise import Exercise
from mwnav.reference.paths import PathConfig, build_reference_path

__all__ = ["PATH_POINTS", "SEGMENT_RESOLUTIONS", "UNWRAP_YAW"]


def _snake(rng: np.random.Generator, steps: int) -> list[tuple[int, int]]:
    """A random 4-connected walk that never stands still (may revisit cells, may reverse)."""
    moves = ((1, 0), (-1, 0), (0, 1), (0, -1))
    cells, (i, j) = [(0, 0)], (0, 0)
    while len(cells) <= steps:
        run = int(rng.integers(1, 4))
        di, dj = moves[int(rng.integers(4))]
        for _ in range(run):
            i, j = i + di, j + dj
            cells.append((i, j))
    return cells[: steps + 1]


# --- 03.path_points ----------------------------------------------------------------------------
def _path_points(cells, resolution: int, cell_size: float) -> np.ndarray:
    config = PathConfig(resolution=int(resolution))
    return np.asarray(
        build_reference_path(cells, cell_size=cell_size, config=config, adaptive=False).points
    )


PATH_POINTS = Exercise(
    "03.path_points",
    "the points of a path at a fixed resolution",
    points=2,
    reference=_path_points,
    forbidden=("mwnav.reference.build_reference_path",),
)


def _compare_points(path_points, what, cells, resolution, cell_size) -> str | None:
    got = path_points([tuple(c) for c in cells], resolution, cell_size)
    want = _path_points(cells, resolution, cell_size)
    try:
        got_a = np.asarray(got, dtype=float)
    except (TypeError, ValueError):
        return f"{what}: return an (M, 2) array of points, yours is {type(got).__name__}."
    head = f"{what} ({len(cells)} cells, resolution {resolution}, {cell_size:g} m cells)"
    if got_a.ndim != 2 or got_a.shape[1:] != (2,):
        return f"{head}: return an (M, 2) array (x, y per row), yours has shape {got_a.shape}."
    if len(got_a) != len(want):
        c, r = len(cells), resolution
        if len(got_a) == len(want) - 1:
            hint = "the last cell's centre closes the path: add it after the last segment"
        elif len(got_a) == (c - 1) * (r + 2) or len(got_a) == (c - 1) * (r + 2) + 1:
            hint = "each segment holds its start centre and r points, not its end centre too"
        else:
            hint = f"M = (C - 1)(r + 1) + 1 = {len(want)}"
        return f"{head}: the path should have {len(want)} points, yours {len(got_a)}: {hint}."
    if np.allclose(got_a, want, atol=1e-9):
        return None
    k = int(np.flatnonzero(~np.isclose(got_a, want, atol=1e-9).all(axis=1))[0])
    if np.allclose(got_a, want - 0.5 * cell_size, atol=1e-9):
        hint = "points sit at cell centres ((i + 1/2) s, (j + 1/2) s), not at the cells' corners"
    elif np.allclose(got_a, want / cell_size, atol=1e-9):
        hint = "multiply by the cell size: the points are in metres"
    else:
        hint = "point q of a segment lies q/(r + 1) of the way from its start centre to its end"
    return (
        f"{head}: point {k} should be ({want[k, 0]:g}, {want[k, 1]:g}), yours is "
        f"({got_a[k, 0]:g}, {got_a[k, 1]:g}): {hint}."
    )


@PATH_POINTS.case
def two_cells(path_points):
    """(0, 0) -> (1, 0), resolution 3"""
    return _compare_points(path_points, "two cells", [(0, 0), (1, 0)], 3, 1.0)


@PATH_POINTS.case
def an_l_in_half_metre_cells(path_points):
    """an L of 5 cells, resolution 2, 0.5 m cells"""
    cells = [(2, 2), (3, 2), (4, 2), (4, 3), (4, 4)]
    return _compare_points(path_points, "an L", cells, 2, 0.5)


@PATH_POINTS.case
def resolution_zero(path_points):
    """resolution 0: the cell centres alone"""
    return _compare_points(path_points, "resolution 0", [(1, 1), (1, 2), (0, 2)], 0, 1.0)


@PATH_POINTS.case(core=True)
def random_walks(path_points):
    """four random walks, resolutions 1 to 5"""
    rng = np.random.default_rng(31)
    for resolution, size in ((1, 1.0), (2, 0.25), (4, 2.0), (5, 1.0)):
        verdict = _compare_points(path_points, "a random walk", _snake(rng, 9), resolution, size)
        if verdict:
            return verdict
    return None


@PATH_POINTS.case
def one_cell(path_points):
    """a path of one cell: its centre"""
    return _compare_points(path_points, "one cell", [(3, 1)], 4, 1.0)


# --- 03.segment_resolutions --------------------------------------------------------------------
def _segment_resolutions(cells, turn_resolution: int, straight_resolution: int) -> list[int]:
    config = PathConfig(turn_resolution=turn_resolution, straight_resolution=straight_resolution)
    path = build_reference_path(cells, config=config, adaptive=True)
    return (np.diff(path.cell_indices) - 1).tolist()


SEGMENT_RESOLUTIONS = Exercise(
    "03.segment_resolutions",
    "adaptive resolution's choice per segment",
    points=2,
    reference=_segment_resolutions,
    forbidden=("mwnav.reference.build_reference_path",),
)


def _turning(cells) -> list[int]:
    return [
        k
        for k in range(1, len(cells) - 1)
        if (cells[k][0] - cells[k - 1][0], cells[k][1] - cells[k - 1][1])
        != (cells[k + 1][0] - cells[k][0], cells[k + 1][1] - cells[k][1])
    ]


def _compare_resolutions(fn, what, cells, turn, straight) -> str | None:
    got = fn([tuple(c) for c in cells], turn, straight)
    want = _segment_resolutions(cells, turn, straight)
    try:
        got_l = [int(v) for v in got]
    except (TypeError, ValueError):
        return f"{what}: return a list of ints, one per segment, yours is {got!r}."
    head = f"{what} ({len(cells)} cells, turn {turn}, straight {straight})"
    if len(got_l) != len(want):
        return (
            f"{head}: return one resolution per segment, {len(want)} for {len(cells)} cells, "
            f"yours has {len(got_l)}."
        )
    if got_l == want:
        return None
    k = next(k for k, (a, b) in enumerate(zip(got_l, want, strict=True)) if a != b)
    turns = _turning(cells)
    seg = f"segment {k}, {cells[k]} -> {cells[k + 1]}"
    if want[k] == turn and k + 1 in turns and k not in turns:
        hint = f"it enters the turning cell {cells[k + 1]}: a segment next to a turn at either end"
    elif want[k] == turn and k in turns:
        hint = f"it leaves the turning cell {cells[k]}: a segment next to a turn at either end"
    elif want[k] == turn:
        hint = "it touches a turning cell"
    elif k == 0 or k == len(cells) - 2:
        hint = "the first and the last cell of a path are never turning cells"
    else:
        hint = "neither of its cells turns (the direction in equals the direction out)"
    return f"{head}: {seg} should get {want[k]}, yours {got_l[k]}: {hint}."


@SEGMENT_RESOLUTIONS.case
def one_turn(fn):
    """east three cells, then north"""
    return _compare_resolutions(fn, "one turn", [(0, 0), (1, 0), (2, 0), (2, 1), (2, 2)], 6, 1)


@SEGMENT_RESOLUTIONS.case
def straight_run(fn):
    """a straight run: no turning cell, its ends included"""
    return _compare_resolutions(fn, "a straight run", [(1, 4), (1, 3), (1, 2), (1, 1)], 5, 2)


@SEGMENT_RESOLUTIONS.case
def u_turn(fn):
    """a reversal is a turn too"""
    return _compare_resolutions(fn, "a U-turn", [(0, 0), (1, 0), (2, 0), (1, 0), (0, 0)], 4, 0)


@SEGMENT_RESOLUTIONS.case
def staircase(fn):
    """a staircase: every inner cell turns"""
    cells = [(0, 0), (1, 0), (1, 1), (2, 1), (2, 2), (3, 2)]
    return _compare_resolutions(fn, "a staircase", cells, 3, 1)


@SEGMENT_RESOLUTIONS.case(core=True)
def random_walks_adaptive(fn):
    """five random walks of 6 to 14 cells"""
    rng = np.random.default_rng(32)
    for steps, turn, straight in ((5, 6, 1), (8, 2, 0), (10, 7, 3), (12, 5, 1), (13, 1, 4)):
        verdict = _compare_resolutions(fn, "a random walk", _snake(rng, steps), turn, straight)
        if verdict:
            return verdict
    return None


@SEGMENT_RESOLUTIONS.case
def one_segment(fn):
    """two cells: one segment, no turn"""
    return _compare_resolutions(fn, "two cells", [(4, 4), (4, 5)], 6, 2)


# --- 03.unwrap_yaw -----------------------------------------------------------------------------
def _unwrap_yaw(yaws) -> np.ndarray:
    """What :func:`mwnav.reference.paths.build_reference_path` does to the yaws of its points."""
    return np.unwrap(np.asarray(yaws, dtype=float))


UNWRAP_YAW = Exercise(
    "03.unwrap_yaw", "a continuous yaw sequence (Algorithm 2 done right)", points=3,
    reference=_unwrap_yaw, forbidden=("numpy.unwrap",))  # fmt: skip


def _compare_unwrap(unwrap_yaw, what, yaws) -> str | None:
    yaws = [float(v) for v in yaws]
    got = unwrap_yaw(list(yaws))
    want = _unwrap_yaw(yaws)
    try:
        got_a = np.asarray(got, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        return f"{what}: return one yaw per input yaw (a list or array), yours is {got!r}."
    if len(got_a) != len(want):
        return f"{what}: return {len(want)} yaws, one per input, yours has {len(got_a)}."
    if np.allclose(got_a, want, atol=1e-9):
        return None
    k = int(np.flatnonzero(~np.isclose(got_a, want, atol=1e-9))[0])
    shown = ", ".join(f"{v:.3f}" for v in yaws[max(0, k - 2) : k + 1])
    head = (
        f"{what}: after the yaws [..., {shown}] yaw {k} should become {want[k]:.4f}, "
        f"yours is {got_a[k]:.4f}"
    )
    steps = np.diff(got_a)
    if np.allclose(got_a, np.mod(yaws, 2 * math.pi), atol=1e-9):
        hint = "that wraps each yaw to [0, 2 pi); unwrapping adds whole turns to make steps small"
    elif np.allclose(got_a, -(np.mod(-np.array(yaws) + math.pi, 2 * math.pi) - math.pi)):
        hint = "that wraps each yaw to (-pi, pi]; unwrapping adds whole turns to make steps small"
    elif not math.isclose(got_a[0], want[0], abs_tol=1e-9):
        hint = "the first yaw stays as it is; only the later ones move, by whole turns"
    elif len(steps) and np.abs(steps).max() > math.pi + 1e-9:
        j = int(np.argmax(np.abs(steps) > math.pi + 1e-9))
        hint = (
            f"step {j} -> {j + 1} of yours is {steps[j]:.3f} rad, more than pi: bring each yaw "
            "within pi of the previous unwrapped one, adding the turns of all earlier steps too"
        )
    elif k and math.isclose(abs(want[k] - want[k - 1]), math.pi, abs_tol=1e-9):
        hint = (
            "a step of exactly pi (a U-turn) keeps its sign: take each step between consecutive "
            "inputs, add whole turns only when it exceeds pi, and add it to the previous output"
        )
    else:
        hint = "each yaw must differ from its input by whole turns (2 pi k)"
    return f"{head}: {hint}."


@UNWRAP_YAW.case
def one_jump(unwrap_yaw):
    """heading -x, then a left turn to -y"""
    return _compare_unwrap(unwrap_yaw, "one jump", [math.pi, math.pi, -math.pi / 2, -math.pi / 2])


@UNWRAP_YAW.case
def clockwise_through_pi(unwrap_yaw):
    """a right turn from -x to +y, downwards through the jump"""
    return _compare_unwrap(unwrap_yaw, "a right turn", [-math.pi / 2, -math.pi, math.pi / 2])


@UNWRAP_YAW.case
def spinning(unwrap_yaw):
    """three full turns counter-clockwise, 1 rad a step, wrapped"""
    yaws = [math.remainder(0.3 + k, 2 * math.pi) for k in range(20)]
    return _compare_unwrap(unwrap_yaw, "spinning", yaws)


@UNWRAP_YAW.case
def no_jump(unwrap_yaw):
    """small steps around 0: nothing to change"""
    return _compare_unwrap(unwrap_yaw, "no jump", [0.3, -0.2, -1.4, 0.5, 2.0, 0.4])


@UNWRAP_YAW.case
def u_turns(unwrap_yaw):
    """steps of exactly pi (a grid path reversing)"""
    return _compare_unwrap(unwrap_yaw, "U-turns", [0.0, math.pi, 0.0, -math.pi, math.pi / 2])


@UNWRAP_YAW.case(core=True)
def random_path_yaws(unwrap_yaw):
    """the atan2 yaws of four random grid walks, and 30 random angles"""
    rng = np.random.default_rng(33)
    for _ in range(4):
        steps = np.diff(np.array(_snake(rng, 25)), axis=0)
        verdict = _compare_unwrap(
            unwrap_yaw, "a random walk's yaws", np.arctan2(steps[:, 1], steps[:, 0])
        )
        if verdict:
            return verdict
    return _compare_unwrap(unwrap_yaw, "random angles", rng.uniform(-3, 3, 30) * 1.04)


@UNWRAP_YAW.case
def start_off_the_range(unwrap_yaw):
    """a single yaw, yaws that start at 7 rad, steps of several turns"""
    return (
        _compare_unwrap(unwrap_yaw, "one yaw", [2.5])
        or _compare_unwrap(unwrap_yaw, "from 7 rad", [7.0, 7.5, 1.9, -4.0])
        or _compare_unwrap(unwrap_yaw, "steps of several turns", [0.0, 13.0, -7.0, 0.2])
    )

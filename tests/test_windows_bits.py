"""The reference windows in plain floats give numpy's answers to the last bit.

:mod:`mwnav.reference.windows` computes its small windows with plain Python floats, because a
numpy call costs more than the arithmetic on a few dozen points. Each function here is checked
against the numpy formulation it replaces (written out below, as a student would write it):
the same floating-point operations in the same order, so the same bits, on random paths, poses
and windows, padded ones and corner cases included.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mwnav.reference import build_reference_path
from mwnav.reference.windows import (
    heading_change,
    nearest_index,
    project_onto_path,
    reference_window,
    resample_window,
)

MOVES = [(1, 0), (0, 1), (-1, 0), (0, -1)]
TWO_PI = 2.0 * math.pi


# --- the numpy formulations ---------------------------------------------------------------
def numpy_nearest_index(path, xy, *, min_index=0, lookahead=1.5, yaw=None):
    m = len(path)
    if min_index >= m - 1:
        return m - 1
    end = int(np.searchsorted(path.arc, path.arc[min_index] + lookahead, side="right"))
    end = max(end, min_index + 1)
    q = np.asarray(xy, dtype=float).reshape(2)
    if yaw is not None:
        dyaw = (path.yaw[min_index:end] - float(yaw) + math.pi) % TWO_PI - math.pi
        d2 = np.sum((path.points[min_index:end] - q) ** 2, axis=1) + dyaw**2
        return min_index + int(np.argmin(d2))
    d2 = np.sum((path.points[min_index:end] - q) ** 2, axis=1)
    best = int(np.argmin(d2))
    if np.count_nonzero(d2 == d2[best]) == 1:
        return min_index + best
    _, idx = path.tree.query(q, k=min(m, 8))
    for i in np.atleast_1d(idx):
        if min_index <= i < end:
            return int(i)
    return min_index + best


def numpy_reference_window(
    path, pose, horizon, *, start_index, turn_correction=True, threshold=0.43
):
    x, y, yaw_robot = (float(v) for v in np.asarray(pose, dtype=float).reshape(3))
    m = len(path)
    start, last = min(int(start_index), m - 1), m - 1
    turns = path.turn_indices
    if turn_correction and turns.size:
        k = int(np.searchsorted(turns, start, side="left"))
        if k < turns.size:
            t = int(turns[k])
            px, py = path.points[t]
            if t < start + horizon and math.hypot(px - x, py - y) > threshold:
                last = t
    idx = np.minimum(np.arange(start, start + horizon), last)
    window = np.empty((horizon, 3))
    window[:, :2] = path.points[idx]
    yaw = path.yaw[idx]
    window[:, 2] = yaw + 2.0 * math.pi * round((yaw_robot - yaw[0]) / (2.0 * math.pi))
    return window


def numpy_resample_window(window, spacing, horizon, *, start=0.0):
    window = np.asarray(window, dtype=float)
    arc = np.r_[0.0, np.cumsum(np.hypot(*np.diff(window[:, :2], axis=0).T))]
    s = np.minimum(start + spacing * np.arange(horizon), arc[-1])
    on = np.clip(np.searchsorted(arc, s, side="right") - 1, 0, len(window) - 1)
    return np.column_stack(
        [np.interp(s, arc, window[:, 0]), np.interp(s, arc, window[:, 1]), window[on, 2]]
    )


def numpy_project_onto_path(points, k, xy):
    xy = np.asarray(xy, dtype=float)
    best, best_d = points[k], math.inf
    for a, b in ((k - 1, k), (k, k + 1)):
        if a < 0 or b >= len(points):
            continue
        seg = points[b] - points[a]
        t = np.clip(np.dot(xy - points[a], seg) / max(np.dot(seg, seg), 1e-12), 0.0, 1.0)
        q = points[a] + t * seg
        d = float(np.hypot(q[0] - xy[0], q[1] - xy[1]))
        if d < best_d:
            best, best_d = q, d
    return best


def same_bits(a, b) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and a.tobytes() == b.tobytes()


# --- random inputs --------------------------------------------------------------------------
@st.composite
def paths(draw, max_len=20):
    """A reference path along a random grid walk without reversals, as A* plans them."""
    moves = [draw(st.integers(0, 3))]
    for _ in range(draw(st.integers(1, max_len))):
        moves.append(draw(st.sampled_from([m for m in range(4) if m != (moves[-1] + 2) % 4])))
    cells = [(draw(st.integers(0, 9)), draw(st.integers(0, 9)))]
    for m in moves:
        cells.append((cells[-1][0] + MOVES[m][0], cells[-1][1] + MOVES[m][1]))
    return build_reference_path(cells, adaptive=draw(st.booleans()))


coordinate = st.floats(-3.0, 13.0, allow_nan=False)
angle = st.floats(-10.0, 10.0, allow_nan=False)


@settings(max_examples=300, deadline=None)
@given(paths(), coordinate, coordinate, angle, st.data())
def test_nearest_index_is_numpys(path, x, y, yaw, data):
    k = data.draw(st.integers(0, len(path) - 1))
    on_point = data.draw(st.booleans())  # exact ties: the robot on a path point
    xy = path.points[k] if on_point else (x, y)
    for options in (
        {},
        {"yaw": yaw},
        {"lookahead": 0.3},
        {"lookahead": -1.0},
        {"lookahead": math.inf},
    ):
        got = nearest_index(path, xy, min_index=k, **options)
        assert got == numpy_nearest_index(path, xy, min_index=k, **options)


def outcome(f, *args, **kwargs):
    """What ``f`` returns, or the type of what it raises."""
    try:
        return f(*args, **kwargs)
    except Exception as err:
        return type(err)


def test_nearest_index_of_a_nan_position_is_numpys():
    path = build_reference_path([(0, 0), (1, 0), (2, 0), (2, 1)], adaptive=False)
    for xy, options in [
        ((math.nan, 0.5), {}),  # no unique nearest point: the KD-tree refuses NaN
        ((math.nan, 0.5), {"yaw": 0.0}),
        ((2.5, 0.5), {"yaw": math.nan}),
    ]:
        got = outcome(nearest_index, path, xy, min_index=2, **options)
        assert got == outcome(numpy_nearest_index, path, xy, min_index=2, **options)


@settings(max_examples=300, deadline=None)
@given(paths(), coordinate, coordinate, angle, st.integers(1, 80), st.booleans(), st.data())
def test_reference_window_is_numpys(path, x, y, yaw, horizon, correction, data):
    k = data.draw(st.integers(0, len(path) + 2))
    got = reference_window(path, (x, y, yaw), horizon, start_index=k, turn_correction=correction)
    want = numpy_reference_window(
        path, (x, y, yaw), horizon, start_index=k, turn_correction=correction
    )
    assert same_bits(got, want)


@settings(max_examples=300, deadline=None)
@given(paths(), coordinate, coordinate, st.data())
def test_project_onto_path_is_numpys(path, x, y, data):
    k = data.draw(st.integers(0, len(path) - 1))
    assert same_bits(project_onto_path(path.points, k, (x, y)), numpy_project_onto_path(
        path.points, k, (x, y)))  # fmt: skip


@settings(max_examples=400, deadline=None)
@given(
    paths(),
    coordinate,
    coordinate,
    angle,
    st.integers(1, 40),
    st.floats(0.01, 0.6),
    st.floats(-0.5, 2.0),
    st.integers(0, 3),
    st.data(),
)
def test_resample_window_is_numpys(path, x, y, yaw, horizon, spacing, start, lead, data):
    """Windows as the navigator builds them: [lead-in,] the robot's place, a padded window."""
    k = data.draw(st.integers(0, len(path) - 1))
    window = reference_window(path, (x, y, yaw), 4 * horizon, start_index=k)
    rows = np.vstack([[x, y, yaw]] * lead + [window])  # lead > 1: repeated rows too
    got = resample_window(rows, spacing, horizon, start=start)
    assert same_bits(got, numpy_resample_window(rows, spacing, horizon, start=start))


@pytest.mark.parametrize(
    ("window", "spacing", "horizon", "start"),
    [
        ([[1.0, 2.0, 0.5]], 0.1, 4, 0.0),  # one point
        ([[1.0, 2.0, 0.5]], 0.1, 4, -0.3),
        ([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 2.0]], 0.25, 6, 0.0),  # a repeated start
        ([[0.0, 0.0, 0.0], [1.0, 0.0, 1.0], [1.0, 0.0, 2.0]], 0.5, 5, 0.5),  # a repeated end
        ([[0.0, 0.0, 0.0], [0.3, 0.4, 1.0], [0.3, 1.4, 2.0]], 0.5, 4, 0.5),  # on the points
        ([[0.0, 0.0, 0.0], [1.0, 0.0, 1.0]], 0.3, 3, -1.0),  # before the window
        ([[0.0, 0.0, 0.0], [1e-300, 0.0, 1.0], [1.0, 0.0, 2.0]], 0.3, 5, 0.0),  # a tiny segment
    ],
)
def test_resample_window_corner_cases_are_numpys(window, spacing, horizon, start):
    got = resample_window(window, spacing, horizon, start=start)
    assert same_bits(got, numpy_resample_window(window, spacing, horizon, start=start))


@pytest.mark.parametrize(
    ("window", "spacing", "start"),
    [
        ([[0.0, 0.0, 0.0], [math.nan, 0.0, 0.0]], 0.1, 0.0),
        ([[0.0, 0.0, 0.0], [math.inf, 0.0, 0.0]], 0.1, 0.0),
        ([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], 0.1, math.nan),
        ([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], math.inf, 0.0),
    ],
)
def test_resample_window_refuses_what_is_not_finite(window, spacing, start):
    with pytest.raises(ValueError, match="finite|spacing"):
        resample_window(window, spacing, 3, start=start)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-20.0, 20.0), min_size=1, max_size=300))
def test_heading_change_is_numpys(yaws):
    assert heading_change(np.array(yaws)) == float(np.abs(np.diff(yaws)).sum())

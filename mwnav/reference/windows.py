"""Reference windows: what the MPC tracks each tick, cut from a reference path (IV-D, IV-E).

:func:`nearest_index` finds where the robot is along the path (the nearest point, as the paper's
KD-tree query of Section IV-D, among the few points ahead: progress never goes back). Then one of
two trackings (Section IV-D5):

- path tracking, :func:`reference_window`: the next ``horizon`` path points, with the
  corrective-turn filter of Section IV-E3 and yaws shifted by whole turns so the first is within
  pi of the robot's yaw (the paper's choice, and the navigator's default);
- point tracking, :func:`point_window`: only the next path point, held over the whole horizon.
  The paper argues against it: a controller that only ever sees one point ahead is asked to
  stop there, so it slows down at every point.

:func:`resample_window` respaces a window at equal arc length (beyond the paper).
"""

from __future__ import annotations

import bisect
import itertools
import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from mwnav.reference.yaw import shift_turns_towards

if TYPE_CHECKING:
    from mwnav.reference.paths import ReferencePath

__all__ = [
    "heading_change",
    "nearest_index",
    "point_window",
    "project_onto_path",
    "reference_window",
    "resample_window",
]

_TWO_PI = 2.0 * math.pi


def nearest_index(
    path: ReferencePath,
    xy: ArrayLike,
    *,
    min_index: int = 0,
    lookahead: float = 1.5,
    yaw: float | None = None,
) -> int:
    """The index of the path point nearest to ``xy``, never behind ``min_index``.

    Only points from ``min_index`` up to ``lookahead`` metres further along the path are
    candidates, so where the path comes back close to itself the robot does not jump to the
    later leg. Those few candidates are measured directly (cheaper than the path's KD-tree
    query, the paper's, which settles exact ties).

    Parameters
    ----------
    path : ReferencePath
    xy : (2,) array_like
        The robot's position, metres.
    min_index : int
        The progress so far (e.g. the previous tick's answer).
    lookahead : float
        Metres along the path beyond ``min_index`` that may be matched.
    yaw : float, optional
        Match on (x, y, yaw) instead, the yaw difference wrapped to [-pi, pi]: the authors'
        KD-tree query on ``(x_cur, y_cur, theta_cur)`` (``participant_controller.py``,
        thisisjaskaran/multi-waypoint-indoor-navigation), over the same candidates.

    Examples
    --------
    A U-turn: the robot at (0.5, 1.4) is nearest to the return leg's last point (0.5, 1.5),
    but while its progress is at the start it matches the outbound leg's first point.

    >>> from mwnav.reference.paths import build_reference_path
    >>> p = build_reference_path([(0, 0), (1, 0), (1, 1), (0, 1)], adaptive=False)
    >>> int(p.tree.query((0.5, 1.4))[1]), len(p)
    (15, 16)
    >>> nearest_index(p, (0.5, 1.4), min_index=0)
    0
    >>> nearest_index(p, (0.5, 1.4), min_index=12)
    15

    With the yaw, a robot at the corner (1.5, 0.5) facing north matches the point after it:

    >>> nearest_index(p, (1.5, 0.5), yaw=0.0), nearest_index(p, (1.5, 0.5), yaw=np.pi / 2)
    (4, 5)
    """
    m = len(path)
    if min_index < 0:
        raise ValueError(f"min_index must be >= 0, got {min_index}")
    if min_index >= m - 1:
        return m - 1
    # bisect on the array is np.searchsorted's answer without its call overhead (NaN included:
    # both put it past the end).
    end = bisect.bisect_right(path.arc, float(path.arc[min_index]) + lookahead, min_index)
    end = max(end, min_index + 1)
    q = np.asarray(xy, dtype=float).reshape(2)
    qx, qy = q.tolist()
    # The candidates are a short stretch of the path (``lookahead`` metres), measured in plain
    # floats: a numpy call costs more than the arithmetic on these few points. The same
    # operations as ``np.sum((points - q) ** 2, axis=1)``, so the same bits, and ``<`` keeps the
    # first of equal distances as ``np.argmin`` does (and its first NaN, a NaN position's).
    candidates = path.points[min_index:end].tolist()
    best, best_d2, ties = 0, math.inf, 0
    if yaw is not None:  # (x, y, yaw), the yaw difference wrapped as np.mod wraps it
        yaw_robot = float(yaw)
        for i, ((px, py), path_yaw) in enumerate(
            zip(candidates, path.yaw[min_index:end].tolist(), strict=True)
        ):
            dx, dy = px - qx, py - qy
            dyaw = (path_yaw - yaw_robot + math.pi) % _TWO_PI - math.pi
            d2 = (dx * dx + dy * dy) + dyaw * dyaw
            if d2 < best_d2:
                best, best_d2 = i, d2
            elif d2 != d2:  # NaN: np.argmin's answer is the first NaN
                return min_index + i
        return min_index + best
    for i, (px, py) in enumerate(candidates):
        dx, dy = px - qx, py - qy
        d2 = dx * dx + dy * dy
        if d2 < best_d2:
            best, best_d2, ties = i, d2, 1
        elif d2 == best_d2:
            ties += 1
        elif d2 != d2:  # NaN: np.argmin's answer is the first NaN, and no distance is unique
            best, ties = i, 0
            break
    # The same squared distances as the KD-tree's, so the same answer; only an exact tie is
    # left to the tree, whose order among equals decides.
    if ties == 1:
        return min_index + best
    # Candidates sorted by distance: the first inside the window is the window's nearest point,
    # because any nearer window point would rank before it.
    _, idx = path.tree.query(q, k=min(m, 8))
    for i in np.atleast_1d(idx):
        if min_index <= i < end:
            return int(i)
    return min_index + best


def reference_window(
    path: ReferencePath,
    pose: ArrayLike,
    horizon: int,
    *,
    start_index: int,
    turn_correction: bool = True,
    threshold: float = 0.43,
) -> np.ndarray:
    """The next ``horizon`` reference states (x, y, yaw) from ``start_index``.

    With ``turn_correction`` (Section IV-E3), while the robot is farther than ``threshold`` from
    the upcoming turning point the points after it are dropped, so the controller drives to the
    corner instead of cutting it. The window is padded with its last kept point, and its yaws are
    shifted by a whole number of turns so the first is within pi of the robot's yaw ``pose[2]``.

    Parameters
    ----------
    path : ReferencePath
    pose : (3,) array_like
        The robot's x, y (m) and yaw (rad).
    horizon : int
        Rows of the window (the MPC's N).
    start_index : int
        The first path point of the window, e.g. from :func:`nearest_index`.
    turn_correction : bool
        Apply the corrective-turn filter.
    threshold : float
        Its distance threshold in metres.

    Returns
    -------
    (horizon, 3) ndarray

    Examples
    --------
    East to the turning cell (2, 0), then north. Far from the corner, the window stops there:

    >>> from mwnav.reference.paths import build_reference_path
    >>> p = build_reference_path([(0, 0), (1, 0), (2, 0), (2, 1)], adaptive=False)
    >>> w = reference_window(p, (0.5, 0.5, 0.0), 12, start_index=0)
    >>> w[-1].round(4).tolist(), p.turn_indices.tolist()
    ([2.5, 0.5, 1.5708], [10])

    Near the corner it goes on round it, and a robot yaw of 2*pi shifts the yaws by a turn:

    >>> w = reference_window(p, (2.3, 0.5, 2 * np.pi), 6, start_index=9)
    >>> w[:, 1].tolist()
    [0.5, 0.5, 0.7, 0.9, 1.1, 1.3]
    >>> (w[:, 2] - 2 * np.pi).round(4).tolist()
    [0.0, 1.5708, 1.5708, 1.5708, 1.5708, 1.5708]
    """
    if isinstance(horizon, bool) or not isinstance(horizon, int | np.integer) or horizon < 1:
        raise ValueError(f"horizon must be an int >= 1, got {horizon!r}")
    if start_index < 0:
        raise ValueError(f"start_index must be >= 0, got {start_index}")
    x, y, yaw_robot = np.asarray(pose, dtype=float).reshape(3).tolist()
    m = len(path)
    start = min(int(start_index), m - 1)
    last = m - 1
    turns = path.turn_indices
    if turn_correction and len(turns):
        k = bisect.bisect_left(turns, start)  # np.searchsorted's, without its call overhead
        if k < len(turns):
            t = int(turns[k])
            px, py = path.points[t].tolist()
            if t < start + horizon and math.hypot(px - x, py - y) > threshold:
                last = t
    # Padded with the last kept point: a slice, then its end repeated (cheaper than indexing
    # with np.minimum(np.arange(...), last), the same rows).
    kept = min(horizon, last - start + 1)
    window = np.empty((horizon, 3))
    window[:kept, :2] = path.points[start : start + kept]
    window[:kept, 2] = path.yaw[start : start + kept]
    if kept < horizon:
        window[kept:, :2] = path.points[last]
        window[kept:, 2] = path.yaw[last]
    # shift_turns_towards, in place: one shift of whole turns for the whole window.
    window[:, 2] += 2.0 * math.pi * round((yaw_robot - float(window[0, 2])) / (2.0 * math.pi))
    return window


def point_window(
    path: ReferencePath,
    pose: ArrayLike,
    horizon: int,
    *,
    start_index: int,
    advance_within: float = 0.05,
) -> np.ndarray:
    """Point tracking (Section IV-D5): the next path point, repeated ``horizon`` times.

    The target is the first path point from ``start_index`` on that is farther than
    ``advance_within`` metres from the robot (the last point when all are nearer): once the
    robot is that close to a point it is taken as passed, so that a controller converging onto
    a point does not hold the robot there. The yaw is the path's at that point, shifted by whole
    turns to within pi of the robot's. A reference held still over the horizon is a state to
    stop in, so its control reference is zero speed (the caller's ``u_ref``).

    Parameters
    ----------
    path : ReferencePath
    pose : (3,) array_like
        The robot's x, y (m) and yaw (rad).
    horizon : int
        Rows of the window (the MPC's N).
    start_index : int
        The first path point that may be the target (e.g. the first point ahead of the robot).
    advance_within : float
        Metres: a point this close to the robot is passed over.

    Returns
    -------
    (horizon, 3) ndarray
        Every row the same (x, y, yaw).

    Examples
    --------
    >>> from mwnav.reference.paths import build_reference_path
    >>> p = build_reference_path([(0, 0), (1, 0), (1, 1)], adaptive=False)
    >>> point_window(p, (0.5, 0.5, 0.0), 3, start_index=0).round(2).tolist()
    [[0.7, 0.5, 0.0], [0.7, 0.5, 0.0], [0.7, 0.5, 0.0]]

    Within ``advance_within`` of (0.7, 0.5), the target moves on to the next point:

    >>> point_window(p, (0.68, 0.5, 0.0), 1, start_index=1).round(2).tolist()
    [[0.9, 0.5, 0.0]]
    """
    if isinstance(horizon, bool) or not isinstance(horizon, int | np.integer) or horizon < 1:
        raise ValueError(f"horizon must be an int >= 1, got {horizon!r}")
    if start_index < 0:
        raise ValueError(f"start_index must be >= 0, got {start_index}")
    if not (math.isfinite(advance_within) and advance_within >= 0):
        raise ValueError(f"advance_within must be >= 0 metres, got {advance_within!r}")
    x, y, yaw_robot = (float(v) for v in np.asarray(pose, dtype=float).reshape(3))
    last = len(path) - 1
    k = min(int(start_index), last)
    ahead = np.hypot(path.points[k:, 0] - x, path.points[k:, 1] - y) > advance_within
    k = k + int(np.argmax(ahead)) if ahead.any() else last
    yaw = shift_turns_towards(path.yaw[k : k + 1], yaw_robot)
    return np.tile([path.points[k, 0], path.points[k, 1], yaw[0]], (horizon, 1))


def heading_change(window: ArrayLike) -> float:
    """Total absolute yaw change (rad) along a window: (N, 3) states or (N,) yaws.

    Examples
    --------
    >>> heading_change(np.array([0.0, 0.0, np.pi / 2, np.pi / 2]))
    1.5707963...
    """
    w = np.asarray(window, dtype=float)
    yaw = w[:, 2] if w.ndim == 2 else w
    # np.diff and .sum() without their Python-level wrappers (this runs every tick).
    return float(np.add.reduce(np.abs(yaw[1:] - yaw[:-1])))


def resample_window(
    window: ArrayLike, spacing: float, horizon: int, *, start: float = 0.0
) -> np.ndarray:
    """Resample a reference window at equal arc-length ``spacing``: ``horizon`` points (x, y, yaw).

    Beyond the paper: its windows are consecutive path points, whatever their spacing, so with
    sparse points (adaptive resolution on a straight run: 0.5 m apart) stage k of the MPC is asked
    to be k * 0.5 m ahead, several times what the robot can drive in k steps. Spacing the points
    at ``cruise_speed * dt`` makes the references reachable in time. Each new point takes the yaw
    of the segment it lies on; past the end the last point is repeated. ``start`` (m) shifts the
    first point along the window: a window that begins at the robot's projection onto the path
    and ``start = spacing`` asks the next state to be one step ahead of where the robot is.
    Positions or a ``start`` that are not finite are a ValueError.

    Examples
    --------
    An L-shaped window; as in a :class:`ReferencePath`, each point's yaw is the direction of
    the segment leaving it, so the corner already carries the new heading:

    >>> w = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, np.pi / 2], [1.0, 1.0, np.pi / 2]])
    >>> resample_window(w, 0.5, 6).round(3)
    array([[0.   , 0.   , 0.   ],
           [0.5  , 0.   , 0.   ],
           [1.   , 0.   , 1.571],
           [1.   , 0.5  , 1.571],
           [1.   , 1.   , 1.571],
           [1.   , 1.   , 1.571]])
    """
    window = np.asarray(window, dtype=float)
    if window.ndim != 2 or window.shape[1] != 3 or len(window) == 0:
        raise ValueError(f"window must have shape (M, 3), got {window.shape}")
    if not (math.isfinite(spacing) and spacing > 0) or horizon < 1:
        raise ValueError(f"spacing must be > 0 and horizon >= 1, got {spacing} and {horizon}")
    # This runs every tick on a few dozen points: plain floats after one np.hypot (which
    # math.hypot does not match to the bit), with the operations of np.cumsum (a running sum,
    # as itertools.accumulate's) and of np.interp.
    step = window[1:] - window[:-1]  # whole rows: contiguous, quicker than the x, y columns
    arc = [0.0, *itertools.accumulate(np.hypot(step[:, 0], step[:, 1]).tolist())]
    total = arc[-1]
    if not (math.isfinite(total) and math.isfinite(start)):
        raise ValueError("window and start must be finite")
    # The rows the points before the end may read: up to the first past the farthest point, or
    # to the first at the end (a window padded with its last point need not be read on).
    reach = start + spacing * (horizon - 1)
    if reach < total:
        rows = window[: bisect.bisect_right(arc, reach) + 1].tolist()
    else:
        rows = window[: bisect.bisect_left(arc, total) + 1].tolist()
    out: list[float] = []
    segment = -1
    for k in range(horizon):
        s = start + spacing * k
        if s >= total:  # np.minimum: from here on, the last point
            out += window[-1].tolist() * (horizon - k)
            break
        j = bisect.bisect_right(arc, s) - 1  # the segment the new point lies on
        if j < 0:  # before the window (start < 0): its first point, as np.interp has it
            out += rows[0]
        elif arc[j] == s:  # on a point: np.interp takes the point itself
            out += rows[j]
        else:  # np.interp: slope * (s - xp[j]) + fp[j], the slopes once per segment
            if j != segment:
                segment = j
                (x0, y0, yaw), (x1, y1, _) = rows[j], rows[j + 1]
                a0, gap = arc[j], arc[j + 1] - arc[j]
                slope_x, slope_y = (x1 - x0) / gap, (y1 - y0) / gap
            along = s - a0
            out += (slope_x * along + x0, slope_y * along + y0, yaw)
    return np.array(out).reshape(horizon, 3)  # from a flat list: quicker than from rows


def project_onto_path(points: np.ndarray, k: int, xy: ArrayLike) -> np.ndarray:
    """The point nearest to ``xy`` on the two path segments around point ``k``.

    Where the robot is along the path, continuously: the resampled reference window starts here.

    Examples
    --------
    >>> pts = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    >>> project_onto_path(pts, 1, (0.4, 0.2)).tolist()
    [0.4, 0.0]
    >>> project_onto_path(pts, 1, (1.3, 0.6)).tolist()
    [1.0, 0.6]
    """
    x, y = np.asarray(xy, dtype=float).reshape(2).tolist()
    lo = max(k - 1, 0)
    near = points[lo : k + 2].tolist()  # points k - 1, k, k + 1 where they exist
    best, best_d = near[k - lo], math.inf
    # Plain floats (speed): the operations of np.dot on two-vectors, in its order; the
    # distance stays np.hypot's, which math.hypot does not match to the bit.
    for a in range(len(near) - 1):
        (ax, ay), (bx, by) = near[a], near[a + 1]
        sx, sy = bx - ax, by - ay
        t = ((x - ax) * sx + (y - ay) * sy) / max(sx * sx + sy * sy, 1e-12)
        t = min(max(t, 0.0), 1.0)  # clipped to the segment
        q = (ax + t * sx, ay + t * sy)
        d = float(np.hypot(q[0] - x, q[1] - y))
        if d < best_d:
            best, best_d = q, d
    return np.array(best, dtype=float)

"""Reference paths: from a raw cell path to the points and yaws the MPC tracks (IV-C, IV-E).

A raw path is a list of grid cells from A*. :func:`build_reference_path` puts a point at every cell
centre and ``resolution`` points between consecutive centres (the paper's definition), or, with
adaptive resolution (Fig. 3), more points on the segments next to a turn and fewer on straight
runs. Every point gets the yaw of its direction of travel, made continuous along the path.

Each control tick, :func:`nearest_index` finds where the robot is along the path (a KD-tree, as in
Section IV-D, with progress that never goes back) and :func:`reference_window` cuts out the next
``horizon`` points, applies the corrective-turn filter of Section IV-E3 and shifts the yaws by whole
turns so the first is within pi of the robot's yaw.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial import cKDTree

__all__ = [
    "PathConfig",
    "ReferencePath",
    "build_reference_path",
    "heading_change",
    "nearest_index",
    "reference_window",
    "resample_window",
]

Cell = tuple[int, int]
_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class PathConfig:
    """Settings of the reference path.

    Parameters
    ----------
    resolution : int
        Points added between two consecutive cell centres when the resolution is fixed.
    turn_resolution : int
        Points added on the segments that enter or leave a turning cell (adaptive resolution):
        dense, so the tracker sees the corner precisely.
    straight_resolution : int
        Points added on the other segments (adaptive resolution): sparse, because a straight
        run is tracked by holding the yaw, and fewer points let the robot drive faster.
    turn_threshold : float
        Corrective turn (Section IV-E3): metres from the upcoming turning point beyond which the
        points after the turn are hidden from the controller (0.43 m, the original code's value).

    Examples
    --------
    >>> PathConfig().resolution
    4
    >>> PathConfig(turn_resolution=-1)
    Traceback (most recent call last):
    ...
    ValueError: PathConfig.turn_resolution must be an int >= 0, got -1
    """

    resolution: int = 4
    turn_resolution: int = 6
    straight_resolution: int = 1
    turn_threshold: float = 0.43

    def __post_init__(self) -> None:
        for name in ("resolution", "turn_resolution", "straight_resolution"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise ValueError(f"PathConfig.{name} must be an int >= 0, got {value!r}")
        if not (math.isfinite(self.turn_threshold) and self.turn_threshold > 0):
            raise ValueError(
                f"PathConfig.turn_threshold must be > 0 metres, got {self.turn_threshold!r}"
            )


@dataclass(frozen=True, eq=False)
class ReferencePath:
    """A reference path: points, a continuous yaw per point, and where the turns are.

    Attributes
    ----------
    points : (M, 2) ndarray
        x, y in metres.
    yaw : (M,) ndarray
        Direction of travel at each point, rad; neighbours never differ by a full turn.
    turn_indices : (K,) int ndarray
        Indices of the points at turning cells (where the direction changes), increasing.
    cell_indices : (C,) int ndarray
        Index of the point at each cell of ``cells``.
    cells : tuple of cells
        The raw cell path.
    arc : (M,) ndarray
        Distance along the path from its first point, metres.
    """

    points: np.ndarray
    yaw: np.ndarray
    turn_indices: np.ndarray
    cell_indices: np.ndarray
    cells: tuple[Cell, ...]
    cell_size: float
    arc: np.ndarray
    tree: cKDTree = field(repr=False)

    def __len__(self) -> int:
        return len(self.points)

    @property
    def length(self) -> float:
        """Path length in metres."""
        return float(self.arc[-1])


def _readonly(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


def build_reference_path(
    cells: Sequence[Cell],
    *,
    cell_size: float = 1.0,
    config: PathConfig | None = None,
    adaptive: bool = True,
    start_yaw: float | None = None,
) -> ReferencePath:
    """Interpolate a cell path into reference points with a yaw each.

    Parameters
    ----------
    cells : sequence of cells
        The raw path, e.g. from ``KnownMap.shortest_path``; consecutive cells must differ.
    cell_size : float
        Metres per cell.
    config : PathConfig
        The resolutions.
    adaptive : bool
        Adaptive resolution (``turn_resolution`` next to turns, ``straight_resolution``
        elsewhere) instead of ``resolution`` everywhere.
    start_yaw : float, optional
        The yaw of a single-cell path (default 0). For longer paths the whole yaw profile is
        shifted by whole turns so it starts within pi of ``start_yaw``.

    Returns
    -------
    ReferencePath

    Examples
    --------
    Three cells east, then north. Fixed resolution 1 puts a point between each pair of centres;
    the yaw turns from 0 to pi/2 at the turning cell (2, 0), point 4.

    >>> cfg = PathConfig(resolution=1)
    >>> p = build_reference_path([(0, 0), (1, 0), (2, 0), (2, 1)], config=cfg, adaptive=False)
    >>> p.points[:, 0]
    array([0.5, 1. , 1.5, 2. , 2.5, 2.5, 2.5])
    >>> p.yaw.round(4)
    array([0.    , 0.    , 0.    , 0.    , 1.5708, 1.5708, 1.5708])
    >>> p.turn_indices
    array([4])

    Heading -x (yaw pi) and turning to -y, the yaw goes on to 3*pi/2: a quarter turn
    counter-clockwise, not three quarters back through 0.

    >>> build_reference_path([(2, 2), (1, 2), (1, 1)], adaptive=False).yaw[[0, -1]]
    array([3.14159265, 4.71238898])
    """
    config = PathConfig() if config is None else config
    if not (math.isfinite(cell_size) and cell_size > 0):
        raise ValueError(f"cell_size must be > 0 metres, got {cell_size!r}")
    c = np.asarray(cells)
    if c.ndim != 2 or c.shape[1] != 2 or len(c) == 0 or not np.issubdtype(c.dtype, np.integer):
        raise ValueError(f"cells must be a non-empty sequence of (i, j) int pairs, got {cells!r}")
    cell_tuple = tuple((int(i), int(j)) for i, j in c)
    centres = (c + 0.5) * cell_size
    if len(c) == 1:
        yaw0 = 0.0 if start_yaw is None else float(start_yaw)
        return ReferencePath(
            points=_readonly(centres.astype(float)),
            yaw=_readonly(np.array([yaw0])),
            turn_indices=_readonly(np.zeros(0, dtype=np.intp)),
            cell_indices=_readonly(np.zeros(1, dtype=np.intp)),
            cells=cell_tuple,
            cell_size=float(cell_size),
            arc=_readonly(np.zeros(1)),
            tree=cKDTree(centres),
        )

    steps = np.diff(c, axis=0)
    if np.any(np.all(steps == 0, axis=1)):
        k = int(np.flatnonzero(np.all(steps == 0, axis=1))[0])
        raise ValueError(f"cells {k} and {k + 1} of the path are the same cell {cell_tuple[k]}")
    # A turning cell is one where the direction changes (exact integer test: no float tolerance).
    a, b = steps[:-1], steps[1:]
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    dot = np.einsum("ij,ij->i", a, b)
    is_turn = np.zeros(len(c), dtype=bool)
    is_turn[1:-1] = (cross != 0) | (dot < 0)

    n_seg = len(steps)
    if adaptive:
        # Segment k joins cells k and k + 1: it is a turn segment if either end turns.
        near_turn = is_turn[:-1] | is_turn[1:]
        res = np.where(near_turn, config.turn_resolution, config.straight_resolution)
    else:
        res = np.full(n_seg, config.resolution)
    counts = res + 1  # points per segment, its start cell included
    starts = np.concatenate(([0], np.cumsum(counts)[:-1]))
    total = int(counts.sum())
    seg = np.repeat(np.arange(n_seg), counts)
    t = (np.arange(total) - starts[seg]) / counts[seg]
    points = np.vstack((centres[seg] + t[:, None] * (centres[seg + 1] - centres[seg]), centres[-1]))

    seg_yaw = np.arctan2(steps[:, 1], steps[:, 0]).astype(float)
    yaw = np.unwrap(np.append(seg_yaw[seg], seg_yaw[-1]))  # the last point keeps its segment's
    if start_yaw is not None:
        yaw = yaw + _TWO_PI * np.round((float(start_yaw) - yaw[0]) / _TWO_PI)

    cell_indices = np.append(starts, total).astype(np.intp)
    arc = np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))))
    return ReferencePath(
        points=_readonly(points),
        yaw=_readonly(yaw),
        turn_indices=_readonly(cell_indices[is_turn]),
        cell_indices=_readonly(cell_indices),
        cells=cell_tuple,
        cell_size=float(cell_size),
        arc=_readonly(arc),
        tree=cKDTree(points),
    )


def nearest_index(
    path: ReferencePath, xy: ArrayLike, *, min_index: int = 0, lookahead: float = 1.5
) -> int:
    """The index of the path point nearest to ``xy``, never behind ``min_index``.

    Only points from ``min_index`` up to ``lookahead`` metres further along the path are
    candidates, so where the path comes back close to itself the robot does not jump to the
    later leg. The KD-tree answers in one query when the nearest few points include a candidate
    (the usual case); otherwise the short window is searched directly.

    Parameters
    ----------
    path : ReferencePath
    xy : (2,) array_like
        The robot's position, metres.
    min_index : int
        The progress so far (e.g. the previous tick's answer).
    lookahead : float
        Metres along the path beyond ``min_index`` that may be matched.

    Examples
    --------
    A U-turn: the robot at (0.5, 1.4) is nearest to the return leg's last point (0.5, 1.5),
    but while its progress is at the start it matches the outbound leg's first point.

    >>> p = build_reference_path([(0, 0), (1, 0), (1, 1), (0, 1)], adaptive=False)
    >>> int(p.tree.query((0.5, 1.4))[1]), len(p)
    (15, 16)
    >>> nearest_index(p, (0.5, 1.4), min_index=0)
    0
    >>> nearest_index(p, (0.5, 1.4), min_index=12)
    15
    """
    m = len(path)
    if min_index < 0:
        raise ValueError(f"min_index must be >= 0, got {min_index}")
    if min_index >= m - 1:
        return m - 1
    end = int(np.searchsorted(path.arc, path.arc[min_index] + lookahead, side="right"))
    end = max(end, min_index + 1)
    q = np.asarray(xy, dtype=float).reshape(2)
    # Candidates sorted by distance: the first inside the window is the window's nearest point,
    # because any nearer window point would rank before it.
    _, idx = path.tree.query(q, k=min(m, 8))
    for i in np.atleast_1d(idx):
        if min_index <= i < end:
            return int(i)
    window = path.points[min_index:end]
    return min_index + int(np.argmin(np.sum((window - q) ** 2, axis=1)))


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
    x, y, yaw_robot = (float(v) for v in np.asarray(pose, dtype=float).reshape(3))
    m = len(path)
    start = min(int(start_index), m - 1)
    last = m - 1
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
    window[:, 2] = yaw + _TWO_PI * round((yaw_robot - yaw[0]) / _TWO_PI)
    return window


def heading_change(window: ArrayLike) -> float:
    """Total absolute yaw change (rad) along a window: (N, 3) states or (N,) yaws.

    Examples
    --------
    >>> heading_change(np.array([0.0, 0.0, np.pi / 2, np.pi / 2]))
    1.5707963...
    """
    w = np.asarray(window, dtype=float)
    yaw = w[:, 2] if w.ndim == 2 else w
    return float(np.abs(np.diff(yaw)).sum())


def resample_window(window: ArrayLike, spacing: float, horizon: int) -> np.ndarray:
    """Resample a reference window at equal arc-length ``spacing``: ``horizon`` points (x, y, yaw).

    Beyond the paper: its windows are consecutive path points, whatever their spacing, so with
    sparse points (adaptive resolution on a straight run: 0.5 m apart) stage k of the MPC is asked
    to be k * 0.5 m ahead, several times what the robot can drive in k steps. Spacing the points
    at ``cruise_speed * dt`` makes the references reachable in time. Each new point takes the yaw
    of the segment it lies on; past the end the last point is repeated.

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
    if not spacing > 0 or horizon < 1:
        raise ValueError(f"spacing must be > 0 and horizon >= 1, got {spacing} and {horizon}")
    arc = np.r_[0.0, np.cumsum(np.hypot(*np.diff(window[:, :2], axis=0).T))]
    s = np.minimum(spacing * np.arange(horizon), arc[-1])
    on = np.clip(np.searchsorted(arc, s, side="right") - 1, 0, len(window) - 1)
    x, y = np.interp(s, arc, window[:, 0]), np.interp(s, arc, window[:, 1])
    return np.column_stack([x, y, window[on, 2]])

"""Reference paths: from a raw cell path to the points and yaws the MPC tracks (IV-C, IV-E).

A raw path is a list of grid cells from A*. :func:`build_reference_path` puts a point at every cell
centre and ``resolution`` points between consecutive centres (the paper's definition), or, with
adaptive resolution (Fig. 3), more points on the segments next to a turn and fewer on straight
runs. Every point gets the yaw of its direction of travel, made continuous along the path.

Each control tick, the functions of :mod:`mwnav.reference.windows` (re-exported here) turn the path
into
what the MPC tracks: :func:`nearest_index` finds where the robot is along the path,
:func:`reference_window` cuts out the next ``horizon`` points (path tracking) and
:func:`point_window` holds only the next point (point tracking, Section IV-D5).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from mwnav import checks
from mwnav.interfaces import Cell
from mwnav.reference.yaw import shift_turns_towards

__all__ = ["PathConfig", "ReferencePath", "build_reference_path"]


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
    mwnav.checks.InvalidSetting: PathConfig.turn_resolution must be an int >= 0, got -1
    """

    resolution: int = 4
    turn_resolution: int = 6
    straight_resolution: int = 1
    turn_threshold: float = 0.43

    @classmethod
    def paper(cls) -> PathConfig:
        """The authors' code: 4 points per cell (0.25 m apart), every second dropped on straight
        runs by adaptive resolution (0.5 m), none dropped next to a turn; corner threshold 0.43 m.

        Examples
        --------
        >>> p = build_reference_path([(0, 0), (1, 0), (2, 0)], config=PathConfig.paper(),
        ...                          adaptive=False)
        >>> np.diff(p.points[:, 0]).round(2).tolist()[:4]
        [0.25, 0.25, 0.25, 0.25]
        """
        return cls(resolution=3, turn_resolution=3, straight_resolution=1, turn_threshold=0.43)

    def __post_init__(self) -> None:
        for name in ("resolution", "turn_resolution", "straight_resolution"):
            checks.integer(getattr(self, name), f"PathConfig.{name}", lo=0)
        checks.positive(self.turn_threshold, "PathConfig.turn_threshold", unit="m")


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
        yaw = shift_turns_towards(yaw, float(start_yaw))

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

"""Occupancy from LiDAR hits: log-odds per cell that rise with hits and fall with pass-throughs.

This is the evidence behind :class:`mwnav.mapping.KnownMap`. Each scan gives every cell two
counts: the hit points that landed in it and the samples of rays that crossed it on their way to
a hit. Its log-odds of being occupied changes by::

    delta = clip(l_hit * hits - l_free * pass_throughs, -scan_cap, +scan_cap)
    L     = clip(L + delta, l_min, l_max)

A real obstacle collects hits and is never crossed, so its ``L`` climbs to ``l_max``; a free cell
that a noisy pose smeared a few hits into is crossed by the rays behind it and falls back. The
clamps keep every belief revisable within a few scans (a cell at ``l_max`` needs
``(l_max - clear_at) / scan_cap`` clear views to be freed). Hits are weighted by how far the
pose's uncertainty may have moved them (``position_std + range * yaw_std``): a scan taken while
the robot is unsure of where it is counts less, or not at all.

The grid also remembers how each cell's evidence was gathered: a cell hit by many rays from
close (``confirm_range``) in scans taken from poses at least ``confirm_spacing`` apart is
*confirmed*. The navigator trusts only confirmed cells when it declares a waypoint walled in.

Examples
--------
>>> grid = OccupancyGrid(4, 1.0, MapConfig())
>>> ys = np.linspace(1.05, 1.95, 10)  # ten hits on the face x = 2 of cell (2, 1)
>>> grid.integrate((0.5, 1.5), np.full(10, 2.0), ys)
>>> float(grid.log_odds[2, 1]), int(grid.hits[2, 1])
(6.0, 10)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from mwnav import checks

__all__ = ["MapConfig", "OccupancyGrid", "hit_weights"]


@dataclass(frozen=True)
class MapConfig:
    """Settings of the known map: how LiDAR evidence becomes blocked and free cells.

    The evidence is occupancy in log-odds per cell (see :mod:`mwnav.mapping.occupancy`): hits raise
    it,
    rays passing through lower it, both clamped so that the map can change its mind. A cell is
    blocked once its log-odds reach ``block_at`` and freed again when they fall to ``clear_at``.

    Parameters
    ----------
    l_hit : float
        Log-odds added per hit point (times the hit's weight, see ``full_weight_error``).
    l_free : float
        Log-odds removed per pass-through sample (rays are sampled every tenth of a cell, so a
        ray crossing a cell removes about ``10 * l_free``). 0 is the paper's rule: hits only.
    scan_cap : float
        Largest change of one cell's log-odds from one scan, either way: a single scan can
        neither bury a cell at ``l_max`` nor wipe out a wall.
    l_min, l_max : float
        Clamps of the log-odds. ``l_max`` bounds how much clearing evidence a blocked cell
        needs: ``(l_max - clear_at) / scan_cap`` scans that see through it.
    block_at, clear_at : float
        Hysteresis: blocked at ``log_odds >= block_at``, freed at ``log_odds <= clear_at``.
        With ``l_hit = 1`` and no pass-throughs, ``block_at = 3`` blocks a cell on its third hit
        point (the paper's vote threshold); a real face in range collects tens of points in one
        scan (667 rays over 190 degrees are 5 mm apart per metre of range).
    hit_push : float
        Metres each hit point is moved across the grid line nearest to it, away from the sensor.
        A ray that stops on an obstacle's face gives a point exactly on the cell boundary, which
        floor division may put in the free cell in front; pushed a little, it lands inside the
        obstacle cell. Keep it a few times the range noise and well below half a cell.
    corner_margin : float
        Metres. A hit closer than this to two grid lines at once lies where two faces meet: the
        ray may have stopped on either, so the cell behind it is ambiguous and the point is not
        counted.
    error_push : float
        Both the push and the corner margin grow by this many times the hit's possible
        displacement from the pose's uncertainty (``s + r * a``, see ``full_weight_error``); the
        push stays below 0.4 of a cell.
    max_range : float or None
        Metres. Hits farther than this from the sensor are not counted: an error of the heading
        estimate moves a hit by range x error, so distant hits misplace cells first.
    full_weight_error, max_hit_error : float
        Metres. A hit at range ``r`` from a pose with position std ``s`` and yaw std ``a`` may be
        off by ``s + r * a``: it counts fully up to ``full_weight_error``, not at all from
        ``max_hit_error``. Scans taken while the pose is uncertain thus count less or not at all.
    confirm_range, confirm_hits, confirm_spacing, confirm_views :
        A blocked cell is *confirmed* when ``confirm_views`` scans, taken from poses at least
        ``confirm_spacing`` m apart, each put ``confirm_hits`` or more hits into it from within
        ``confirm_range`` m. Only confirmed cells may make the navigator give up a waypoint.
    remember_visited : bool
        Remember every cell the robot has been in as free for good. The robot's body fits inside
        a free cell only, so this is safe unless the position error exceeds the robot's radius.

    Examples
    --------
    >>> MapConfig(block_at=5.0).block_at
    5.0
    >>> MapConfig(hit_push=-1.0)
    Traceback (most recent call last):
    ...
    mwnav.checks.InvalidSetting: MapConfig.hit_push must be a finite real number >= 0, got -1.0
    >>> MapConfig.paper().l_free  # the paper counts hits only
    0.0
    """

    l_hit: float = 1.0
    l_free: float = 0.1
    scan_cap: float = 6.0
    l_min: float = -4.0
    l_max: float = 12.0
    block_at: float = 3.0
    clear_at: float = 0.0
    hit_push: float = 0.05
    corner_margin: float = 0.03
    error_push: float = 3.0
    max_range: float | None = 4.0
    full_weight_error: float = 0.06
    max_hit_error: float = 0.2
    confirm_range: float = 2.5
    confirm_hits: int = 4
    confirm_spacing: float = 0.25
    confirm_views: int = 2
    remember_visited: bool = True

    def __post_init__(self) -> None:
        nonneg = (
            "l_hit", "l_free", "hit_push", "corner_margin", "full_weight_error", "error_push",
        )  # fmt: skip
        positive = ("scan_cap", "max_hit_error", "confirm_range", "confirm_spacing")
        for name in nonneg + positive:
            check = checks.non_negative if name in nonneg else checks.positive
            finite = name not in ("scan_cap", "max_hit_error")
            check(getattr(self, name), f"MapConfig.{name}", finite=finite)
        for name in ("l_min", "l_max", "block_at", "clear_at"):
            checks.real(getattr(self, name), f"MapConfig.{name}", finite=False)
        if not self.l_min <= self.clear_at < self.block_at <= self.l_max:
            raise checks.InvalidSetting(
                "MapConfig needs l_min <= clear_at < block_at <= l_max, got "
                f"{self.l_min}, {self.clear_at}, {self.block_at}, {self.l_max}"
            )
        for name in ("confirm_hits", "confirm_views"):
            checks.integer(getattr(self, name), f"MapConfig.{name}", lo=1)
        checks.positive(
            self.max_range, "MapConfig.max_range", finite=False, unit="m", optional=True
        )

    @classmethod
    def paper(cls) -> MapConfig:
        """The paper's known map: a cell is blocked for good on its third hit point."""
        return cls(
            l_free=0.0, scan_cap=math.inf, l_max=math.inf, clear_at=-math.inf, l_min=-math.inf,
            max_hit_error=math.inf,
        )  # fmt: skip


def hit_weights(
    ranges: np.ndarray, pose_std: tuple[float, float], full_error: float, max_error: float
) -> np.ndarray:
    """Weight of each hit in [0, 1] from the displacement the pose's uncertainty may cause.

    A hit at range ``r`` seen from a pose with position std ``s`` and yaw std ``a`` may be off by
    about ``s + r * a``: weight 1 up to ``full_error``, 0 from ``max_error``, linear between.

    Examples
    --------
    >>> hit_weights(np.array([1.0, 3.0, 10.0]), (0.02, 0.01), 0.05, 0.15)
    array([1. , 1. , 0.3])
    """
    error = float(pose_std[0]) + np.asarray(ranges, dtype=float) * float(pose_std[1])
    return _error_weights(error, full_error, max_error)


def _weight_at(error: float, full_error: float, max_error: float) -> float:
    """The weight of one hit of possible displacement ``error``: :func:`_error_weights` in
    Python floats (the same operations, so the same result)."""
    if math.isinf(max_error):
        return 1.0
    if max_error <= full_error:
        return float(error <= full_error)
    return min(max((max_error - error) / (max_error - full_error), 0.0), 1.0)


def _error_weights(error: np.ndarray, full_error: float, max_error: float) -> np.ndarray:
    """:func:`hit_weights` from the hits' possible displacements ``error``."""
    if math.isinf(max_error):
        return np.ones_like(error)
    if max_error <= full_error:
        return (error <= full_error).astype(float)
    return np.clip((max_error - error) / (max_error - full_error), 0.0, 1.0)


class OccupancyGrid:
    """Log-odds, hit counts and the confirmation record of a ``size`` x ``size`` grid.

    Parameters
    ----------
    size : int
        Cells per side.
    cell_size : float
        Side of a cell, m.
    config : MapConfig
        The evidence weights, clamps and confirmation rule.
    """

    def __init__(self, size: int, cell_size: float, config: MapConfig) -> None:
        self.size, self.cell_size, self.config = int(size), float(cell_size), config
        shape = (self.size, self.size)
        self.log_odds = np.zeros(shape)
        self.hits = np.zeros(shape, dtype=np.int64)  # every hit point ever, for the lessons
        self.views = np.zeros(shape, dtype=np.int64)
        self.view_xy = np.full((*shape, 2), np.nan)  # where each cell's last view was taken
        self.dropped = 0
        self._times = np.zeros(0)  # ray sample times, see _sample_times

    def integrate(
        self,
        origin_xy: ArrayLike,
        hit_x: ArrayLike,
        hit_y: ArrayLike,
        *,
        pose_std: tuple[float, float] = (0.0, 0.0),
    ) -> None:
        """Add one scan: hit points in the world frame, seen from ``origin_xy``.

        The steps: drop the non-finite points (counted in :attr:`dropped`); weigh each hit by
        its range and the pose's uncertainty (:func:`hit_weights`); find the cell each hit
        lands in (:meth:`_hit_cells`); count per cell the hits and the samples of the rays that
        crossed it (:meth:`pass_throughs`); add the clamped log-odds change; count a view of
        each cell seen well from close by (:meth:`count_views`). The x and y of the points and
        rays travel together as the two rows of one array, so each numpy call does both axes.
        """
        cfg, size = self.config, self.size
        ox, oy = np.asarray(origin_xy, dtype=float).reshape(2).tolist()
        hx = np.asarray(hit_x, dtype=float).ravel()
        hy = np.asarray(hit_y, dtype=float).ravel()
        if hx.shape != hy.shape:
            raise ValueError(f"hit_x and hit_y differ in length: {hx.size} vs {hy.size}")
        finite = np.isfinite(hx) & np.isfinite(hy)
        kept = int(np.count_nonzero(finite))
        if kept < hx.size:  # rays with no return
            self.dropped += hx.size - kept
            hx, hy = hx[finite], hy[finite]
        if not kept:
            return
        points = np.array((hx, hy))  # row 0: x, row 1: y
        rays = points - np.array(((ox,), (oy,)))  # sensor to hit, per axis
        r = np.hypot(rays[0], rays[1])
        # How far the pose's uncertainty may have moved each hit (see hit_weights): the push and
        # the corner margin grow with it, so that a hit that landed short of its face still
        # reaches the obstacle.
        error = float(pose_std[0]) + r * float(pose_std[1])
        # The weight falls as the error grows, so the largest error has the smallest weight.
        # When even that weight is exactly 1 (a confident pose, the usual case) the weighted
        # sums are plain counts: unweighted bincounts give the same floats, four times faster.
        weight = None
        if _weight_at(float(error.max()), cfg.full_weight_error, cfg.max_hit_error) != 1.0:
            weight = _error_weights(error, cfg.full_weight_error, cfg.max_hit_error)
        if cfg.max_range is not None:
            usable = r <= cfg.max_range
            if weight is not None:
                usable &= weight > 0
        else:
            usable = np.ones(kept, dtype=bool) if weight is None else weight > 0
        cells, on_grid = self._hit_cells(points, rays, error)
        counted = usable & on_grid
        cells[0] *= size  # whole floats: the flat cell index i * size + j is exact
        cells[0] += cells[1]
        flat = cells[0][counted].astype(np.intp)  # the counted hits' cells, in scan order
        n = size * size
        hit_count = np.bincount(flat, minlength=n)
        self.hits += hit_count.reshape(size, size)
        if weight is None:
            scan_hits = hit_count  # l_hit * an int count: the same floats as of a float count
        else:
            scan_hits = np.bincount(flat, weights=weight[counted], minlength=n)
        if cfg.l_free == 0:  # the paper's rule: hits only (no rays to walk)
            delta = cfg.l_hit * scan_hits
        else:
            free = rays.compress(usable, axis=1)
            w_free = None if weight is None else weight[usable]
            scan_free = self.pass_throughs(ox, oy, *free, r[usable], w_free)
            delta = cfg.l_hit * scan_hits - cfg.l_free * scan_free.reshape(-1)
        # clip(x, lo, hi) is maximum then minimum: the same floats without np.clip's wrapper.
        np.minimum(np.maximum(delta, -cfg.scan_cap, out=delta), cfg.scan_cap, out=delta)
        odds = self.log_odds
        odds += delta.reshape(size, size)
        np.minimum(np.maximum(odds, cfg.l_min, out=odds), cfg.l_max, out=odds)
        close = r[counted] <= cfg.confirm_range
        if weight is not None:
            close &= weight[counted] >= 0.5
        self.count_views(ox, oy, flat[close])

    def _hit_cells(
        self, points: np.ndarray, rays: np.ndarray, error: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """The cell of each hit, rows ``(i, j)`` as whole floats, and whether it may count.

        ``points`` and ``rays`` are ``(2, n)``: the hits and the sensor-to-hit vectors.
        """
        # Obstacles fill whole cells, so a true hit lies on a grid line: push the point across the
        # nearest grid line, in the ray's direction along that axis. Pushing along the ray itself
        # would carry hits near a face's end into the free neighbour cell. A hit near two grid
        # lines at once (a corner) may belong to either face: it is not counted.
        cfg, inv = self.config, 1.0 / self.cell_size
        uv = points if inv == 1.0 else points * inv  # x * 1.0 is x: skipped on unit cells
        off = np.abs(uv - np.rint(uv))  # distance to the nearest grid line (rint: round's ufunc)
        on_vertical = off[0] <= off[1]  # nearer a line x = const than a line y = const
        spread = cfg.error_push * error
        push = np.minimum(cfg.hit_push + spread, 0.4 * self.cell_size)
        margin = cfg.corner_margin + spread
        if inv != 1.0:
            push *= inv
            margin *= inv
        along = (on_vertical, ~on_vertical)  # the axis each point is pushed along
        cells = uv + np.where(along, np.sign(rays) * push, 0.0)  # rays: the push's direction
        np.floor(cells, out=cells)
        # Away from a corner: at least one grid line is farther than the margin.
        ok = np.maximum(off[0], off[1]) > margin
        inside = (cells >= 0) & (cells < self.size)
        ok &= inside[0]
        ok &= inside[1]
        return cells, ok

    def pass_throughs(
        self,
        ox: float,
        oy: float,
        dx: np.ndarray,
        dy: np.ndarray,
        r: np.ndarray,
        weight: np.ndarray | None,
    ) -> np.ndarray:
        """Per cell, the weighted samples (every tenth of a cell) of rays that crossed it.

        Rays from ``(ox, oy)`` along ``(dx, dy)`` to hits at range ``r``; ``weight=None`` means
        every ray weighs 1 (then the sums are counts).
        """
        if r.size == 0:
            return np.zeros_like(self.log_odds)
        cs, size = self.cell_size, self.size
        # Stop well short of the hit so that the face's own cell is not counted as crossed.
        reach = r - 2 * self.config.hit_push
        # Fine samples from the sensor on (a tenth of a cell apart): a cell the robot looks across
        # from close by (a face just beyond it) must see the short stretch of each ray inside it.
        t = self._sample_times(float(r.max()))
        count = t.searchsorted(reach, side="left")  # t is sorted: the samples short of reach
        total = int(count.sum())
        if total == 0:  # every hit within reach of the sensor: no ray crossed a cell
            return np.zeros_like(self.log_odds)
        if r.min() > 0:
            inv_r = 1.0 / r
        else:  # a hit at the sensor itself: no samples (count 0), and no division by zero
            inv_r = np.divide(1.0, r, out=np.zeros_like(r), where=r > 0)
        # Every ray's samples at once, one flat array: ray k takes the first count[k] sample
        # times, ray after ray. Only the samples that exist are computed, with the same
        # arithmetic per sample as a (rays x samples) table would; in place, because the
        # arrays are long (about 10 000 samples) and fresh ones cost memory traffic.
        sample = np.arange(total)
        sample -= (count.cumsum() - count).repeat(count)  # the index along its ray
        scale = t[sample]
        scale *= inv_r.repeat(count)  # t / r, one rounding either way round
        u = dx.repeat(count)  # the samples (ox + dx * scale), in cells
        u *= scale
        u += ox
        v = dy.repeat(count)
        v *= scale
        v += oy
        if cs != 1.0:  # x / 1.0 is x exactly: skip the division on unit cells
            u /= cs
            v /= cs
        n = size * size
        w = None if weight is None else weight.repeat(count)
        # Four reductions decide whether any sample is off the grid (cheaper than a mask of
        # four comparisons); when none is, truncation is the floor (all are >= 0).
        if u.min() >= 0 and v.min() >= 0 and u.max() < size and v.max() < size:
            flat = u.astype(np.intp)
            flat *= size
            flat += v.astype(np.intp)
        else:  # samples off the grid (a sensor outside it, a long ray): dropped
            i, j = np.floor(u).astype(np.intp), np.floor(v).astype(np.intp)
            ok = (i >= 0) & (i < size) & (j >= 0) & (j < size)
            flat, w = (i * size + j)[ok], None if w is None else w[ok]
        # Summed in the same order (ray after ray, sample after sample): the same rounding.
        if w is None:
            return np.bincount(flat, minlength=n).astype(float).reshape(size, -1)
        return np.bincount(flat, weights=w, minlength=n).reshape(size, -1)

    def _sample_times(self, longest: float) -> np.ndarray:
        """The ray sample times ``(k + 1/2) * cell_size / 10`` up to at least ``longest`` m.

        The same table for every scan (it depends on the cell size alone), grown when a longer
        ray comes: each entry is computed on its own, so a longer table starts with the same
        floats, and the samples short of a ray's reach are the same.
        """
        step = self.cell_size / 10
        needed = math.ceil(longest / step)
        if needed > len(self._times):
            self._times = (np.arange(needed) + 0.5) * step
        return self._times

    def count_views(self, ox: float, oy: float, flat: np.ndarray) -> None:
        """One more view of each cell hit at least ``confirm_hits`` times among ``flat`` (flat
        cell indices of one scan's close, confident hits, seen from ``(ox, oy)``), unless its
        last view (:attr:`view_xy`) was taken less than ``confirm_spacing`` away."""
        cfg = self.config
        if not flat.size:
            return
        counts = np.bincount(flat)  # up to the largest cell index: the others have none
        # The cells this scan saw well, all at once: a view counts when the cell has none yet
        # or the last one was taken at least confirm_spacing away.
        (seen,) = (counts >= cfg.confirm_hits).nonzero()
        if not seen.size:
            return
        # By flat cell index, on flat views of the (contiguous) arrays: no (i, j) pairs needed.
        view_xy = self.view_xy.reshape(-1, 2)
        last = view_xy[seen]
        new = np.isnan(last[:, 0]) | (
            np.hypot(ox - last[:, 0], oy - last[:, 1]) >= cfg.confirm_spacing
        )
        cells = seen[new]
        self.views.reshape(-1)[cells] += 1  # each cell once: the cells are distinct
        view_xy[cells] = (ox, oy)

    def forget(self, cells: np.ndarray) -> None:
        """Clear the evidence of the cells in the boolean mask (protected or visited cells)."""
        # The cells found once, as flat indices (take and put): three masked assignments would
        # each search the mask, and indexing by (i, j) pairs costs twice as much.
        index = np.flatnonzero(cells)
        self.log_odds.put(index, np.minimum(self.log_odds.take(index), 0.0))
        self.views.put(index, 0)
        self.view_xy.reshape(-1, 2)[index] = np.nan

    def reset_views(self, i: int, j: int) -> None:
        """A cleared cell starts its confirmation record again."""
        self.views[i, j] = 0
        self.view_xy[i, j] = np.nan

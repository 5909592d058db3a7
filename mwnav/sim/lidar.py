"""A 2-D LiDAR like TIAGo's: settings, scans, and ray casters that agree.

The world is made of axis-aligned boxes (obstacle cells and the four walls), so a ray's first hit
can be found for every ray and every box at once with the *slab method*: a ray enters a box when
it has entered both the x slab and the y slab, and leaves it when it leaves either.
:func:`cast_boxes_all` does this with numpy arrays of shape (boxes, rays), the plain version.
:func:`cast_boxes`, the simulator's, gets the same ranges to the last bit from far fewer pairs:
a box can only be hit by the rays between its corners' bearings (:func:`ray_spans`).
:func:`cast_pymunk` asks pymunk instead, one ``segment_query_first`` per ray; tests show the three
agree, so the fast one can be trusted.

Examples
--------
One box 2 m ahead of a scanner at the origin; the middle ray hits its face:

>>> from mwnav.sim.lidar import LidarConfig, cast_boxes
>>> config = LidarConfig(n_rays=3, fov=np.pi / 2, max_range=5.0)
>>> boxes = np.array([[2.0, -1.0, 3.0, 1.0]])
>>> cast_boxes((0.0, 0.0), 0.0, config.angles(), boxes, config.max_range).round(4)
array([inf,  2., inf])
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from contextlib import nullcontext
from dataclasses import dataclass

import numpy as np
import pymunk

from mwnav import checks
from mwnav.interfaces import LidarScan

__all__ = [
    "LidarConfig",
    "LidarScan",
    "boxes_near",
    "cast_boxes",
    "cast_boxes_all",
    "cast_pymunk",
    "cell_boxes",
    "corrupt_ranges",
    "ray_spans",
    "wall_boxes",
]

# A ray with an exactly zero direction component would make 0 * inf = NaN in the slab test;
# a tiny stand-in keeps the arithmetic finite and only matters for rays that graze a face.
_TINY = 1e-300
_TURN = 2 * math.pi
# How far (rad) beyond a box's corners a ray is still tested against it, far above round-off.
_MARGIN = 1e-6
_WIDEN = np.array([[-_MARGIN], [_MARGIN]])
_WIDEN.flags.writeable = False


@dataclass(frozen=True)
class LidarConfig:
    """Settings of the 2-D laser scanner, mounted at the robot centre and facing forward.

    Parameters
    ----------
    n_rays : int
        Number of rays (TIAGo's scanner: about 667).
    fov : float
        Field of view (rad), centred on the heading; rays run from ``-fov/2`` to ``+fov/2``.
    max_range : float
        Farthest return (m); rays that hit nothing closer read ``inf``.
    noise_std : float
        Standard deviation (m) of Gaussian noise added to each finite range. Off by default.
    dropout : float
        Probability that a ray returns nothing (``inf``). Off by default.

    Examples
    --------
    >>> from mwnav.sim import LidarConfig
    >>> config = LidarConfig()
    >>> config.n_rays, round(float(np.degrees(config.fov))), config.max_range
    (667, 190, 5.6)
    >>> LidarConfig(dropout=1.5)
    Traceback (most recent call last):
    ...
    mwnav.checks.InvalidSetting: LidarConfig.dropout must be a probability in [0, 1], got 1.5
    """

    n_rays: int = 667
    fov: float = math.radians(190)
    max_range: float = 5.6
    noise_std: float = 0.0
    dropout: float = 0.0

    def __post_init__(self) -> None:
        checks.integer(self.n_rays, "LidarConfig.n_rays", lo=1)
        checks.real(self.fov, "LidarConfig.fov", lo=0, hi=2 * math.pi, lo_open=True, unit="rad")
        checks.positive(self.max_range, "LidarConfig.max_range", unit="m")
        checks.non_negative(self.noise_std, "LidarConfig.noise_std", unit="m")
        checks.probability(self.dropout, "LidarConfig.dropout")

    def angles(self) -> np.ndarray:
        """Ray angles (rad) in the robot frame, from ``-fov/2`` to ``+fov/2``, evenly spaced.

        A full circle (``fov = 2*pi``) leaves out the last ray, which would repeat the first.
        """
        if self.n_rays == 1:
            return np.zeros(1)
        full = math.isclose(self.fov, 2 * math.pi)
        return np.linspace(-self.fov / 2, self.fov / 2, self.n_rays, endpoint=not full)


def cell_boxes(cells: Iterable[tuple[int, int]], cell_size: float) -> np.ndarray:
    """Boxes ``(xmin, ymin, xmax, ymax)`` of grid cells, shape (B, 4), in sorted cell order."""
    ij = np.array(sorted(cells), dtype=float).reshape(-1, 2)
    return np.column_stack([ij * cell_size, (ij + 1) * cell_size])


def wall_boxes(extent: float, thickness: float) -> np.ndarray:
    """Four boxes of ``thickness`` just outside the square ``[0, extent]^2``, shape (4, 4)."""
    e, t = extent, thickness
    return np.array(
        [
            [-t, -t, 0.0, e + t],  # west
            [e, -t, e + t, e + t],  # east
            [0.0, -t, e, 0.0],  # south
            [0.0, e, e, e + t],  # north
        ]
    )


def cast_boxes_all(
    origin: Iterable[float],
    yaw: float,
    angles: np.ndarray,
    boxes: np.ndarray,
    max_range: float,
) -> np.ndarray:
    """Range to the first box along each ray: the slab test on every (box in range, ray) pair.

    The plain version of :func:`cast_boxes` (same parameters, same ranges to the last bit), kept
    as the readable reference: arrays of shape (boxes, rays), the nearest hit their minimum over
    the boxes.

    Examples
    --------
    >>> from mwnav.sim.lidar import cast_boxes_all
    >>> boxes = np.array([[2.0, -1.0, 3.0, 1.0]])
    >>> cast_boxes_all((0.0, 0.0), 0.0, np.array([-1.0, 0.0, 1.0]), boxes, 5.0).round(4)
    array([inf,  2., inf])
    """
    ox, oy = (float(o) for o in origin)
    theta = yaw + np.asarray(angles, dtype=float)
    ranges = np.full(theta.shape, np.inf)
    # Boxes out of reach cannot be hit: drop them first (often half of a paper world).
    nx = np.clip(ox, boxes[:, 0], boxes[:, 2])
    ny = np.clip(oy, boxes[:, 1], boxes[:, 3])
    near = boxes[(nx - ox) ** 2 + (ny - oy) ** 2 <= max_range**2]
    if len(near) == 0:
        return ranges
    dx, dy = np.cos(theta), np.sin(theta)
    with np.errstate(over="ignore"):  # a direction below 1e-308 (a yaw of 1e-310): inf
        inv_dx = 1.0 / np.where(dx == 0.0, _TINY, dx)
        inv_dy = 1.0 / np.where(dy == 0.0, _TINY, dy)
    # Arrays of shape (boxes, rays): numpy runs fastest along the long, contiguous axis (the
    # rays), and the nearest hit is then an element-wise minimum over the rows.
    x0, y0, x1, y1 = (near.T - np.array([ox, oy, ox, oy])[:, None])[:, :, None]
    with np.errstate(over="ignore", invalid="ignore"):  # an axis-parallel ray's 1e300
        tx1, tx2 = x0 * inv_dx, x1 * inv_dx  # when the ray crosses the x = xmin and xmax lines
        ty1, ty2 = y0 * inv_dy, y1 * inv_dy
    t_enter = np.maximum(np.minimum(tx1, tx2), np.minimum(ty1, ty2))
    t_leave = np.minimum(np.maximum(tx1, tx2), np.maximum(ty1, ty2))
    hit = (t_enter <= t_leave) & (t_leave >= 0.0)
    t = np.where(hit, np.maximum(t_enter, 0.0), np.inf).min(axis=0)
    ranges[t <= max_range] = t[t <= max_range]
    return ranges


def cast_boxes(
    origin: Iterable[float],
    yaw: float,
    angles: np.ndarray,
    boxes: np.ndarray,
    max_range: float,
) -> np.ndarray:
    """Range to the first box along each ray, vectorised (slab method); ``inf`` beyond max_range.

    Parameters
    ----------
    origin : (x, y)
        Scanner position (m), world frame.
    yaw : float
        Scanner heading (rad); ray ``k`` points at ``yaw + angles[k]``.
    angles : numpy.ndarray, shape (R,)
        Ray angles in the scanner frame (rad).
    boxes : numpy.ndarray, shape (B, 4)
        Axis-aligned boxes ``(xmin, ymin, xmax, ymax)``; only those within ``max_range`` are
        tested (:func:`boxes_near` picks them from a grid without looking at the others).
    max_range : float
        Farthest return (m).

    Returns
    -------
    numpy.ndarray, shape (R,)
        Ranges (m); 0 for an origin inside a box, ``inf`` for no hit within ``max_range``.

    Notes
    -----
    A box seen from the scanner covers only the rays between its corners' bearings (a 1 m box
    3 m away: about a tenth of TIAGo's 667 rays), so each box's slab test runs on those rays
    alone (:func:`ray_spans` picks them, with a margin far above the round-off of a bearing),
    and the nearest hit of each ray is the minimum over the (box, ray) pairs left. Every pair
    dropped is one the slab test calls a miss, and a minimum does not depend on the order of its
    terms, so the ranges are :func:`cast_boxes_all`'s to the last bit (the tests check it on
    many worlds). Where the culling does not apply (rays not in increasing order or over more
    than a turn, an origin in or on a box, directions a million radians or more from 0),
    :func:`cast_boxes_all` answers.

    The boxes out of range are dropped first; in a large world :func:`boxes_near` picks the
    candidates from a grid, so the scan does not even look at the boxes far away. The ranges do
    not depend on which farther boxes were passed in.
    """
    ox, oy = (float(o) for o in origin)
    theta = yaw + np.asarray(angles, dtype=float)
    # Few numpy calls on rows of numbers: the scan runs every tick, and a numpy call costs a
    # microsecond or more however short its array. Rows xmin, ymin, xmax, ymax seen from the
    # scanner, so that the x and y halves are contiguous (2, B) blocks.
    rel = np.subtract(boxes.T, np.array([[ox], [oy], [ox], [oy]]), order="C")
    # Each box's point nearest the scanner: the same squares and sum as cast_boxes_all's.
    gap = np.square(np.minimum(np.maximum(0.0, rel[:2]), rel[2:]))
    d2 = gap[0] + gap[1]
    if not (d2.all() and _cullable(theta)):  # d2 = 0: the scanner is in or on a box
        return cast_boxes_all(origin, yaw, angles, boxes, max_range)
    rel = np.compress(d2 <= max_range**2, rel, axis=1)
    if rel.shape[1] == 0:
        return np.full(theta.shape, np.inf)
    d = np.empty((2, len(theta)))
    np.cos(theta, out=d[0])
    np.sin(theta, out=d[1])
    count, ray = ray_spans(rel.T, theta)
    pair = np.repeat(rel, count, axis=1)  # (4, pairs): box k's corners count[k] times
    # A ray (almost) along an axis: 1/dx near 1e300 may overflow below (rare; cast_boxes_all's
    # stand-in for 0). Otherwise the products stay far from the largest float. Within a million
    # radians no float is nearer than 1e-18 to a nonzero multiple of pi/2, so only a direction
    # next to 0 has a component below 1e-150: look at the rays on either side of 0.
    k = int(np.searchsorted(theta, 0.0))
    axis_parallel = min(abs(theta[max(k - 1, 0)]), abs(theta[min(k, len(theta) - 1)])) < 1e-150
    with np.errstate(over="ignore", invalid="ignore") if axis_parallel else nullcontext():
        if axis_parallel:
            d[d == 0.0] = _TINY
        inv = np.take(1.0 / d, ray, axis=1)  # rows 1/dx and 1/dy of each pair
        t1 = pair[:2] * inv  # when the ray crosses the x = xmin and y = ymin lines
        t2 = pair[2:] * inv  # and the x = xmax and y = ymax lines
    near, far = np.minimum(t1, t2), np.maximum(t1, t2)
    t_enter = np.maximum(np.maximum(near[0], near[1]), 0.0)
    t_leave = np.minimum(far[0], far[1])
    # cast_boxes_all's test in two calls fewer: "t_enter <= t_leave and t_leave >= 0" is
    # "max(t_enter, 0) <= t_leave" (a NaN fails both), and a hit beyond max_range reads inf.
    np.minimum(t_leave, max_range, out=t_leave)
    t = np.where(t_enter <= t_leave, t_enter, np.inf)
    ranges = np.full(theta.shape, np.inf)
    np.minimum.at(ranges, ray, t)  # each ray's nearest hit, whatever the order of the pairs
    return ranges


def ray_spans(rel: np.ndarray, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The (box, ray) pairs whose ray may hit the box: ray directions between its corners.

    Parameters
    ----------
    rel : numpy.ndarray, shape (B, 4)
        Boxes ``(xmin, ymin, xmax, ymax)`` relative to the scanner, none containing it or
        touching it (such a box subtends half a turn or more).
    theta : numpy.ndarray, shape (R,)
        Ray directions (rad, world frame), non-decreasing, spanning at most a full turn.

    Returns
    -------
    count : numpy.ndarray of int, shape (B,)
        How many rays each box may be hit by.
    ray : numpy.ndarray of int, shape (sum(count),)
        Those rays, box after box: box 0's ``count[0]`` rays first. A box's rays are those whose
        direction (up to whole turns) is in its corners' angular interval, widened by ``1e-6``
        rad each side.

    Examples
    --------
    A unit box 2 m ahead covers the bearings -0.245..0.245 rad: the middle three rays. One
    behind the scanner covers pi +- 0.245 rad: the last ray (3.2 rad) and the first (-3 rad,
    3.28 rad a turn on):

    >>> from mwnav.sim.lidar import ray_spans
    >>> rel = np.array([[2.0, -0.5, 3.0, 0.5], [-3.0, -0.5, -2.0, 0.5]])
    >>> theta = np.array([-3.0, -0.3, -0.2, 0.0, 0.2, 0.3, 3.2])
    >>> count, ray = ray_spans(rel, theta)
    >>> count.tolist(), ray.tolist()
    ([3, 2], [2, 3, 4, 6, 0])
    """
    # The bearings of the four corners, (4, B), as offsets from half a turn before the first
    # one's: a box that does not touch the scanner subtends less than half a turn, so the offsets
    # wrap into (0, 2 pi) without ambiguity, also for a box across the +-pi cut of arctan2.
    x, y = rel[:, ::2].T, rel[:, 1::2].T
    bearing = np.arctan2(y[:, None], x[None, :]).reshape(4, -1)
    ref = bearing[0] - np.pi
    offset = (bearing - ref) % _TURN
    # The interval from the smallest to the largest offset, measured from the first ray (the
    # reference moved into [0, 2 pi) from it), widened by a margin: the slab test decides a ray
    # that grazes a corner by round-off (about 1e-15 rad); 1e-6 rad keeps every such ray.
    ends = np.empty((2, len(rel)))
    offset.min(axis=0, out=ends[0])
    offset.max(axis=0, out=ends[1])
    ends += (ref - theta[0]) % _TURN
    ends += _WIDEN
    # The rays, then the same rays a turn on: each interval is one run of indices in there.
    turned = np.empty(2 * len(theta))
    np.subtract(theta, theta[0], out=turned[: len(theta)])
    np.add(turned[: len(theta)], _TURN, out=turned[len(theta) :])
    first, last = np.searchsorted(turned, ends)
    count = last - first
    # The indices of every run, one run after the other: a running count minus where each run
    # starts in it (the sum of the counts before it, less its first index).
    total = np.cumsum(count)
    ray = np.arange(total[-1] if len(total) else 0) - np.repeat(total - last, count)
    ray %= len(theta)  # a turn on: the same ray
    return count, ray


def _cullable(theta: np.ndarray) -> bool:
    # What ray_spans needs of the ray directions (a scanner's always are): increasing, within a
    # turn, and not so far from 0 (many turns) that the round-off of a bearing minus a direction
    # (about 1e-16 of it, plus 2 pi's own round-off times the turns) could reach the margin.
    return (
        theta.ndim == 1
        and len(theta) > 0
        and -1e6 < theta[0]
        and theta[-1] < 1e6
        and theta[-1] - theta[0] <= _TURN
        and bool(np.greater_equal(theta[1:], theta[:-1]).all())
    )


def boxes_near(
    occupied: np.ndarray, cell_size: float, origin: Iterable[float], reach: float
) -> np.ndarray:
    """Boxes of the occupied cells in the square of half-side ``reach`` around ``origin``.

    A grid lookup: only the cells of that square are looked at, so a scan in a large world does
    not pay for the obstacles far away. The boxes are :func:`cell_boxes`' (the same numbers),
    in row-major cell order; :func:`cast_boxes` then keeps those truly within range.

    Examples
    --------
    >>> occupied = np.zeros((10, 10), dtype=bool)
    >>> occupied[[1, 8], [1, 8]] = True
    >>> boxes_near(occupied, 1.0, (1.5, 2.5), 2.0)
    array([[1., 1., 2., 2.]])
    """
    ox, oy = (float(o) for o in origin)
    # One cell of margin each side: a box exactly ``reach`` away (to the last bit) is in range.
    i0 = max(math.floor((ox - reach) / cell_size) - 1, 0)
    j0 = max(math.floor((oy - reach) / cell_size) - 1, 0)
    i1, j1 = math.floor((ox + reach) / cell_size) + 2, math.floor((oy + reach) / cell_size) + 2
    i, j = np.nonzero(occupied[i0:i1, j0:j1])  # slicing stops at the grid's end by itself
    # The corners' cell indices (integers are exact in floats), times the cell size: the same
    # products as cell_boxes', in few numpy calls (this runs every tick).
    boxes = np.empty((len(i), 4))
    boxes[:, ::2] = i[:, None]
    boxes[:, 1::2] = j[:, None]
    boxes += (i0, j0, i0 + 1, j0 + 1)
    boxes *= float(cell_size)
    return boxes


def cast_pymunk(
    space: pymunk.Space,
    origin: Iterable[float],
    yaw: float,
    angles: np.ndarray,
    max_range: float,
    shape_filter: pymunk.ShapeFilter,
) -> np.ndarray:
    """Range to the first shape along each ray with pymunk, one ``segment_query_first`` per ray.

    The reference for :func:`cast_boxes` (slower: a Python call per ray). ``shape_filter`` picks
    the shapes a ray can hit (the simulator's excludes the robot's own body). The query radius is
    0, so a ray is a line, as in the slab method.
    """
    ox, oy = (float(o) for o in origin)
    ranges = np.full(len(angles), np.inf)
    for k, a in enumerate(angles):
        th = yaw + float(a)
        end = (ox + max_range * math.cos(th), oy + max_range * math.sin(th))
        info = space.segment_query_first((ox, oy), end, 0.0, shape_filter)
        if info is not None:
            ranges[k] = info.alpha * max_range
    return ranges


def corrupt_ranges(ranges: np.ndarray, config: LidarConfig, rng: np.random.Generator) -> np.ndarray:
    """Measured ranges: true ranges plus Gaussian noise, with dropouts as ``inf``.

    One normal draw per ray (hit or not) and one uniform draw per ray, so the random stream does
    not depend on what the rays hit. Noisy ranges are clipped at 0; those past ``max_range`` read
    ``inf``. With the defaults (no noise, no dropout) the input comes back unchanged and ``rng`` is
    not touched.
    """
    out = np.array(ranges, dtype=float)
    if config.noise_std > 0:
        out += rng.normal(0.0, config.noise_std, out.shape)  # inf + noise stays inf
        np.maximum(out, 0.0, out=out)
        out[out > config.max_range] = np.inf
    if config.dropout > 0:
        out[rng.random(out.shape) < config.dropout] = np.inf
    return out

"""A 2-D LiDAR like TIAGo's: settings, scans, and two ray casters that agree.

The world is made of axis-aligned boxes (obstacle cells and the four walls), so a ray's first hit
can be found for every ray and every box at once with the *slab method*: a ray enters a box when
it has entered both the x slab and the y slab, and leaves it when it leaves either.
:func:`cast_boxes` does this with numpy arrays of shape (boxes, rays). :func:`cast_pymunk` asks
pymunk instead, one ``segment_query_first`` per ray; a test shows the two agree, so the fast one
can be trusted.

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
    "cast_pymunk",
    "cell_boxes",
    "corrupt_ranges",
    "wall_boxes",
]

# A ray with an exactly zero direction component would make 0 * inf = NaN in the slab test;
# a tiny stand-in keeps the arithmetic finite and only matters for rays that graze a face.
_TINY = 1e-300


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
    The cost is rays x boxes, so the boxes out of range are dropped first; in a large world
    :func:`boxes_near` picks the candidates from a grid, so the scan does not even look at the
    boxes far away. The ranges do not depend on which farther boxes were passed in (the
    nearest hit is a minimum), to the last bit.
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
    inv_dx = 1.0 / np.where(dx == 0.0, _TINY, dx)
    inv_dy = 1.0 / np.where(dy == 0.0, _TINY, dy)
    # Arrays of shape (boxes, rays): numpy runs fastest along the long, contiguous axis (the
    # 667 rays), and the nearest hit is then an element-wise minimum over the rows.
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
    ij = np.column_stack([i + i0, j + j0]).astype(float)
    return np.column_stack([ij * cell_size, (ij + 1) * cell_size])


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

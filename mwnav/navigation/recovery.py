"""Recoveries that first look: back off only into space the map and the last scan say is free.

When the robot makes no progress, the navigator stops and backs off a little before replanning
(Nav2's "back up" behaviour). Backing off blindly drives into whatever is behind, so the move is
checked first: the robot's disc, swept along the back-off, must stay on the grid, off every
blocked cell of the known map, and clear of every hit point of the last scan. When it is not
free, the robot turns in place towards its path instead: a round robot turning on the spot
sweeps no new area, so it cannot start a contact.

Examples
--------
>>> from mwnav.mapping.known_map import KnownMap
>>> m = KnownMap(4)
>>> _ = m.block([(0, 1)])
>>> pose = np.array([0.5, 2.5, -np.pi / 2])  # in cell (0, 2), facing down, (0, 1) ahead
>>> none = np.array([])
>>> backoff_is_free(m, pose, 0.2, 0.27, none, none)  # backs up, away from (0, 1): free
True
>>> pose = np.array([0.5, 2.5, np.pi / 2])  # facing up: backing up goes towards (0, 1)
>>> backoff_is_free(m, pose, 0.3, 0.27, none, none)
False
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["backoff_is_free"]


def backoff_is_free(
    known_map,
    pose: np.ndarray,
    distance: float,
    radius: float,
    scan_x: np.ndarray,
    scan_y: np.ndarray,
    *,
    margin: float = 0.03,
) -> bool:
    """Whether backing ``distance`` m straight back from ``pose`` keeps the robot's disc free.

    Parameters
    ----------
    known_map : KnownMap
        Blocked cells and the grid's extent.
    pose : ndarray
        ``(x, y, yaw)``, the estimated pose.
    distance : float
        How far the back-off drives, m.
    radius : float
        The robot's radius, m.
    scan_x, scan_y : ndarray
        The last scan's hit points in the world frame (non-finite entries are ignored).
    margin : float
        Extra clearance, m (the pose estimate's error, the physics' slop).
    """
    x, y, yaw = (float(p) for p in pose)
    r = radius + margin
    # Sample the swept segment finely enough that the discs overlap.
    n = max(2, math.ceil(distance / (0.25 * r)) + 1)
    s = np.linspace(0.0, distance, n)
    cx, cy = x - s * math.cos(yaw), y - s * math.sin(yaw)
    extent = known_map.size * known_map.cell_size
    if np.any((cx < r) | (cy < r) | (cx > extent - r) | (cy > extent - r)):
        return False
    c = known_map.cell_size
    for bi, bj in known_map.blocked:
        # Distance from each disc centre to the cell's box.
        dx = np.maximum(np.maximum(bi * c - cx, 0.0), cx - (bi + 1) * c)
        dy = np.maximum(np.maximum(bj * c - cy, 0.0), cy - (bj + 1) * c)
        if np.any(dx * dx + dy * dy < r * r):
            return False
    hx, hy = np.asarray(scan_x, dtype=float), np.asarray(scan_y, dtype=float)
    finite = np.isfinite(hx) & np.isfinite(hy)
    if finite.any():
        d2 = (hx[finite, None] - cx[None, :]) ** 2 + (hy[finite, None] - cy[None, :]) ** 2
        if np.any(d2 < r * r):
            return False
    return True

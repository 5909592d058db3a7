"""The authors' map rule: a cell hit by more than 65 LiDAR points in one scan is blocked for good.

It copies ``participant_controller.py`` of the authors' repository,
thisisjaskaran/multi-waypoint-indoor-navigation; :class:`~mwnav.mapping.KnownMap`
applies it on top of the log-odds when the paper profile asks for it
(:meth:`mwnav.navigation.config.NavigatorConfig.authors`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mwnav import checks

__all__ = ["ScanVoteRule"]


@dataclass(frozen=True)
class ScanVoteRule:
    """The authors' map rule: a cell with more than ``block_over`` hits in one scan is blocked.

    ``participant_controller.py`` of thisisjaskaran/multi-waypoint-indoor-navigation counts the
    LiDAR points per cell in each scan (``votes``), blocks the cells with more than 65 for good
    (``or_gate``), and zeroes the votes of the waypoint cells whose centre lies within 0.85 m of
    the robot: waypoint cells are protected only near the robot. The counts are this scan's hit
    points after :class:`MapConfig`'s filters (range, push, corner margin).

    Examples
    --------
    >>> ScanVoteRule().block_over, ScanVoteRule().protect_radius
    (65, 0.85)
    >>> ScanVoteRule(block_over=-1)
    Traceback (most recent call last):
    ...
    mwnav.checks.InvalidSetting: ScanVoteRule.block_over must be an int >= 0, got -1
    """

    block_over: int = 65
    protect_radius: float = 0.85

    def __post_init__(self) -> None:
        checks.integer(self.block_over, "ScanVoteRule.block_over", lo=0)
        checks.non_negative(self.protect_radius, "ScanVoteRule.protect_radius", unit="m")

    def blocks(self, votes: np.ndarray) -> np.ndarray:
        """The cells one scan's ``votes`` (hit points per cell) block: more than ``block_over``."""
        return votes > self.block_over

    def near(self, cells, origin_xy, cell_size: float, shape: tuple[int, int]) -> np.ndarray:
        """A mask of the ``cells`` whose centre lies within ``protect_radius`` of ``origin_xy``."""
        mask = np.zeros(shape, dtype=bool)
        ox, oy = (float(v) for v in np.asarray(origin_xy, dtype=float).reshape(2))
        for i, j in cells:
            if math.hypot((i + 0.5) * cell_size - ox, (j + 0.5) * cell_size - oy) < (
                self.protect_radius
            ):
                mask[i, j] = True
        return mask

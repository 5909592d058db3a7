"""The colour palette and the drawing steps that every 2-D plot of :mod:`mwnav.viz` shares.

:class:`Palette` (and its default, :data:`FIG1`, the colours of Fig. 1 of the paper) colours the
matplotlib plots and the 3-D scenes of :mod:`mwnav.viz.scene` alike. The helpers below
draw the parts a world picture is made of (the grid, obstacle squares, start/goal/waypoint
markers, visit numbers) for :mod:`mwnav.viz.plots` and :mod:`mwnav.viz.mission_plots`.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, fields

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.colors import is_color_like
from matplotlib.patches import Circle, Patch, Rectangle

from mwnav.interfaces import Cell

__all__ = ["FIG1", "Palette"]


@dataclass(frozen=True)
class Palette:
    """Colours shared by the 2-D plots and the 3-D scenes (any matplotlib colour; hex for 3-D).

    Examples
    --------
    >>> Palette().start
    '#1a9e1a'
    >>> Palette(goal="nonsense")
    Traceback (most recent call last):
    ...
    ValueError: Palette.goal='nonsense' is not a colour; use a name or '#rrggbb'
    """

    start: str = "#1a9e1a"
    goal: str = "#d62020"
    waypoint: str = "#1f4fe0"
    obstacle: str = "#161616"  # Fig. 1's black; also "discovered" (the robot knows it)
    undiscovered: str = "#a8a8a8"  # a true obstacle the robot has not seen (yet)
    path: str = "#ff9f1c"
    trajectory: str = "#8e44ad"
    robot: str = "#8e44ad"
    heading: str = "#ffffff"
    collision: str = "#e00000"
    unreachable: str = "#000000"
    floor: str = "#f2f2ee"
    grid: str = "#8a8a8a"
    sky_top: str = "#f5f6f8"  # 3-D background gradient: neutral, so no Fig. 1 colour hides in it
    sky_bottom: str = "#c4c7cc"
    speed_cmap: str = "viridis"

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "speed_cmap":
                if value not in plt.colormaps():
                    raise ValueError(f"Palette.speed_cmap={value!r} is not a matplotlib colormap")
            elif not is_color_like(value):
                raise ValueError(
                    f"Palette.{f.name}={value!r} is not a colour; use a name or '#rrggbb'"
                )


FIG1 = Palette()


def axes_or_new(ax: Axes | None) -> Axes:
    if ax is None:
        _, ax = plt.subplots(figsize=(6.4, 5.6))
    return ax


def cell_xy(cell: Iterable[int], cell_size: float) -> tuple[float, float]:
    i, j = cell
    return (i + 0.5) * cell_size, (j + 0.5) * cell_size


def cell_set(cells) -> set[Cell]:
    """A set of cells from a KnownMap (``.blocked``), a set, or None."""
    if cells is None:
        return set()
    cells = getattr(cells, "blocked", cells)
    return {(int(i), int(j)) for i, j in cells}


def draw_grid(ax: Axes, size: int, cell_size: float, palette: Palette) -> None:
    extent = size * cell_size
    edges = np.arange(size + 1) * cell_size
    ax.set_xlim(0, extent)
    ax.set_ylim(0, extent)
    ax.set_aspect("equal")
    step = max(1, size // 10)
    ax.set_xticks(edges[::step])
    ax.set_yticks(edges[::step])
    ax.vlines(edges, 0, extent, colors=palette.grid, linewidth=0.5, alpha=0.5, zorder=0.5)
    ax.hlines(edges, 0, extent, colors=palette.grid, linewidth=0.5, alpha=0.5, zorder=0.5)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def draw_obstacles(ax, world, known, palette) -> list[Patch]:
    """True obstacles; with ``known``, discovered ones black and the rest grey and hatched."""
    cs = world.cell_size
    true = cell_set(world.obstacles)
    handles = []
    if known is None:
        groups = [(true, "obstacle", dict(facecolor=palette.obstacle), "obstacles")]
    else:
        found = cell_set(known)
        groups = [
            (found, "obstacle-discovered", dict(facecolor=palette.obstacle), "discovered"),
            (
                true - found,
                "obstacle-undiscovered",
                dict(facecolor=palette.undiscovered, hatch="///", edgecolor="#555555"),
                "not discovered",
            ),
        ]
    for cells, gid, style, label in groups:
        for i, j in sorted(cells):
            r = Rectangle((i * cs, j * cs), cs, cs, linewidth=0.5, zorder=1, gid=gid, **style)
            ax.add_patch(r)
        if cells:
            handles.append(Patch(label=f"{label} ({len(cells)})", **style))
    return handles


def draw_markers(ax, world, palette) -> list[Patch]:
    cs = world.cell_size
    r = 0.28 * cs
    items = [(world.start, palette.start, "start")]
    items += [(c, palette.waypoint, "waypoint") for c in world.waypoints]
    items += [(world.goal, palette.goal, "goal")]
    for cell, colour, gid in items:
        ax.add_patch(Circle(cell_xy(cell, cs), r, color=colour, zorder=3, gid=gid))
    return [
        Patch(color=palette.start, label="start"),
        Patch(color=palette.goal, label="goal"),
        Patch(color=palette.waypoint, label="waypoints"),
    ]


def draw_world(ax, world, known, palette) -> list[Patch]:
    draw_grid(ax, world.size, world.cell_size, palette)
    return draw_obstacles(ax, world, known, palette) + draw_markers(ax, world, palette)


def number_tour(ax, order: Sequence[Cell], cell_size: float) -> None:
    """Visit numbers 1..len(order) on the markers (the goal, last, gets the last number)."""
    for k, cell in enumerate(order, start=1):
        x, y = cell_xy(cell, cell_size)
        style = dict(ha="center", va="center", color="white", fontsize=8, fontweight="bold")
        ax.text(x, y, str(k), zorder=4, gid="order-label", **style)

"""Matplotlib pictures of worlds, reference paths, the known map and whole missions.

Colours follow Fig. 1 of the paper (green start, red goal, blue waypoints, black obstacles); the
same :class:`Palette` colours the 3-D scenes of :mod:`mwnav.viz.scene`. Every function draws on
the Axes it is given (or a new one) and returns it, never calls ``plt.show()``, and works headless.
Functions are duck-typed on attribute names (``world.size``, ``result.trajectory.v``, ...) so that
tests and notebooks can hand them small stand-ins.

Artists carry a ``gid`` ("obstacle", "waypoint", "order-label", "collision", ...) so that a test
or a notebook cell can find what was drawn.

The palette and the shared drawing steps live in :mod:`mwnav.viz.plots_base`, the mission plots
(:func:`plot_mission`, :func:`plot_controls` and the event helpers) in
:mod:`mwnav.viz.mission_plots`; this module re-exports them, so ``from mwnav.viz.plots import X``
works for every name in ``__all__``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection
from matplotlib.colors import TwoSlopeNorm
from matplotlib.figure import Figure
from matplotlib.patches import FancyArrowPatch, Patch, Rectangle

from mwnav.viz.mission_plots import event_cells, event_positions, plot_controls, plot_mission
from mwnav.viz.plots_base import (
    FIG1,
    Cell,
    Palette,
    axes_or_new,
    cell_set,
    cell_xy,
    draw_grid,
    draw_markers,
    draw_world,
    number_tour,
)

__all__ = [
    "FIG1",
    "Palette",
    "event_cells",
    "event_positions",
    "plot_controls",
    "plot_known_map",
    "plot_mission",
    "plot_reference_path",
    "plot_world",
    "save_figure",
]


def plot_world(
    world,
    *,
    ax: Axes | None = None,
    order: Sequence[Cell] | None = None,
    known=None,
    palette: Palette = FIG1,
    legend: bool = True,
) -> Axes:
    """Draw a world as in Fig. 1, optionally with a tour and what the robot has discovered.

    Parameters
    ----------
    world : GridWorld
        Anything with ``size, cell_size, start, goal, waypoints, obstacles``.
    ax : Axes, optional
        Where to draw (a new figure when None).
    order : sequence of cells, optional
        A tour (intermediate waypoints then the goal, start excluded, as ``order_waypoints``
        returns it): drawn as arrows from the start, each stop numbered in visit order.
    known : KnownMap or iterable of cells, optional
        The robot's discovered obstacles: drawn black, the undiscovered true ones grey and hatched.
    palette : Palette
        Colours.
    legend : bool
        Draw a legend beside the grid.

    Returns
    -------
    Axes

    Examples
    --------
    >>> w = mwnav.GridWorld(4, (0, 0), (3, 3), [(2, 0), (0, 2)], [(1, 1), (2, 2)])
    >>> ax = plot_world(w, order=[(2, 0), (0, 2), (3, 3)])
    >>> sum(p.get_gid() == "obstacle" for p in ax.patches)
    2
    >>> [t.get_text() for t in ax.texts if t.get_gid() == "order-label"]
    ['1', '2', '3']
    """
    ax = axes_or_new(ax)
    cs = world.cell_size
    handles = draw_world(ax, world, known, palette)
    if order is not None and len(order):
        stops = [world.start, *order]
        style = dict(arrowstyle="-|>", mutation_scale=12, linewidth=1.5, shrinkA=6, shrinkB=8)
        for a, b in zip(stops[:-1], stops[1:], strict=False):
            ab = cell_xy(a, cs), cell_xy(b, cs)
            ax.add_patch(FancyArrowPatch(*ab, color=palette.path, zorder=2, gid="tour", **style))
        number_tour(ax, order, cs)
        handles.append(Patch(color=palette.path, label="tour"))
    if legend:
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1), fontsize=8)
    return ax


def plot_reference_path(
    path,
    *,
    ax: Axes | None = None,
    cell_size: float = 1.0,
    color: str | None = None,
    label: str | None = None,
) -> Axes:
    """Draw a reference path: its points, a yaw arrow per point, and its turning points.

    Call it once per path on side-by-side Axes to compare resolutions as in Fig. 3.

    Parameters
    ----------
    path : ReferencePath
        Anything with ``points (M, 2)`` and ``yaw (M,)``; ``turn_indices`` and ``cells`` are
        drawn when present.
    ax : Axes, optional
    cell_size : float
        To draw the raw cell path (``path.cells``) through cell centres.
    color, label : str, optional
        Line colour and legend label (default: the palette's path colour, "M points").

    Returns
    -------
    Axes

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> p = SimpleNamespace(points=np.array([[0.5, 0.5], [1.0, 0.5], [1.5, 0.5]]),
    ...                     yaw=np.zeros(3))
    >>> ax = plot_reference_path(p)
    >>> len(ax.collections[0].get_offsets())
    3
    """
    ax = axes_or_new(ax)
    color = color or FIG1.path
    pts = np.asarray(path.points, dtype=float).reshape(-1, 2)
    yaw = np.asarray(path.yaw, dtype=float).reshape(-1)
    cells = getattr(path, "cells", None)
    if cells is not None and len(cells):
        c = np.array([cell_xy(cell, cell_size) for cell in cells])
        ax.plot(c[:, 0], c[:, 1], ":", color="0.5", linewidth=1, label="cell path", zorder=1)
    label = label or f"{len(pts)} points"
    ax.scatter(*pts.T, s=14, color=color, zorder=3, gid="path-points", label=label)
    ax.plot(pts[:, 0], pts[:, 1], "-", color=color, linewidth=1, alpha=0.6, zorder=2)
    span = np.ptp(pts, axis=0).max() if len(pts) > 1 else 1.0
    arrow = 0.06 * max(span, cell_size)
    uv = arrow * np.cos(yaw), arrow * np.sin(yaw)
    style = dict(angles="xy", scale_units="xy", scale=1, width=0.004, color="0.25")
    ax.quiver(*pts.T, *uv, zorder=4, gid="yaw", **style)
    turns = np.asarray(getattr(path, "turn_indices", ()), dtype=int).reshape(-1)
    if turns.size:
        style = dict(s=60, facecolors="none", edgecolors=FIG1.goal, label="turning points")
        ax.scatter(*pts[turns].T, zorder=5, gid="turns", **style)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(loc="best", fontsize=8)
    return ax


def plot_known_map(
    known_map,
    *,
    ax: Axes | None = None,
    world=None,
    palette: Palette = FIG1,
    limits: tuple[float, float] | None = None,
) -> Axes:
    """Draw the robot's belief: the evidence per cell, the blocked cells and the graph's edges.

    The evidence is the occupancy log-odds when the map has them (orange: hits, purple: rays
    passed through), else the LiDAR votes (hit points) per cell.

    Parameters
    ----------
    known_map : KnownMap
        Anything with ``votes (size, size)`` or ``log_odds (size, size)``, ``blocked`` and
        ``graph`` (networkx, cell nodes).
    ax : Axes, optional
    world : GridWorld, optional
        Overlays the true obstacles (dashed outlines) and the waypoints.
    palette : Palette
    limits : (low, high), optional
        The colour scale's ends (default: this map's own range). A replay passes the range of
        all its frames, so that one colour means one amount of evidence in every frame.

    Returns
    -------
    Axes

    Examples
    --------
    >>> from mwnav.mapping import KnownMap
    >>> m = KnownMap(3)
    >>> ax = plot_known_map(m)
    >>> len(ax.collections[-1].get_segments()) == m.graph.number_of_edges()
    True
    """
    ax = axes_or_new(ax)
    odds = getattr(known_map, "log_odds", None)
    evidence = np.asarray(known_map.votes if odds is None else odds, dtype=float)
    size = evidence.shape[0]
    cs = float(getattr(known_map, "cell_size", getattr(world, "cell_size", 1.0)))
    extent = size * cs
    style = dict(origin="lower", extent=(0, extent, 0, extent), interpolation="nearest")
    if limits is None:
        limits = (float(evidence.min()), float(evidence.max()))
    if odds is None:
        lo, hi = min(limits[0], 0.0), max(limits[1], 1.0)
        image = ax.imshow(evidence.T, cmap="Oranges", zorder=0, vmin=lo, vmax=hi, **style)
        label = "LiDAR votes"
    else:  # centred on 0 (no evidence either way): orange occupied, purple seen through
        lo, hi = min(limits[0], -1.0), max(limits[1], 1.0)
        norm = TwoSlopeNorm(0.0, vmin=lo, vmax=hi)
        # Pale, so that the blocked cells (black, on top) stand out from confidently free ones.
        image = ax.imshow(evidence.T, cmap="PuOr_r", norm=norm, alpha=0.45, zorder=0, **style)
        label = "occupancy log-odds"
    ax.figure.colorbar(image, ax=ax, shrink=0.8, label=label)
    draw_grid(ax, size, cs, palette)
    for i, j in sorted(cell_set(known_map)):
        square = Rectangle((i * cs, j * cs), cs, cs, facecolor=palette.obstacle, alpha=0.85)
        ax.add_patch(square).set(zorder=1, gid="blocked")
    if world is not None:
        for i, j in sorted(cell_set(world.obstacles)):
            square = Rectangle((i * cs, j * cs), cs, cs, fill=False, edgecolor=palette.collision)
            ax.add_patch(square).set(linestyle="--", zorder=2, gid="true-obstacle")
        draw_markers(ax, world, palette)
    segments = [[cell_xy(a, cs), cell_xy(b, cs)] for a, b in known_map.graph.edges]
    edges = LineCollection(segments, colors="#3060a0", linewidths=0.6, alpha=0.6)
    ax.add_collection(edges).set(zorder=2.5, gid="graph-edges")
    ax.set_title(
        f"known map: {len(cell_set(known_map))} blocked, "
        f"{known_map.graph.number_of_nodes()} free vertices"
    )
    return ax


def save_figure(fig: Figure | Axes, path: str | Path, *, dpi: int = 150) -> Path:
    """Write ``fig`` (or the figure of an Axes) to ``path`` (PNG, SVG, PDF by suffix).

    Parent folders are created; the figure is closed afterwards so that loops do not pile up
    open figures. Returns the path written.

    Examples
    --------
    >>> import tempfile, os
    >>> ax = plot_world(mwnav.GridWorld(3, (0, 0), (2, 2), [], []))
    >>> out = save_figure(ax, os.path.join(tempfile.mkdtemp(), "sub", "w.png"))
    >>> out.stat().st_size > 0
    True
    """
    fig = fig.figure if isinstance(fig, Axes) else fig
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return path

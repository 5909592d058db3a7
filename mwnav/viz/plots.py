"""Matplotlib pictures of worlds, reference paths, the known map and whole missions.

Colours follow Fig. 1 of the paper (green start, red goal, blue waypoints, black obstacles); the
same :class:`Palette` colours the 3-D scenes of :mod:`mwnav.viz.scene`. Every function draws on
the Axes it is given (or a new one) and returns it, never calls ``plt.show()``, and works headless.
Functions are duck-typed on attribute names (``world.size``, ``result.trajectory.v``, ...) so that
tests and notebooks can hand them small stand-ins.

Artists carry a ``gid`` ("obstacle", "waypoint", "order-label", "collision", ...) so that a test
or a notebook cell can find what was drawn.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, fields
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection
from matplotlib.colors import is_color_like
from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrowPatch, Patch, Rectangle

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

Cell = tuple[int, int]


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


def _ax(ax: Axes | None) -> Axes:
    if ax is None:
        _, ax = plt.subplots(figsize=(6.4, 5.6))
    return ax


def _center(cell: Iterable[int], cell_size: float) -> tuple[float, float]:
    i, j = cell
    return (i + 0.5) * cell_size, (j + 0.5) * cell_size


def _cells(cells) -> set[Cell]:
    """A set of cells from a KnownMap (``.blocked``), a set, or None."""
    if cells is None:
        return set()
    cells = getattr(cells, "blocked", cells)
    return {(int(i), int(j)) for i, j in cells}


def _grid(ax: Axes, size: int, cell_size: float, palette: Palette) -> None:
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


def _obstacles(ax, world, known, palette) -> list[Patch]:
    """True obstacles; with ``known``, discovered ones black and the rest grey and hatched."""
    cs = world.cell_size
    true = _cells(world.obstacles)
    handles = []
    if known is None:
        groups = [(true, "obstacle", dict(facecolor=palette.obstacle), "obstacles")]
    else:
        found = _cells(known)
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


def _markers(ax, world, palette) -> list[Patch]:
    cs = world.cell_size
    r = 0.28 * cs
    items = [(world.start, palette.start, "start")]
    items += [(c, palette.waypoint, "waypoint") for c in world.waypoints]
    items += [(world.goal, palette.goal, "goal")]
    for cell, colour, gid in items:
        ax.add_patch(Circle(_center(cell, cs), r, color=colour, zorder=3, gid=gid))
    return [
        Patch(color=palette.start, label="start"),
        Patch(color=palette.goal, label="goal"),
        Patch(color=palette.waypoint, label="waypoints"),
    ]


def _draw_world(ax, world, known, palette) -> list[Patch]:
    _grid(ax, world.size, world.cell_size, palette)
    return _obstacles(ax, world, known, palette) + _markers(ax, world, palette)


def _number(ax, order: Sequence[Cell], cell_size: float) -> None:
    """Visit numbers 1..len(order) on the markers (the goal, last, gets the last number)."""
    for k, cell in enumerate(order, start=1):
        x, y = _center(cell, cell_size)
        style = dict(ha="center", va="center", color="white", fontsize=8, fontweight="bold")
        ax.text(x, y, str(k), zorder=4, gid="order-label", **style)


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
    ax = _ax(ax)
    cs = world.cell_size
    handles = _draw_world(ax, world, known, palette)
    if order is not None and len(order):
        stops = [world.start, *order]
        style = dict(arrowstyle="-|>", mutation_scale=12, linewidth=1.5, shrinkA=6, shrinkB=8)
        for a, b in zip(stops[:-1], stops[1:], strict=False):
            ab = _center(a, cs), _center(b, cs)
            ax.add_patch(FancyArrowPatch(*ab, color=palette.path, zorder=2, gid="tour", **style))
        _number(ax, order, cs)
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
    ax = _ax(ax)
    color = color or FIG1.path
    pts = np.asarray(path.points, dtype=float).reshape(-1, 2)
    yaw = np.asarray(path.yaw, dtype=float).reshape(-1)
    cells = getattr(path, "cells", None)
    if cells is not None and len(cells):
        c = np.array([_center(cell, cell_size) for cell in cells])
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
    known_map, *, ax: Axes | None = None, world=None, palette: Palette = FIG1
) -> Axes:
    """Draw the robot's belief: LiDAR votes per cell, the blocked cells and the graph's edges.

    Parameters
    ----------
    known_map : KnownMap
        Anything with ``votes (size, size)``, ``blocked`` and ``graph`` (networkx, cell nodes).
    ax : Axes, optional
    world : GridWorld, optional
        Overlays the true obstacles (dashed outlines) and the waypoints.
    palette : Palette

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
    ax = _ax(ax)
    votes = np.asarray(known_map.votes)
    size = votes.shape[0]
    cs = float(getattr(known_map, "cell_size", getattr(world, "cell_size", 1.0)))
    extent = size * cs
    style = dict(origin="lower", extent=(0, extent, 0, extent), interpolation="nearest")
    image = ax.imshow(votes.T, cmap="Oranges", zorder=0, **style)
    ax.figure.colorbar(image, ax=ax, shrink=0.8, label="LiDAR votes")
    _grid(ax, size, cs, palette)
    for i, j in sorted(_cells(known_map)):
        square = Rectangle((i * cs, j * cs), cs, cs, facecolor=palette.obstacle, alpha=0.85)
        ax.add_patch(square).set(zorder=1, gid="blocked")
    if world is not None:
        for i, j in sorted(_cells(world.obstacles)):
            square = Rectangle((i * cs, j * cs), cs, cs, fill=False, edgecolor=palette.collision)
            ax.add_patch(square).set(linestyle="--", zorder=2, gid="true-obstacle")
        _markers(ax, world, palette)
    segments = [[_center(a, cs), _center(b, cs)] for a, b in known_map.graph.edges]
    edges = LineCollection(segments, colors="#3060a0", linewidths=0.6, alpha=0.6)
    ax.add_collection(edges).set(zorder=2.5, gid="graph-edges")
    ax.set_title(
        f"known map: {len(_cells(known_map))} blocked, "
        f"{known_map.graph.number_of_nodes()} free vertices"
    )
    return ax


def event_cells(result, kind: str) -> list[Cell]:
    """The cells of ``result``'s events of one kind (by value, e.g. ``"waypoint_unreachable"``)."""
    return [tuple(e.cell) for e in result.events if _kind(e) == kind and e.cell is not None]


def event_positions(result, kind: str) -> np.ndarray:
    """Where the robot was at each event of one kind: (E, 2), interpolated along the trajectory.

    Falls back to the event's cell centre when the trajectory is empty.
    """
    events = [e for e in result.events if _kind(e) == kind]
    tr = result.trajectory
    t = np.asarray(tr.t, dtype=float)
    if not events:
        return np.zeros((0, 2))
    if t.size == 0:
        cs = result.world.cell_size
        return np.array([_center(e.cell, cs) for e in events if e.cell is not None]).reshape(-1, 2)
    times = np.array([e.t for e in events], dtype=float)
    return np.column_stack([np.interp(times, t, tr.x), np.interp(times, t, tr.y)])


def _kind(event) -> str:
    return getattr(event.kind, "value", event.kind)


def plot_mission(
    result, *, ax: Axes | None = None, color_by_speed: bool = True, palette: Palette = FIG1
) -> Axes:
    """Draw a whole mission: the world, what was discovered, the plans and the drive.

    True obstacles the robot never saw are grey and hatched, discovered ones black; every
    planned reference path is dashed; the driven trajectory is coloured by speed (or plain);
    the waypoints are numbered in the order they were reached; waypoints found unreachable get a
    hollow X; every collision a red x where the robot was.

    Parameters
    ----------
    result : MissionResult
        Anything with ``world, trajectory (t, x, y, v), paths, events, order, discovered``.
    ax : Axes, optional
    color_by_speed : bool
        Colour the trajectory by its linear speed (with a colour bar).
    palette : Palette

    Returns
    -------
    Axes
    """
    ax = _ax(ax)
    world = result.world
    handles = _draw_world(ax, world, result.discovered, palette)
    for k, pts in enumerate(result.paths):
        pts = np.asarray(pts, dtype=float).reshape(-1, 2)
        label = "reference paths" if k == 0 else None
        style = dict(color=palette.path, linewidth=1.0, alpha=0.7, zorder=2)
        ax.plot(*pts.T, "--", gid="reference-path", label=label, **style)
    tr = result.trajectory
    xy = np.column_stack([np.asarray(tr.x, float), np.asarray(tr.y, float)])
    if len(xy) > 1 and color_by_speed:
        segments = np.stack([xy[:-1], xy[1:]], axis=1)
        lines = LineCollection(segments, cmap=palette.speed_cmap, linewidths=2.0)
        lines.set(zorder=3.5, gid="trajectory")
        lines.set_array(np.asarray(tr.v, float)[:-1])
        ax.add_collection(lines)
        ax.figure.colorbar(lines, ax=ax, shrink=0.7, pad=0.02, label="speed (m/s)")
    elif len(xy):
        style = dict(color=palette.trajectory, linewidth=2.0, zorder=3.5)
        ax.plot(*xy.T, "-", gid="trajectory", label="trajectory", **style)
    _number(ax, list(result.order), world.cell_size)
    bad = event_cells(result, "waypoint_unreachable")
    if bad:
        c = np.array([_center(cell, world.cell_size) for cell in bad])
        style = dict(marker="X", s=220, facecolors="white", edgecolors=palette.unreachable)
        ax.scatter(*c.T, linewidths=1.5, zorder=5, gid="unreachable", **style)
        ax.collections[-1].set_label(f"unreachable ({len(bad)})")
    hits = event_positions(result, "collision")
    if len(hits):
        style = dict(marker="x", s=90, color=palette.collision, linewidths=2.5, zorder=6)
        ax.scatter(*hits.T, gid="collision", label=f"collisions ({len(hits)})", **style)
    handles += ax.get_legend_handles_labels()[0]
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=4, fontsize=8)
    ax.set_title(_summary(result), fontsize=9)
    return ax


def _summary(result) -> str:
    m = getattr(result, "metrics", None)
    reached = len(result.order)
    total = len(result.world.waypoints) + 1
    if m is None:
        return f"reached {reached}/{total}"
    return (
        f"reached {reached}/{total}, {getattr(m, 'traversal_time', float('nan')):.1f} s, "
        f"CTE {getattr(m, 'cte_rms', float('nan')):.3f} m, "
        f"collisions {getattr(m, 'collisions', 0)}"
    )


def plot_controls(result, *, palette: Palette = FIG1) -> Figure:
    """Plot the executed linear and angular speeds against time, with the mission's events.

    Dotted lines mark waypoints reached; red lines collisions.

    Parameters
    ----------
    result : MissionResult
        Anything with ``trajectory (t, v, w)`` and ``events``.
    palette : Palette

    Returns
    -------
    Figure
        Two stacked Axes, v (m/s) on top and w (rad/s) below.
    """
    fig, (ax_v, ax_w) = plt.subplots(2, 1, sharex=True, figsize=(7.0, 4.2))
    tr = result.trajectory
    ax_v.plot(tr.t, tr.v, color=palette.trajectory, linewidth=1.2, gid="v")
    ax_w.plot(tr.t, tr.w, color=palette.path, linewidth=1.2, gid="w")
    for e in result.events:
        kind = _kind(e)
        if kind in ("waypoint_reached", "collision"):
            style = (
                dict(color="0.4", linestyle=":", gid="reached")
                if kind == "waypoint_reached"
                else dict(color=palette.collision, linestyle="-", gid="collision")
            )
            for ax in (ax_v, ax_w):
                ax.axvline(e.t, linewidth=0.8, **style)
    ax_v.set_ylabel("v (m/s)")
    ax_w.set_ylabel("w (rad/s)")
    ax_w.set_xlabel("t (s)")
    for ax in (ax_v, ax_w):
        ax.grid(True, alpha=0.3)
    ax_v.set_title("executed controls (dotted: waypoint reached, red: collision)", fontsize=9)
    fig.tight_layout()
    return fig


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

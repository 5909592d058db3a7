"""Matplotlib pictures of a whole mission: the drive over the world, and the executed controls.

Both take a :class:`mwnav.mission.MissionResult` (or anything with the same attribute names) and
mark the mission's events on it: waypoints reached, waypoints found unreachable, collisions.
:func:`event_cells` and :func:`event_positions` find those events; the 3-D scene of
:func:`mwnav.viz.scene.draw_mission` uses them too. Re-exported by :mod:`mwnav.viz.plots`.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure

from mwnav.viz.plots_base import FIG1, Cell, Palette, axes_or_new, cell_xy, draw_world, number_tour

__all__ = ["event_cells", "event_positions", "plot_controls", "plot_mission"]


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
        return np.array([cell_xy(e.cell, cs) for e in events if e.cell is not None]).reshape(-1, 2)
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
    ax = axes_or_new(ax)
    world = result.world
    handles = draw_world(ax, world, result.discovered, palette)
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
    number_tour(ax, list(result.order), world.cell_size)
    bad = event_cells(result, "waypoint_unreachable")
    if bad:
        c = np.array([cell_xy(cell, world.cell_size) for cell in bad])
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

"""Tests of mwnav.viz.plots: the artists drawn match the data given.

``fake_mission`` builds a duck-typed MissionResult (a SimpleNamespace with the contract's
attribute names) from a hand-made world, so these tests need no simulator; test_scene and
test_browser reuse it.
"""

from __future__ import annotations

from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import networkx as nx  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from mwnav import GridWorld  # noqa: E402
from mwnav.events import Event, EventKind  # noqa: E402
from mwnav.viz import (  # noqa: E402
    Palette,
    plot_controls,
    plot_known_map,
    plot_mission,
    plot_reference_path,
    plot_world,
    save_figure,
)

WORLD = GridWorld(
    6,
    start=(0, 0),
    goal=(5, 5),
    waypoints=[(2, 0), (0, 3), (4, 2), (5, 0)],
    obstacles=[(1, 1), (2, 1), (3, 3), (4, 4), (1, 4), (4, 0), (5, 1), (2, 4)],
)  # (5, 0) is walled in by (4, 0) and (5, 1)


def fake_mission(world: GridWorld = WORLD, *, speed: float = 0.5, dt: float = 0.1, collide=True):
    """A plausible mission: grid paths between the reachable stops, events along the way."""
    free = nx.grid_2d_graph(world.size, world.size)
    free.remove_nodes_from(world.obstacles)
    unreachable = [c for c in world.waypoints if not nx.has_path(free, world.start, c)]
    stops = [c for c in world.waypoints if c not in unreachable] + [world.goal]
    cs = world.cell_size
    xy, events, paths, order = [np.array(world.center(world.start))], [], [], []
    here, t = world.start, 0.0
    for stop in stops:
        cells = nx.shortest_path(free, here, stop)
        pts = np.array([world.center(c) for c in cells])
        paths.append(pts)
        events.append(Event(t, EventKind.REPLANNED, stop, "fake"))
        for a, b in zip(pts[:-1], pts[1:], strict=False):
            n = max(1, int(round(np.linalg.norm(b - a) / (speed * dt))))
            xy.extend(a + (b - a) * k / n for k in range(1, n + 1))
        t = (len(xy) - 1) * dt
        events.append(Event(t, EventKind.WAYPOINT_REACHED, stop, "fake"))
        order.append(stop)
        here = stop
        if stop == stops[0] and unreachable:
            events += [
                Event(t, EventKind.WAYPOINT_UNREACHABLE, c, "walled in") for c in unreachable
            ]
    xy = np.array(xy)
    ts = np.arange(len(xy)) * dt
    d = np.diff(xy, axis=0, append=xy[-1:])
    yaw = np.unwrap(np.arctan2(d[:, 1], d[:, 0]))
    v = np.linalg.norm(d, axis=1) / dt * (0.8 + 0.2 * np.cos(ts))
    w = np.gradient(yaw, dt)
    discovered = set()
    for cell in sorted(world.obstacles):
        dist = np.linalg.norm(xy - np.array(world.center(cell)), axis=1)
        if dist.min() < 1.6 * cs:
            k = int(np.argmax(dist < 1.6 * cs))
            events.append(Event(ts[k], EventKind.OBSTACLE_FOUND, cell, "fake"))
            discovered.add(cell)
    if collide:
        k = len(ts) // 3
        events.append(Event(ts[k], EventKind.COLLISION, (1, 1), f"contact at {xy[k]}"))
    events.sort(key=lambda e: e.t)
    n_coll = sum(e.kind == EventKind.COLLISION for e in events)
    return SimpleNamespace(
        world=world,
        trajectory=SimpleNamespace(t=ts, x=xy[:, 0], y=xy[:, 1], yaw=yaw, v=v, w=w),
        references=np.column_stack([xy, yaw]),
        paths=paths,
        events=events,
        order=order,
        discovered=frozenset(discovered),
        metrics=SimpleNamespace(traversal_time=ts[-1], cte_rms=0.0, collisions=n_coll),
    )


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _gids(ax, gid):
    return [a for a in ax.get_children() if a.get_gid() == gid]


def _patches(ax, gid):
    return [p for p in ax.patches if p.get_gid() == gid]


def test_plot_world_draws_one_patch_per_obstacle_in_fig1_colours():
    ax = plot_world(WORLD)
    obstacles = _patches(ax, "obstacle")
    assert len(obstacles) == len(WORLD.obstacles)
    black = matplotlib.colors.to_rgba(Palette().obstacle)
    assert all(np.allclose(p.get_facecolor(), black) for p in obstacles)
    assert len(_patches(ax, "waypoint")) == len(WORLD.waypoints)
    (start,) = _patches(ax, "start")
    assert np.allclose(start.get_facecolor()[:3], matplotlib.colors.to_rgb(Palette().start))
    assert start.center == pytest.approx(WORLD.center(WORLD.start))
    assert ax.get_xlim() == (0, 6) and ax.get_ylim() == (0, 6)


def test_plot_world_tour_numbers_every_stop_and_draws_an_arrow_per_leg():
    order = [(2, 0), (4, 2), (0, 3), (5, 0), (5, 5)]
    ax = plot_world(WORLD, order=order)
    labels = [t for t in ax.texts if t.get_gid() == "order-label"]
    assert [t.get_text() for t in labels] == ["1", "2", "3", "4", "5"]
    assert [t.get_position() for t in labels] == [WORLD.center(c) for c in order]
    assert len(_patches(ax, "tour")) == len(order)  # start -> first, then between stops


def test_plot_world_known_overlay_splits_discovered_from_undiscovered():
    known = SimpleNamespace(blocked=frozenset({(1, 1), (3, 3), (0, 5)}))  # (0, 5) false alarm
    ax = plot_world(WORLD, known=known)
    found = _patches(ax, "obstacle-discovered")
    hidden = _patches(ax, "obstacle-undiscovered")
    assert len(found) == 3
    assert len(hidden) == len(WORLD.obstacles) - 2
    assert all(p.get_hatch() for p in hidden) and not any(p.get_hatch() for p in found)
    assert not _patches(ax, "obstacle")


def test_plot_reference_path_draws_points_yaw_arrows_and_turns():
    path = SimpleNamespace(
        points=np.array([[0.5, 0.5], [1.0, 0.5], [1.5, 0.5], [1.5, 1.0], [1.5, 1.5]]),
        yaw=np.array([0, 0, np.pi / 4, np.pi / 2, np.pi / 2]),
        turn_indices=np.array([2]),
        cells=[(0, 0), (1, 0), (1, 1)],
    )
    ax = plot_reference_path(path)
    (points,) = _gids(ax, "path-points")
    assert len(points.get_offsets()) == 5
    (arrows,) = _gids(ax, "yaw")
    assert np.allclose(np.arctan2(arrows.V, arrows.U), path.yaw)
    (turns,) = _gids(ax, "turns")
    assert np.allclose(turns.get_offsets(), [[1.5, 0.5]])


def test_plot_known_map_shows_votes_blocked_cells_and_graph_edges():
    graph = nx.grid_2d_graph(4, 4)
    graph.remove_node((1, 2))
    votes = np.zeros((4, 4), dtype=int)
    votes[1, 2], votes[3, 0] = 7, 2
    known = SimpleNamespace(votes=votes, blocked=frozenset({(1, 2)}), graph=graph, cell_size=0.5)
    ax = plot_known_map(known, world=None)
    assert ax.images[0].get_array().T[1, 2] == 7  # drawn transposed: x along columns
    (blocked,) = _patches(ax, "blocked")
    assert blocked.get_xy() == (0.5, 1.0)
    (edges,) = _gids(ax, "graph-edges")
    assert len(edges.get_segments()) == graph.number_of_edges() == 24 - 4


def test_plot_mission_marks_everything_the_mission_produced():
    result = fake_mission()
    ax = plot_mission(result)
    assert len(_patches(ax, "obstacle-discovered")) == len(result.discovered)
    assert len(_patches(ax, "obstacle-undiscovered")) == len(WORLD.obstacles - result.discovered)
    labels = [t for t in ax.texts if t.get_gid() == "order-label"]
    assert len(labels) == len(result.order) and labels[-1].get_text() == str(len(result.order))
    assert len(_gids(ax, "reference-path")) == len(result.paths)
    (trajectory,) = _gids(ax, "trajectory")
    assert len(trajectory.get_segments()) == len(result.trajectory.t) - 1
    (unreachable,) = _gids(ax, "unreachable")
    assert np.allclose(unreachable.get_offsets(), [WORLD.center((5, 0))])
    (collisions,) = _gids(ax, "collision")
    hit = next(e for e in result.events if e.kind == EventKind.COLLISION)
    k = int(np.searchsorted(result.trajectory.t, hit.t))
    assert np.allclose(collisions.get_offsets(), [[result.trajectory.x[k], result.trajectory.y[k]]])


def test_plot_mission_without_collisions_or_speed_colour_draws_no_markers():
    result = fake_mission(collide=False)
    ax = plot_mission(result, color_by_speed=False)
    assert not _gids(ax, "collision")
    (line,) = _gids(ax, "trajectory")
    assert np.allclose(line.get_xdata(), result.trajectory.x)


def test_plot_controls_plots_v_and_w_with_event_lines():
    result = fake_mission()
    fig = plot_controls(result)
    ax_v, ax_w = fig.axes
    assert np.allclose(ax_v.lines[0].get_ydata(), result.trajectory.v)
    assert np.allclose(ax_w.lines[0].get_ydata(), result.trajectory.w)
    reached = [line for line in ax_v.lines if line.get_gid() == "reached"]
    assert len(reached) == len(result.order)
    assert len([line for line in ax_w.lines if line.get_gid() == "collision"]) == 1


def test_save_figure_writes_a_png(tmp_path):
    out = save_figure(plot_mission(fake_mission()), tmp_path / "deep" / "mission.png")
    image = plt.imread(out)
    assert image.shape[0] > 300 and image.shape[1] > 300
    assert not plt.get_fignums()  # closed after saving


def test_palette_rejects_a_bad_colour_naming_the_field():
    with pytest.raises(ValueError, match="Palette.waypoint"):
        Palette(waypoint="not-a-colour")
    with pytest.raises(ValueError, match="speed_cmap"):
        Palette(speed_cmap="nope")

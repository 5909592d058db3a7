"""3-D meshcat scenes of a world and an animated mission, recorded without any server.

meshcat's :class:`~meshcat.Visualizer` draws into a "window". :class:`SceneRecorder` (defined in
:mod:`mwnav.viz.recorder`, re-exported here) is one that keeps the scene tree in-process, exactly
as ``meshcat-server`` would, so a scene is built in a plain Python process: no subprocess, no
port, nothing to clean up. :mod:`mwnav.viz.html` turns a recording into a page, and offers the
live view (:class:`~mwnav.viz.live.LiveScene`) for when a server is wanted.

The same drawing functions, :func:`draw_world` and :func:`draw_mission`, serve both windows
(the recorder and the live view).
Scene paths (under ``/meshcat/mwnav``): ``floor``, ``grid``, ``obstacles/...``, ``start``,
``goal``, ``waypoints/i_j``, ``markers/i_j``, ``tour``, ``paths/k``, ``trajectory/k``, ``robot``,
``unreachable/i_j``, ``collisions/k``.
"""

from __future__ import annotations

import math
import os
import warnings
from dataclasses import dataclass

import numpy as np
from matplotlib import colormaps
from matplotlib.colors import Normalize, to_hex, to_rgb

with warnings.catch_warnings():  # meshcat's server module imports a deprecated pyzmq loop
    warnings.simplefilter("ignore", DeprecationWarning)
    import meshcat
    import meshcat.geometry as g
    import meshcat.transformations as tf
    from meshcat import Visualizer
    from meshcat.animation import Animation

from mwnav.viz.mission_plots import event_positions
from mwnav.viz.plots_base import FIG1, Palette, cell_xy
from mwnav.viz.recorder import SceneRecorder

__all__ = [
    "MissionAnimation",
    "SceneRecorder",
    "draw_mission",
    "draw_world",
]

ROOT = "mwnav"
ROBOT_HEIGHT = 0.30  # m; TIAGo Base is about this tall
OBSTACLE_HEIGHT = 0.5  # m; low enough that the camera sees over them
VIEWER_JS = os.path.join(meshcat.viewer_assets_path(), "dist", "main.min.js")


@dataclass(frozen=True)
class MissionAnimation:
    """What :func:`draw_mission` animated: ``frames`` poses at ``fps``, ``duration`` s of playback,
    ``times`` the simulated second of each frame."""

    frames: int
    fps: float
    duration: float
    times: np.ndarray


def _hex(colour: str) -> int:
    return int(to_hex(colour)[1:], 16)


def _material(colour: str, *, opacity: float = 1.0, basic: bool = False):
    kind = g.MeshBasicMaterial if basic else g.MeshLambertMaterial
    return kind(color=_hex(colour), opacity=opacity)


def _pose(x: float, y: float, yaw: float = 0.0, z: float = 0.0) -> np.ndarray:
    T = tf.rotation_matrix(yaw, [0, 0, 1])
    T[:3, 3] = [x, y, z]
    return T


def _name(cell) -> str:
    return f"{int(cell[0])}_{int(cell[1])}"


def _ribbon(points: np.ndarray, width: float, z: float, colours: np.ndarray | None = None):
    """A flat strip along a polyline (WebGL draws lines 1 px wide whatever linewidth says)."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    keep = np.r_[True, np.any(np.abs(np.diff(pts, axis=0)) > 1e-9, axis=1)]
    pts = pts[keep]
    if colours is not None:
        colours = np.asarray(colours, dtype=float)[keep]
    if len(pts) < 2:
        return None
    tangent = np.gradient(pts, axis=0)
    tangent /= np.maximum(np.linalg.norm(tangent, axis=1, keepdims=True), 1e-12)
    normal = np.column_stack([-tangent[:, 1], tangent[:, 0]]) * (width / 2)
    vertices = np.empty((2 * len(pts), 3))
    vertices[0::2, :2], vertices[1::2, :2] = pts + normal, pts - normal
    vertices[:, 2] = z
    k = np.arange(len(pts) - 1) * 2
    faces = np.concatenate(
        [np.column_stack([k, k + 1, k + 2]), np.column_stack([k + 1, k + 3, k + 2])]
    )
    colour = None if colours is None else np.repeat(colours, 2, axis=0)
    return g.TriangularMeshGeometry(vertices, faces, color=colour)


def _cross(node, size: float, colour: str, z: float) -> None:
    """An X of two bars, used for unreachable waypoints and collisions."""
    for k, angle in enumerate((np.pi / 4, -np.pi / 4)):
        bar = node[f"bar{k}"]
        bar.set_object(g.Box([size, 0.08 * size + 0.02, 0.04]), _material(colour, basic=True))
        bar.set_transform(_pose(0, 0, angle, z))


def _setup(vis: Visualizer, world, palette: Palette) -> Visualizer:
    """Clear our subtree; floor, grid lines, start/goal/waypoint tiles, camera over the grid."""
    root = vis[ROOT]
    root.delete()
    cs, n = world.cell_size, world.size
    extent = n * cs
    vis["/Grid"].set_property("visible", False)  # meshcat's own 0.5 m grid, centred at 0
    vis["/Axes"].set_property("visible", False)
    vis["/Background"].set_property("top_color", list(to_rgb(palette.sky_top)))
    vis["/Background"].set_property("bottom_color", list(to_rgb(palette.sky_bottom)))
    root["floor"].set_object(g.Box([extent, extent, 0.02]), _material(palette.floor, basic=True))
    root["floor"].set_transform(_pose(extent / 2, extent / 2, z=-0.011))
    edges = np.arange(n + 1) * cs
    segs = [[(e, 0, 0.002), (e, extent, 0.002)] for e in edges]
    segs += [[(0, e, 0.002), (extent, e, 0.002)] for e in edges]
    lines = g.PointsGeometry(np.asarray(segs, dtype=np.float32).reshape(-1, 3).T)
    root["grid"].set_object(g.LineSegments(lines, g.LineBasicMaterial(color=_hex(palette.grid))))
    tile = g.Box([0.86 * cs, 0.86 * cs, 0.02])
    root["start"].set_object(tile, _material(palette.start))
    root["start"].set_transform(_pose(*cell_xy(world.start, cs), z=0.01))
    root["goal"].set_object(tile, _material(palette.goal))
    root["goal"].set_transform(_pose(*cell_xy(world.goal, cs), z=0.01))
    for cell in world.waypoints:
        node = root[f"waypoints/{_name(cell)}"]
        node["tile"].set_object(tile, _material(palette.waypoint))
        node.set_transform(_pose(*cell_xy(cell, cs), z=0.01))
    stops = [(c, palette.waypoint) for c in world.waypoints] + [(world.goal, palette.goal)]
    for cell, colour in stops:
        marker = root[f"markers/{_name(cell)}"]
        marker.set_object(g.Sphere(0.14 * cs), _material(colour))
        marker.set_transform(_pose(*cell_xy(cell, cs), z=0.35 * cs))
    # The viewer's orbit controls look at the world origin whatever /Cameras/default's transform
    # says, so the grid is moved to put its centre there instead. The camera's own frame is
    # y-up: [0, a, b] puts it a metres up and b metres south of the centre.
    root.set_transform(tf.translation_matrix([-extent / 2, -extent / 2, 0.0]))
    vis["/Cameras/default/rotated/<object>"].set_property(
        "position", [0.0, 0.8 * extent, 0.45 * extent]
    )
    return root


def _obstacle_boxes(root, world, known, palette) -> dict[str, dict]:
    """Boxes for obstacles; with ``known``: ``discovered`` (black) and ``undiscovered`` (grey)."""
    cs = world.cell_size
    true = {tuple(map(int, c)) for c in world.obstacles}
    box = g.Box([0.98 * cs, 0.98 * cs, OBSTACLE_HEIGHT])
    groups = {}
    if known is None:
        groups["obstacles"] = (true, _material(palette.obstacle))
    else:
        found = {tuple(map(int, c)) for c in getattr(known, "blocked", known)}
        groups["obstacles/discovered"] = (found, _material(palette.obstacle))
        groups["obstacles/undiscovered"] = (true, _material(palette.undiscovered, opacity=0.4))
    nodes: dict[str, dict] = {}
    for group, (cells, material) in groups.items():
        nodes[group] = {}
        for cell in sorted(cells):
            node = root[f"{group}/{_name(cell)}"]
            node.set_object(box, material)
            node.set_transform(_pose(*cell_xy(cell, cs), z=OBSTACLE_HEIGHT / 2))
            nodes[group][cell] = node
    return nodes


def _robot(root, diameter: float, palette: Palette):
    robot = root["robot"]
    body = tf.rotation_matrix(np.pi / 2, [1, 0, 0])  # three.js cylinders stand along y
    body[2, 3] = ROBOT_HEIGHT / 2
    robot["body"].set_object(g.Cylinder(ROBOT_HEIGHT, diameter / 2), _material(palette.robot))
    robot["body"].set_transform(body)
    robot["heading"].set_object(
        g.Box([diameter * 0.45, 0.06, 0.03]), _material(palette.heading, basic=True)
    )
    robot["heading"].set_transform(_pose(diameter * 0.22, 0, z=ROBOT_HEIGHT + 0.016))
    return robot


def draw_world(
    vis: Visualizer,
    world,
    *,
    known=None,
    order=None,
    palette: Palette = FIG1,
    robot_diameter: float = 0.54,
) -> None:
    """Draw a world: floor and grid, obstacle boxes, start/goal/waypoint tiles, robot at start.

    Parameters
    ----------
    vis : meshcat.Visualizer
        From :meth:`SceneRecorder.visualizer` or :attr:`LiveScene.vis`.
    world : GridWorld
        Anything with ``size, cell_size, start, goal, waypoints, obstacles``.
    known : KnownMap or iterable of cells, optional
        Discovered obstacles (black); the other true ones become translucent grey.
    order : sequence of cells, optional
        A tour from the start (as ``order_waypoints`` returns it), drawn as a strip.
    palette : Palette
    robot_diameter : float
        Metres (TIAGo Base: 0.54).

    Examples
    --------
    >>> rec = SceneRecorder()
    >>> draw_world(rec.visualizer(), mwnav.GridWorld(3, (0, 0), (2, 2), [(1, 0)], [(1, 1)]))
    >>> "/meshcat/mwnav/obstacles/1_1" in rec.object_paths()
    True
    """
    root = _setup(vis, world, palette)
    _obstacle_boxes(root, world, known, palette)
    if order is not None and len(order):
        pts = np.array([cell_xy(c, world.cell_size) for c in [world.start, *order]])
        strip = _ribbon(pts, 0.06 * world.cell_size, 0.03)
        if strip is not None:
            root["tour"].set_object(strip, _material(palette.path, basic=True))
    robot = _robot(root, robot_diameter, palette)
    robot.set_transform(_pose(*cell_xy(world.start, world.cell_size)))


def _frames(result, max_frames: int) -> tuple[np.ndarray, ...]:
    tr = result.trajectory
    t = np.asarray(tr.t, dtype=float)
    if t.size == 0:
        x, y = cell_xy(result.world.start, result.world.cell_size)
        return np.zeros(1), np.array([x]), np.array([y]), np.zeros(1)
    n = int(min(max_frames, t.size))
    ts = np.linspace(t[0], t[-1], n) if n > 1 else t[:1]
    yaw = np.unwrap(np.asarray(tr.yaw, dtype=float))  # interpolate the short way round
    return ts, np.interp(ts, t, tr.x), np.interp(ts, t, tr.y), np.interp(ts, t, yaw)


def _first_times(result, kind: str) -> dict[tuple[int, int], float]:
    """Cell -> time of its first event of ``kind`` (an ``EventKind`` value)."""
    out: dict[tuple[int, int], float] = {}
    for e in result.events:
        if getattr(e.kind, "value", e.kind) == kind and e.cell is not None:
            out.setdefault(tuple(e.cell), float(e.t))
    return out


def draw_mission(
    vis: Visualizer,
    result,
    *,
    palette: Palette = FIG1,
    max_frames: int = 300,
    speed: float | None = None,
    robot_diameter: float = 0.54,
    chunks: int = 40,
    loop: bool = True,
) -> MissionAnimation:
    """Draw a mission and animate it: the robot drives, obstacles turn black when found.

    The static scene is the mission's end (all plans, the whole trajectory, discovered
    obstacles); the animation replays it: the robot's pose, the current reference path, the
    driven trail growing, each obstacle turning from translucent grey (true, not yet seen) to
    black at its ``OBSTACLE_FOUND`` event, waypoint spheres vanishing when reached, Xs for
    unreachable waypoints and collisions from the time they happen.

    Parameters
    ----------
    vis : meshcat.Visualizer
    result : MissionResult
        Anything with ``world, trajectory (t, x, y, yaw, v), paths, events, discovered``.
    palette : Palette
    max_frames : int
        Robot poses in the animation (sampled evenly in time).
    speed : float, optional
        Simulated seconds per second of playback (default: real time, or faster so the
        playback lasts at most 20 s).
    robot_diameter : float
    chunks : int
        Pieces of the trail that appear one after another.
    loop : bool
        Replay the animation for ever (the default: a viewer shown after a long notebook run
        would otherwise sit at the goal, its replay hidden under Open Controls -> Animations),
        or play it once and stop at the end.

    Returns
    -------
    MissionAnimation
    """
    if max_frames < 1:
        raise ValueError(f"max_frames must be >= 1, got {max_frames}")
    world, cs = result.world, result.world.cell_size
    root = _setup(vis, world, palette)
    found_at = _first_times(result, "obstacle_found")
    nodes = _obstacle_boxes(root, world, result.discovered, palette)
    ts, xs, ys, yaws = _frames(result, max_frames)
    t0, span = float(ts[0]), float(ts[-1] - ts[0])
    speed = speed or max(1.0, span / 20.0)
    duration = span / speed
    fps = (len(ts) - 1) / duration if duration > 0 else 30.0
    anim = Animation(default_framerate=fps)

    def frame(t: float) -> float:
        return 0.0 if span <= 0 else float(np.clip((t - t0) / span, 0, 1) * (len(ts) - 1))

    last = float(len(ts) - 1)

    def switch(path: str, t_on: float | None = None, t_off: float | None = None) -> None:
        """Visible from t_on (None: from the start) until t_off (None: to the end).

        three.js gives each object's clip the length of its own keys, and meshcat loops each
        clip on its own: every track therefore ends with a key at the mission's last frame, so
        that all of them share the robot's timeline (one mission, one clock).
        """
        f_on = 0.0 if t_on is None else frame(t_on)
        f_off = None if t_off is None else frame(t_off)
        keys = {0.0: f_on <= 0 and (f_off is None or f_off > 0)}
        if f_on > 0:
            keys[f_on] = True
        if f_off is not None and f_off > max(f_on, 0.0):
            keys[f_off] = False
        keys.setdefault(last, keys[max(keys)])  # hold the last state to the end of the mission
        root[path].set_property("visible", f_off is None)
        for f, value in sorted(keys.items()):
            anim.at_frame(root, f)[path].set_property("visible", "boolean", bool(value))

    for cell in nodes["obstacles/discovered"]:
        t = found_at.get(cell)
        switch(f"obstacles/discovered/{_name(cell)}", t)
        if cell in nodes["obstacles/undiscovered"]:
            switch(f"obstacles/undiscovered/{_name(cell)}", None, t if t is not None else t0)
    stops = set(map(tuple, world.waypoints)) | {tuple(world.goal)}
    for cell, t in _first_times(result, "waypoint_reached").items():
        if cell in stops:
            switch(f"markers/{_name(cell)}", None, t)
    replans = [e.t for e in result.events if getattr(e.kind, "value", e.kind) == "replanned"]
    timed = len(replans) == len(result.paths)  # the navigator logs one REPLANNED per path
    for k, pts in enumerate(result.paths):
        strip = _ribbon(pts, 0.05 * cs, 0.02)
        if strip is None:
            continue
        root[f"paths/{k}"].set_object(strip, _material(palette.path, basic=True))
        if timed:
            switch(f"paths/{k}", replans[k], replans[k + 1] if k + 1 < len(replans) else None)
    _trail(root, result, palette, cs, chunks, switch)
    for cell, t in _first_times(result, "waypoint_unreachable").items():
        node = root[f"unreachable/{_name(cell)}"]
        _cross(node, 0.7 * cs, palette.unreachable, 0.05)
        node.set_transform(_pose(*cell_xy(cell, cs)))
        switch(f"unreachable/{_name(cell)}", t)
    hits = event_positions(result, "collision")[:100]  # a long scrape logs many contacts
    times = [e.t for e in result.events if getattr(e.kind, "value", e.kind) == "collision"]
    for k, (x, y) in enumerate(hits):
        _cross(root[f"collisions/{k}"], 0.35 * cs, palette.collision, ROBOT_HEIGHT + 0.1)
        root[f"collisions/{k}"].set_transform(_pose(x, y))
        switch(f"collisions/{k}", times[k])
    robot = _robot(root, robot_diameter, palette)
    robot.set_transform(_pose(xs[-1], ys[-1], yaws[-1]))
    for k in range(len(ts)):
        anim.at_frame(root, k)["robot"].set_transform(_pose(xs[k], ys[k], yaws[k]))
    # three.js counts repetitions of a LoopRepeat action; infinity never finishes.
    vis.set_animation(anim, play=True, repetitions=math.inf if loop else 1)
    return MissionAnimation(frames=len(ts), fps=fps, duration=duration, times=ts)


def _trail(root, result, palette, cs, chunks, switch) -> None:
    """The driven trajectory as strips coloured by speed, each appearing when it is driven."""
    tr = result.trajectory
    t = np.asarray(tr.t, dtype=float)
    if t.size < 2:
        return
    xy = np.column_stack([tr.x, tr.y]).astype(float)
    v = np.asarray(tr.v, dtype=float)
    top = max(float(np.max(np.abs(v))), 1e-6)
    colours = colormaps[palette.speed_cmap](Normalize(0, top)(np.abs(v)))[:, :3]
    bounds = np.unique(np.linspace(0, t.size - 1, max(2, min(chunks, t.size // 2) + 1)).astype(int))
    for k, (a, b) in enumerate(zip(bounds[:-1], bounds[1:], strict=False)):
        strip = _ribbon(xy[a : b + 1], 0.07 * cs, 0.025, colours[a : b + 1])
        if strip is None:
            continue
        material = g.MeshBasicMaterial(color=0xFFFFFF, vertexColors=True)
        root[f"trajectory/{k}"].set_object(strip, material)
        switch(f"trajectory/{k}", float(t[a]) if a else None)

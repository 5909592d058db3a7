"""ipywidgets panels for the notebooks: sliders, toggles and a picture that follows them.

Each panel is a function that returns an ``ipywidgets.VBox`` subclass. Its controls are public
attributes (``panel.gamma``, ``panel.horizon``, ...) and its callbacks are plain methods
(``panel.update()``, ``panel.run()``), so a test can set ``panel.gamma.value = 3`` in code and check
what changed: a result attribute, a line's data, a label's text. The picture is a matplotlib
``Figure`` (``panel.fig``, not registered with pyplot, so nothing pops up twice) rendered to PNG
into an ``ipywidgets.Image``: it works in any front-end and headless, with no ipympl.

Only the mission panel runs a closed loop, and only on its Run button; every other control
redraws in well under a second.
"""

from __future__ import annotations

import io
import math
import time
from dataclasses import dataclass, field

import ipywidgets as widgets
import networkx as nx
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Circle

from mwnav import ordering
from mwnav.adaptive import Features
from mwnav.mission import simulate
from mwnav.mpc import MPC, MPCConfig
from mwnav.paths import PathConfig, build_reference_path, nearest_index, reference_window
from mwnav.robot import step
from mwnav.viz.html import mission_html, show_html
from mwnav.viz.plots import plot_known_map, plot_mission, plot_reference_path, plot_world
from mwnav.world import GridWorld
from mwnav.yaw import fix_yaw

__all__ = [
    "MappingFrame",
    "OrderingPoint",
    "ShootingStats",
    "adaptive_panel",
    "corrective_turn_panel",
    "mapping_replay_panel",
    "mission_panel",
    "ordering_panel",
    "path_resolution_panel",
    "shooting_panel",
    "track",
    "yaw_dials_panel",
]

Cell = tuple[int, int]


class _Panel(widgets.VBox):
    """A VBox with a figure rendered into an Image widget below its controls."""

    def __init__(self, controls: list[widgets.Widget], *, figsize=(6.4, 4.8), dpi: int = 80):
        self.fig = Figure(figsize=figsize, dpi=dpi)
        FigureCanvasAgg(self.fig)
        self.image = widgets.Image(format="png", layout=widgets.Layout(max_width="100%"))
        self.label = widgets.HTML()
        super().__init__([*controls, self.label, self.image])

    def _observe(self, *controls: widgets.Widget) -> None:
        for control in controls:
            control.observe(lambda _change: self.update(), names="value")

    def _render(self) -> None:
        buf = io.BytesIO()
        self.fig.savefig(buf, format="png", bbox_inches="tight")
        self.image.value = buf.getvalue()

    def update(self) -> None:  # pragma: no cover - every panel overrides it
        raise NotImplementedError


def _slider(description: str, value, lo, hi, step, *, kind=widgets.FloatSlider, **kw):
    return kind(value=value, min=lo, max=hi, step=step, description=description,
                continuous_update=False, style={"description_width": "initial"}, **kw)  # fmt: skip


# --- 01: the known map over time ----------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class MappingFrame:
    """What the known map looked like after one LiDAR scan (for :func:`mapping_replay_panel`).

    Attributes
    ----------
    t : float
        Simulated time (s).
    pose : (x, y, yaw)
        The robot's pose when it scanned.
    votes : (size, size) int ndarray
        Hit points per cell so far.
    blocked : frozenset of cells
        Cells blocked so far.
    graph : networkx.Graph
        A copy of the known graph (its free vertices and their edges).
    hits : (H, 2) ndarray
        This scan's finite hit points (world frame).
    """

    t: float
    pose: tuple[float, float, float]
    votes: np.ndarray
    blocked: frozenset
    graph: nx.Graph
    hits: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))

    @classmethod
    def capture(cls, t: float, pose, known_map, xs=(), ys=()) -> MappingFrame:
        """Snapshot ``known_map`` (a :class:`mwnav.mapping.KnownMap`) and one scan's points."""
        pts = np.column_stack([np.asarray(xs, float).ravel(), np.asarray(ys, float).ravel()])
        pts = pts[np.all(np.isfinite(pts), axis=1)]
        return cls(float(t), tuple(float(p) for p in pose), np.array(known_map.votes),
                   frozenset(known_map.blocked), known_map.graph.copy(), pts)  # fmt: skip


class MappingReplayPanel(_Panel):
    """A slider over the recorded frames; draws votes, blocked cells, the graph and the scan."""

    def __init__(self, world, frames: list[MappingFrame]):
        if not frames:
            raise ValueError("mapping_replay_panel needs at least one MappingFrame; record some")
        self.world, self.frames = world, list(frames)
        self.frame = _slider("frame", 0, 0, len(frames) - 1, 1, kind=widgets.IntSlider)
        self.play = widgets.Play(value=0, min=0, max=len(frames) - 1, interval=300)
        widgets.jslink((self.play, "value"), (self.frame, "value"))
        super().__init__([widgets.HBox([self.play, self.frame])], figsize=(6.4, 5.2))
        self._observe(self.frame)
        self.update()

    @property
    def current(self) -> MappingFrame:
        return self.frames[self.frame.value]

    def update(self) -> None:
        f = self.current
        self.fig.clear()
        ax = self.fig.add_subplot()
        plot_known_map(f, ax=ax, world=self.world)
        if len(f.hits):
            ax.scatter(f.hits[:, 0], f.hits[:, 1], s=2, color="#00a0c0", zorder=6, gid="hits")
        x, y, yaw = f.pose
        r = 0.27 * self.world.cell_size
        ax.add_patch(_disc(x, y, r))
        ax.plot([x, x + r * math.cos(yaw)], [y, y + r * math.sin(yaw)], color="w", zorder=8)
        self.label.value = (
            f"t = {f.t:.1f} s &nbsp; {len(f.blocked)} cells blocked &nbsp; "
            f"{f.graph.number_of_nodes()} graph vertices &nbsp; {len(f.hits)} hit points"
        )
        self._render()


def _disc(x, y, r):
    return Circle((x, y), r, color="#8e44ad", zorder=7, gid="robot")


def mapping_replay_panel(world, frames: list[MappingFrame]) -> MappingReplayPanel:
    """A time slider (and play button) over recorded known-map frames.

    Parameters
    ----------
    world : GridWorld
        Drawn underneath (true obstacles dashed, waypoints).
    frames : list of MappingFrame
        E.g. one per control tick, from :meth:`MappingFrame.capture`.

    Returns
    -------
    MappingReplayPanel
        ``.frame`` (IntSlider), ``.current`` (the frame shown), ``.label``, ``.fig``.

    Examples
    --------
    >>> from mwnav.viz.widgets import MappingFrame, mapping_replay_panel
    >>> world = mwnav.GridWorld(3, (0, 0), (2, 2), [], [(1, 1)])
    >>> known = mwnav.KnownMap(3, protected=[(0, 0), (2, 2)])
    >>> frames = [MappingFrame.capture(0.0, (0.5, 0.5, 0.0), known)]
    >>> _ = known.block([(1, 1)])
    >>> frames.append(MappingFrame.capture(1.0, (0.5, 0.5, 0.0), known))
    >>> panel = mapping_replay_panel(world, frames)
    >>> panel.frame.value = 1
    >>> panel.current.blocked
    frozenset({(1, 1)})
    """
    return MappingReplayPanel(world, frames)


# --- 03: Algorithm 2 on two dials ---------------------------------------------------------------
@dataclass(frozen=True)
class YawFix:
    """What Algorithm 2 did to one pair of yaws, and which way the robot turns.

    ``naive_turn`` is the error ``yaw_ref - yaw_cur`` a controller would close without the fix;
    ``turn`` is the error after it (positive: counter-clockwise).
    """

    yaw_cur: float
    yaw_ref: float
    fixed_cur: float
    fixed_ref: float
    naive_turn: float
    turn: float
    branch: str

    @property
    def direction(self) -> str:
        if abs(self.turn) < 1e-12:
            return "none"
        return "counter-clockwise" if self.turn > 0 else "clockwise"


class YawDialsPanel(_Panel):
    """Two sliders (current and reference yaw); a dial shows the turn with and without the fix."""

    def __init__(self, yaw_cur: float, yaw_ref: float):
        self.yaw_cur = _slider("current yaw (rad)", yaw_cur, -math.pi, math.pi, 0.01)
        self.yaw_ref = _slider("reference yaw (rad)", yaw_ref, -math.pi, math.pi, 0.01)
        super().__init__([self.yaw_cur, self.yaw_ref], figsize=(4.2, 4.2))
        self.result: YawFix | None = None
        self._observe(self.yaw_cur, self.yaw_ref)
        self.update()

    def update(self) -> None:
        cur, ref = float(self.yaw_cur.value), float(self.yaw_ref.value)
        fixed_cur, fixed_ref = fix_yaw(cur, ref)
        if fixed_cur != cur:
            branch = "lines 1-4: the reference sits on +-pi, so the current yaw moves a full turn"
        elif fixed_ref != ref:
            branch = "lines 5-10: opposite signs more than pi apart, so the reference moves a turn"
        else:
            branch = "no fix needed: the plain difference is already the short way"
        self.result = r = YawFix(cur, ref, fixed_cur, fixed_ref, ref - cur, fixed_ref - fixed_cur,
                                 branch)  # fmt: skip
        self.fig.clear()
        ax = self.fig.add_subplot(projection="polar")
        ax.set_yticks([])
        ax.set_ylim(0, 1.25)
        for yaw, colour, name in ((cur, "#8e44ad", "current"), (ref, "#d62020", "reference")):
            ax.annotate("", xy=(yaw, 1.0), xytext=(0, 0), gid=name,
                        arrowprops=dict(arrowstyle="-|>", color=colour, lw=2))  # fmt: skip
        for start, delta, radius, style, gid in (
            (cur, r.naive_turn, 0.55, dict(color="0.55", linestyle="--"), "naive-arc"),
            (cur, r.turn, 0.8, dict(color="#1a9e1a", linewidth=2.5), "fixed-arc"),
        ):
            theta = start + np.linspace(0, delta, 60)
            ax.plot(theta, np.full_like(theta, radius), gid=gid, **style)
        ax.set_title("purple: robot, red: reference\ngrey dashed: without Algorithm 2, "
                     "green: with it", fontsize=8)  # fmt: skip
        self.label.value = (
            f"without the fix the controller turns {abs(r.naive_turn):.2f} rad "
            f"{'counter-clockwise' if r.naive_turn > 0 else 'clockwise'}; with Algorithm 2 "
            f"(yaw_cur={fixed_cur:.3f}, yaw_ref={fixed_ref:.3f}) it turns {abs(r.turn):.2f} rad "
            f"<b>{r.direction}</b>.<br>{branch}"
        )
        self._render()


def yaw_dials_panel(yaw_cur: float = math.pi, yaw_ref: float = -math.pi / 2) -> YawDialsPanel:
    """Algorithm 2 (:func:`mwnav.fix_yaw`) with two sliders, as dials.

    Returns
    -------
    YawDialsPanel
        ``.yaw_cur``, ``.yaw_ref`` (FloatSliders, rad), ``.result`` (:class:`YawFix`), ``.label``.

    Examples
    --------
    >>> from mwnav.viz.widgets import yaw_dials_panel
    >>> panel = yaw_dials_panel()  # the paper's example: at pi, asked for -pi/2
    >>> panel.result.direction, round(panel.result.turn, 4)
    ('counter-clockwise', 1.5708)
    >>> panel.yaw_cur.value, panel.yaw_ref.value = 0.5, -0.5
    >>> panel.result.direction
    'clockwise'
    """
    return YawDialsPanel(yaw_cur, yaw_ref)


# --- 03: resolution and the corrective turn ---------------------------------------------------
class PathResolutionPanel(_Panel):
    """Sliders for the fixed and adaptive resolutions of one cell path (Fig. 3)."""

    def __init__(self, cells, cell_size: float):
        self.cells, self.cell_size = list(cells), cell_size
        base = PathConfig()
        self.adaptive = widgets.Checkbox(value=True, description="adaptive resolution")
        self.resolution = _slider("resolution", base.resolution, 0, 12, 1, kind=widgets.IntSlider)
        self.turn_resolution = _slider("turn resolution", base.turn_resolution, 0, 12, 1,
                                       kind=widgets.IntSlider)  # fmt: skip
        self.straight_resolution = _slider("straight resolution", base.straight_resolution, 0,
                                           12, 1, kind=widgets.IntSlider)  # fmt: skip
        controls = [self.adaptive, self.resolution, self.turn_resolution, self.straight_resolution]
        super().__init__(controls, figsize=(5.6, 4.6))
        self.path = None
        self._observe(*controls)
        self.update()

    def update(self) -> None:
        config = PathConfig(resolution=self.resolution.value,
                            turn_resolution=self.turn_resolution.value,
                            straight_resolution=self.straight_resolution.value)  # fmt: skip
        self.path = build_reference_path(self.cells, cell_size=self.cell_size, config=config,
                                         adaptive=self.adaptive.value)  # fmt: skip
        self.fig.clear()
        plot_reference_path(self.path, ax=self.fig.add_subplot(), cell_size=self.cell_size)
        kind = "adaptive" if self.adaptive.value else "fixed"
        self.label.value = (f"{kind} resolution: {len(self.path)} points for "
                            f"{len(self.cells)} cells ({self.path.length:.1f} m)")  # fmt: skip
        self._render()


def path_resolution_panel(cells, *, cell_size: float = 1.0) -> PathResolutionPanel:
    """Fixed vs adaptive resolution of a cell path, with sliders (Fig. 3).

    Returns
    -------
    PathResolutionPanel
        ``.adaptive`` (Checkbox), ``.resolution``, ``.turn_resolution``,
        ``.straight_resolution`` (IntSliders), ``.path`` (the ReferencePath drawn), ``.label``.

    Examples
    --------
    >>> from mwnav.viz.widgets import path_resolution_panel
    >>> panel = path_resolution_panel([(0, 0), (1, 0), (2, 0)])
    >>> panel.adaptive.value, panel.resolution.value = False, 3
    >>> len(panel.path)  # 2 segments of 3 + 1 points, and the last cell
    9
    """
    return PathResolutionPanel(cells, cell_size)


class CorrectiveTurnPanel(_Panel):
    """Slide the robot along an L-shaped path; see which reference points the MPC is given."""

    def __init__(self, cells, cell_size: float, horizon: int):
        self.horizon = horizon
        self.path = build_reference_path(cells, cell_size=cell_size, adaptive=False)
        self.distance = _slider("robot along path (m)", 0.0, 0.0, round(self.path.length, 2), 0.05)
        self.turn_correction = widgets.Checkbox(value=True, description="turn correction")
        self.threshold = _slider("threshold (m)", PathConfig().turn_threshold, 0.05, 2.0, 0.01)
        super().__init__([self.distance, self.turn_correction, self.threshold], figsize=(5, 4.6))
        self.window: np.ndarray | None = None
        self._observe(self.distance, self.turn_correction, self.threshold)
        self.update()

    def update(self) -> None:
        p = self.path
        s = float(self.distance.value)
        k = min(int(np.searchsorted(p.arc, s, side="right")) - 1, len(p) - 1)
        pose = (*p.points[k], float(p.yaw[k]))
        start = nearest_index(p, pose[:2], min_index=k)
        self.window = w = reference_window(p, pose, self.horizon, start_index=start,
                                           turn_correction=self.turn_correction.value,
                                           threshold=self.threshold.value)  # fmt: skip
        self.fig.clear()
        ax = self.fig.add_subplot()
        plot_reference_path(p, ax=ax, cell_size=p.cell_size, color="0.7", label="path")
        ax.plot(w[:, 0], w[:, 1], "o-", color="#1f4fe0", ms=5, zorder=6, gid="window",
                label=f"window ({len(np.unique(w[:, :2], axis=0))} distinct points)")  # fmt: skip
        ax.add_patch(_disc(pose[0], pose[1], 0.27 * p.cell_size))
        ax.legend(fontsize=8, loc="best")
        turns = p.turn_indices[p.turn_indices >= start]
        if turns.size and turns[0] >= start + self.horizon:
            self.label.value = "the next turn is beyond the horizon: nothing to filter yet"
        elif turns.size:
            d = math.dist(pose[:2], p.points[turns[0]])
            if not self.turn_correction.value:
                state = "filter off: the window goes round the turn (the MPC will cut it)"
            elif d > self.threshold.value:
                state = f"farther than {self.threshold.value:.2f} m: points after the turn hidden"
            else:
                state = "within the threshold: the window goes round the turn"
            self.label.value = f"{d:.2f} m to the next turning point; {state}"
        else:
            self.label.value = "past the last turn: the window is the rest of the path"
        self._render()


def corrective_turn_panel(cells, *, cell_size: float = 1.0, horizon: int = 20):
    """The corrective-turn filter of Section IV-E3 on a cell path, with a slider for the robot.

    Returns
    -------
    CorrectiveTurnPanel
        ``.distance`` (FloatSlider, m along the path), ``.turn_correction`` (Checkbox),
        ``.threshold`` (FloatSlider, m), ``.window`` ((horizon, 3) array given to the MPC).

    Examples
    --------
    >>> from mwnav.viz.widgets import corrective_turn_panel
    >>> panel = corrective_turn_panel([(0, 0), (1, 0), (2, 0), (2, 1)], horizon=16)
    >>> panel.window[-1, :2].tolist()  # far from the corner: the window ends there
    [2.5, 0.5]
    >>> panel.turn_correction.value = False
    >>> bool(panel.window[-1, 1] > 0.5)
    True
    """
    return CorrectiveTurnPanel(cells, cell_size, horizon)


# --- 04: single vs multiple shooting ------------------------------------------------------------
@dataclass(frozen=True)
class ShootingStats:
    """One transcription at one horizon, tracking a path for a few ticks from the same pose.

    ``prediction`` is the first (cold) solve's predicted states, (N+1, 3); ``first_control`` its
    ``(v, w)``; ``solve_ms`` the median wall-clock ms per solve over the warm-started ticks;
    ``iterations`` the solver's iterations per tick (the first one cold); ``build_s`` the seconds
    spent building the NLP.
    """

    shooting: str
    horizon: int
    prediction: np.ndarray
    first_control: tuple[float, float]
    solve_ms: float
    iterations: tuple[int, ...]
    build_s: float


def track(path, pose, config: MPCConfig, *, ticks: int, speed: float) -> ShootingStats:
    """Run ``ticks`` MPC ticks along ``path`` on the kinematic model (no simulator, no map)."""
    mpc = MPC(config)
    x = np.asarray(pose, dtype=float)
    N, progress = config.horizon, 0
    prediction, first, times, iterations = None, None, [], []
    for _ in range(ticks):
        progress = nearest_index(path, x[:2], min_index=progress)
        window = reference_window(path, x, N, start_index=progress, turn_correction=False)
        sol = mpc.solve(x, window, np.tile([speed, 0.0], (N, 1)))
        if prediction is None:
            prediction, first = sol.x, sol.command
        else:
            times.append(sol.solve_time)
        iterations.append(sol.iterations)
        x = step(x, sol.u[0], config.dt, config.integrator)
    solve_ms = 1e3 * float(np.median(times)) if times else float("nan")
    return ShootingStats(config.shooting, N, prediction, first, solve_ms, tuple(iterations),
                         mpc.build_time)  # fmt: skip


class ShootingPanel(_Panel):
    """A horizon slider; both transcriptions solve the same problem at that horizon."""

    def __init__(self, path, pose, config: MPCConfig, ticks: int, speed: float, horizons):
        self.path, self.pose, self.config = path, tuple(pose), config
        self.ticks, self.speed = ticks, speed
        lo, hi, stride = horizons
        self.horizon = _slider("horizon N", config.horizon, lo, hi, stride, kind=widgets.IntSlider)
        super().__init__([self.horizon], figsize=(6.4, 4.4))
        self._cache: dict[tuple[str, int], ShootingStats] = {}
        self.stats: dict[str, ShootingStats] = {}
        self._observe(self.horizon)
        self.update()

    def run(self, shooting: str, horizon: int) -> ShootingStats:
        """The statistics of one transcription at one horizon (cached: a rebuild takes time)."""
        key = (shooting, horizon)
        if key not in self._cache:
            cfg = MPCConfig(**{**vars(self.config), "horizon": horizon, "shooting": shooting})
            self._cache[key] = track(self.path, self.pose, cfg, ticks=self.ticks, speed=self.speed)
        return self._cache[key]

    def update(self) -> None:
        N = int(self.horizon.value)
        self.stats = {s: self.run(s, N) for s in ("single", "multiple")}
        self.fig.clear()
        ax = self.fig.add_subplot()
        plot_reference_path(self.path, ax=ax, cell_size=self.path.cell_size, color="0.7",
                            label="reference path")  # fmt: skip
        for (name, st), style in zip(self.stats.items(), ("-", "--"), strict=True):
            ax.plot(st.prediction[:, 0], st.prediction[:, 1], style, linewidth=2, gid=name,
                    label=f"{name} shooting: predicted x(1..{N})")  # fmt: skip
        ax.legend(fontsize=8, loc="best")
        rows = "".join(
            f"<tr><td>{st.shooting}</td><td>{st.solve_ms:.2f}</td>"
            f"<td>{np.mean(st.iterations[1:] or st.iterations):.1f}</td>"
            f"<td>{st.iterations[0]}</td><td>{st.build_s * 1e3:.0f}</td></tr>"
            for st in self.stats.values()
        )
        self.label.value = (
            f"<table><tr><th>N = {N}</th><th>ms / solve (warm)</th><th>iterations (warm)</th>"
            f"<th>iterations (cold)</th><th>build ms</th></tr>{rows}</table>"
        )
        self._render()


def shooting_panel(path, *, pose=None, config: MPCConfig | None = None, ticks: int = 6,
                   speed: float = 0.6, horizons=(5, 40, 5)) -> ShootingPanel:  # fmt: skip
    """Single vs multiple shooting on the same tracking problem, with a horizon slider.

    Parameters
    ----------
    path : ReferencePath
        The path to track.
    pose : (x, y, yaw), optional
        Where the robot starts (default: the path's first point and yaw).
    config : MPCConfig, optional
        Everything but ``horizon`` and ``shooting``, which the panel sets.
    ticks : int
        MPC ticks per transcription and horizon (on the kinematic model).
    speed : float
        The reference speed ``u_ref`` (m/s).
    horizons : (lo, hi, step)
        The slider's range.

    Returns
    -------
    ShootingPanel
        ``.horizon`` (IntSlider), ``.stats`` (``{"single": ShootingStats, "multiple": ...}``).

    Examples
    --------
    >>> from mwnav.viz.widgets import shooting_panel
    >>> path = mwnav.build_reference_path([(0, 0), (1, 0), (2, 0)])
    >>> config = mwnav.MPCConfig(horizon=5)
    >>> panel = shooting_panel(path, ticks=2, horizons=(5, 10, 5), config=config)
    >>> panel.stats["multiple"].prediction.shape
    (6, 3)
    """
    if pose is None:
        pose = (*path.points[0], float(path.yaw[0]))
    return ShootingPanel(path, pose, config or MPCConfig(), ticks, speed, horizons)


# --- 02: accuracy and computation of the probabilistic method (Fig. 6 in small) -----------------
@dataclass(frozen=True)
class OrderingPoint:
    """The probabilistic method at one gamma on a few worlds with N tour points.

    ``accuracy``: share of runs whose cost equals the optimum (within 1e-9); ``computation``: mean
    orders examined relative to the whole space, ``(N - 2)!``; ``ms``: mean wall-clock ms per call.
    """

    n: int
    gamma: float
    accuracy: float
    computation: float
    ms: float


class OrderingPanel(_Panel):
    """Sliders for gamma and the number of tour points; Fig. 6's two curves, live."""

    def __init__(self, n, gamma, n_range, worlds, repeats, gammas, seed):
        self.worlds, self.repeats, self.gammas, self.seed = worlds, repeats, tuple(gammas), seed
        self.n_waypoints = _slider("waypoints N (start, goal incl.)", n, *n_range, 1,
                                   kind=widgets.IntSlider)  # fmt: skip
        self.gamma = _slider("gamma", gamma, 1.0, max(self.gammas), 0.1)
        super().__init__([self.n_waypoints, self.gamma], figsize=(6.4, 4.0))
        self._instances: dict[int, list] = {}
        self._points: dict[tuple[int, float], OrderingPoint] = {}
        self.point: OrderingPoint | None = None
        self._observe(self.n_waypoints, self.gamma)
        self.update()

    def instances(self, n: int) -> list:
        """``(start, waypoints, goal, optimum)`` of the panel's worlds with ``n`` tour points."""

        if n not in self._instances:
            rows = []
            for k in range(self.worlds):
                w = GridWorld.random(self.seed + k, n_waypoints=n - 2)
                best = ordering.exact(w.start, list(w.waypoints), w.goal).cost
                rows.append((w.start, list(w.waypoints), w.goal, best))
            self._instances[n] = rows
        return self._instances[n]

    def evaluate(self, n: int, gamma: float) -> OrderingPoint:
        """Run the probabilistic method ``repeats`` times on each world (cached per n, gamma)."""

        key = (n, round(float(gamma), 6))
        if key not in self._points:
            hits, share, seconds, runs = 0, 0.0, 0.0, 0
            space = math.factorial(n - 2)
            for k, (start, waypoints, goal, best) in enumerate(self.instances(n)):
                for r in range(self.repeats):
                    rng = np.random.default_rng([self.seed, n, k, r])
                    tic = time.perf_counter()
                    res = ordering.probabilistic(start, waypoints, goal, gamma=gamma, rng=rng)
                    seconds += time.perf_counter() - tic
                    hits += res.cost <= best + 1e-9
                    share += res.examined / space
                    runs += 1
            self._points[key] = OrderingPoint(n, float(gamma), hits / runs, share / runs,
                                              1e3 * seconds / runs)  # fmt: skip
        return self._points[key]

    def update(self) -> None:
        n, gamma = int(self.n_waypoints.value), float(self.gamma.value)
        curve = [self.evaluate(n, g) for g in self.gammas]
        self.point = pt = self.evaluate(n, gamma)
        self.fig.clear()
        ax = self.fig.add_subplot()
        g = [c.gamma for c in curve]
        ax.plot(g, [100 * c.accuracy for c in curve], "o-", color="C0", gid="accuracy",
                label="accuracy (%)")  # fmt: skip
        ax.plot(g, [100 * c.computation for c in curve], "o:", color="C1", gid="computation",
                label="orders examined (% of gamma = 1)")  # fmt: skip
        ax.axvline(gamma, color="0.5", linewidth=1, gid="gamma")
        ax.plot([gamma, gamma], [100 * pt.accuracy, 100 * pt.computation], "ks", ms=6)
        title = f"probabilistic method, N = {n}: {math.factorial(n - 2)} orders in all"
        ax.set(xlabel="gamma", ylabel="%", ylim=(-5, 105), title=title)
        ax.legend(fontsize=8, loc="center right")
        self.label.value = (
            f"gamma = {gamma:.2f}: accuracy {100 * pt.accuracy:.0f} % over {self.worlds} worlds x "
            f"{self.repeats} runs, {100 * pt.computation:.1f} % of the orders examined, "
            f"{pt.ms:.2f} ms per call"
        )
        self._render()


def ordering_panel(*, n: int = 8, gamma: float = 2.0, n_range=(4, 9), worlds: int = 5,
                   repeats: int = 4, gammas=(1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0),
                   seed: int = 0) -> OrderingPanel:  # fmt: skip
    """Fig. 6 in small: the probabilistic method's accuracy and computation against gamma.

    ``n`` counts every point of the tour, start and goal included (the paper's reading, see
    :mod:`mwnav.experiments.table2`), so there are ``(n - 2)!`` orders. Each point of the curves
    runs the method ``repeats`` times on each of ``worlds`` random paper worlds.

    Returns
    -------
    OrderingPanel
        ``.gamma`` (FloatSlider), ``.n_waypoints`` (IntSlider), ``.point`` (:class:`OrderingPoint`
        at the current values), ``.evaluate(n, gamma)``.

    Examples
    --------
    >>> from mwnav.viz.widgets import ordering_panel
    >>> panel = ordering_panel(n=5, worlds=1, repeats=1, gammas=(1.0, 3.0))
    >>> panel.gamma.value = 3.0
    >>> panel.point.computation  # ceil(3! / 3) of the 3! orders
    0.3333...
    """
    return OrderingPanel(n, gamma, n_range, worlds, repeats, gammas, seed)


# --- 05 and 06: closed-loop runs (on an explicit Run button only) --------------------------------
def _metrics_html(result) -> str:
    m = result.metrics
    rows = [
        ("success", m.success),
        ("reached", f"{len(m.reached)} / {len(result.world.waypoints) + 1}"),
        ("unreachable", ", ".join(map(str, m.unreachable)) or "none"),
        ("collisions", m.collisions), ("cross-track error RMS", f"{m.cte_rms:.3f} m"),
        ("jerk, eq. 15-16 (lin / ang)", f"{m.jerk_linear:.4f} / {m.jerk_angular:.4f}"),
        ("jerk, m/s^3 / rad/s^3", f"{m.jerk_linear_true:.2f} / {m.jerk_angular_true:.2f}"),
        ("traversal time", f"{m.traversal_time:.1f} s"),
        ("control rate", f"{m.control_hz:.0f} Hz ({m.realtime_factor:.1f}x real time)"),
    ]  # fmt: skip
    return "<table>" + "".join(f"<tr><td>{k}</td><td>{v}</td></tr>" for k, v in rows) + "</table>"


def _features(panel):
    return Features(adaptive_resolution=panel.adaptive_resolution.value,
                    turn_correction=panel.turn_correction.value,
                    adaptive_weights=panel.adaptive_weights.value)  # fmt: skip


def _feature_boxes(panel, features) -> list[widgets.Widget]:
    panel.adaptive_resolution = widgets.Checkbox(value=features.adaptive_resolution,
                                                 description="adaptive resolution")  # fmt: skip
    panel.turn_correction = widgets.Checkbox(value=features.turn_correction,
                                             description="turn correction")  # fmt: skip
    panel.adaptive_weights = widgets.Checkbox(value=features.adaptive_weights,
                                              description="adaptive weights")  # fmt: skip
    return [panel.adaptive_resolution, panel.turn_correction, panel.adaptive_weights]


class AdaptivePanel(_Panel):
    """Feature toggles and Q, R sliders; Run drives one mission and overlays it on the last one."""

    def __init__(self, world, features, mpc: MPCConfig, max_time: float):
        self.world, self.mpc, self.max_time = world, mpc, max_time
        boxes = _feature_boxes(self, features)
        qx, _, qyaw = mpc.Q
        rv, rw = mpc.R
        self.q_xy = _slider("Q x, y", qx, 0.0, 50.0, 0.5)
        self.q_yaw = _slider("Q yaw", qyaw, 0.0, 20.0, 0.1)
        self.r_v = _slider("R v", rv, 0.0, 5.0, 0.05)
        self.r_w = _slider("R w", rw, 0.0, 2.0, 0.01)
        self.run_button = widgets.Button(description="Run", button_style="primary")
        self.run_button.on_click(lambda _button: self.run())
        controls = [widgets.HBox(boxes), widgets.HBox([self.q_xy, self.q_yaw]),
                    widgets.HBox([self.r_v, self.r_w]), self.run_button]  # fmt: skip
        super().__init__(controls, figsize=(6.4, 5.2))
        #: (MissionResult, Features, MPCConfig) of the previous and the current run
        self.runs: list[tuple] = []
        self.label.value = "set the switches and weights, then press Run"

    @property
    def config(self) -> MPCConfig:
        """The MPC settings the sliders describe (Q and R are unused with adaptive weights)."""
        return MPCConfig(**{**vars(self.mpc), "Q": (self.q_xy.value, self.q_xy.value,
                                                    self.q_yaw.value),
                            "R": (self.r_v.value, self.r_w.value)})  # fmt: skip

    @property
    def result(self):
        """The MissionResult of the last run (None before the first)."""
        return self.runs[-1][0] if self.runs else None

    @property
    def previous(self):
        """The MissionResult of the run before it (None until there are two)."""
        return self.runs[-2][0] if len(self.runs) > 1 else None

    def run(self):
        """Drive one mission with the current settings; returns the MissionResult."""

        features, config = _features(self), self.config
        result = simulate(self.world, features=features, mpc=config, max_time=self.max_time)
        self.runs = [*self.runs[-1:], (result, features, config)]
        self.update()
        return result

    def update(self) -> None:
        if not self.runs:
            return

        self.fig.clear()
        ax = self.fig.add_subplot()
        plot_world(self.world, ax=ax, legend=False)
        for k, pts in enumerate(self.result.paths):
            ax.plot(pts[:, 0], pts[:, 1], ":", color="#e0b000", lw=2,
                    label="reference (A* path)" if k == 0 else None)  # fmt: skip
        styles = [("current", "#1f4fe0"), ("previous", "#d62020")][: len(self.runs)][::-1]
        for (res, features, _), (gid, colour) in zip(self.runs, styles, strict=True):
            label = f"{gid} run ({features.label}): CTE {res.metrics.cte_rms:.3f} m"
            ax.plot(res.trajectory.x, res.trajectory.y, "-", color=colour, lw=2, gid=gid,
                    label=label)  # fmt: skip
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1))
        _, features, config = self.runs[-1]
        weights = f"Q, R = {config.weights}"
        if features.adaptive_weights:
            weights = "adaptive weight schedule (the Q, R sliders are unused)"
        self.label.value = f"<b>{features.label}</b>, {weights}" + _metrics_html(self.result)
        self._render()


def adaptive_panel(world, *, features=None, mpc: MPCConfig | None = None,
                   max_time: float = 60.0) -> AdaptivePanel:  # fmt: skip
    """Table I's switches and the MPC weights on one world; Run overlays a run on the previous one.

    Returns
    -------
    AdaptivePanel
        ``.adaptive_resolution``, ``.turn_correction``, ``.adaptive_weights`` (Checkboxes),
        ``.q_xy``, ``.q_yaw``, ``.r_v``, ``.r_w`` (FloatSliders), ``.run()`` (also the Run
        button), ``.result`` and ``.previous`` (MissionResults), ``.config`` (the MPCConfig).

    Examples
    --------
    >>> from mwnav.viz.widgets import adaptive_panel
    >>> panel = adaptive_panel(mwnav.GridWorld(3, (0, 0), (2, 2), [], [(1, 1)]))
    >>> panel.q_yaw.value = 2.5
    >>> panel.config.Q[2], panel.result is None  # nothing runs until Run is pressed
    (2.5, True)
    """

    return AdaptivePanel(world, features or Features(), mpc or MPCConfig(), max_time)


class MissionPanel(_Panel):
    """World seed, features, method and gamma; Run simulates and shows plot, metrics and 3-D."""

    METHODS = ("exact", "best_cost", "probabilistic", "greedy")

    def __init__(self, seed, method, gamma, features, max_time, world_options, animation):
        self.max_time, self.world_options = max_time, dict(world_options)
        self.seed = widgets.BoundedIntText(value=seed, min=0, max=10**9, description="world seed")
        boxes = _feature_boxes(self, features)
        self.method = widgets.Dropdown(options=self.METHODS, value=method, description="method")
        self.gamma = _slider("gamma", gamma, 1.0, 8.0, 0.1)
        self.show_animation = widgets.Checkbox(value=animation, description="3-D animation")
        self.run_button = widgets.Button(description="Run", button_style="primary")
        self.run_button.on_click(lambda _button: self.run())
        self.animation = widgets.HTML()
        controls = [widgets.HBox([self.seed, self.method, self.gamma]), widgets.HBox(boxes),
                    widgets.HBox([self.show_animation, self.run_button])]  # fmt: skip
        super().__init__(controls, figsize=(7.0, 5.2))
        self.children = (*self.children, self.animation)
        self.result = None
        self.label.value = "pick a world and the settings, then press Run"

    def world(self):
        """The random paper world of the current seed."""

        return GridWorld.random(int(self.seed.value), **self.world_options)

    def run(self):
        """Simulate one mission with the current settings; returns the MissionResult."""

        self.label.value = "running..."
        self.result = r = simulate(self.world(), features=_features(self), method=self.method.value,
                                   gamma=float(self.gamma.value), seed=int(self.seed.value),
                                   max_time=self.max_time)  # fmt: skip
        self.fig.clear()
        plot_mission(r, ax=self.fig.add_subplot())
        self.label.value = (f"<b>seed {self.seed.value}, {_features(self).label}, "
                            f"{self.method.value}</b>" + _metrics_html(r))  # fmt: skip
        self.animation.value = show_html(mission_html(r)).data if self.show_animation.value else ""
        self._render()
        return r


def mission_panel(*, seed: int = 0, method: str = "exact", gamma: float = 2.0, features=None,
                  max_time: float = 600.0, world_options=None,
                  animation: bool = True) -> MissionPanel:  # fmt: skip
    """The whole closed loop on a random paper world, on a Run button.

    Parameters
    ----------
    seed, method, gamma, features
        Initial values of the controls.
    max_time : float
        Simulated seconds before a mission is stopped.
    world_options : dict, optional
        Passed to ``GridWorld.random`` (``size``, ``n_waypoints``, ``n_obstacles``): small worlds
        for quick runs and tests.
    animation : bool
        Initially show the meshcat animation (offline HTML in an iframe, no server).

    Returns
    -------
    MissionPanel
        ``.seed``, ``.method``, ``.gamma``, the three feature Checkboxes, ``.show_animation``,
        ``.run()`` (also the Run button), ``.result`` (MissionResult), ``.animation`` (HTML).

    Examples
    --------
    >>> from mwnav.viz.widgets import mission_panel
    >>> small = {"size": 5, "n_waypoints": 2, "n_obstacles": (3, 5)}
    >>> panel = mission_panel(seed=7, world_options=small)
    >>> panel.world() == mwnav.GridWorld.random(7, **small), panel.result is None
    (True, True)
    """

    return MissionPanel(seed, method, gamma, features or Features(), max_time,
                        world_options or {}, animation)  # fmt: skip

"""Panels for what the planner knows and decides: the known map over time (notebook 01) and the
waypoint order of the probabilistic method against gamma (notebook 02, Fig. 6 in small).

Re-exported by :mod:`mwnav.viz.widgets`; see :mod:`mwnav.viz.panels_base` for how a panel works.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import ipywidgets as widgets
import networkx as nx
import numpy as np

from mwnav import ordering
from mwnav.viz.panels_base import Panel, disc, slider
from mwnav.viz.plots import plot_known_map
from mwnav.world import GridWorld

__all__ = [
    "MappingFrame",
    "MappingReplayPanel",
    "OrderingPanel",
    "OrderingPoint",
    "mapping_replay_panel",
    "ordering_panel",
]


PLAY_MIN_MS = 300  # the fastest replay step (ms), whatever the machine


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
    log_odds : (size, size) float ndarray or None
        The occupancy evidence per cell (hits raise it, rays passing through lower it), when the
        map keeps it.
    """

    t: float
    pose: tuple[float, float, float]
    votes: np.ndarray
    blocked: frozenset
    graph: nx.Graph
    hits: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    log_odds: np.ndarray | None = None

    @classmethod
    def capture(cls, t: float, pose, known_map, xs=(), ys=()) -> MappingFrame:
        """Snapshot ``known_map`` (a :class:`mwnav.mapping.KnownMap`) and one scan's points."""
        pts = np.column_stack([np.asarray(xs, float).ravel(), np.asarray(ys, float).ravel()])
        pts = pts[np.all(np.isfinite(pts), axis=1)]
        odds = getattr(known_map, "log_odds", None)
        return cls(float(t), tuple(float(p) for p in pose), np.array(known_map.votes),
                   frozenset(known_map.blocked), known_map.graph.copy(), pts,
                   None if odds is None else np.array(odds))  # fmt: skip


class MappingReplayPanel(Panel):
    """A slider over the recorded frames: the evidence, blocked cells, the graph and the scan."""

    def __init__(self, world, frames: list[MappingFrame]):
        if not frames:
            raise ValueError("mapping_replay_panel needs at least one MappingFrame; record some")
        self.world, self.frames = world, list(frames)
        # One colour scale for the whole replay: the range of every frame's evidence.
        evidence = [f.votes if f.log_odds is None else f.log_odds for f in self.frames]
        self.limits = (float(min(e.min() for e in evidence)), float(max(e.max() for e in evidence)))
        self.frame = slider("frame", 0, 0, len(frames) - 1, 1, kind=widgets.IntSlider)
        self.play = widgets.Play(value=0, min=0, max=len(frames) - 1, interval=PLAY_MIN_MS)
        widgets.jslink((self.play, "value"), (self.frame, "value"))
        super().__init__([widgets.HBox([self.play, self.frame])], figsize=(6.4, 5.2))
        self._primary(self.frame)
        self._observe(self.frame)
        tic = time.perf_counter()
        self.update()
        self.pace(time.perf_counter() - tic)

    def pace(self, draw_seconds: float) -> int:
        """Set Play's step to at least 1.5 draws (ms; returned), so that frames never queue up.

        A step shorter than a draw piles value changes up in the kernel: the replay lags behind
        and goes on drawing long after Stop. The first draw measures it (it is the slowest).
        """
        ms = max(PLAY_MIN_MS, 50 * math.ceil(1.5 * 1e3 * float(draw_seconds) / 50))
        self.play.interval = int(ms)
        return self.play.interval

    @property
    def current(self) -> MappingFrame:
        return self.frames[self.frame.value]

    def update(self) -> None:
        f = self.current
        self.fig.clear()
        ax = self.fig.add_subplot()
        plot_known_map(f, ax=ax, world=self.world, limits=self.limits)
        if len(f.hits):
            ax.scatter(f.hits[:, 0], f.hits[:, 1], s=2, color="#00a0c0", zorder=6, gid="hits")
        x, y, yaw = f.pose
        r = 0.27 * self.world.cell_size
        ax.add_patch(disc(x, y, r))
        ax.plot([x, x + r * math.cos(yaw)], [y, y + r * math.sin(yaw)], color="w", zorder=8)
        self.label.value = (
            f"t = {f.t:.1f} s &nbsp; {len(f.blocked)} cells blocked &nbsp; "
            f"{f.graph.number_of_nodes()} graph vertices &nbsp; {len(f.hits)} hit points"
        )
        self._render()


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


class OrderingPanel(Panel):
    """Sliders for gamma and the number of tour points; Fig. 6's two curves, live."""

    def __init__(self, n, gamma, n_range, worlds, repeats, gammas, seed):
        self.worlds, self.repeats, self.gammas, self.seed = worlds, repeats, tuple(gammas), seed
        self.n_range = tuple(n_range)
        self.n_waypoints = slider("waypoints N (start, goal incl.)", n, *n_range, 1,
                                   kind=widgets.IntSlider)  # fmt: skip
        self.gamma = slider("gamma", gamma, 1.0, max(self.gammas), 0.1)
        super().__init__([self.n_waypoints, self.gamma], figsize=(6.4, 4.0))
        self._primary(self.gamma)
        self._instances: dict[int, list] = {}
        self._points: dict[tuple[int, float], OrderingPoint] = {}
        self.point: OrderingPoint | None = None
        self._observe(self.n_waypoints, self.gamma)
        self.update()

    def site_grid(self) -> dict[str, tuple]:
        """The course site's pictures: every gamma of the curves, N up to two below the shown."""
        n = int(self.n_waypoints.value)
        return {"n_waypoints": tuple(range(max(self.n_range[0], n - 2), n + 1)),
                "gamma": self.gammas}  # fmt: skip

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

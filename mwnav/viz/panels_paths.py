"""Panels for the reference path and its yaw (notebook 03): Algorithm 2 on two dials, the fixed
and adaptive resolutions of a cell path (Fig. 3), and the corrective-turn filter.

Re-exported by :mod:`mwnav.viz.widgets`; see :mod:`mwnav.viz.panels_base` for how a panel works.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import ipywidgets as widgets
import numpy as np

from mwnav.reference.paths import PathConfig, build_reference_path
from mwnav.reference.windows import nearest_index, reference_window
from mwnav.reference.yaw import fix_yaw
from mwnav.viz.panels_base import Panel, disc, slider
from mwnav.viz.plots import plot_reference_path

__all__ = [
    "CorrectiveTurnPanel",
    "PathResolutionPanel",
    "YawDialsPanel",
    "YawFix",
    "corrective_turn_panel",
    "path_resolution_panel",
    "yaw_dials_panel",
]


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


class YawDialsPanel(Panel):
    """Two sliders (current and reference yaw); a dial shows the turn with and without the fix."""

    def __init__(self, yaw_cur: float, yaw_ref: float):
        self.yaw_cur = slider("current yaw (rad)", yaw_cur, -math.pi, math.pi, 0.01)
        self.yaw_ref = slider("reference yaw (rad)", yaw_ref, -math.pi, math.pi, 0.01)
        super().__init__([self.yaw_cur, self.yaw_ref], figsize=(4.2, 4.2))
        self._primary(self.yaw_ref)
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
class PathResolutionPanel(Panel):
    """Sliders for the fixed and adaptive resolutions of one cell path (Fig. 3)."""

    def __init__(self, cells, cell_size: float):
        self.cells, self.cell_size = list(cells), cell_size
        base = PathConfig()
        self.adaptive = widgets.Checkbox(value=True, description="adaptive resolution")
        self.resolution = slider("resolution", base.resolution, 0, 12, 1, kind=widgets.IntSlider)
        self.turn_resolution = slider("turn resolution", base.turn_resolution, 0, 12, 1,
                                       kind=widgets.IntSlider)  # fmt: skip
        self.straight_resolution = slider("straight resolution", base.straight_resolution, 0,
                                           12, 1, kind=widgets.IntSlider)  # fmt: skip
        controls = [self.adaptive, self.resolution, self.turn_resolution, self.straight_resolution]
        super().__init__(controls, figsize=(5.6, 4.6))
        self._primary(self.adaptive)
        self.path = None
        self._observe(*controls)
        self.update()

    def update(self) -> None:
        config = PathConfig(resolution=self.resolution.value,
                            turn_resolution=self.turn_resolution.value,
                            straight_resolution=self.straight_resolution.value)  # fmt: skip
        adaptive = self.adaptive.value
        self._enable(self.resolution, not adaptive, "unused while adaptive resolution is on")
        for control in (self.turn_resolution, self.straight_resolution):
            self._enable(control, adaptive, "used by adaptive resolution only")
        self.path = build_reference_path(self.cells, cell_size=self.cell_size, config=config,
                                         adaptive=self.adaptive.value)  # fmt: skip
        self.fig.clear()
        plot_reference_path(self.path, ax=self.fig.add_subplot(), cell_size=self.cell_size)
        kind = "adaptive" if adaptive else "fixed"
        unused = "resolution" if adaptive else "turn and straight resolution"
        self.label.value = (f"{kind} resolution: {len(self.path)} points for "
                            f"{len(self.cells)} cells ({self.path.length:.1f} m)<br>"
                            f"<i>{unused} unused (greyed out) in this mode</i>")  # fmt: skip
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


class CorrectiveTurnPanel(Panel):
    """Slide the robot along an L-shaped path; see which reference points the MPC is given."""

    def __init__(self, cells, cell_size: float, horizon: int):
        self.horizon = horizon
        self.path = build_reference_path(cells, cell_size=cell_size, adaptive=False)
        self.distance = slider("robot along path (m)", 0.0, 0.0, round(self.path.length, 2), 0.05)
        self.turn_correction = widgets.Checkbox(value=True, description="turn correction")
        self.threshold = slider("threshold (m)", PathConfig().turn_threshold, 0.05, 2.0, 0.01)
        super().__init__([self.distance, self.turn_correction, self.threshold], figsize=(5, 4.6))
        self._primary(self.distance)
        self.window: np.ndarray | None = None
        self._observe(self.distance, self.turn_correction, self.threshold)
        self.update()

    def update(self) -> None:
        p = self.path
        s = float(self.distance.value)
        k = min(int(np.searchsorted(p.arc, s, side="right")) - 1, len(p) - 1)
        # Between path points, not snapped to one: every step of the slider moves the robot.
        nxt = min(k + 1, len(p) - 1)
        frac = (s - p.arc[k]) / (p.arc[nxt] - p.arc[k]) if nxt > k else 0.0
        xy = p.points[k] + min(max(frac, 0.0), 1.0) * (p.points[nxt] - p.points[k])
        pose = (float(xy[0]), float(xy[1]), float(p.yaw[k]))
        start = nearest_index(p, pose[:2], min_index=k)
        self.window = w = reference_window(p, pose, self.horizon, start_index=start,
                                           turn_correction=self.turn_correction.value,
                                           threshold=self.threshold.value)  # fmt: skip
        self.fig.clear()
        ax = self.fig.add_subplot()
        plot_reference_path(p, ax=ax, cell_size=p.cell_size, color="0.7", label="path")
        ax.plot(w[:, 0], w[:, 1], "o-", color="#1f4fe0", ms=5, zorder=6, gid="window",
                label=f"window ({len(np.unique(w[:, :2], axis=0))} distinct points)")  # fmt: skip
        ax.add_patch(disc(pose[0], pose[1], 0.27 * p.cell_size))
        ax.legend(fontsize=8, loc="best")
        turns = p.turn_indices[p.turn_indices >= start]
        # The filter acts only on a turn inside the window; the threshold only when it is on.
        near = bool(turns.size) and turns[0] < start + self.horizon
        idle = "does nothing here: no turn inside the horizon"
        self._enable(self.turn_correction, near, idle)
        self._enable(self.threshold, near and self.turn_correction.value,
                     idle if not near else "unused while turn correction is off")  # fmt: skip
        if turns.size and not near:
            self.label.value = (
                "the next turn is beyond the horizon: nothing to filter yet "
                "(turn correction and threshold greyed out)"
            )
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
            self.label.value = (
                "past the last turn: the window is the rest of the path "
                "(turn correction and threshold greyed out)"
            )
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

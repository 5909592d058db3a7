"""Panels for the controller and the closed loop: single vs multiple shooting (notebook 04), the
adaptive switches and MPC weights (notebook 05) and a whole mission (notebook 06).

The two closed-loop panels run a mission only on their Run button; the shooting panel solves a
few MPC ticks on the kinematic model per horizon (cached). Re-exported by
:mod:`mwnav.viz.widgets`; see :mod:`mwnav.viz.panels_base` for how a panel works.
"""

from __future__ import annotations

from dataclasses import dataclass

import ipywidgets as widgets
import numpy as np

from mwnav.mission import MissionConfig, simulate
from mwnav.mpc import MPC, MPCConfig
from mwnav.navigation.adaptive import Features
from mwnav.reference.windows import nearest_index, reference_window
from mwnav.robot import step
from mwnav.viz.panels_base import (
    Panel,
    feature_boxes,
    features_of,
    metrics_table,
    row,
    slider,
)
from mwnav.viz.plots import plot_reference_path, plot_world

__all__ = [
    "AdaptivePanel",
    "ShootingPanel",
    "ShootingStats",
    "adaptive_panel",
    "run_name",
    "shooting_panel",
    "track",
]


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


class ShootingPanel(Panel):
    """A horizon slider; both transcriptions solve the same problem at that horizon."""

    def __init__(self, path, pose, config: MPCConfig, ticks: int, speed: float, horizons):
        self.path, self.pose, self.config = path, tuple(pose), config
        self.ticks, self.speed = ticks, speed
        lo, hi, stride = horizons
        self.horizon = slider("horizon N", config.horizon, lo, hi, stride, kind=widgets.IntSlider)
        super().__init__([self.horizon], figsize=(6.4, 4.4))
        self._primary(self.horizon)
        self._cache: dict[tuple[str, int], ShootingStats] = {}
        self.stats: dict[str, ShootingStats] = {}
        self._observe(self.horizon)
        self.update()

    def site_grid(self) -> dict[str, tuple]:
        """The course site's pictures: every horizon of the slider."""
        h = self.horizon
        return {"horizon": tuple(range(h.min, h.max + 1, h.step))}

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


# --- 05 and 06: closed-loop runs (on an explicit Run button only) --------------------------------
def run_name(features: Features, config: MPCConfig) -> str:
    """What a run was: its switches in words, and its fixed weights when they were used.

    Two runs that differ only in Q or R get different names; "no features" cannot be misread as
    "no run".
    """
    name = "no features" if features.label == "none" else features.label
    if features.adaptive_weights:
        return name
    (qx, qy, qyaw), (rv, rw) = config.Q, config.R
    return f"{name}, Q {qx:g}/{qy:g}/{qyaw:g}, R {rv:g}/{rw:g}"


class AdaptivePanel(Panel):
    """Feature toggles and Q, R sliders; Run drives one mission and overlays it on the last one."""

    def __init__(self, world, features, mpc: MPCConfig, max_time: float, mission: MissionConfig):
        self.world, self.mpc, self.max_time, self.mission = world, mpc, max_time, mission
        boxes = feature_boxes(self, features)
        qx, _, qyaw = mpc.Q
        rv, rw = mpc.R
        self.q_xy = slider("Q x, y", qx, 0.0, 50.0, 0.5)
        self.q_yaw = slider("Q yaw", qyaw, 0.0, 20.0, 0.1)
        self.r_v = slider("R v", rv, 0.0, 5.0, 0.05)
        self.r_w = slider("R w", rw, 0.0, 2.0, 0.01)
        self.run_button = widgets.Button(description="Run", button_style="primary")
        self.run_button.on_click(lambda _button: self.run())
        controls = [row(*boxes), row(self.q_xy, self.q_yaw), row(self.r_v, self.r_w),
                    self.run_button]  # fmt: skip
        super().__init__(controls, figsize=(6.4, 5.2))
        self._primary(self.turn_correction)
        #: (MissionResult, Features, MPCConfig) of the previous and the current run
        self.runs: list[tuple] = []
        self._site_runs: dict[tuple, tuple] = {}
        self.adaptive_weights.observe(lambda _change: self._weights_in_use(), names="value")
        self._weights_in_use()
        self.label.value = "set the switches and weights, then press Run"

    def _weights_in_use(self) -> None:
        for control in (self.q_xy, self.q_yaw, self.r_v, self.r_w):
            self._enable(control, not self.adaptive_weights.value,
                         "unused while adaptive weights are on")  # fmt: skip

    def site_grid(self) -> dict[str, tuple]:
        """The course site's pictures: the eight combinations of the three switches."""
        both = (False, True)
        return {"adaptive_resolution": both, "turn_correction": both, "adaptive_weights": both}

    def _refresh(self) -> None:
        """One run at the controls' settings, alone in the picture (cached per settings)."""
        features, config = features_of(self), self.config
        key = (features, config.Q, config.R)
        if key not in self._site_runs:
            result = simulate(self.world, features=features, mpc=config, max_time=self.max_time,
                              config=self.mission)  # fmt: skip
            self._site_runs[key] = (result, features, config)
        self.runs = [self._site_runs[key]]
        self.update()

    def _save(self):
        return list(self.runs)

    def _restore(self, saved) -> None:
        self.runs = saved
        if saved:
            self.update()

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

        features, config = features_of(self), self.config
        result = simulate(self.world, features=features, mpc=config, max_time=self.max_time,
                          config=self.mission)  # fmt: skip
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
                    label="A* plans (the first on the empty map)" if k == 0 else None)  # fmt: skip
        styles = [("current", "#1f4fe0"), ("previous", "#d62020")][: len(self.runs)][::-1]
        for (res, features, cfg), (gid, colour) in zip(self.runs, styles, strict=True):
            label = f"{gid} run: {run_name(features, cfg)}; CTE {res.metrics.cte_rms:.3f} m"
            ax.plot(res.trajectory.x, res.trajectory.y, "-", color=colour, lw=2, gid=gid,
                    label=label)  # fmt: skip
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1))
        _, features, config = self.runs[-1]
        weights = f"Q, R = {config.weights}"
        if features.adaptive_weights:
            weights = "adaptive weight schedule (the Q, R sliders are unused)"
        name = "no features" if features.label == "none" else features.label
        self.label.value = f"<b>{name}</b>, {weights}" + metrics_table(self.result)
        self._render()


def adaptive_panel(world, *, features=None, mpc: MPCConfig | None = None, max_time: float = 60.0,
                   config: MissionConfig | None = None) -> AdaptivePanel:  # fmt: skip
    """Table I's switches and the MPC weights on one world; Run overlays a run on the previous one.

    ``config`` is the mission's navigator and simulator (default ``MissionConfig()``; Table I's
    comparisons use ``MissionConfig.paper()``).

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

    return AdaptivePanel(world, features or Features(), mpc or MPCConfig(), max_time,
                         config or MissionConfig())  # fmt: skip

"""The whole closed loop on a Run button (notebook 06): a random paper world, the method, gamma,
the Table I switches, the metrics and the offline 3-D replay. Re-exported by
:mod:`mwnav.viz.widgets`.
"""

from __future__ import annotations

import ipywidgets as widgets

from mwnav.mission import simulate
from mwnav.navigation.adaptive import Features
from mwnav.viz.html import mission_html, show_html
from mwnav.viz.panels_base import (
    Panel,
    checkbox,
    feature_boxes,
    features_of,
    metrics_table,
    row,
    slider,
)
from mwnav.viz.plots import plot_mission
from mwnav.world import GridWorld

__all__ = ["MissionPanel", "mission_panel"]


class MissionPanel(Panel):
    """World seed, features, method and gamma; Run simulates and shows plot, metrics and 3-D."""

    METHODS = ("exact", "best_cost", "probabilistic", "greedy")

    def __init__(self, seed, method, gamma, features, max_time, world_options, animation):
        self.max_time, self.world_options = max_time, dict(world_options)
        self.seed = widgets.BoundedIntText(value=seed, min=0, max=10**9, description="world seed")
        boxes = feature_boxes(self, features)
        self.method = widgets.Dropdown(options=self.METHODS, value=method, description="method")
        self.gamma = slider("gamma", gamma, 1.0, 8.0, 0.1)
        self.show_animation = checkbox(animation, "3-D animation")
        self.run_button = widgets.Button(description="Run", button_style="primary")
        self.run_button.on_click(lambda _button: self.run())
        self.animation = widgets.HTML()
        self.seed.layout = widgets.Layout(width="14em")
        self.method.layout = widgets.Layout(width="16em")
        controls = [row(self.seed, self.method, self.gamma), row(*boxes),
                    row(self.show_animation, self.run_button)]  # fmt: skip
        super().__init__(controls, figsize=(6.4, 5.0))
        self._primary(self.adaptive_resolution)  # then Run: the same settings redraw the same
        self.children = (*self.children, self.animation)
        self.result = None
        self.method.observe(lambda _change: self._gamma_in_use(), names="value")
        self._gamma_in_use()
        self.label.value = "pick a world and the settings, then press Run"

    def _gamma_in_use(self) -> None:
        self._enable(self.gamma, self.method.value == "probabilistic",
                     "gamma is used by the probabilistic method only")  # fmt: skip

    def world(self):
        """The random paper world of the current seed."""

        return GridWorld.random(int(self.seed.value), **self.world_options)

    def run(self):
        """Simulate one mission with the current settings; returns the MissionResult."""

        self.label.value = "running..."
        self.result = r = simulate(self.world(), features=features_of(self),
                                   method=self.method.value, gamma=float(self.gamma.value),
                                   seed=int(self.seed.value), max_time=self.max_time)  # fmt: skip
        self.fig.clear()
        plot_mission(r, ax=self.fig.add_subplot())
        self.label.value = (f"<b>seed {self.seed.value}, {features_of(self).label}, "
                            f"{self.method.value}</b>" + metrics_table(r))  # fmt: skip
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

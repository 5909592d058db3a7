"""What every notebook panel of :mod:`mwnav.viz.widgets` is built on.

A panel is an ``ipywidgets.VBox`` subclass of :class:`Panel`: its controls on top, then the
picture at its natural size with a label (``panel.label``, HTML) beside it. The picture is a
matplotlib ``Figure`` (``panel.fig``, not registered with pyplot, so nothing pops up twice)
rendered to PNG into an ``ipywidgets.Image`` (``panel.image``): it works in any front-end and
headless, with no ipympl. A subclass builds its controls, calls ``_observe`` on the ones that
should redraw, and implements ``update()``, which draws on ``panel.fig`` and ends with
``_render()``.

The same drawing serves the course site: :meth:`Panel.render` gives the picture for given
control values (what the widget shows after a user sets them), and :meth:`Panel.precompute`
renders a grid of values (``site_grid()``, a few values per control) for the site's own script
to swap without a kernel (:func:`site_frames` collects them from a notebook's shown panels).
"""

from __future__ import annotations

import base64
import io
import itertools
import json
import weakref
from collections.abc import Mapping, Sequence
from typing import Any

import ipywidgets as widgets
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Circle

from mwnav.navigation.adaptive import Features


class Panel(widgets.VBox):
    """A VBox: the controls on top, then the picture with the label to its right.

    The picture keeps its natural size: a flex box stretches its children to its width by
    default, which would blow a 400-pixel PNG up to the cell's width (blurry, and so tall that a
    slider and its picture no longer fit on one screen). Where the cell is too narrow for the
    label beside the picture, the label wraps below it.
    """

    def __init__(self, controls: list[widgets.Widget], *, figsize=(6.4, 4.8), dpi: int = 80):
        self.fig = Figure(figsize=figsize, dpi=dpi)
        FigureCanvasAgg(self.fig)
        self.image = widgets.Image(
            format="png",
            layout=widgets.Layout(width="auto", height="auto", max_width="100%",
                                  align_self="flex-start", flex="0 0 auto"),
        )  # fmt: skip
        self.label = widgets.HTML(layout=widgets.Layout(flex="1 1 16em", min_width="16em",
                                                        margin="0 0 0 1em"))  # fmt: skip
        wrap = widgets.Layout(flex_flow="row wrap", align_items="flex-start")
        body = widgets.HBox([self.image, self.label], layout=wrap)
        super().__init__([*controls, body])
        self.add_class("mwnav-panel")  # what the browser test looks for
        self._quiet = False  # True while render() sets several controls at once
        _PANELS[self.model_id] = self

    def _primary(self, control: widgets.Widget) -> None:
        """Mark the control a student would try first (the browser test moves it)."""
        control.add_class("mwnav-primary")

    def _observe(self, *controls: widgets.Widget) -> None:
        for control in controls:
            control.observe(self._changed, names="value")

    def _changed(self, _change=None) -> None:
        if not self._quiet:
            self.update()

    @staticmethod
    def _enable(control: widgets.Widget, on: bool, why: str) -> None:
        """Grey a control out while it does nothing, and say why in its tooltip."""
        control.disabled = not on
        control.tooltip = None if on else why

    # --- pictures for given control values (the widget's callback and the site's build) -------
    def site_grid(self) -> dict[str, tuple]:
        """Control attribute -> the values the course site precomputes (empty: a frozen panel)."""
        return {}

    def _refresh(self) -> None:
        """Redraw after :meth:`render` set the controls (a panel with a Run button runs here)."""
        self.update()

    def render(self, values: Mapping[str, Any] | None = None) -> bytes:
        """The panel's picture (PNG bytes) with its controls set to ``values``.

        ``values`` maps control attributes to values (e.g. ``{"gamma": 3.0}``); the controls keep
        them afterwards, as if a user had set them, and the picture is drawn once.
        """
        self._quiet = True
        try:
            for name, value in (values or {}).items():
                control = getattr(self, name, None)
                if not isinstance(control, widgets.ValueWidget):
                    raise ValueError(f"{type(self).__name__} has no control {name!r}")
                control.value = value
        finally:
            self._quiet = False
        self._refresh()
        return self.image.value

    def precompute(self, grid: Mapping[str, Sequence] | None = None) -> dict:
        """Pictures and labels over every combination of ``grid`` (default :meth:`site_grid`).

        Returns a JSON-able dict: ``controls`` (attribute, model id, description, values, the
        value shown), ``frames`` (key -> base64 PNG) and ``labels`` (key -> label HTML), the key
        being the values' JSON list in the order of ``controls``. The controls are put back as
        they were afterwards.

        Examples
        --------
        >>> from mwnav.viz.widgets import yaw_dials_panel
        >>> panel = yaw_dials_panel()
        >>> out = panel.precompute({"yaw_ref": [0.0, 1.0]})
        >>> sorted(out["frames"]), round(panel.yaw_ref.value, 4)  # put back as it was
        (['[0.0]', '[1.0]'], -1.5708)
        """
        grid = dict(self.site_grid() if grid is None else grid)
        controls = {name: getattr(self, name) for name in grid}
        before = {name: c.value for name, c in controls.items()}
        saved = self._save()
        frames, labels = {}, {}
        try:
            for combo in itertools.product(*grid.values()):
                values = dict(zip(grid, combo, strict=True))
                key = json.dumps(list(combo))
                frames[key] = base64.b64encode(self.render(values)).decode("ascii")
                labels[key] = self.label.value
        finally:
            self.render(before)
            self._restore(saved)
        meta = [
            {"name": name, "model_id": c.model_id, "description": c.description,
             "values": list(grid[name]), "value": before[name]}
            for name, c in controls.items()
        ]  # fmt: skip
        return {"controls": meta, "frames": frames, "labels": labels,
                "image_id": self.image.model_id, "label_id": self.label.model_id}  # fmt: skip

    def _save(self):
        """State that :meth:`render` changes beyond the controls (see AdaptivePanel)."""
        return None

    def _restore(self, saved) -> None:
        pass

    def _render(self) -> None:
        buf = io.BytesIO()
        self.fig.savefig(buf, format="png", bbox_inches="tight")
        self.image.value = buf.getvalue()

    def update(self) -> None:  # pragma: no cover - every panel overrides it
        raise NotImplementedError


_PANELS: weakref.WeakValueDictionary[str, Panel] = weakref.WeakValueDictionary()


def site_frames(model_ids: Sequence[str]) -> dict[str, dict]:
    """:meth:`Panel.precompute` of every live panel among ``model_ids`` that has a site grid.

    The course site's build calls this in a notebook's kernel, after the notebook ran, with the
    model ids of the panels its outputs show (the ``check`` panels of the asserts are left out).
    """
    wanted = [_PANELS.get(m) for m in model_ids]
    return {p.model_id: p.precompute() for p in wanted if p is not None and p.site_grid()}


def slider_width(description: str) -> str:
    """A slider's width: its label's plus a track of about 12 em and the readout.

    ipywidgets' default (300 px) leaves a long label a track a few pixels wide.
    """
    return f"{round(14 + 0.55 * len(description))}em"


def slider(description: str, value, lo, hi, step, *, kind=widgets.FloatSlider, **kw):
    layout = widgets.Layout(width=slider_width(description), max_width="100%")
    return kind(value=value, min=lo, max=hi, step=step, description=description,
                continuous_update=False, style={"description_width": "initial"}, layout=layout,
                **kw)  # fmt: skip


def row(*controls: widgets.Widget) -> widgets.HBox:
    """Controls side by side, wrapping onto a new line where the cell is narrow."""
    return widgets.HBox(list(controls), layout=widgets.Layout(flex_flow="row wrap"))


def disc(x, y, r):
    return Circle((x, y), r, color="#8e44ad", zorder=7, gid="robot")


# --- the closed-loop panels' shared pieces (notebooks 05 and 06) ---
def metrics_table(result) -> str:
    """A mission's metrics as a small HTML table (the closed-loop panels' label)."""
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


def features_of(panel) -> Features:
    """The Table I switches a panel's three checkboxes show."""
    return Features(adaptive_resolution=panel.adaptive_resolution.value,
                    turn_correction=panel.turn_correction.value,
                    adaptive_weights=panel.adaptive_weights.value)  # fmt: skip


def checkbox(value: bool, description: str) -> widgets.Checkbox:
    """A checkbox as wide as its label."""
    # As wide as its label: ipywidgets' 300 px each put three in a row past 900 px.
    return widgets.Checkbox(value=value, description=description, indent=False,
                            layout=widgets.Layout(width="auto", margin="0 1.5em 0 0"))  # fmt: skip


def feature_boxes(panel, features) -> list[widgets.Widget]:
    """The three switches as ``panel.adaptive_resolution`` etc., in a list for a row."""
    panel.adaptive_resolution = checkbox(features.adaptive_resolution, "adaptive resolution")
    panel.turn_correction = checkbox(features.turn_correction, "turn correction")
    panel.adaptive_weights = checkbox(features.adaptive_weights, "adaptive weights")
    return [panel.adaptive_resolution, panel.turn_correction, panel.adaptive_weights]

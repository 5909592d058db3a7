"""What every notebook panel of :mod:`mwnav.viz.widgets` is built on.

A panel is an ``ipywidgets.VBox`` subclass of :class:`_Panel`: its controls on top, then the
picture at its natural size with a label (``panel.label``, HTML) beside it. The picture is a
matplotlib ``Figure`` (``panel.fig``, not registered with pyplot, so nothing pops up twice)
rendered to PNG into an ``ipywidgets.Image`` (``panel.image``): it works in any front-end and
headless, with no ipympl. A subclass builds its controls, calls ``_observe`` on the ones that
should redraw, and implements ``update()``, which draws on ``panel.fig`` and ends with
``_render()``.
"""

from __future__ import annotations

import io

import ipywidgets as widgets
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Circle


class _Panel(widgets.VBox):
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

    def _primary(self, control: widgets.Widget) -> None:
        """Mark the control a student would try first (the browser test moves it)."""
        control.add_class("mwnav-primary")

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


def _disc(x, y, r):
    return Circle((x, y), r, color="#8e44ad", zorder=7, gid="robot")

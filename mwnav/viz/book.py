"""Widget panels as static HTML, for a site built from executed notebooks.

A notebook panel (:mod:`mwnav.viz.widgets`) is an ipywidgets tree; an executed notebook keeps only a
reference to it in the cell output (``application/vnd.jupyter.widget-view+json``) and the state of
every widget in its metadata. A static site can only show that through the ipywidgets HTML manager,
a JavaScript bundle that is not on PyPI (sites load it from a CDN). :func:`freeze_widgets` instead
replaces each widget output by plain HTML drawn from the saved state: the panel's picture (its
``Image`` widget, a PNG), its label and the value of each control, as the notebook left them. The
page then needs no script and no network, and the picture is an ordinary ``<img>``.

Works on notebooks as dictionaries (``json.load`` or ``nbformat.read``), so nothing here needs a
kernel, nbclient or Sphinx.
"""

from __future__ import annotations

import html
from collections.abc import Mapping
from typing import Any

__all__ = ["FROZEN_NOTE", "WIDGET_STATE", "WIDGET_VIEW", "freeze_widgets", "widget_html"]

WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"
WIDGET_STATE = "application/vnd.jupyter.widget-state+json"
FROZEN_NOTE = (
    "Interactive panel, shown as the notebook left it: its controls work in Jupyter "
    "(<code>make lab</code>) or on Binder."
)

_BOXES = {"VBoxModel": "column", "HBoxModel": "row", "BoxModel": "row", "GridBoxModel": "row"}
_TEXT = {"HTMLModel", "HTMLMathModel"}
_PLAIN = {"LabelModel"}


def _ref(value: Any) -> str | None:
    if isinstance(value, str) and value.startswith("IPY_MODEL_"):
        return value[len("IPY_MODEL_") :]
    return None


def _image(state: Mapping[str, Any], buffers: Mapping[str, str]) -> str:
    data = buffers.get("value") or state.get("value") or ""
    if not isinstance(data, str) or not data:
        return ""
    fmt = html.escape(str(state.get("format", "png")))
    return f'<img alt="panel figure" src="data:image/{fmt};base64,{data}" style="max-width:100%">'


def _control(state: Mapping[str, Any]) -> str:
    label = html.escape(str(state.get("description", "") or ""))
    labels, index = state.get("_options_labels"), state.get("index")
    if isinstance(labels, list) and isinstance(index, int) and 0 <= index < len(labels):
        value = labels[index]  # selection widgets save the chosen option's index
    elif "value" in state:
        value = state["value"]
    else:
        return f"<span class='mwnav-control'>{label}</span>" if label else ""
    shown = html.escape(str(value))
    text = f"{label}: <b>{shown}</b>" if label else f"<b>{shown}</b>"
    return f"<span class='mwnav-control'>{text}</span>"


def _output(state: Mapping[str, Any]) -> str:
    parts = []
    for out in state.get("outputs", []):
        data = out.get("data", {}) if isinstance(out, Mapping) else {}
        if "image/png" in data:
            parts.append(f'<img alt="output" src="data:image/png;base64,{data["image/png"]}">')
        elif "text/html" in data:
            parts.append("".join(data["text/html"]))
        elif "text" in out or "text/plain" in data:
            text = out.get("text", data.get("text/plain", ""))
            parts.append(f"<pre>{html.escape(''.join(text))}</pre>")
    return "".join(parts)


def widget_html(model_id: str, models: Mapping[str, Mapping[str, Any]], *, _seen=None) -> str:
    """Static HTML of one saved widget and its children.

    Parameters
    ----------
    model_id : str
        The widget's model id (as in a widget-view output).
    models : mapping
        ``metadata.widgets[WIDGET_STATE]["state"]`` of an executed notebook: model id ->
        ``{"model_name", "state", "buffers"}``.

    Examples
    --------
    >>> children = ["IPY_MODEL_s", "IPY_MODEL_h"]
    >>> models = {
    ...     "box": {"model_name": "VBoxModel", "state": {"children": children}},
    ...     "s": {"model_name": "IntSliderModel", "state": {"description": "N", "value": 8}},
    ...     "h": {"model_name": "HTMLModel", "state": {"value": "<i>8 points</i>"}},
    ... }
    >>> print(widget_html("box", models).replace("><", ">\\n<"))
    <div style='display:flex;flex-direction:column;gap:4px'>
    <span class='mwnav-control'>N: <b>8</b>
    </span>
    <div>
    <i>8 points</i>
    </div>
    </div>
    >>> widget_html("missing", models)
    ''
    """
    seen = set() if _seen is None else _seen
    model = models.get(model_id)
    if model is None or model_id in seen:  # a reference to nothing, or a cycle
        return ""
    seen.add(model_id)
    name = model.get("model_name", "")
    state = model.get("state", {})
    buffers = {
        ".".join(map(str, b.get("path", []))): b.get("data", "")
        for b in model.get("buffers", [])
        if b.get("encoding", "base64") == "base64"
    }
    if name in _BOXES:
        inner = "".join(
            widget_html(ref, models, _seen=seen)
            for ref in map(_ref, state.get("children", []))
            if ref is not None
        )
        return f"<div style='display:flex;flex-direction:{_BOXES[name]};gap:4px'>{inner}</div>"
    if name == "ImageModel":
        return _image(state, buffers)
    if name in _TEXT:
        return f"<div>{state.get('value', '')}</div>"
    if name in _PLAIN:
        return f"<div>{html.escape(str(state.get('value', '')))}</div>"
    if name == "OutputModel":
        return _output(state)
    if name == "ButtonModel":
        label = html.escape(str(state.get("description", "")))
        return f"<button class='mwnav-control' disabled>{label}</button>"
    if name.endswith("Model") and ("description" in state or "value" in state or "index" in state):
        return _control(state)
    return ""


def freeze_widgets(nb: dict, *, note: str = FROZEN_NOTE) -> int:
    """Replace every widget output of an executed notebook by static HTML; returns how many.

    Each output that shows a widget gets a ``text/html`` rendering of the saved state (see
    :func:`widget_html`) with ``note`` above it, and loses its widget view, so a site generator
    renders it as plain HTML. The saved widget state is removed from the metadata afterwards
    (nothing needs it any more, and it would make a site load the ipywidgets scripts).

    Examples
    --------
    >>> nb = {"metadata": {"widgets": {WIDGET_STATE: {"state": {
    ...     "l": {"model_name": "LabelModel", "state": {"value": "a < b"}}}}}},
    ...     "cells": [{"cell_type": "code", "outputs": [{"output_type": "display_data",
    ...         "data": {WIDGET_VIEW: {"model_id": "l"}, "text/plain": "Label(...)"}}]}]}
    >>> freeze_widgets(nb, note="")
    1
    >>> nb["cells"][0]["outputs"][0]["data"]
    {'text/html': "<div class='mwnav-frozen-widget'><div>a &lt; b</div></div>"}
    >>> "widgets" in nb["metadata"]
    False
    """
    saved = nb.get("metadata", {}).get("widgets", {}).get(WIDGET_STATE, {})
    models = saved.get("state", {})
    frozen = 0
    for cell in nb.get("cells", []):
        for out in cell.get("outputs", []) if cell.get("cell_type") == "code" else []:
            data = out.get("data", {})
            if WIDGET_VIEW not in data:
                continue
            body = widget_html(data[WIDGET_VIEW].get("model_id", ""), models)
            head = f"<p class='mwnav-frozen-note'>{note}</p>" if note else ""
            out["data"] = {"text/html": f"<div class='mwnav-frozen-widget'>{head}{body}</div>"}
            frozen += 1
    nb.get("metadata", {}).pop("widgets", None)
    return frozen

"""Showing scenes: one self-contained HTML file per scene, inline notebook display, a live view.

The page is meshcat's static HTML (what ``meshcat-server`` answers to ``get_scene``): the viewer's
JavaScript bundle inlined, then the recorded msgpack commands. Two changes, both for robustness:
the commands are decoded and handled synchronously, in order (the server's page ``fetch``\\ es each
one from a data URL, and the promises may settle out of order), and a small legend is added.
No server, no network: the file works from ``file://``, on Binder and in a notebook's output.
:class:`~mwnav.viz.live.LiveScene` is the live alternative.
"""

from __future__ import annotations

import base64
import html as _html
import json
import os
import warnings
from functools import lru_cache
from pathlib import Path

with warnings.catch_warnings():  # meshcat's server module imports a deprecated pyzmq loop
    warnings.simplefilter("ignore", DeprecationWarning)

from mwnav.viz.plots import FIG1, Palette
from mwnav.viz.scene import VIEWER_JS, SceneRecorder, draw_mission, draw_world

__all__ = [
    "mission_html",
    "show_html",
    "show_mission",
    "show_world",
    "static_html",
    "viewer_js",
    "world_html",
    "write_html",
    "write_mission_html",
]


@lru_cache(maxsize=1)
def viewer_js() -> str:
    """The meshcat viewer's JavaScript bundle as shipped with the meshcat package."""
    path = Path(VIEWER_JS)
    if not path.is_file():
        raise FileNotFoundError(
            f"meshcat's viewer bundle is missing at {path}; reinstall meshcat (pip install meshcat)"
        )
    return path.read_text(encoding="utf-8").replace("</script", "<\\/script")


_PAGE = """<!DOCTYPE html>
<html>
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
body {{ margin: 0; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#mwnav-legend {{ position: absolute; left: 8px; top: 8px; padding: 6px 8px;
  font: 12px sans-serif; background: rgba(255, 255, 255, 0.85); border-radius: 4px; }}
#mwnav-legend span {{ display: inline-block; width: 10px; height: 10px; margin-right: 4px; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
{legend}
<script>
{viewer}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(function () {{
  var commands = {commands};
  for (var i = 0; i < commands.length; i++) {{
    var text = atob(commands[i]);
    var bytes = new Uint8Array(text.length);
    for (var k = 0; k < text.length; k++) {{ bytes[k] = text.charCodeAt(k); }}
    try {{ viewer.handle_command_bytearray(bytes); }}
    catch (err) {{ console.error("mwnav: command " + i + " failed", err); }}
  }}
}})();
</script>
</body>
</html>
"""


def _legend(title: str, entries: list[tuple[str, str]]) -> str:
    rows = "".join(
        f'<div><span style="background:{colour}"></span>{_html.escape(label)}</div>'
        for label, colour in entries
    )
    return f'<div id="mwnav-legend"><b>{_html.escape(title)}</b>{rows}</div>'


def static_html(
    recorder: SceneRecorder, *, title: str = "mwnav", legend: list | None = None
) -> str:
    """The offline HTML page of a recorded scene.

    Parameters
    ----------
    recorder : SceneRecorder
        The scene.
    title : str
        Page title (and legend heading).
    legend : list of (label, colour), optional
        Swatches shown in a corner; None for no legend.

    Examples
    --------
    >>> page = static_html(SceneRecorder())
    >>> page.startswith("<!DOCTYPE html>") and "MeshCat.Viewer" in page
    True
    """
    commands = [base64.b64encode(c).decode("ascii") for c in recorder.commands()]
    return _PAGE.format(
        title=_html.escape(title),
        legend=_legend(title, legend) if legend else "",
        viewer=viewer_js(),
        commands=json.dumps(commands),
    )


def _entries(palette: Palette, *, known: bool, tour: bool = False, mission: bool = False):
    out = [("start", palette.start), ("goal", palette.goal), ("waypoints", palette.waypoint)]
    if known:
        out += [
            ("obstacle, discovered", palette.obstacle),
            ("obstacle, not (yet) seen", palette.undiscovered),
        ]
    else:
        out += [("obstacles", palette.obstacle)]
    if tour:
        out += [("tour", palette.path)]
    if mission:
        out += [("reference path", palette.path), ("collision", palette.collision)]
    return out + [("robot", palette.robot)]


def world_html(
    world,
    *,
    known=None,
    order=None,
    palette: Palette = FIG1,
    legend: bool = True,
    title: str = "mwnav world",
) -> str:
    """A world's 3-D scene (see :func:`mwnav.viz.scene.draw_world`) as one offline HTML page.

    Examples
    --------
    >>> page = world_html(mwnav.GridWorld(3, (0, 0), (2, 2), [(1, 0)], [(1, 1)]))
    >>> "<script src" in page
    False
    """
    rec = SceneRecorder()
    draw_world(rec.visualizer(), world, known=known, order=order, palette=palette)
    entries = _entries(palette, known=known is not None, tour=order is not None) if legend else None
    return static_html(rec, title=title, legend=entries)


def mission_html(
    result, *, palette: Palette = FIG1, legend: bool = True, title: str = "mwnav mission", **kwargs
) -> str:
    """A mission's animated 3-D scene as one offline HTML page.

    ``kwargs`` go to :func:`mwnav.viz.scene.draw_mission` (``max_frames``, ``speed``, ...).
    The meshcat controls (top right, "Animations") replay, pause and scrub the animation.
    """
    rec = SceneRecorder()
    draw_mission(rec.visualizer(), result, palette=palette, **kwargs)
    return static_html(
        rec, title=title, legend=_entries(palette, known=True, mission=True) if legend else None
    )


def write_html(page: str, path: str | os.PathLike[str]) -> Path:
    """Write an HTML page (UTF-8), creating parent folders; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(page, encoding="utf-8")
    return path


def write_mission_html(result, path: str | os.PathLike[str], **kwargs) -> Path:
    """Write :func:`mission_html` to ``path`` (what ``mwnav run --html FILE`` does)."""
    return write_html(mission_html(result, **kwargs), path)


def show_html(page: str, *, height: int = 500):
    """Show an HTML page inline in a notebook: an ``<iframe srcdoc>``, no server needed.

    Returns an :class:`IPython.display.HTML` object (display it, or end a cell with it). The page
    is escaped as an attribute value, so its quotes and ampersands survive.

    Examples
    --------
    >>> shown = show_html('<p title="a & b">hi</p>', height=120)
    >>> 'srcdoc="&lt;p title=&quot;a &amp; b&quot;&gt;hi&lt;/p&gt;"' in shown.data
    True
    """
    from IPython.display import HTML

    if not (isinstance(height, int) and height > 0):
        raise ValueError(f"height must be a positive number of pixels, got {height!r}")
    srcdoc = _html.escape(page, quote=True)
    return HTML(
        f'<div style="height: {height}px; width: 100%; resize: both; overflow: hidden">'
        f'<iframe srcdoc="{srcdoc}" style="width: 100%; height: 100%; border: none" '
        'sandbox="allow-scripts allow-downloads"></iframe></div>'
    )


def show_world(world, *, height: int = 500, live=None, **kwargs):
    """Show a world's 3-D scene in a notebook: inline from static HTML, or in ``live``.

    ``live`` is an open :class:`mwnav.viz.scene.LiveScene`; the world is drawn into it and its
    live iframe returned (close the scene when done).
    """
    if live is not None:
        live.draw_world(world, **kwargs)
        return live.jupyter_cell(height=height)
    return show_html(world_html(world, **kwargs), height=height)


def show_mission(result, *, height: int = 500, live=None, **kwargs):
    """Show a mission's animation in a notebook: inline from static HTML, or in ``live``."""
    if live is not None:
        live.draw_mission(result, **kwargs)
        return live.jupyter_cell(height=height)
    return show_html(mission_html(result, **kwargs), height=height)

"""Pictures of mwnav: matplotlib plots, meshcat 3-D scenes, offline HTML animations.

``mwnav.viz`` sits on top of the package (nothing in planning or control imports it):

- :mod:`mwnav.viz.plots`: Fig. 1-style worlds, reference paths (Fig. 3), the known map, missions
  and their controls, all headless and returning their Axes or Figure.
- :mod:`mwnav.viz.scene`: meshcat scenes of a world and an animated mission, recorded without a
  server (:class:`SceneRecorder`).
- :mod:`mwnav.viz.html`: one self-contained HTML file per scene that plays offline, inline
  display in notebooks through an ``<iframe srcdoc>``, and a live view (:class:`LiveScene`,
  which always ends the server it starts).
"""

from __future__ import annotations

from mwnav.viz.html import mission_html as mission_html
from mwnav.viz.html import show_html as show_html
from mwnav.viz.html import show_mission as show_mission
from mwnav.viz.html import show_world as show_world
from mwnav.viz.html import static_html as static_html
from mwnav.viz.html import world_html as world_html
from mwnav.viz.html import write_html as write_html
from mwnav.viz.html import write_mission_html as write_mission_html

# --- offline HTML and notebook display (mwnav/viz/html.py), a live server (live.py) ---
from mwnav.viz.live import LiveScene as LiveScene
from mwnav.viz.live import MeshcatUnavailable as MeshcatUnavailable
from mwnav.viz.live import running_meshcat_servers as running_meshcat_servers

# --- plots (mwnav/viz/plots.py) ---
from mwnav.viz.plots import FIG1 as FIG1
from mwnav.viz.plots import Palette as Palette
from mwnav.viz.plots import plot_controls as plot_controls
from mwnav.viz.plots import plot_known_map as plot_known_map
from mwnav.viz.plots import plot_mission as plot_mission
from mwnav.viz.plots import plot_reference_path as plot_reference_path
from mwnav.viz.plots import plot_world as plot_world
from mwnav.viz.plots import save_figure as save_figure

# --- 3-D scenes (mwnav/viz/scene.py) ---
from mwnav.viz.scene import MissionAnimation as MissionAnimation
from mwnav.viz.scene import SceneRecorder as SceneRecorder
from mwnav.viz.scene import draw_mission as draw_mission
from mwnav.viz.scene import draw_world as draw_world

# --- widgets (mwnav/viz/widgets.py) ---

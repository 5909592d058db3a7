"""A real browser opens the exported HTML offline and the screenshot shows the scene.

Headless Chromium renders WebGL in software (SwiftShader). Each test loads a page through
``file://`` with name resolution disabled (so nothing can come from the network), takes a
screenshot and counts pixels of the Fig. 1 colours. A world without obstacles or waypoints is the
negative control: the same counts are near zero there, so the counts come from the rendered
objects and not from the page around them. Screenshots are kept in ``artifacts/``.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import headless_chromium
import numpy as np
import pytest
from matplotlib.colors import rgb_to_hsv
from matplotlib.image import imread
from test_plots import WORLD, fake_mission

from mwnav import GridWorld
from mwnav.viz import mission_html, show_html, world_html, write_html

pytestmark = pytest.mark.browser

ARTIFACTS = Path(__file__).resolve().parents[1] / "artifacts"


def screenshot(page: str, name: str, tmp_path: Path) -> np.ndarray:
    """Render ``page`` in headless Chromium at 800x600; returns RGB floats, keeps the PNG."""
    html_file = write_html(page, tmp_path / f"{name}.html")
    ARTIFACTS.mkdir(exist_ok=True)
    png = ARTIFACTS / f"{name}.png"
    png.unlink(missing_ok=True)
    cmd = [
        headless_chromium.executable(),
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--enable-unsafe-swiftshader",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        headless_chromium.NO_NAMES,
        f"--user-data-dir={tmp_path / 'profile'}",
        "--window-size=800,600",
        "--virtual-time-budget=5000",
        f"--screenshot={png}",
        html_file.as_uri(),
    ]
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert png.exists(), (
        f"chromium wrote no screenshot (exit {run.returncode}):\n{run.stderr[-2000:]}"
    )
    image = imread(png)[..., :3].astype(float)
    assert image.shape[:2] == (600, 800)
    return image


def counts(image: np.ndarray) -> dict[str, int]:
    """Pixels of each Fig. 1 colour, allowing for the scene's lighting (hue and saturation).

    The top 30 rows are left out: meshcat's (black) "Open Controls" bar sits there.
    """
    image = image[30:]
    hsv = rgb_to_hsv(image)
    hue, sat, val = hsv[..., 0], hsv[..., 1], hsv[..., 2]
    vivid = (sat > 0.5) & (val > 0.25)
    return {
        "obstacle": int(np.sum((image.max(axis=-1) < 0.3) & (np.ptp(image, axis=-1) < 0.08))),
        "waypoint": int(np.sum(vivid & (hue > 0.58) & (hue < 0.70))),
        "start": int(np.sum(vivid & (hue > 0.25) & (hue < 0.42))),
        "goal": int(np.sum(vivid & ((hue < 0.03) | (hue > 0.97)))),
        "robot": int(np.sum(vivid & (hue > 0.74) & (hue < 0.84))),
    }


def test_world_scene_renders_obstacles_and_waypoints_in_their_colours(tmp_path):
    image = screenshot(world_html(WORLD, legend=False), "browser_scene", tmp_path)
    seen = counts(image)
    assert image.std() > 0.05, "blank canvas"
    assert seen["obstacle"] > 10000, seen
    assert seen["waypoint"] > 5000, seen
    assert seen["start"] > 1000 and seen["goal"] > 500 and seen["robot"] > 1000, seen
    empty = screenshot(
        world_html(GridWorld(6, (0, 0), (5, 5), [], []), legend=False), "browser_control", tmp_path
    )
    control = counts(empty)
    assert control["obstacle"] < 50 and control["waypoint"] < 50, control
    assert control["start"] > 1000 and control["goal"] > 500, control


def test_mission_animation_plays_offline(tmp_path):
    image = screenshot(mission_html(fake_mission(), legend=False), "browser_mission", tmp_path)
    seen = counts(image)
    assert seen["obstacle"] > 5000, seen  # the first obstacles are discovered (black) by now
    assert seen["waypoint"] > 5000 and seen["robot"] > 500, seen


def test_inline_notebook_display_renders_inside_its_srcdoc_iframe(tmp_path):
    shown = show_html(world_html(WORLD, legend=False), height=560)
    page = f"<!DOCTYPE html><html><body style='margin:0'>{shown.data}</body></html>"
    seen = counts(screenshot(page, "browser_inline", tmp_path))
    assert seen["obstacle"] > 10000 and seen["waypoint"] > 5000, seen

"""The course site (``make book``): built in test mode, then opened in headless Chromium.

The browser tests build the whole site once into a temporary folder (``docs/book/build.py
--test-mode``: every notebook executed with ``MWNAV_TEST_MODE=1``), open it through ``file://``
with every request outside ``file:``/``data:``/``blob:`` aborted and recorded, and check what a
student would see: each lesson and tutorial linked from the index, every figure decoded, the
formulas typeset by the local MathJax, and the full mission's meshcat animation drawing pixels.
Screenshots go to ``artifacts/book/``. The other tests check the build's pieces without a browser.
"""

from __future__ import annotations

import base64
import importlib.util
import io
import os
import re
import subprocess
import sys
from pathlib import Path
from urllib.parse import unquote

import headless_chromium
import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.image import imread

from mwnav.viz.book import WIDGET_STATE, WIDGET_VIEW, freeze_widgets

ROOT = Path(__file__).resolve().parents[1]
BUILD_SCRIPT = ROOT / "docs" / "book" / "build.py"
ARTIFACTS = ROOT / "artifacts" / "book"
LOCAL = re.compile(r"^(file|data|blob|about):")
CHROMIUM_ARGS = [*headless_chromium.LAUNCH_ARGS, headless_chromium.NO_NAMES]


def _load_build_module():
    spec = importlib.util.spec_from_file_location("mwnav_book_build", BUILD_SCRIPT)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up by name
    spec.loader.exec_module(module)
    return module


book = _load_build_module()


# --- the pieces, no browser -------------------------------------------------------------------


def _panel_notebook() -> dict:
    """An executed notebook as nbclient saves it: one panel (VBox: slider, label, PNG image)."""
    png = io.BytesIO()
    fig = Figure(figsize=(1, 1))
    FigureCanvasAgg(fig).print_png(png)
    data = base64.b64encode(png.getvalue()).decode()
    models = {
        "box": {"model_name": "VBoxModel", "state": {"children": ["IPY_MODEL_s", "IPY_MODEL_d",
                                                                    "IPY_MODEL_l", "IPY_MODEL_i"]}},
        "s": {"model_name": "FloatSliderModel", "state": {"description": "gamma", "value": 2.0}},
        "d": {"model_name": "DropdownModel",
              "state": {"description": "method", "index": 1, "_options_labels": ["a", "exact"]}},
        "l": {"model_name": "HTMLModel", "state": {"value": "<b>N = 8</b>"}},
        "i": {"model_name": "ImageModel", "state": {"format": "png"},
              "buffers": [{"path": ["value"], "data": data, "encoding": "base64"}]},
    }  # fmt: skip
    view = {"output_type": "display_data", "data": {WIDGET_VIEW: {"model_id": "box"}}}
    other = {"output_type": "stream", "name": "stdout", "text": "hello"}
    return {
        "metadata": {"widgets": {WIDGET_STATE: {"state": models}}},
        "cells": [{"cell_type": "code", "outputs": [other, view]}],
    }


def test_freeze_widgets_shows_the_panels_picture_label_and_controls():
    nb = _panel_notebook()
    assert freeze_widgets(nb) == 1
    other, frozen = nb["cells"][0]["outputs"]
    assert other["text"] == "hello"  # other outputs untouched
    page = frozen["data"]["text/html"]
    assert list(frozen["data"]) == ["text/html"]
    assert '<img alt="panel figure" src="data:image/png;base64,iVBOR' in page
    assert "gamma: <b>2.0</b>" in page and "method: <b>exact</b>" in page
    assert "<b>N = 8</b>" in page and "make lab" in page
    assert "widgets" not in nb["metadata"]  # or myst-nb would load the CDN scripts


def test_freeze_widgets_survives_missing_state_and_cycles():
    nb = _panel_notebook()
    models = nb["metadata"]["widgets"][WIDGET_STATE]["state"]
    models["box"]["state"]["children"].append("IPY_MODEL_box")  # a cycle
    models["box"]["state"]["children"].append("IPY_MODEL_gone")  # a dangling reference
    assert freeze_widgets(nb) == 1
    assert nb["cells"][0]["outputs"][1]["data"]["text/html"].count("panel figure") == 1
    bare = {
        "cells": [{"cell_type": "code", "outputs": [_panel_notebook()["cells"][0]["outputs"][1]]}]
    }
    assert freeze_widgets(bare, note="") == 1
    assert bare["cells"][0]["outputs"][0]["data"]["text/html"] == (
        "<div class='mwnav-frozen-widget'></div>"
    )


def test_stage_copies_the_sites_sources_in_the_repository_layout(tmp_path):
    notebooks = book.stage(ROOT, tmp_path / "src")
    assert [p.name for p in notebooks] == sorted(p.name for p in ROOT.glob("notebooks/*.ipynb"))
    assert len(notebooks) == 7
    for rel in ("index.md", "README.md", "docs/mission.png", "results/README.md"):
        assert (tmp_path / "src" / rel).is_file(), rel
    assert len(list((tmp_path / "src" / "tutorials").glob("*.md"))) == 4
    with pytest.raises(book.BookBuildError, match="is this a mwnav clone"):
        book.stage(tmp_path / "empty", tmp_path / "src2")


def test_remote_images_become_their_alt_text_and_links_stay():
    badge = "[![Binder](https://mybinder.org/badge_logo.svg)](https://mybinder.org/v2/gh/x)"
    assert book.offline_markdown(badge) == "[Binder](https://mybinder.org/v2/gh/x)"
    local = "![A mission](docs/mission.png) and ![](//cdn.example/x.png)"
    assert book.offline_markdown(local) == "![A mission](docs/mission.png) and image"


def test_kernel_env_has_inline_figures_and_the_test_switch_as_asked(monkeypatch):
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.setenv("MWNAV_TEST_MODE", "1")
    full = book.kernel_env(test_mode=False)
    assert "MWNAV_TEST_MODE" not in full and full["MPLBACKEND"].endswith("backend_inline")
    assert full["PYTHONPATH"].split(os.pathsep)[0] == str(book.REPO)
    assert book.kernel_env(test_mode=True)["MWNAV_TEST_MODE"] == "1"


@pytest.mark.parametrize(
    ("field", "value", "error"),
    [("timeout", 0, ValueError), ("jobs", 1.5, ValueError), ("jobs", True, ValueError),
     ("test_mode", "yes", TypeError), ("allow_errors", 1, TypeError)],
)  # fmt: skip
def test_execution_config_names_the_bad_field(field, value, error):
    with pytest.raises(error, match=rf"ExecutionConfig\.{field} .*{re.escape(repr(value))}"):
        book.ExecutionConfig(**{field: value})


def test_conf_serves_mathjax_locally_and_no_widget_scripts():
    conf: dict = {}
    exec(compile((ROOT / "docs/book/conf.py").read_text(), "conf.py", "exec"), conf)
    assert conf["nb_ipywidgets_js"] == {} and conf["nb_execution_mode"] == "off"
    assert not conf["mathjax_path"].startswith(("http:", "https:", "//"))
    assert (conf["_mathjax_source"]() / conf["mathjax_path"].split("/", 1)[1]).is_file()


# --- the site in a browser --------------------------------------------------------------------


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    """The site built in test mode; the build's time table is printed (pytest -s shows it).

    ``MWNAV_BOOK_SITE=build/book`` checks an already built site instead (e.g. after ``make book``).
    """
    prebuilt = os.environ.get("MWNAV_BOOK_SITE")
    if prebuilt:
        return Path(prebuilt).resolve()
    out = tmp_path_factory.mktemp("book") / "book"
    # --allow-errors: a failing notebook (the nbval tests report it) shows its traceback on its
    # page, which the first browser test reports, and the site's other checks still run.
    cmd = [sys.executable, str(BUILD_SCRIPT), "--out", str(out), "--test-mode", "--allow-errors"]
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=1500, cwd=ROOT)
    assert run.returncode == 0, f"the site did not build:\n{run.stdout}\n{run.stderr[-4000:]}"
    print(run.stdout)
    return out


@pytest.fixture(scope="module")
def browser():
    executable = headless_chromium.executable()
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:  # a set-up error, not a reason to skip: make test installs it
        pytest.fail("Playwright for Python is missing: pip install -e '.[book]'")
    with sync_playwright() as p:
        chromium = p.chromium.launch(executable_path=executable, args=CHROMIUM_ARGS)
        yield chromium
        chromium.close()


class Visit:
    """A browser context that aborts and records every request that is not local."""

    def __init__(self, browser) -> None:
        self.context = browser.new_context(viewport={"width": 1200, "height": 900})
        self.remote: list[str] = []
        self.failed: list[str] = []
        self.context.route(re.compile(r"^(?!(file|data|blob|about):)"), self._abort)
        self.context.on("requestfailed", self._failed)

    def _abort(self, route) -> None:
        self.remote.append(route.request.url)
        route.abort()

    def _failed(self, request) -> None:
        if LOCAL.match(request.url):  # the remote ones are in self.remote already
            self.failed.append(request.url)

    def open(self, path: Path):
        page = self.context.new_page()
        page.goto(path.as_uri(), wait_until="load")
        return page


@pytest.fixture()
def visit(browser):
    v = Visit(browser)
    yield v
    v.context.close()


def _links(page) -> set[str]:
    hrefs = page.eval_on_selector_all("a[href]", "els => els.map(e => e.href)")
    return {h.split("#")[0] for h in hrefs if h.startswith("file:")}


def _expected_pages(site: Path) -> list[Path]:
    src = site.with_name(site.name + "-src")
    names = ["README"] + [f"{d}/{p.stem}" for d in ("notebooks", "tutorials")
                          for p in sorted((src / d).iterdir())]  # fmt: skip
    return [site / f"{name}.html" for name in names]


@pytest.mark.browser
def test_the_request_log_catches_a_page_that_asks_the_network(visit, tmp_path):
    # The negative control of the checks below: a CDN script and image are caught, not fetched.
    page = tmp_path / "remote.html"
    page.write_text(
        '<script src="https://cdn.jsdelivr.net/npm/x.js"></script>'
        '<img src="http://example.org/a.png"><img src="missing.png">'
    )
    visit.open(page).wait_for_load_state("networkidle")
    assert sorted(visit.remote) == ["http://example.org/a.png", "https://cdn.jsdelivr.net/npm/x.js"]
    assert visit.failed == [(tmp_path / "missing.png").as_uri()]


@pytest.mark.browser
def test_every_lesson_and_tutorial_is_reachable_from_the_index_and_renders(site, visit):
    assert (site / ".nojekyll").is_file()  # GitHub Pages serves _static/ and _images/ then
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    index = visit.open(site / "index.html")
    index.screenshot(path=str(ARTIFACTS / "index.png"), full_page=True)
    linked = _links(index)
    expected = _expected_pages(site)
    assert len(expected) == 1 + 7 + 4
    missing = [p.relative_to(site) for p in expected if p.as_uri() not in linked]
    assert not missing, f"pages not linked from the index: {missing}"
    problems = []  # every page is checked, then every problem is reported at once
    panel_figures = 0
    for path in expected:
        page = visit.open(path)
        page.wait_for_load_state("networkidle")
        name = str(path.relative_to(site))
        stem = name.removesuffix(".html").replace("/", "_")
        page.screenshot(path=str(ARTIFACTS / f"{stem}.png"))
        if not page.locator("article h1").first.inner_text().strip():
            problems.append(f"{name} has no heading")
        errors = page.locator(".output.error, .output.traceback")
        if errors.count():
            problems.append(
                f"{name}: {errors.count()} cell(s) failed:\n{errors.first.inner_text()}"
            )
        sizes = page.eval_on_selector_all(
            "article img", "els => els.map(e => [e.currentSrc.slice(0, 80), e.naturalWidth])"
        )
        broken = [src for src, width in sizes if width == 0]
        if broken:
            problems.append(f"{name}: images that did not decode: {broken}")
        if path.parent.name == "notebooks" and not sizes:  # every lesson has a picture
            problems.append(f"{name} shows no figure")
        panel_figures += page.locator(".mwnav-frozen-widget img").count()
        page.close()
    assert not problems, "\n".join(problems)
    assert panel_figures >= 6, f"only {panel_figures} widget panels show their figure"  # 01-06
    assert not visit.remote, f"requests left file://: {sorted(set(visit.remote))}"
    assert not visit.failed, f"local files the pages asked for and did not find: {visit.failed}"


@pytest.mark.browser
def test_every_link_inside_the_site_resolves(site):
    broken = []
    for page in site.rglob("*.html"):
        if "_static" in page.parts:  # the theme's template fragments, not pages
            continue
        for href in re.findall(r'href="([^"#?]+)', page.read_text(encoding="utf-8")):
            if not re.match(r"^[a-z][a-z0-9+.-]*:", href):  # relative: a file of the site
                if not (page.parent / unquote(href)).exists():
                    broken.append(f"{page.relative_to(site)} -> {href}")
    assert not broken, broken


@pytest.mark.browser
def test_formulas_are_typeset_by_the_local_mathjax(site, visit):
    page = visit.open(site / "notebooks" / "04_single_vs_multiple_shooting.html")
    page.wait_for_function("document.querySelectorAll('mjx-container').length > 0", timeout=20000)
    assert page.locator("mjx-container").count() >= 3
    assert not visit.remote, visit.remote


@pytest.mark.browser
def test_the_full_missions_animation_draws_offline(site, visit):
    page = visit.open(site / "notebooks" / "06_full_mission.html")
    frames = page.locator("iframe[srcdoc]")
    assert frames.count() >= 1, "notebook 06 shows no inline animation (iframe srcdoc)"
    frames.first.scroll_into_view_if_needed()
    canvas = page.frame_locator("iframe[srcdoc]").first.locator("canvas").first
    canvas.wait_for(state="visible", timeout=30000)
    page.wait_for_timeout(4000)  # a few seconds of the animation
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    shot = ARTIFACTS / "06_animation_canvas.png"
    canvas.screenshot(path=str(shot))
    image = imread(shot)[..., :3].astype(float)
    assert image.shape[0] > 100 and image.shape[1] > 100, image.shape
    colours = len(np.unique((image * 255).astype(np.uint8).reshape(-1, 3), axis=0))
    assert image.std() > 0.05 and colours > 50, f"blank canvas: std {image.std():.3f}, {colours}"
    page.wait_for_timeout(1500)  # the animation plays (it lasts up to 20 s, then loops)
    later = ARTIFACTS / "06_animation_canvas_later.png"
    canvas.screenshot(path=str(later))
    moved = np.abs(imread(later)[..., :3].astype(float) - image).max(axis=-1) > 0.1
    assert moved.sum() > 50, f"the animation did not move: {moved.sum()} pixels changed"
    assert not visit.remote, f"requests left file://: {visit.remote}"

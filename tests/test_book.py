"""The course site (``make book``): built in test mode, then opened in headless Chromium.

The browser tests build the whole site once into a temporary folder (``docs/book/build.py
--test-mode``: every notebook executed with ``MWNAV_TEST_MODE=1``), open it through ``file://``
with every request outside ``file:``/``data:``/``blob:`` aborted and recorded, and check what a
student would see: each lesson and tutorial linked from the index, every figure decoded, the
formulas typeset by the local MathJax, the full mission's meshcat animation drawing pixels, the
precomputed panels of lessons 02, 04 and 05 changing picture and label when a control is moved
(keyboard or click, as a user would), and every solution folded under its exercise. A tiny
repository built twice checks the student site against the instructor's: no solution line
anywhere in it. Screenshots go to ``artifacts/book/``. The other tests check the build's pieces
without a browser.
"""

from __future__ import annotations

import base64
import importlib.util
import io
import json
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


# What building the site needs beside mwnav: the [book] extra. Without it the site's tests
# skip, naming the module and the install; the pieces below that need none of it still run.
SITE_MODULES = ("sphinx", "myst_nb", "sphinx_book_theme", "sphinx-mathjax-offline", "nbclient")


def needs_book_extra(*modules: str) -> None:
    """Skip the calling test (or fixture) when a module of the [book] extra is missing."""
    for module in modules:
        pytest.importorskip(
            module, reason=f"{module} is missing: pip install -e '.[book]' (the course site)"
        )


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


def _live_frames() -> dict:
    """What ``precompute`` returns for the panel of :func:`_panel_notebook`, over two gammas."""
    return {
        "controls": [{"name": "gamma", "model_id": "s", "description": "gamma",
                      "values": [1.0, 2.0], "value": 2.0}],
        "frames": {"[1.0]": "AAAA", "[2.0]": "BBBB"},
        "labels": {"[1.0]": "<b>one</b>", "[2.0]": "<b>two</b>"},
        "image_id": "i", "label_id": "l",
    }  # fmt: skip


def test_a_precomputed_panel_gets_inputs_and_carries_its_pictures():
    nb = _panel_notebook()
    assert freeze_widgets(nb, live={"box": _live_frames()}) == 1
    page = nb["cells"][0]["outputs"][1]["data"]["text/html"]
    assert "no kernel needed" in page and "<div class='mwnav-live-panel'>" in page
    assert '<input type="range" data-mwnav-control="0" min="0" max="1" step="1" value="1"' in page
    assert "gamma: <b>2.0</b>" not in page  # the frozen text gave way to the input
    assert "method: <b>exact</b>" in page  # a control without pictures stays frozen
    assert '<img alt="panel figure" data-mwnav-image' in page
    assert "<div data-mwnav-label><b>N = 8</b></div>" in page
    data = json.loads(re.search(r"class='mwnav-frames'>(.*?)</script>", page, re.S).group(1))
    assert data["frames"] == {"0": "AAAA", "1": "BBBB"} and data["labels"]["0"] == "<b>one</b>"
    tricky = _live_frames() | {"labels": {"[1.0]": "</script><b>x</b>", "[2.0]": ""}}
    nb = _panel_notebook()
    freeze_widgets(nb, live={"box": tricky})
    assert nb["cells"][0]["outputs"][1]["data"]["text/html"].count("</script>") == 1


def test_a_panel_of_switches_gets_checkboxes():
    frames = _live_frames()
    frames["controls"][0] |= {"values": [False, True], "value": True, "description": "TC"}
    frames["frames"] = {"[false]": "AAAA", "[true]": "BBBB"}
    frames["labels"] = {"[false]": "off", "[true]": "on"}
    nb = _panel_notebook()
    freeze_widgets(nb, live={"box": frames})
    page = nb["cells"][0]["outputs"][1]["data"]["text/html"]
    assert '<input type="checkbox" data-mwnav-control="0" data-on="1" checked> TC' in page


def _exercise_notebook():
    import nbformat

    source = (
        "def tour_cost(cells):\n"
        "    # BEGIN SOLUTION\n"
        "    return sum(abs(a - b) for a, b in zip(cells, cells[1:]))  # SECRET-LINE\n"
        "    # END SOLUTION\n"
        "\n"
        "print('check:', tour_cost([0, 3, 1]))\n"
    )
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_markdown_cell("# 01 · An exercise"),
                nbformat.v4.new_code_cell(source)]  # fmt: skip
    return nb


def test_fold_solutions_shows_the_stub_and_folds_the_solution():
    nb = _exercise_notebook()
    nb.cells[1].outputs = [{"output_type": "stream", "name": "stdout", "text": "check: 5\n"}]
    assert book.fold_solutions(nb, where="x") == 1
    cell = nb.cells[1]
    assert "SECRET-LINE" not in cell.source and "raise NotImplementedError" in cell.source
    details, printed = cell.outputs
    assert details["data"]["text/html"].startswith(
        "<details class='mwnav-solution'><summary>show solution</summary>"
    )
    assert "SECRET-LINE" in details["data"]["text/html"] and printed["text"] == "check: 5\n"
    assert book.fold_solutions(nb, where="x") == 0  # nothing left to fold


def _tiny_repo(root: Path) -> Path:
    import nbformat

    for rel, text in [("README.md", "# tiny\n"), ("tutorials/a.md", "# a\n"),
                      ("results/README.md", "# results\n")]:  # fmt: skip
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(text)
    (root / "docs").mkdir()
    (root / "docs" / "x.png").write_bytes((ROOT / "docs" / "mission.png").read_bytes())
    (root / "notebooks").mkdir()
    nbformat.write(_exercise_notebook(), root / "notebooks" / "01_exercise.ipynb")
    return root


@pytest.mark.browser
def test_instructor_site_folds_the_solution_and_the_student_site_has_none(tmp_path):
    needs_book_extra(*SITE_MODULES)
    repo = _tiny_repo(tmp_path / "repo")
    pages = {}
    for student in (False, True):
        out = tmp_path / ("student" if student else "instructor")
        cmd = [sys.executable, str(BUILD_SCRIPT), "--out", str(out), "--repo", str(repo),
               "--allow-errors"] + (["--student"] if student else [])  # fmt: skip
        run = subprocess.run(cmd, capture_output=True, text=True, timeout=600, cwd=ROOT)
        assert run.returncode == 0, run.stderr[-3000:]
        pages[student] = (out / "notebooks" / "01_exercise.html").read_text(encoding="utf-8")
        everything = " ".join(p.read_text("utf-8", "replace") for p in out.rglob("*.html"))
        everything += " ".join(p.read_text("utf-8", "replace") for p in out.rglob("*.ipynb"))
        if student:
            assert "SECRET-LINE" not in everything, "a solution reached the student site"
            src = out.with_name(out.name + "-src")
            assert "SECRET-LINE" not in (src / "notebooks" / "01_exercise.ipynb").read_text()
    instructor, student = pages[False], pages[True]
    assert instructor.count("<summary>show solution</summary>") == 1, instructor[-3000:]
    assert "show solution" in instructor and "SECRET-LINE" in instructor
    assert "check: 5" in instructor  # the solution ran: its check's output is on the page
    assert "show solution" not in student and "NotImplementedError" in student
    for page in pages.values():
        assert "launch this lesson on Binder" in page and "01_exercise.ipynb" in page


def test_stage_copies_the_sites_sources_in_the_repository_layout(tmp_path):
    notebooks = book.stage(ROOT, tmp_path / "src")
    assert [p.name for p in notebooks] == sorted(p.name for p in ROOT.glob("notebooks/*.ipynb"))
    assert len(notebooks) == 8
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
     ("test_mode", "yes", TypeError), ("allow_errors", 1, TypeError),
     ("student", "1", TypeError), ("panels", None, TypeError)],
)  # fmt: skip
def test_execution_config_names_the_bad_field(field, value, error):
    with pytest.raises(error, match=rf"ExecutionConfig\.{field} .*{re.escape(repr(value))}"):
        book.ExecutionConfig(**{field: value})


def test_conf_serves_mathjax_locally_and_no_widget_scripts():
    needs_book_extra("sphinx-mathjax-offline")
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
    needs_book_extra(*SITE_MODULES)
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
    needs_book_extra("playwright.sync_api")
    from playwright.sync_api import sync_playwright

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
        self.context.route(re.compile(r"^(?!(file|data|blob|about):)"), self.abort_remote)
        self.context.on("requestfailed", self.record_failure)

    def abort_remote(self, route) -> None:
        self.remote.append(route.request.url)
        route.abort()

    def record_failure(self, request) -> None:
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
    assert len(expected) == 1 + 8 + 4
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
    # The replay is the mission's: every object's clip runs on the robot's one timeline.
    viewers = [f for f in page.frames if f.evaluate("typeof viewer !== 'undefined'")]
    assert viewers, "no meshcat viewer in the page's frames"
    for frame in viewers:
        clips = "viewer.animator.actions.map(a => a.getClip().duration)"
        lengths = frame.evaluate(f"[...new Set({clips})]")
        assert len(lengths) == 1, f"the clips loop on {len(lengths)} different timelines"
    assert not visit.remote, f"requests left file://: {visit.remote}"


def _live_panel(page, lesson: str):
    panels = page.locator(".mwnav-live-panel")
    assert panels.count() >= 1, f"{lesson}: no panel responds on the site"
    panel = panels.first
    panel.scroll_into_view_if_needed()
    return panel


def _shown(panel) -> tuple[str, str, int]:
    image = panel.locator("img[data-mwnav-image]")
    src, width = image.evaluate("i => [i.src, i.naturalWidth]")
    return src, panel.locator("[data-mwnav-label]").inner_html(), width


@pytest.mark.browser
@pytest.mark.parametrize(
    ("lesson", "control"),
    [("02_choosing_the_next_waypoint", "gamma"), ("04_single_vs_multiple_shooting", "horizon N"),
     ("05_adaptive_behaviours", "turn correction")],
)  # fmt: skip
def test_precomputed_panels_respond_offline(site, visit, lesson, control):
    page = visit.open(site / "notebooks" / f"{lesson}.html")
    page.wait_for_load_state("networkidle")
    panel = _live_panel(page, lesson)
    before = _shown(panel)
    assert before[2] > 0, "the panel's picture did not decode"
    box = panel.locator(".mwnav-live-control", has_text=control).locator("input")
    assert box.count() == 1, f"{lesson}: no live control {control!r}"
    if box.get_attribute("type") == "checkbox":
        box.click()
    else:  # a user's keys: focus the slider, one step to the left or the right
        box.focus()
        at_end = box.get_attribute("value") == box.get_attribute("max")
        page.keyboard.press("ArrowLeft" if at_end else "ArrowRight")
    page.wait_for_timeout(200)
    after = _shown(panel)
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    panel.screenshot(path=str(ARTIFACTS / f"{lesson}_live_panel.png"))
    assert after[0] != before[0], f"{lesson}: moving {control!r} did not change the picture"
    assert after[1] != before[1], f"{lesson}: moving {control!r} did not change the label"
    assert after[2] > 0, "the new picture did not decode"
    assert not visit.remote, f"requests left file://: {sorted(set(visit.remote))}"
    assert not visit.failed, visit.failed


@pytest.mark.browser
def test_every_solution_is_folded_on_the_instructor_site(site):
    student = _load_student()
    blocks = 0
    for path in sorted((ROOT / "notebooks").glob("*.ipynb")):
        nb = json.loads(path.read_text(encoding="utf-8"))
        blocks += sum(
            bool(student.solution_blocks("".join(c["source"])))
            for c in nb["cells"]
            if c["cell_type"] == "code"
        )
    pages = " ".join(p.read_text("utf-8") for p in (site / "notebooks").glob("*.html"))
    assert pages.count("<summary>show solution</summary>") == blocks


def _load_student():
    spec = importlib.util.spec_from_file_location(
        "mwnav_course_student_test", ROOT / "mwnav" / "course" / "student.py"
    )
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module

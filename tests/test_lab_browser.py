"""The lessons as a student meets them: ``make lab``, each notebook run in JupyterLab in Chromium.

JupyterLab is started the way the README tells students to, through the Makefile's ``lab``
target, with only what a test needs added (``LAB_ARGS``: a fixed port and token, no browser, a
private settings folder that turns autosave off so the committed notebooks stay without outputs)
and ``MWNAV_TEST_MODE=1`` so that long loops are short. ``MPLBACKEND`` is removed from the
environment, as in a student's shell: the kernel must draw its figures inline by itself.

Playwright drives the system's Chromium (``/usr/bin/chromium``, installed by ``.ci/run``; its own
browser download is never used). For every notebook: open it, Run All, wait until the kernel is
idle, then check that no cell shows an error, that every matplotlib figure has been decoded
(natural width > 0), that every mwnav panel shows its picture at its natural size and fits on
the screen with its controls, and that one interaction per panel (a slider moved with the
keyboard, a checkbox, a Run button) changes its picture. A screenshot of each notebook and of
each panel goes to ``artifacts/lab/``. The server (and with it every kernel) is shut down at the
end, also on failure, and no meshcat server is left running.
"""

from __future__ import annotations

import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import time
import urllib.request
from dataclasses import dataclass
from pathlib import Path

import headless_chromium
import pytest

pytestmark = pytest.mark.browser

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("0[1-7]_*.ipynb"))
ARTIFACTS = ROOT / "artifacts" / "lab"
WINDOW = {"width": 1400, "height": 1000}
PANEL_MAX_WIDTH = 900  # px: a 1366 x 768 screen, less JupyterLab's sidebar and the cell's margins
# Settings a student could set in Settings -> Settings Editor: no autosave (the test must not write
# outputs into the committed notebooks) and every cell kept in the page (so that figures far down
# a notebook are in the DOM to be checked).
SETTINGS = {
    "@jupyterlab/docmanager-extension/plugin.jupyterlab-settings": {"autosave": False},
    "@jupyterlab/notebook-extension/tracker.jupyterlab-settings": {"windowingMode": "none"},
    "@jupyterlab/apputils-extension/notification.jupyterlab-settings": {
        "fetchNews": "false",
        "checkForUpdates": False,
    },
}
# The notebook's scrolling area: what a student sees of it at once.
SCROLLER = ".jp-NotebookPanel:not(.lm-mod-hidden) .jp-WindowedPanel-outer"
RUN_ALL_TIMEOUT_S = 180  # per notebook; each runs in well under a minute under test
INTERACTION_TIMEOUT_S = 60


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _api(url: str, token: str, *, method: str = "GET") -> object:
    request = urllib.request.Request(
        url, method=method, headers={"Authorization": f"token {token}"}
    )
    with urllib.request.urlopen(request, timeout=10) as response:
        body = response.read()
    return json.loads(body) if body else None


def _stat(pid: int) -> list[str] | None:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None


def _descendants(pid: int) -> set[tuple[int, str]]:
    """Every process below ``pid``, as (pid, start time).

    Read from /proc: kernels, and any server they start, run in sessions of their own. The start
    time tells a process from a later one that was given the same pid.
    """
    children: dict[int, list[int]] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        fields = _stat(int(stat.parent.name))
        if fields:
            children.setdefault(int(fields[1]), []).append(int(stat.parent.name))
    found, todo = set(), [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            fields = _stat(child)
            if fields and (child, fields[19]) not in found:
                found.add((child, fields[19]))
                todo.append(child)
    return found


def _alive(process: tuple[int, str]) -> bool:
    """Whether that very process (pid and start time) still runs (a zombie does not)."""
    fields = _stat(process[0])
    return bool(fields) and fields[19] == process[1] and fields[0] != "Z"


@dataclass(frozen=True)
class Lab:
    """The running server: its URL, token, process id, and the processes seen below it."""

    base: str
    token: str
    pid: int
    seen: set[tuple[int, str]]


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    """``make lab`` on a free port; yields (base URL, token); shuts everything down after."""
    headless_chromium.executable()  # skips where there is none
    pytest.importorskip("playwright.sync_api", reason="pip install -e '.[test]' installs it")
    pytest.importorskip("jupyterlab", reason="jupyterlab is missing: pip install -e '.[lab]'")
    if shutil.which("make") is None:
        pytest.skip("make not found: the test starts JupyterLab through `make lab`")
    home = tmp_path_factory.mktemp("lab")
    settings = home / "settings"
    for name, value in SETTINGS.items():
        (settings / name).parent.mkdir(parents=True, exist_ok=True)
        (settings / name).write_text(json.dumps(value))
    port, token = _free_port(), secrets.token_hex(16)
    lab_args = " ".join([
        "--no-browser", f"--port={port}", "--ServerApp.port_retries=0", "--ip=127.0.0.1",
        f"--IdentityProvider.token={token}", f"--LabApp.user_settings_dir={settings}",
        f"--LabApp.workspaces_dir={home / 'workspaces'}", "--LabApp.news_url=",
        "--LabApp.expose_app_in_browser=True",  # window.jupyterapp: its commands, for Run All
        f"--FileCheckpoints.checkpoint_dir={home / 'checkpoints'}",  # not in notebooks/
        *(["--allow-root"] if os.geteuid() == 0 else []),  # CI containers run as root
    ])  # fmt: skip
    env = {k: v for k, v in os.environ.items() if k not in ("MPLBACKEND", "PYTEST_CURRENT_TEST")}
    env["MWNAV_TEST_MODE"] = "1"
    env["JUPYTER_RUNTIME_DIR"] = str(home / "runtime")  # connection files, cookie secret
    log = (home / "lab.log").open("w")
    from mwnav.viz import running_meshcat_servers

    meshcat_before = running_meshcat_servers()
    server = subprocess.Popen(
        ["make", "--no-print-directory", "lab", f"LAB_ARGS={lab_args}"],
        cwd=ROOT, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
    )  # fmt: skip
    base = f"http://127.0.0.1:{port}"
    seen: set[tuple[int, str]] = set()  # every process seen below the server (kernels, ...)
    try:
        deadline = time.monotonic() + 120
        while True:
            try:
                _api(f"{base}/api/status", token)
                break
            except OSError:
                if server.poll() is not None or time.monotonic() > deadline:
                    log.flush()
                    pytest.fail(f"`make lab` did not serve {base}:\n{_tail(home / 'lab.log')}")
                time.sleep(0.5)
        yield Lab(base, token, server.pid, seen)
    finally:
        processes = seen | _descendants(server.pid)
        try:  # the server's own shutdown also shuts down every kernel it started
            _api(f"{base}/api/shutdown", token, method="POST")
            server.wait(timeout=30)
        except (OSError, subprocess.TimeoutExpired):
            pass
        processes |= _descendants(server.pid)
        if server.poll() is None:
            os.kill(server.pid, signal.SIGKILL)
        for process in processes:
            if _alive(process):
                try:
                    os.kill(process[0], signal.SIGKILL)
                except ProcessLookupError:
                    pass
        server.wait(timeout=10)
        log.close()
        saved = [nb.name for nb in NOTEBOOKS if _strip_outputs(nb)]
        assert not saved, f"JupyterLab saved outputs into {saved} (stripped again)"
        time.sleep(0.5)
        left = sorted(pid for pid, start in processes if _alive((pid, start)))
        assert not left, f"processes left behind by `make lab`: {left}"
        from mwnav.viz import running_meshcat_servers

        assert running_meshcat_servers() == meshcat_before, "a meshcat server was left running"


def _strip_outputs(notebook: Path) -> bool:
    """Remove outputs JupyterLab saved into a committed notebook; True if there were any.

    Only outputs and execution counts go: anything else in the file (someone may be editing it
    while the test runs) stays as it is.
    """
    nb = json.loads(notebook.read_text(encoding="utf-8"))
    code = [c for c in nb["cells"] if c["cell_type"] == "code"]
    if not any(c.get("outputs") or c.get("execution_count") is not None for c in code):
        return False
    for cell in code:
        cell["outputs"], cell["execution_count"] = [], None
    notebook.write_text(json.dumps(nb, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    return True


def _tail(path: Path, n: int = 3000) -> str:
    return path.read_text(errors="replace")[-n:]


@pytest.fixture(scope="module")
def browser(lab):
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        executable = headless_chromium.executable()
        chromium = p.chromium.launch(executable_path=executable, args=headless_chromium.LAUNCH_ARGS)
        try:
            yield chromium
        finally:
            chromium.close()


# --- driving JupyterLab ------------------------------------------------------------------------
# Not awaited: the command's promise settles only when every cell has run (evaluate has no timeout).
JS_RUN_ALL = "() => { window.jupyterapp.commands.execute('notebook:run-all-cells'); return true; }"
# The kernel's own status: the toolbar's indicator reads "idle" before the kernel has even started.
JS_KERNEL = """() => {
  const w = window.jupyterapp && window.jupyterapp.shell.currentWidget;
  const kernel = w && w.sessionContext && w.sessionContext.session
                 && w.sessionContext.session.kernel;
  return kernel ? kernel.connectionStatus + '/' + kernel.status : 'none';
}"""
JS_STATE = """() => {
  const panel = document.querySelector('.jp-NotebookPanel:not(.lm-mod-hidden)');
  if (!panel) return null;
  const cells = [...panel.querySelectorAll('.jp-CodeCell')];
  const prompts = cells.map(c => (c.querySelector('.jp-InputPrompt') || {}).textContent || '');
  return {
    code_cells: cells.length,
    done: prompts.filter(p => /\\[\\d+\\]/.test(p)).length,
    busy: prompts.filter(p => p.includes('*')).length,
    kernel: (KERNEL)(),
  };
}""".replace("KERNEL", JS_KERNEL)
JS_ERRORS = """() => [...document.querySelectorAll(
    '.jp-NotebookPanel:not(.lm-mod-hidden) .jp-OutputArea-output')]
  .filter(o => o.matches('[data-mime-type="application/vnd.jupyter.stderr"]')
               || o.querySelector('[data-mime-type="application/vnd.jupyter.error"]')
               || /Error displaying widget|Failed to load model class/.test(o.textContent))
  .map(o => o.textContent.slice(0, 600))"""
JS_FIGURES = """() => [...document.querySelectorAll(
    '.jp-NotebookPanel:not(.lm-mod-hidden) .jp-RenderedImage img')]
  .map(i => ({natural: i.naturalWidth, width: i.getBoundingClientRect().width}))"""
JS_PANELS = """() => [...document.querySelectorAll(
    '.jp-NotebookPanel:not(.lm-mod-hidden) .mwnav-panel')].map((p, k) => {
  const img = p.querySelector('img');
  const r = p.getBoundingClientRect();
  return {
    index: k,
    height: r.height,
    src: img ? img.src : null,
    natural: img ? img.naturalWidth : 0,
    width: img ? img.getBoundingClientRect().width : 0,
    primary: p.querySelectorAll('.mwnav-primary').length,
    // What the panel needs across: its picture and every control (the label wraps below).
    needs: Math.max(0, ...[...p.querySelectorAll(
        'img, .widget-slider, .widget-checkbox, .widget-dropdown, .widget-text, .widget-play, '
        + '.widget-button')].map(e => e.getBoundingClientRect().right - r.left)),
    overflows: p.scrollWidth > p.clientWidth + 1,
  };
})"""


def _wait_idle(page, expected_cells: int, timeout: float) -> dict:
    deadline = time.monotonic() + timeout
    state = None
    while time.monotonic() < deadline:
        state = page.evaluate(JS_STATE)
        if (
            state
            and state["code_cells"] == expected_cells
            and state["done"] == expected_cells
            and state["busy"] == 0
            and state["kernel"] == "connected/idle"
        ):
            return state
        if state and state["busy"] == 0 and state["kernel"] == "connected/idle":
            if page.evaluate(JS_ERRORS):  # Run All stops at a failing cell: report it
                return state
        time.sleep(0.5)
    raise AssertionError(f"the notebook did not finish within {timeout:.0f} s: {state}")


def _code_cells(notebook: Path) -> int:
    cells = json.loads(notebook.read_text())["cells"]
    return sum(c["cell_type"] == "code" and "".join(c["source"]).strip() != "" for c in cells)


def _interact(page, panel) -> str:
    """Move the panel's first control as a student would (then Run, if it has one)."""
    primary = panel.locator(".mwnav-primary").first
    kind = primary.evaluate(
        "e => e.matches('.widget-slider') ? 'slider' : e.matches('.widget-checkbox') ? "
        "'checkbox' : e.matches('button') ? 'button' : e.className"
    )
    if kind == "slider":
        primary.locator(".noUi-handle").first.focus()
        page.keyboard.press("ArrowRight")
        done = "slider one step right (keyboard)"
    elif kind == "checkbox":
        primary.locator("input[type=checkbox]").click()
        done = "checkbox"
    elif kind == "button":
        done = ""
    else:
        raise AssertionError(f"a panel's first control is not a slider, checkbox or button: {kind}")
    run = panel.get_by_role("button", name="Run", exact=True)
    if run.count():  # a closed-loop panel redraws on its Run button only
        run.click()
        done = f"{done} + Run" if done else "Run"
    return done


@pytest.mark.parametrize("notebook", NOTEBOOKS, ids=[nb.stem for nb in NOTEBOOKS])
def test_notebook_runs_and_its_panels_respond_in_jupyterlab(lab, browser, notebook):
    base, token = lab.base, lab.token
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    context = browser.new_context(viewport=WINDOW)
    page = context.new_page()
    messages: list[str] = []
    page.on("pageerror", lambda err: messages.append(f"page error: {err}"))
    tic = time.monotonic()
    try:
        # A workspace of its own, reset: only this notebook opens (no tabs restored from the last).
        page.goto(f"{base}/lab/workspaces/{notebook.stem}/tree/{notebook.name}?reset&token={token}")
        page.wait_for_function(f"() => ({JS_KERNEL})() === 'connected/idle'", timeout=90_000)
        page.evaluate(JS_RUN_ALL)
        _wait_idle(page, _code_cells(notebook), RUN_ALL_TIMEOUT_S)
        ran = time.monotonic() - tic
        page.screenshot(path=str(ARTIFACTS / f"{notebook.stem}.png"))

        errors = page.evaluate(JS_ERRORS)
        assert not errors, f"{notebook.name} shows errors after Run All:\n" + "\n".join(errors)

        figures = page.evaluate(JS_FIGURES)
        # Every lesson draws with matplotlib: none inline means the kernel got a non-inline
        # backend (e.g. MPLBACKEND=Agg inherited from the shell that started JupyterLab).
        assert figures, f"{notebook.name} shows no matplotlib figure after Run All"
        broken = [f for f in figures if f["natural"] <= 0]
        assert not broken, f"{len(broken)} of {len(figures)} figures were not rendered"

        panels = page.evaluate(JS_PANELS)
        visible = page.evaluate(
            f"() => document.querySelector({SCROLLER!r}).getBoundingClientRect().height"
        )
        report = []
        for info in panels:
            k = info["index"]
            panel = page.locator(".jp-NotebookPanel:not(.lm-mod-hidden) .mwnav-panel").nth(k)
            panel.scroll_into_view_if_needed()
            assert info["natural"] > 0, f"panel {k} has no picture"
            assert info["primary"] == 1, f"panel {k} marks {info['primary']} first controls"
            # Drawn at its natural size (not stretched to the cell's width: blurry) ...
            assert abs(info["width"] - info["natural"]) <= 1, info
            # ... and the panel (controls and picture) fits on the screen at once, and across
            # in the 900 px a 1366 px laptop leaves a notebook beside JupyterLab's sidebar.
            assert info["height"] <= visible, (info, visible)
            assert info["needs"] <= PANEL_MAX_WIDTH and not info["overflows"], info
            before = info["src"]
            done = _interact(page, panel)
            page.wait_for_function(
                """([k, before]) => {
                  const p = document.querySelectorAll(
                    '.jp-NotebookPanel:not(.lm-mod-hidden) .mwnav-panel')[k];
                  const img = p && p.querySelector('img');
                  return img && img.src !== before && img.naturalWidth > 0;
                }""",
                arg=[k, before],
                timeout=INTERACTION_TIMEOUT_S * 1000,
            )
            panel.screenshot(path=str(ARTIFACTS / f"{notebook.stem}-panel{k}.png"))
            report.append(f"panel {k}: {done}")
        _wait_idle(page, _code_cells(notebook), INTERACTION_TIMEOUT_S)
        errors = page.evaluate(JS_ERRORS)
        assert not errors, f"{notebook.name} shows errors after the interactions:\n" + "\n".join(
            errors
        )
        assert not messages, messages
        # The whole notebook in one picture: a window as tall as its content.
        tall = page.evaluate(f"() => document.querySelector({SCROLLER!r}).scrollHeight")
        page.set_viewport_size({"width": WINDOW["width"], "height": min(tall + 200, 20_000)})
        page.wait_for_timeout(500)
        page.screenshot(path=str(ARTIFACTS / f"{notebook.stem}-whole.png"))
        line = (
            f"{notebook.name}: Run All {ran:.1f} s, {len(figures)} figures, "
            f"{len(panels)} panels ({'; '.join(report) or 'none'}), "
            f"{time.monotonic() - tic:.1f} s in all"
        )
        print(line)
        with (ARTIFACTS / "summary.txt").open("a") as f:
            f.write(line + "\n")
    finally:
        context.close()
        lab.seen.update(_descendants(lab.pid))  # before its kernel goes: what it started
        for session in _api(f"{base}/api/sessions", token):  # one kernel at a time
            _api(f"{base}/api/sessions/{session['id']}", token, method="DELETE")

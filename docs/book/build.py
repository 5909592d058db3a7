"""Build the course site: ``python docs/book/build.py [--out build/book] [--test-mode]``.

Four steps, each one plain:

1. stage: copy README.md (and the picture it shows), the notebooks, the tutorials, the results
   summary and this folder's index page into ``<out>-src/``, in the repository's layout, so the
   relative links between them keep working (remote images, i.e. the Binder badge, become text);
2. execute every notebook with nbclient (a fresh kernel each, in the notebooks' folder), the full
   lessons by default or with ``MWNAV_TEST_MODE=1`` (``--test-mode``: the short loops of the tests);
3. freeze each widget panel into static HTML (:func:`mwnav.viz.book.freeze_widgets`), since the
   ipywidgets page scripts exist only on CDNs;
4. render with Sphinx and myst-nb (configuration: ``conf.py`` beside this file) into ``<out>``.

A notebook whose cell fails stops the build with the notebook's name and the error (with
``--allow-errors`` the build goes on and the traceback is shown on the page). The table printed
at the end gives each notebook's execution time.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import re
import shutil
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
# What the site is made of, relative to the repository root.
SOURCES = ("README.md", "docs/*.png", "notebooks/*.ipynb", "tutorials/*.md", "results/README.md")


class BookBuildError(RuntimeError):
    """The site could not be built (a notebook failed, Sphinx failed, or a source is missing)."""


@dataclass(frozen=True)
class ExecutionConfig:
    """How the notebooks are executed.

    Parameters
    ----------
    test_mode : bool
        Run them with ``MWNAV_TEST_MODE=1`` (the short loops of the tests) instead of in full.
    timeout : int
        Seconds allowed per cell.
    allow_errors : bool
        Keep going past a failing cell (its traceback is shown on the page) instead of stopping.
    jobs : int
        Notebooks executed at once, each in its own kernel.
    """

    test_mode: bool = False
    timeout: int = 1800
    allow_errors: bool = False
    jobs: int = 1

    def __post_init__(self) -> None:
        for name in ("timeout", "jobs"):
            value = getattr(self, name)
            if not (isinstance(value, int) and not isinstance(value, bool) and value >= 1):
                raise ValueError(f"ExecutionConfig.{name} must be an integer >= 1, got {value!r}")
        for name in ("test_mode", "allow_errors"):
            if not isinstance(getattr(self, name), bool):
                raise TypeError(
                    f"ExecutionConfig.{name} must be True or False, got {getattr(self, name)!r}"
                )


@dataclass(frozen=True)
class NotebookRun:
    """One executed notebook: its name, seconds taken, cells, panels frozen, cells that failed."""

    name: str
    seconds: float
    cells: int
    panels: int
    errors: int


_ANSI = re.compile(r"\x1b\[[0-9;]*m")  # the colours of IPython's tracebacks
# A markdown image whose source is on the web, e.g. README's Binder badge.
_REMOTE_IMAGE = re.compile(r"!\[([^\]]*)\]\((?:https?:)?//[^)\s]+\)")


def offline_markdown(text: str) -> str:
    """Markdown with every remote image replaced by its alt text (a link around it stays).

    The site must open with no network request, and a badge is not worth one.
    """
    return _REMOTE_IMAGE.sub(lambda m: m.group(1) or "image", text)


def stage(repo: Path, src: Path) -> list[Path]:
    """Copy the site's sources into ``src`` (emptied first); returns the staged notebooks."""
    if src.exists():
        shutil.rmtree(src)
    src.mkdir(parents=True)
    for pattern in SOURCES:
        matches = sorted(repo.glob(pattern))
        if not matches:
            raise BookBuildError(f"no file matches {pattern!r} in {repo}: is this a mwnav clone?")
        for path in matches:
            target = src / path.relative_to(repo)
            target.parent.mkdir(parents=True, exist_ok=True)
            if path.suffix == ".md":
                target.write_text(offline_markdown(path.read_text(encoding="utf-8")), "utf-8")
            else:
                shutil.copy2(path, target)
    shutil.copy2(HERE / "index.md", src / "index.md")
    return sorted((src / "notebooks").glob("*.ipynb"))


def kernel_env(*, test_mode: bool, repo: Path = REPO) -> dict[str, str]:
    """The environment of the notebooks' kernels.

    Figures inline, the test-mode switch as asked, and ``import mwnav`` from the tree being built
    (ahead of any installed copy).
    """
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(repo), env.get("PYTHONPATH")]))
    # The tests run with MPLBACKEND=Agg; inherited by a kernel it would remove every figure.
    env["MPLBACKEND"] = "module://matplotlib_inline.backend_inline"
    env.pop("MWNAV_TEST_MODE", None)
    if test_mode:
        env["MWNAV_TEST_MODE"] = "1"
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    return env


def _widget_freezer():
    """:func:`mwnav.viz.book.freeze_widgets`, loaded from its file.

    That module needs only the standard library; loading it by path keeps the site's build from
    importing the whole package (the notebooks' kernels do that, from the tree being built).
    """
    path = REPO / "mwnav" / "viz" / "book.py"
    spec = importlib.util.spec_from_file_location("_mwnav_viz_book", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.freeze_widgets


def execute(path: Path, config: ExecutionConfig, repo: Path = REPO) -> NotebookRun:
    """Execute one staged notebook in place and freeze its widgets; returns what it took."""
    import nbformat
    from nbclient import NotebookClient
    from nbclient.exceptions import CellExecutionError, CellTimeoutError

    print(f"executing {path.name} ...", file=sys.stderr, flush=True)
    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(
        nb,
        timeout=config.timeout,
        kernel_name="python3",
        resources={"metadata": {"path": str(path.parent)}},
        store_widget_state=True,
        allow_errors=config.allow_errors,
    )
    start = time.perf_counter()
    try:
        client.execute(env=kernel_env(test_mode=config.test_mode, repo=repo))
    except (CellExecutionError, CellTimeoutError) as err:
        text = _ANSI.sub("", str(err))
        raise BookBuildError(
            f"notebook {path.name} failed while building the site:\n{text}"
        ) from err
    seconds = time.perf_counter() - start
    panels = _widget_freezer()(nb)
    nbformat.write(nb, path)
    code = [cell for cell in nb.cells if cell.cell_type == "code"]
    errors = sum(any(o.get("output_type") == "error" for o in c.get("outputs", [])) for c in code)
    return NotebookRun(path.name, seconds, len(code), panels, errors)


def render(src: Path, out: Path, *, quiet: bool = True) -> None:
    """Run Sphinx (html builder, fresh environment) on the staged sources."""
    from sphinx.cmd.build import build_main

    if out.exists():
        shutil.rmtree(out)
    args = ["-b", "html", "-E", "-c", str(HERE), "-d", str(src / ".doctrees"), str(src), str(out)]
    status = build_main([*args, "-q"] if quiet else args)
    if status != 0:
        raise BookBuildError(f"sphinx-build exited with status {status}; see the messages above")


def build(
    out: Path, *, repo: Path = REPO, config: ExecutionConfig | None = None
) -> tuple[list[NotebookRun], float]:
    """Stage, execute, freeze and render the site into ``out``.

    Returns the notebook runs and the seconds Sphinx took to render.
    """
    config = ExecutionConfig() if config is None else config
    out = Path(out).resolve()
    src = out.with_name(out.name + "-src")
    notebooks = stage(Path(repo), src)
    if config.jobs == 1:
        runs = [execute(nb, config, Path(repo)) for nb in notebooks]
    else:
        n = len(notebooks)
        with ProcessPoolExecutor(max_workers=config.jobs) as pool:
            runs = list(pool.map(execute, notebooks, [config] * n, [Path(repo)] * n))
    start = time.perf_counter()
    render(src, out)
    return runs, time.perf_counter() - start


def table(runs: list[NotebookRun], *, render_s: float, total_s: float, test_mode: bool) -> str:
    """A markdown table of the build's times."""
    mode = "MWNAV_TEST_MODE=1" if test_mode else "MWNAV_TEST_MODE unset: full lessons"
    lines = [
        f"| notebook ({mode}) | code cells | failed cells | panels frozen | execute s |",
        "|---|---|---|---|---|",
    ]
    lines += [f"| {r.name} | {r.cells} | {r.errors} | {r.panels} | {r.seconds:.1f} |" for r in runs]
    lines.append(f"| all notebooks | | | | {sum(r.seconds for r in runs):.1f} |")
    lines.append(f"| Sphinx render | | | | {render_s:.1f} |")
    lines.append(f"| **total** | | | | **{total_s:.1f}** |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=REPO / "build" / "book")
    parser.add_argument(
        "--repo", type=Path, default=REPO, help="the mwnav tree to build from (default: this one)"
    )
    parser.add_argument(
        "--test-mode", action="store_true", help="run the notebooks with MWNAV_TEST_MODE=1 (quick)"
    )
    parser.add_argument("--jobs", type=int, default=1, help="notebooks executed at once")
    parser.add_argument("--timeout", type=int, default=1800, help="seconds allowed per cell")
    parser.add_argument(
        "--allow-errors", action="store_true", help="show failing cells instead of stopping"
    )
    args = parser.parse_args(argv)
    start = time.perf_counter()
    try:
        config = ExecutionConfig(
            test_mode=args.test_mode,
            timeout=args.timeout,
            allow_errors=args.allow_errors,
            jobs=args.jobs,
        )
        runs, render_s = build(args.out, repo=args.repo.resolve(), config=config)
    except (BookBuildError, ValueError, TypeError) as err:
        print(f"make book: {err}", file=sys.stderr)
        return 1
    total = time.perf_counter() - start
    print(table(runs, render_s=render_s, total_s=total, test_mode=args.test_mode))
    print(f"\nsite: {args.out.resolve() / 'index.html'}")
    failed = [r.name for r in runs if r.errors]
    if failed:  # only with --allow-errors: the site is built, the failures are on its pages
        print(f"cells failed in {', '.join(failed)}; their tracebacks are on the pages")
    return 0


if __name__ == "__main__":
    sys.exit(main())

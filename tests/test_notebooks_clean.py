"""The notebooks are committed clean: no outputs, no execution counts, and each one teaches with
at least one ``assert`` cell and one picture or widget from the package.

Stored outputs go stale and bloat diffs (underactuated and gtbook fail their builds on them); a
notebook that asserts nothing can silently stop showing what its text claims.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import nbformat
import pytest

NOTEBOOKS = Path(__file__).resolve().parent.parent / "notebooks"
PATHS = sorted(NOTEBOOKS.glob("*.ipynb"))
# The six lessons (07, the reproduction of the paper, is checked when present).
LESSONS = (
    "01_worlds_and_mapping",
    "02_choosing_the_next_waypoint",
    "03_paths_and_yaw",
    "04_single_vs_multiple_shooting",
    "05_adaptive_behaviours",
    "06_full_mission",
)
# A call that draws or builds a widget: mwnav.viz's plot_*/animate*/show_html/mission_html, or a
# panel function from mwnav.viz.widgets (named *_panel).
PICTURE = re.compile(r"\b(plot_\w+|\w+_panel|show_html|mission_html|animate\w*)\s*\(")


def _code(cell) -> str:
    """A code cell's source without IPython magics and shell escapes (not Python syntax)."""
    return "\n".join(
        line for line in cell.source.splitlines() if not line.lstrip().startswith(("%", "!"))
    )


def _has_assert(source: str) -> bool:
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return False
    return any(isinstance(node, ast.Assert) for node in ast.walk(tree))


def test_the_six_lessons_exist():
    names = {p.stem for p in PATHS}
    missing = [name for name in LESSONS if name not in names]
    assert not missing, f"notebooks missing from {NOTEBOOKS}: {missing}"


@pytest.mark.parametrize("path", PATHS, ids=[p.name for p in PATHS])
def test_notebook_is_committed_clean(path):
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    assert nb.metadata.get("kernelspec", {}).get("name") == "python3", (
        f"{path.name}: set the kernelspec to python3"
    )
    assert "widgets" not in nb.metadata, f"{path.name}: stored widget state; strip it"
    for k, cell in enumerate(nb.cells):
        if cell.cell_type != "code":
            continue
        assert cell.outputs == [], f"{path.name}: cell {k} has stored outputs; strip them"
        assert cell.execution_count is None, f"{path.name}: cell {k} has an execution count"


@pytest.mark.parametrize("path", PATHS, ids=[p.name for p in PATHS])
def test_notebook_asserts_and_shows(path):
    nb = nbformat.read(path, as_version=4)
    code = [_code(c) for c in nb.cells if c.cell_type == "code"]
    assert any(_has_assert(src) for src in code), f"{path.name}: no cell asserts what it claims"
    assert any(PICTURE.search(src) for src in code), (
        f"{path.name}: no plot, animation or widget panel from mwnav.viz"
    )
    assert any(c.cell_type == "markdown" for c in nb.cells), f"{path.name}: no explanation"
    for k, src in enumerate(code):
        try:
            ast.parse(src)
        except SyntaxError as err:  # pragma: no cover - the message is the point
            pytest.fail(f"{path.name}: code cell {k} is not valid Python: {err}")


def test_the_checks_can_fail(tmp_path):
    """The detectors reject a notebook with outputs and no asserts (the test is not vacuous)."""
    nb = nbformat.v4.new_notebook()
    cell = nbformat.v4.new_code_cell("x = 1\nx")
    cell.execution_count = 3
    cell.outputs = [nbformat.v4.new_output("execute_result", data={"text/plain": "1"})]
    nb.cells = [cell]
    assert cell.outputs and cell.execution_count == 3
    assert not _has_assert(_code(cell))
    assert not PICTURE.search(_code(cell))
    assert _has_assert("assert x == 1") and PICTURE.search("panel = yaw_dials_panel()")
    assert _code(nbformat.v4.new_code_cell("%time y = 2\nassert y")) == "assert y"

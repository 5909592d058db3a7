"""Every ```python block of every guide in tutorials/ runs, in order, in one namespace per guide."""

import re
from pathlib import Path

import pytest

TUTORIALS = sorted((Path(__file__).resolve().parents[1] / "tutorials").glob("*.md"))
BLOCK = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


def test_there_are_tutorials_with_code():
    assert len(TUTORIALS) >= 4
    assert all(BLOCK.search(p.read_text()) for p in TUTORIALS)


@pytest.mark.parametrize("guide", TUTORIALS, ids=[p.stem for p in TUTORIALS])
def test_tutorial_code_runs(guide, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # guides may write files; keep them out of the repo
    namespace: dict = {"__name__": f"tutorial_{guide.stem}"}
    for k, block in enumerate(BLOCK.findall(guide.read_text())):
        code = compile(block, f"{guide.name}[block {k + 1}]", "exec")
        exec(code, namespace)

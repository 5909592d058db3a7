"""Binder's pinned requirements name exactly the runtime dependencies of pyproject.toml."""

import re
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _name(requirement: str) -> str:
    return re.split(r"[<>=!~\[; ]", requirement.strip(), maxsplit=1)[0].lower().replace("_", "-")


def test_binder_requirements_match_pyproject_dependencies():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    declared = {_name(r) for r in project["dependencies"]}
    lines = (ROOT / "binder" / "requirements.txt").read_text().splitlines()
    reqs = [ln for ln in (ln.strip() for ln in lines) if ln and not ln.startswith("#")]
    assert "-e ." in reqs, "binder must install mwnav itself (-e .)"
    pinned = [r for r in reqs if r != "-e ."]
    assert all("==" in r for r in pinned), f"binder requirements must be pinned: {pinned}"
    assert {_name(r) for r in pinned} == declared


def test_binder_runtime_matches_requires_python():
    runtime = (ROOT / "binder" / "runtime.txt").read_text().strip()
    assert runtime.startswith("python-3.")
    minor = int(runtime.split(".")[1])
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["requires-python"] == ">=3.11" and minor >= 11

"""mwnav bench compare: two checkouts, the same missions, one run."""

from __future__ import annotations

from pathlib import Path

import pytest

from mwnav.arguments import UsageError
from mwnav.benchmarks import compare

ROOT = Path(__file__).resolve().parents[1]


def test_a_checkout_against_itself_drives_identical_trajectories(capsys):
    argv = [str(ROOT), str(ROOT), "--worlds", "1", "--size", "5", "--waypoints", "2"]
    assert compare.main([*argv, "--obstacles", "3"]) == 0
    out = capsys.readouterr().out
    assert f"# A: {ROOT}" in out and f"# B: {ROOT}" in out
    assert "identical trajectories (to the last bit): 1/1 worlds" in out
    rows = [line for line in out.splitlines() if line.startswith(("| A |", "| B |"))]
    assert len(rows) == 2 and rows[0].split("|")[2:4] == rows[1].split("|")[2:4]
    stages = out.split("| A / B (mean) |")[1].splitlines()[2:9]
    assert [row.split("|")[1].strip() for row in stages][:2] == ["pose filter", "known-map update"]


def test_a_directory_without_mwnav_is_a_usage_error(tmp_path):
    with pytest.raises(UsageError, match="not a checkout of mwnav"):
        compare.main([str(tmp_path), str(ROOT)])

"""mwnav bench irsim: the same world and LiDAR in ir-sim, ranges that agree, both timed."""

from __future__ import annotations

import re

import pytest

from mwnav.benchmarks import irsim as bench

pytest.importorskip("irsim", reason="ir-sim is missing: pip install -e '.[bench]'")


def test_irsim_scans_the_same_world_to_the_same_ranges(capsys):
    assert bench.main(["--worlds", "1", "--poses", "2", "--size", "6"]) == 0
    out = capsys.readouterr().out
    agree = re.search(r"ranges: (\d+)/(\d+) rays agree .* difference is (\S+) m", out)
    assert agree and agree[1] == agree[2] and int(agree[2]) == 2 * 667
    assert float(agree[3]) < 1e-9  # the same faces, to rounding
    rows = [line for line in out.splitlines() if line.startswith(("| mwnav", "| ir-sim"))]
    assert len(rows) == 2 and all(float(r.split("|")[2]) > 0 for r in rows)

"""mwnav bench mission: world options, noise preset, and the stage shares of the wall time."""

from __future__ import annotations

import pytest

from mwnav.benchmarks import mission


def test_world_options_and_shares_table(capsys):
    argv = ["--worlds", "1", "--solvers", "rti", "--size", "6", "--waypoints", "3"]
    assert mission.main([*argv, "--obstacles", "2", "--noise", "realistic"]) == 0
    out = capsys.readouterr().out
    assert "6x6 cells, 3 waypoints, 2 obstacles, noise realistic" in out
    shares = out.split("planning % worst world |")[1].splitlines()[2]
    values = [float(v) for v in shares.strip("|").split("|")[1:]]
    assert 95 <= sum(values[:4]) <= 105  # the four stages make up the wall time
    assert 0 < values[1] == values[4]  # one world: its planning share is also the worst


def test_impossible_worlds_are_a_usage_error(capsys):
    with pytest.raises(SystemExit) as err:
        mission.main(["--size", "4", "--waypoints", "3", "--obstacles", "12"])
    assert err.value.code == 2
    assert "--obstacles 12" in capsys.readouterr().err


def test_mission_row_shares_add_up():
    class Metrics:
        success, collisions, cte_rms, traversal_time, realtime_factor, control_hz = (
            True, 0, 0.1, 10.0, 5.0, 100.0)  # fmt: skip

    class Result:
        metrics = Metrics()
        times = {"mapping": 1.0, "planning": 0.5, "mpc": 2.0, "physics": 0.5, "wall": 5.0,
                 "ticks": 100.0}  # fmt: skip

    row = mission.mission_row(Result())
    assert row[6:10] == pytest.approx([20.0, 5.0, 20.0, 5.0])  # ms per tick: sensing in mapping
    assert row[10:] == pytest.approx([40.0, 10.0, 40.0, 10.0])

"""``mwnav bench soak``: per-mission records, the per-noise table, resume, crashes, timeouts."""

from __future__ import annotations

import csv
import json
import math

import pytest

import mwnav
from mwnav.benchmarks import soak
from mwnav.cli.main import main as cli_main

COLUMNS = [
    "noise",
    "missions",
    "clean successes",
    "with contact",
    "reachable targets missed",
    "false unreachable",
    "crashes",
    "timeouts",
    "CTE RMS mean (m)",
    "CTE RMS p95 (m)",
    "real-time factor median",
    "worst seeds",
]


@pytest.fixture(autouse=True)
def _test_mode(monkeypatch):
    # Small worlds: a soak of 4 missions takes seconds, not minutes.
    monkeypatch.setenv("MWNAV_TEST_MODE", "1")


def _read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _runs(out):
    return [json.loads(line) for line in (out / "runs.jsonl").read_text().splitlines()]


@pytest.fixture(scope="module")
def soaked(tmp_path_factory):
    out = tmp_path_factory.mktemp("soak")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("MWNAV_TEST_MODE", "1")
        argv = ["bench", "soak", "--worlds", "2", "--noise", "none", "harsh"]
        code = cli_main([*argv, "--first-seed", "40", "--out", str(out)])
    return out, code


def test_records_one_row_per_mission(soaked):
    out, _ = soaked
    rows = _read(out / "tasks.csv")
    assert [(r["noise"], int(r["world_seed"])) for r in rows] == [
        ("none", 40),
        ("none", 41),
        ("harsh", 40),
        ("harsh", 41),
    ]
    kinds = [f"events_{k.value}" for k in mwnav.EventKind]
    for r in rows:
        assert {"success", "collisions", "targets", "missed", "false_unreachable"} <= set(r)
        assert {"crash", "crash_message", "timed_out", "cte_rms", "realtime_factor"} <= set(r)
        assert set(kinds) <= set(r) and r["world_kind"] == "small"
        assert (r["crash"], r["timed_out"]) == ("", "False")
        world = mwnav.GridWorld.random(
            int(r["world_seed"]), size=5, n_waypoints=2, n_obstacles=(2, 4)
        )
        assert int(r["targets"]) == len(world.waypoints) + 1 - len(world.unreachable())
        assert all(int(r[k]) >= 0 for k in kinds)
        assert int(r["events_waypoint_reached"]) == int(r["targets"]) - int(r["missed"])
        assert 0 <= int(r["missed"]) <= int(r["targets"])
        assert float(r["wall_s"]) > 0 and float(r["realtime_factor"]) > 0
        if r["success"] == "True":
            assert (r["collisions"], r["missed"], r["false_unreachable"]) == ("0", "0", "0")


def test_table_counts_agree_with_the_records(soaked):
    out, code = soaked
    rows, table = _read(out / "tasks.csv"), _read(out / "soak.csv")
    assert list(table[0]) == COLUMNS
    assert [t["noise"] for t in table] == ["none", "harsh"]
    all_clean = True
    for t in table:
        group = [r for r in rows if r["noise"] == t["noise"]]
        clean = [r["success"] == "True" and r["collisions"] == "0" for r in group]
        all_clean &= all(clean)
        assert int(t["missions"]) == len(group) == 2
        assert int(t["clean successes"]) == sum(clean)
        assert int(t["with contact"]) == sum(int(r["collisions"]) > 0 for r in group)
        assert int(t["reachable targets missed"]) == sum(int(r["missed"]) for r in group)
        assert int(t["false unreachable"]) == sum(int(r["false_unreachable"]) for r in group)
        assert (t["crashes"], t["timeouts"]) == ("0", "0")
        cte = [float(r["cte_rms"]) for r in group]
        assert float(t["CTE RMS mean (m)"]) == pytest.approx(sum(cte) / 2, abs=1e-4)
        assert min(cte) - 1e-4 <= float(t["CTE RMS p95 (m)"]) <= max(cte) + 1e-4
        seeds = t["worst seeds"].split()
        assert sorted(seeds) == ["40", "41"]
        # failures first, then by falling CTE
        by_seed = {
            r["world_seed"]: (c, float(r["cte_rms"])) for r, c in zip(group, clean, strict=True)
        }
        assert [by_seed[s] for s in seeds] == sorted(by_seed.values(), key=lambda v: (v[0], -v[1]))
    assert code == (0 if all_clean else 1)
    md = (out / "soak.md").read_text()
    assert "| " + " | ".join(COLUMNS) + " |" in md
    assert "`mwnav run --seed 40 --noise harsh`" in md


def test_second_run_resumes_everything(soaked):
    out, code = soaked
    before = (out / "tasks.csv").read_text()
    argv = ["bench", "soak", "--worlds", "2", "--noise", "none", "harsh", "--first-seed", "40"]
    assert cli_main([*argv, "--out", str(out)]) == code
    assert (out / "tasks.csv").read_text() == before
    assert (_runs(out)[-1]["computed"], _runs(out)[-1]["resumed"]) == (0, 4)


def test_a_crash_is_recorded_not_raised(tmp_path, monkeypatch, capsys):
    def explode(world, **kwargs):
        raise RuntimeError("solver blew up\non two lines")

    monkeypatch.setattr(mwnav, "simulate", explode)
    code = soak.main(["--worlds", "1", "--noise", "realistic", "--out", str(tmp_path)])
    assert code == 1
    (row,) = _read(tmp_path / "tasks.csv")
    assert (row["crash"], row["crash_message"]) == ("RuntimeError", "solver blew up on two lines")
    assert (row["success"], row["timed_out"], row["missed"], row["targets"]) == (
        "False",
        "False",
        "3",
        "3",
    )
    assert math.isnan(float(row["cte_rms"]))
    (t,) = _read(tmp_path / "soak.csv")
    assert (t["crashes"], t["clean successes"], t["worst seeds"]) == ("1", "0", "7000000")
    assert "crash: RuntimeError: solver blew up on two lines" in capsys.readouterr().out


def test_a_mission_past_its_deadline_is_a_timeout(tmp_path):
    # A deadline a microsecond away: the first tick's progress callback already passes it.
    code = soak.main(
        ["--worlds", "1", "--noise", "none", "--timeout", "1e-6", "--out", str(tmp_path)]
    )
    assert code == 1
    (row,) = _read(tmp_path / "tasks.csv")
    assert (row["timed_out"], row["success"], row["crash"]) == ("True", "False", "")
    assert float(row["sim_time"]) > 0 and int(row["missed"]) == int(row["targets"])
    assert math.isnan(float(row["collisions"]))
    (t,) = _read(tmp_path / "soak.csv")
    assert (t["timeouts"], t["crashes"], t["with contact"]) == ("1", "0", "0")


def test_worst_worlds_crashes_then_timeouts_then_failures_then_cte():
    base = dict(noise="none", solver="ipopt", success=True, collisions=0, missed=0,
                false_unreachable=0, crash="", crash_message="", timed_out=False,
                cte_rms=0.05, realtime_factor=10.0, sim_time=20.0, world_kind="paper")  # fmt: skip
    rows = [
        {**base, "world_seed": 1},
        {**base, "world_seed": 2, "cte_rms": 0.2},
        {**base, "world_seed": 3, "success": False, "missed": 1},
        {**base, "world_seed": 4, "timed_out": True, "success": False, "cte_rms": math.nan},
        {**base, "world_seed": 5, "crash": "KeyError", "success": False, "cte_rms": math.nan},
        {**base, "world_seed": 6, "success": False, "collisions": 2, "cte_rms": 0.1},
    ]
    (t,) = soak.summarize(rows, worst=6)
    assert t["worst seeds"] == "5 4 6 3 2 1"
    assert (t["clean successes"], t["with contact"], t["crashes"], t["timeouts"]) == (2, 1, 1, 1)
    assert t["CTE RMS mean (m)"] == pytest.approx((0.05 * 2 + 0.2 + 0.1) / 4)  # NaN CTEs left out
    assert soak.summarize(rows, worst=2)[0]["worst seeds"] == "5 4"
    with pytest.raises(ValueError, match="worst"):
        soak.summarize(rows, worst=-1)


def test_replay_command_names_a_non_default_solver():
    row = {"world_seed": 7000003, "noise": "realistic", "solver": "ipopt"}
    assert soak.replay_command(row) == "mwnav run --seed 7000003 --noise realistic --solver ipopt"
    row["solver"] = "rti"  # mwnav run's default
    assert soak.replay_command(row) == "mwnav run --seed 7000003 --noise realistic"


@pytest.mark.parametrize(
    "bad",
    [
        ["--worlds", "0"],
        ["--noise", "loud"],
        ["--solver", "newton"],
        ["--timeout", "0"],
        ["--timeout", "nan"],
        ["--jobs", "0"],
        ["--first-seed", "-1"],
    ],
)
def test_bad_options_exit_2(bad, tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        soak.main([*bad, "--out", str(tmp_path)])
    assert info.value.code == 2
    assert bad[0] in capsys.readouterr().err
    assert not (tmp_path / "tasks.csv").exists()


def test_help_documents_the_seed_range(capsys):
    with pytest.raises(SystemExit) as info:
        soak.main(["--help"])
    assert info.value.code == 0
    assert "7000000" in capsys.readouterr().out.replace("_", "")

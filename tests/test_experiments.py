"""The experiments: identical results however they run, resume, and the paper's columns."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from mwnav.experiments import fig6, fig7, paper, table1, table2
from mwnav.experiments.runner import ResultsMismatch, RunTask, run_tasks

# Columns that depend on the wall clock; everything else must match exactly across backends.
TIMING = {
    "time_s",
    "wall_s",
    "control_hz",
    "realtime_factor",
    "mean_time_s",
    "median_time_s",
    "best_cost_median_time_s",
    "relative_time_pct",
    "time_vs_gamma1_pct",
    "peak_mb",
}


def _rows(path):
    with open(path, newline="") as f:
        rows = [{k: v for k, v in r.items() if k not in TIMING} for r in csv.DictReader(f)]
    return sorted(rows, key=lambda r: r.get("key", str(r)))


def _table2(out, *extra):
    args = ["--waypoints", "6", "7", "--worlds", "2", "--repeats", "3", "--out", str(out)]
    assert table2.main([*args, *extra]) == 0


# --- the task record -------------------------------------------------------------------------
def test_task_seed_depends_on_fields_only():
    a = RunTask.make("table2", 4, repeat=2, method="probabilistic", n=9, gamma=2.0)
    b = RunTask.make("table2", 4, repeat=2, gamma=2.0, n=9, method="probabilistic")
    c = RunTask.make("table2", 4, repeat=3, method="probabilistic", n=9, gamma=2.0)
    assert a == b and a.seed == b.seed and a.seed != c.seed
    assert a.rng().integers(1 << 30) == b.rng().integers(1 << 30)
    with pytest.raises(ValueError, match="world_seed"):
        RunTask.make("table2", -1)
    with pytest.raises(ValueError, match="scalar"):
        RunTask.make("table2", 0, cells=[1, 2])


# --- Table II: backends, resume, accuracy, the paper's columns ---------------------------------
def test_table2_serial_equals_two_processes_and_resumes(tmp_path, capsys):
    _table2(tmp_path / "serial")
    _table2(tmp_path / "jobs", "--jobs", "2")
    assert _rows(tmp_path / "serial" / "tasks.csv") == _rows(tmp_path / "jobs" / "tasks.csv")
    assert _rows(tmp_path / "serial" / "table2.csv") == _rows(tmp_path / "jobs" / "table2.csv")
    before = (tmp_path / "serial" / "table2.md").read_text()
    tasks_before = (tmp_path / "serial" / "tasks.csv").read_text()
    capsys.readouterr()
    _table2(tmp_path / "serial")  # same --out: everything is found done
    assert "0 tasks run, 24 resumed" in capsys.readouterr().out
    assert (tmp_path / "serial" / "table2.md").read_text() == before
    assert (tmp_path / "serial" / "tasks.csv").read_text() == tasks_before
    for name in ("table2.csv", "table2.md", "table2.png"):
        assert (tmp_path / "serial" / name).stat().st_size > 0
    runs = [json.loads(x) for x in (tmp_path / "serial" / "runs.jsonl").read_text().splitlines()]
    assert [(r["computed"], r["resumed"]) for r in runs] == [(24, 0), (0, 24)]
    assert runs[0]["command"].startswith("mwnav table2 --waypoints 6 7")


def test_table2_accuracy_and_paper_columns(tmp_path):
    out = tmp_path / "t2"
    assert (
        table2.main(["--waypoints", "8", "--worlds", "2", "--repeats", "2", "--out", str(out)]) == 0
    )
    rows = list(csv.DictReader(open(out / "table2.csv")))
    acc = {r["method"]: float(r["accuracy_pct"]) for r in rows}
    assert acc["best_cost"] == 100.0 and acc["exact"] == 100.0
    assert 0.0 <= acc["greedy"] <= 100.0 and 0.0 <= acc["probabilistic"] <= 100.0
    text = (out / "table2.md").read_text()
    p = paper.TABLE2[8]
    assert "(paper)" in text and "BCP acc % (ours)" in text
    for value in (p.bcp_time, p.probabilistic_accuracy, p.probabilistic_time, p.greedy_time):
        assert f"| {value:g} |" in text


def test_table2_manhattan_costs_keep_exact_and_best_cost_equal(tmp_path):
    out = tmp_path / "m"
    argv = ["--waypoints", "7", "--worlds", "2", "--repeats", "1", "--cost", "manhattan"]
    assert table2.main([*argv, "--out", str(out)]) == 0
    rows = list(csv.DictReader(open(out / "table2.csv")))
    assert {r["method"]: float(r["accuracy_pct"]) for r in rows}["best_cost"] == 100.0
    assert (
        "Manhattan costs (grid steps ignoring obstacles); not the paper's reading"
        in (out / "table2.md").read_text()
    )


def test_bcp_worlds_limits_best_cost_only_at_large_n():
    tasks = table2.make_tasks([10, 11], [0, 1, 2], repeats=1, bcp_worlds=1)
    bcp = [(t.param("n"), t.world_seed) for t in tasks if t.param("method") == "best_cost"]
    assert bcp == [(10, 0), (10, 1), (10, 2), (11, 0)]


def test_resume_recomputes_only_missing_tasks_and_a_torn_export_row(tmp_path):
    tasks = [
        RunTask.make("table2", s, method="greedy", n=6, gamma=0.0, cost="euclidean")
        for s in range(5)
    ]
    path = tmp_path / "tasks.csv"
    first = run_tasks(tasks[:3], table2.run_task, path)
    assert first.store == tmp_path / "tasks.sqlite"
    path.write_text(path.read_text()[:-20])  # the export torn: the store still has all three
    second = run_tasks(tasks[:4], table2.run_task, path)
    assert (second.computed, second.skipped) == (1, 3)
    assert len(path.read_text().splitlines()) == 1 + 4  # exported again from the store
    # Without the store, the CSV is imported: its torn last row is the only one recomputed.
    first.store.unlink()
    lines = path.read_text().splitlines(keepends=True)
    path.write_text("".join(lines[:-1]) + lines[-1][:15])
    third = run_tasks(tasks, table2.run_task, path)
    assert (third.computed, third.skipped) == (2, 3)
    assert [r["tour_cost"] for r in third.rows[:3]] == [r["tour_cost"] for r in first.rows]
    with pytest.raises(ResultsMismatch, match="another --out"):
        run_tasks([RunTask.make("other", 0, x=1)], table2.run_task, path)


@pytest.mark.slow
def test_dask_local_cluster_equals_serial(tmp_path):
    distributed = pytest.importorskip(
        "distributed", reason="distributed is missing: pip install -e '.[dask]'"
    )
    _table2(tmp_path / "serial")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        _table2(tmp_path / "dask", "--scheduler", cluster.scheduler_address)
    assert _rows(tmp_path / "serial" / "tasks.csv") == _rows(tmp_path / "dask" / "tasks.csv")


# --- Fig. 6 and Fig. 7 -------------------------------------------------------------------------
def test_fig6_gamma_one_is_exhaustive(tmp_path):
    out = tmp_path / "f6"
    argv = ["--waypoints", "7", "--gammas", "2", "4", "--worlds", "2", "--repeats", "2"]
    assert fig6.main([*argv, "--out", str(out)]) == 0
    rows = {float(r["gamma"]): r for r in csv.DictReader(open(out / "fig6.csv"))}
    assert sorted(rows) == [1.0, 2.0, 4.0]  # gamma = 1 added as the reference
    assert float(rows[1.0]["accuracy_pct"]) == 100.0
    assert float(rows[1.0]["relative_examined_pct"]) == 100.0
    assert float(rows[2.0]["relative_examined_pct"]) == pytest.approx(50.0, abs=1.0)
    assert float(rows[4.0]["relative_examined_pct"]) == pytest.approx(25.0, abs=1.0)
    assert (out / "fig6.png").stat().st_size > 0
    tasks = list(csv.DictReader(open(out / "tasks.csv")))
    bcp = sorted(float(r["time_s"]) for r in tasks if r["method"] == "best_cost")
    assert len(bcp) == 2  # one best_cost run per world: the time reference
    for gamma, row in rows.items():
        times = [
            float(r["time_s"])
            for r in tasks
            if r["method"] == "probabilistic" and float(r["gamma"]) == gamma
        ]
        ratio = float(row["median_time_s"]) / float(row["best_cost_median_time_s"])
        assert float(row["median_time_s"]) == pytest.approx(float(np.median(times)))
        assert float(row["relative_time_pct"]) == pytest.approx(100.0 * ratio)
        assert float(row["best_cost_median_time_s"]) == pytest.approx((bcp[0] + bcp[1]) / 2)
        # The caption's reference: the time at gamma = 1 is 100 %.
        gamma1 = float(rows[1.0]["median_time_s"])
        assert float(row["time_vs_gamma1_pct"]) == pytest.approx(
            100.0 * float(row["median_time_s"]) / gamma1
        )
    assert float(rows[1.0]["time_vs_gamma1_pct"]) == pytest.approx(100.0)


def test_fig7_counts_optimal_orders(tmp_path):
    out = tmp_path / "f7"
    argv = ["--waypoints", "7", "--gammas", "1", "2", "--worlds", "2", "--repeats", "3"]
    assert fig7.main([*argv, "--out", str(out)]) == 0
    rows = {float(r["gamma"]): r for r in csv.DictReader(open(out / "fig7.csv"))}
    whole = float(rows[1.0]["mean_optimal"])
    assert whole >= 1.0  # the whole space holds every optimal order, at least one
    assert float(rows[2.0]["mean_optimal"]) <= whole
    assert float(rows[1.0]["min_optimal"]) >= 1.0


# --- Table I -----------------------------------------------------------------------------------
@pytest.mark.slow
def test_table1_serial_equals_two_processes(tmp_path):
    argv = ["--worlds", "1", "--max-time", "4"]
    assert table1.main([*argv, "--out", str(tmp_path / "serial")]) == 0
    assert table1.main([*argv, "--out", str(tmp_path / "jobs"), "--jobs", "2"]) == 0
    serial = _rows(tmp_path / "serial" / "tasks.csv")
    assert len(serial) == 8 and serial == _rows(tmp_path / "jobs" / "tasks.csv")
    text = (tmp_path / "serial" / "table1.md").read_text()
    assert "check (" in text and "(paper)" in text
    assert "| 0.007 |" in text and "| 152.224 |" in text


def test_fig7_counts_the_sample_probabilistic_examines():
    from mwnav import ordering

    start, wps, goal = table2.instance(9, 3)
    optimum = ordering.exact(start, wps, goal).cost
    for gamma, seed in ((2.0, 5), (3.0, 11), (1.5, 2)):
        hits, examined, best = fig7.count_optimal(
            start, wps, goal, gamma=gamma, rng=seed, optimum=optimum
        )
        result = ordering.probabilistic(start, wps, goal, gamma=gamma, rng=seed)
        assert examined == result.examined
        assert best == pytest.approx(result.cost, abs=1e-9)
        assert (hits > 0) == (abs(result.cost - optimum) <= 1e-9)


def test_table1_profiles_pick_method_and_settings():
    from mwnav.experiments.profiles import mission_setup

    default = table1.make_tasks([0], profile="default")
    paper_tasks = table1.make_tasks([0], profile="paper")
    assert {t.param("method") for t in default} == {"auto"}
    assert {t.param("method") for t in paper_tasks} == {"greedy"}
    assert {t.param("profile") for t in paper_tasks} == {"paper"} and len(paper_tasks) == 8
    assert table1.make_tasks([0], profile="paper", method="exact")[0].param("method") == "exact"
    config, mpc, method = mission_setup("paper")
    nav = config.navigator
    assert (method, nav.reach_tolerance, nav.ordering_cost) == ("greedy", 0.16, "hops")
    assert (nav.replan, nav.reach_rule, nav.estimation) == ("every_tick", "norm", "raw")
    assert nav.path.resolution == 3 and nav.path.straight_resolution == 1
    assert mpc.Q[0] == pytest.approx(10.0) and mpc.R[0] > mpc.R[1]  # rv = 20 r^-2 > rw
    assert mpc is config.mpc and mpc.dt == 0.15 and nav.adaptive_horizon
    with pytest.raises(ValueError, match="unknown profile 'fast'"):
        mission_setup("fast")
    with pytest.raises(ValueError, match="unknown profile 'fast'"):
        table1.make_tasks([0], profile="fast")

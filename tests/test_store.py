"""The results store: one record per task after kill -9, damaged files recovered or named."""

from __future__ import annotations

import csv
import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from mwnav.cli.main import main as cli_main
from mwnav.experiments import table2
from mwnav.experiments.runner import RunTask, run_tasks
from mwnav.experiments.store import ResultsStore, StoreError

ROOT = Path(__file__).resolve().parents[1]
SMALL = ["table2", "--waypoints", "6", "7", "--worlds", "2", "--repeats", "2"]
N_SMALL = 2 * 2 * (3 + 2)  # N values x worlds x (exact, greedy, best_cost + the repeats)
TIMING = {"time_s", "mean_time_s", "median_time_s", "best_cost_median_time_s", "wall_s"}


def _records(out: Path) -> tuple[int, int]:
    """(records, distinct keys) in a store, read only."""
    with sqlite3.connect(f"file:{out / 'tasks.sqlite'}?mode=ro", uri=True) as db:
        return db.execute("SELECT count(*), count(DISTINCT key) FROM records").fetchone()


def _stored(out: Path) -> int:
    """Records stored so far (0 while the store is being created), for polling a running store."""
    try:
        return _records(out)[0]
    except sqlite3.OperationalError:
        return 0


def _rows(path: Path) -> list[dict]:
    with open(path, newline="") as f:
        rows = [{k: v for k, v in r.items() if k not in TIMING} for r in csv.DictReader(f)]
    return sorted(rows, key=lambda r: r.get("key", str(r)))


def _env() -> dict[str, str]:
    path = os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])
    return {**os.environ, "PYTHONPATH": path, "MWNAV_TEST_MODE": "1"}


def _mwnav(*argv: str) -> subprocess.Popen:
    command = [sys.executable, "-m", "mwnav.cli", *argv]
    return subprocess.Popen(command, env=_env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


@pytest.fixture(scope="module")
def clean(tmp_path_factory) -> Path:
    """A complete small Table II run: the reference every damaged run is compared with."""
    out = tmp_path_factory.mktemp("clean")
    assert cli_main([*SMALL, "--out", str(out)]) == 0
    return out


def _copy(clean: Path, tmp_path: Path) -> Path:
    out = tmp_path / "out"
    shutil.copytree(clean, out)
    return out


def _rerun(out: Path, capsys) -> tuple[int, str, str]:
    capsys.readouterr()
    code = cli_main([*SMALL, "--out", str(out)])
    got = capsys.readouterr()
    return code, got.out, got.err


# --- kill -9 at any moment ---------------------------------------------------------------------
@pytest.mark.slow
def test_kill_9_at_any_moment_leaves_one_record_per_task(tmp_path, clean):
    argv = ["table2", "--waypoints", "10", "11", "--worlds", "3", "--repeats", "4", "--jobs", "2"]
    total = 2 * 3 * (3 + 4)  # a few seconds of tasks
    out = tmp_path / "killed"
    store = out / "tasks.sqlite"
    # Before the store exists, then after 1, 10, 30 records, then once all are stored (the
    # aggregate and the exports are being written).
    for at_least in (None, 1, 10, 25, total):
        run = _mwnav(*argv, "--out", str(out))
        deadline = time.monotonic() + 60
        while run.poll() is None and time.monotonic() < deadline:
            if at_least is None or (store.exists() and _stored(out) >= at_least):
                break
            time.sleep(0.01)
        run.send_signal(signal.SIGKILL)
        run.wait()
        if _stored(out):
            n, distinct = _records(out)
            assert n == distinct <= total
        if (out / "tasks.csv").exists():  # an export is whole or absent, never half
            assert len((out / "tasks.csv").read_text().splitlines()) in (1 + total, 1)
    done = subprocess.run(
        [sys.executable, "-m", "mwnav.cli", *argv, "--out", str(out)],
        env=_env(),
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert _records(out) == (total, total)
    fresh = tmp_path / "fresh"  # in this process, one task after the other
    assert cli_main([*argv[:-2], "--out", str(fresh)]) == 0
    assert _rows(out / "tasks.csv") == _rows(fresh / "tasks.csv")
    assert _rows(out / "table2.csv") == _rows(fresh / "table2.csv")


# --- a damaged store ---------------------------------------------------------------------------
def _truncate(path: Path) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2 + 100])


def _garbage(path: Path) -> None:
    data = bytearray(path.read_bytes())
    data[:4096] = os.urandom(4096)  # the header page and the schema
    path.write_bytes(bytes(data))


def _table_missing(path: Path) -> None:
    with sqlite3.connect(path) as db:
        db.execute("DROP TABLE records")


def _directory(path: Path) -> None:
    path.unlink()
    path.mkdir()


@pytest.mark.parametrize("damage", [_truncate, _garbage, _table_missing, _directory])
def test_a_damaged_store_is_recovered_or_named_never_exit_3(damage, clean, tmp_path, capsys):
    out = _copy(clean, tmp_path)
    with sqlite3.connect(out / "tasks.sqlite") as db:  # fold the log in: the file is the store
        db.execute("PRAGMA wal_checkpoint(TRUNCATE)")
    damage(out / "tasks.sqlite")
    code, text, err = _rerun(out, capsys)
    assert code in (0, 2), err
    (line,) = err.strip().splitlines()
    assert str(out / "tasks.sqlite") in line
    if code == 0:
        assert line.startswith("warning:") and "damaged" in line
        assert _records(out) == (N_SMALL, N_SMALL)
        assert _rows(out / "tasks.csv") == _rows(clean / "tasks.csv")
        assert (out / "tasks.sqlite.damaged").exists()
        assert f"resumed from {out / 'tasks.sqlite'};" not in text  # they came from elsewhere
        code, text, err = _rerun(out, capsys)  # recovered for good: a quiet resume
        assert (code, err) == (0, "") and f"0 tasks run, {N_SMALL} resumed" in text


@pytest.mark.parametrize(
    ("row", "where", "dropped"),
    [
        ("'[1,2]'", "", N_SMALL),  # JSON, not an object
        ("'{}'", "", N_SMALL),  # an object without the task's fields
        ("'{not json'", "WHERE rowid = 3", 1),
        ("5", "WHERE rowid = 1", 1),  # not text
        ("json_set(row, '$.tour_cost', json('[1]'))", "WHERE rowid = 2", 1),  # not a scalar
        ("json_remove(row, '$.tour_cost')", "WHERE rowid = 2", 1),  # a column missing
        ("json_set(row, '$.world_seed', 999)", "WHERE rowid = 4", 1),  # key and columns differ
    ],
)
def test_records_that_are_not_rows_of_a_task_are_dropped_and_recomputed(
    row, where, dropped, clean, tmp_path, capsys
):
    out = _copy(clean, tmp_path)
    with sqlite3.connect(out / "tasks.sqlite") as db:
        db.execute(f"UPDATE records SET row = {row} {where}")
    code, text, err = _rerun(out, capsys)
    assert code == 0, err
    (line,) = err.strip().splitlines()
    assert line.startswith(f"warning: {out / 'tasks.sqlite'}: {dropped} damaged record")
    assert ("records dropped" in line) == (dropped > 1)
    assert f"{dropped} tasks run, {N_SMALL - dropped} resumed" in text
    assert _records(out) == (N_SMALL, N_SMALL)
    assert _rows(out / "tasks.csv") == _rows(clean / "tasks.csv")
    with sqlite3.connect(out / "tasks.sqlite.damaged") as db:  # the file as found
        assert db.execute(f"SELECT count(*) FROM records {where}").fetchone()[0] == dropped
    code, text, err = _rerun(out, capsys)
    assert (code, err) == (0, "") and f"0 tasks run, {N_SMALL} resumed" in text


def test_an_empty_store_takes_the_export_and_says_so(clean, tmp_path, capsys):
    out = _copy(clean, tmp_path)
    (out / "tasks.sqlite").write_bytes(b"")
    code, text, err = _rerun(out, capsys)
    assert code == 0
    (line,) = err.strip().splitlines()
    assert line.startswith(f"warning: {out / 'tasks.sqlite'} was empty")
    assert f"took {N_SMALL} records from tasks.csv" in line
    assert f"0 tasks run, {N_SMALL} resumed from {out / 'tasks.csv'};" in text
    code, text, err = _rerun(out, capsys)
    assert err == "" and f"{N_SMALL} resumed from {out / 'tasks.sqlite'};" in text


@pytest.mark.parametrize("name", ["table2.csv", "table2.md", "table2.png"])
def test_a_directory_in_place_of_an_export_is_named_before_any_work(name, clean, tmp_path, capsys):
    out = _copy(clean, tmp_path)
    (out / name).unlink()
    (out / name).mkdir()
    (out / "tasks.sqlite").unlink()  # so that a task would run if the check came late
    code, text, err = _rerun(out, capsys)
    assert code == 2 and "tasks run" not in text
    (line,) = err.strip().splitlines()
    assert f"{out / name} is a directory" in line


@pytest.mark.parametrize("name", ["soak.csv", "soak.md"])
def test_a_directory_in_place_of_a_soak_output_is_named_before_any_work(name, tmp_path, capsys):
    (tmp_path / name).mkdir()
    code = cli_main(["bench", "soak", "--worlds", "1", "--noise", "none", "--out", str(tmp_path)])
    text, err = capsys.readouterr()
    assert code == 2 and "missions run" not in text and not (tmp_path / "tasks.sqlite").exists()
    (line,) = err.strip().splitlines()
    assert f"{tmp_path / name} is a directory" in line


def test_records_of_a_damaged_store_are_kept_when_the_export_is_gone(clean, tmp_path, capsys):
    out = _copy(clean, tmp_path)
    (out / "tasks.csv").unlink()
    with sqlite3.connect(out / "tasks.sqlite") as db:
        db.execute("DROP TABLE meta")
    code, text, err = _rerun(out, capsys)
    assert code == 0 and "damaged" in err
    assert f"0 tasks run, {N_SMALL} resumed" in text


def test_a_truncated_store_without_an_export_keeps_the_records_before_the_cut(tmp_path, capsys):
    opts = dict(task_columns=["key"], settings={}, key_of=lambda r: r["key"])
    rows = {f"k{i:04d}": {"key": f"k{i:04d}", "x": i / 7, "note": "n" * 200} for i in range(400)}
    with ResultsStore(tmp_path / "s.sqlite", **opts) as store:
        for key, row in rows.items():
            store.put(key, row)
    data = (tmp_path / "s.sqlite").read_bytes()
    assert len(data) > 20 * 4096  # the log was folded in when the store closed
    (tmp_path / "s.sqlite").write_bytes(data[: len(data) // 2])
    with ResultsStore(tmp_path / "s.sqlite", **opts) as store:
        kept = store.records()
    assert "is damaged" in capsys.readouterr().err
    assert 50 < len(kept) < 400 and all(rows[k] == row for k, row in kept.items())


def test_a_store_busy_in_another_run_is_named_not_taken_for_damage(tmp_path):
    opts = dict(task_columns=["key"], settings={}, key_of=lambda r: r["key"], timeout=0.2)
    with ResultsStore(tmp_path / "s.sqlite", **opts) as store:
        store.put("a", {"key": "a", "x": 1})
        other = sqlite3.connect(tmp_path / "s.sqlite", isolation_level=None)
        other.execute("BEGIN IMMEDIATE")  # another run writing
        with pytest.raises(StoreError, match="s.sqlite: cannot use it .*database is locked"):
            store.put("b", {"key": "b", "x": 2})
        other.execute("ROLLBACK")
        other.close()
        store.put("b", {"key": "b", "x": 2})
    with ResultsStore(tmp_path / "s.sqlite", **opts) as store:
        assert sorted(store.records()) == ["a", "b"]
    assert not list(tmp_path.glob("*.damaged"))


def test_records_under_other_settings_are_recomputed_and_said(tmp_path, capsys):
    tasks = [
        RunTask.make("table2", s, method="greedy", n=6, gamma=0.0, cost="hops") for s in (1, 2)
    ]
    path = tmp_path / "tasks.csv"
    run_tasks(tasks, table2.run_task, path, settings={"size": 10})
    again = run_tasks(tasks, table2.run_task, path, settings={"size": 10})
    other = run_tasks(tasks, table2.run_task, path, settings={"size": 12})
    assert (again.computed, other.computed) == (0, 2)
    assert "2 records in" in capsys.readouterr().err
    assert _records(tmp_path) == (2, 2)


# --- a tasks.csv written before the store: imported, damaged lines dropped -------------------
def _unterminated_quote(lines: list[bytes]) -> list[bytes]:
    return [*lines[:3], lines[3].replace(b",", b',"', 1), *lines[4:]]


TOUR_COST, WORLD_SEED = 8, 2  # columns of Table II's tasks.csv (before the quoted order)


def _set(line: bytes, column: int, value: bytes) -> bytes:
    fields = line.split(b",")
    fields[column] = value
    return b",".join(fields)


def _key_twice(lines: list[bytes]) -> list[bytes]:
    return [*lines, _set(lines[5], TOUR_COST, b"999.0")]  # another cost under the same key


def _garbage_values(lines: list[bytes]) -> list[bytes]:
    lines = list(lines)
    lines[2] = _set(lines[2], TOUR_COST, b"banana")  # text in a numeric column
    lines[3] = _set(lines[3], WORLD_SEED, b"-7x")  # a key that its columns do not give
    return lines


def _not_utf8(lines: list[bytes]) -> list[bytes]:
    return [*lines[:4], lines[4][:20] + b"\xff\xfe\x80" + lines[4][20:], *lines[5:]]


def _torn(lines: list[bytes]) -> list[bytes]:
    return [*lines[:-1], lines[-1][:25]]


def _bad_header(lines: list[bytes]) -> list[bytes]:
    return [b"\x00\x01garbage", *lines[1:]]


LEGACY = {  # damage -> lines it damages (None: refused, exit 2)
    _unterminated_quote: 1,
    _key_twice: 1,
    _garbage_values: 2,
    _not_utf8: 1,
    _torn: 1,
    _bad_header: None,
}


@pytest.mark.parametrize("damage", list(LEGACY), ids=lambda f: f.__name__.strip("_"))
def test_a_damaged_tasks_csv_is_recovered_or_named_never_exit_3(damage, clean, tmp_path, capsys):
    out = _copy(clean, tmp_path)
    (out / "tasks.sqlite").unlink()  # a results folder from before the store
    lines = (out / "tasks.csv").read_bytes().split(b"\n")[:-1]
    damaged = b"\n".join(damage(lines))
    if damage is not _torn:
        damaged += b"\n"
    (out / "tasks.csv").write_bytes(damaged)
    code, text, err = _rerun(out, capsys)
    (line,) = err.strip().splitlines()
    assert str(out / "tasks.csv") in line
    if LEGACY[damage] is None:
        assert code == 2 and "header" in line
        return
    assert code == 0 and line.startswith("warning:"), err
    assert (f"{LEGACY[damage]} damaged line dropped" in line) == (LEGACY[damage] == 1)
    assert f"{LEGACY[damage]} tasks run, {N_SMALL - LEGACY[damage]} resumed" in text
    assert f"resumed from {out / 'tasks.csv'};" in text
    assert (out / "tasks.csv.damaged").read_bytes() == damaged
    assert _rows(out / "tasks.csv") == _rows(clean / "tasks.csv")
    assert _records(out) == (N_SMALL, N_SMALL)
    code, text, err = _rerun(out, capsys)  # imported once: the next run resumes quietly
    assert (code, err) == (0, "") and f"0 tasks run, {N_SMALL} resumed" in text


def test_a_directory_in_place_of_tasks_csv_is_named_exit_2(tmp_path, capsys):
    (tmp_path / "tasks.csv").mkdir()
    code, _, err = _rerun(tmp_path, capsys)
    assert code == 2 and str(tmp_path / "tasks.csv") in err and "directory" in err


def test_a_damaged_runs_log_is_skipped_and_a_directory_named(clean, tmp_path, capsys):
    out = _copy(clean, tmp_path)
    with (out / "runs.jsonl").open("ab") as f:
        f.write(b'{"command": "mwnav table2", "comm\xff\n[1, 2]\n')  # torn, not UTF-8, a list
    code, text, err = _rerun(out, capsys)
    assert (code, err) == (0, "") and f"0 tasks run, {N_SMALL} resumed" in text
    (out / "runs.jsonl").unlink()
    (out / "runs.jsonl").mkdir()
    (out / "tasks.sqlite").unlink()  # so that a task would run if the check came late
    code, text, err = _rerun(out, capsys)
    assert code == 2 and str(out / "runs.jsonl") in err and "tasks run" not in text


def test_results_of_another_experiment_are_refused_exit_2(clean, tmp_path, capsys):
    out = _copy(clean, tmp_path)
    code = cli_main(["fig7", "--waypoints", "6", "--worlds", "1", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and str(out / "tasks.sqlite") in err and "another --out" in err


# --- committed results: imported once, nothing recomputed ---------------------------------
@pytest.mark.parametrize(
    ("folder", "argv", "unit"),
    [
        ("table2", ["table2", "--waypoints", "8", "9", "--worlds", "2"], "tasks"),
        ("fig7", ["fig7", "--waypoints", "8", "--worlds", "2", "--repeats", "3"], "tasks"),
        ("soak_none", ["bench", "soak", "--worlds", "3", "--noise", "none"], "missions"),
    ],
)
def test_committed_results_are_imported_and_nothing_is_recomputed(
    folder, argv, unit, tmp_path, capsys, monkeypatch
):
    monkeypatch.setenv("MWNAV_TEST_MODE", "0")  # the committed soak ran paper-sized worlds
    out = tmp_path / folder
    shutil.copytree(ROOT / "results" / folder, out)
    code = cli_main([*argv, "--out", str(out)])
    text, err = capsys.readouterr()
    assert code in (0, 1) and "warning" not in err and "error" not in err
    assert f"\n0 {unit} run, " in text
    n, distinct = _records(out)
    committed = len((ROOT / "results" / folder / "tasks.csv").read_text().splitlines()) - 1
    assert n == distinct == committed


def test_the_store_keeps_types_and_one_record_per_key(tmp_path):
    opts = dict(task_columns=["key"], settings={}, key_of=lambda r: r["key"])
    with ResultsStore(tmp_path / "s.sqlite", **opts) as store:
        for value in (1.5, 2.5):
            store.put("a", {"key": "a", "x": value, "ok": True, "n": 3, "note": "4,4 6,3"})
    with ResultsStore(tmp_path / "s.sqlite", **opts) as store:
        assert store.records() == {
            "a": {"key": "a", "x": 2.5, "ok": True, "n": 3, "note": "4,4 6,3"}
        }

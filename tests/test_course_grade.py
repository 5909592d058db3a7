"""``mwnav grade`` on toy lesson-00 submissions: scores, limits, bad paths, JSON and CSV."""

import csv
import json
import time
from pathlib import Path

import nbformat
import pytest
from course_toys import toy_notebook
from nbformat.v4 import new_code_cell, new_notebook

from mwnav.cli.main import main
from mwnav.course import exercises

ROOT = Path(__file__).resolve().parents[1]


def grade(capsys, *args):
    code = main(["grade", *map(str, args)])
    out, err = capsys.readouterr()
    return code, out, err


def test_a_right_submission_gets_full_marks_in_a_table(tmp_path, capsys):
    path = toy_notebook(tmp_path / "00_alice.ipynb")
    code, out, _ = grade(capsys, path)
    assert code == 0
    lines = out.splitlines()
    assert lines[0].startswith("00_alice.ipynb: 2/2 (")
    assert lines[1].split() == ["exercise", "score", "max", "feedback"]
    assert lines[2].split() == ["00.add", "2", "2", "every", "case", "passes"]


def test_partial_credit_and_the_json_shape(tmp_path, capsys):
    path = toy_notebook(tmp_path / "00_bob.ipynb", "    return a + b if a > 0 else 0")
    code, out, _ = grade(capsys, path, "--json")
    assert code == 0
    assert json.loads(out) == {
        "00.add": {
            "score": 1.0,
            "max": 2.0,
            "feedback": ["-4 + 1.5 should be -2.5, yours is 0: check the signs."],
        }
    }


def test_a_loop_is_graded_zero_within_the_timeout_and_its_processes_are_killed(tmp_path, capsys):
    pid_file = tmp_path / "sleeper.pid"
    path = toy_notebook(tmp_path / "00_loop.ipynb", "    while True:\n        pass")
    nb = nbformat.read(path, 4)
    # The submission also starts a process of its own: the kill must reach it too.
    nb.cells.insert(
        2,
        new_code_cell(
            "import subprocess\n"
            "sleeper = subprocess.Popen(['sleep', '300'])\n"
            f"open({str(pid_file)!r}, 'w').write(str(sleeper.pid))"
        ),
    )
    nbformat.write(nb, path)
    start = time.perf_counter()
    code, out, _ = grade(capsys, path, "--json", "--timeout", "10")
    elapsed = time.perf_counter() - start
    assert code == 0
    record = json.loads(out)["00.add"]
    assert record["score"] == 0 and record["max"] == 2
    assert record["feedback"][0].startswith("not graded: did not finish within 10 s")
    assert "cell 4" in record["feedback"][0]
    assert elapsed < 10 + 20  # the limit, plus starting the command on a busy machine
    assert _ends_within(int(pid_file.read_text()), seconds=5)


def _ends_within(pid: int, *, seconds: float) -> bool:
    """True once the process is gone or a zombie waiting for init to reap it."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except (FileNotFoundError, ProcessLookupError):
            return True
        if state in ("Z", "X"):
            return True
        time.sleep(0.1)
    return False


def test_a_check_past_its_own_limit_costs_that_exercise_and_the_notebook_goes_on(tmp_path, capsys):
    path = toy_notebook(tmp_path / "00_slow.ipynb", "    while True:\n        pass")
    code, out, _ = grade(capsys, path, "--check-timeout", "2", "--timeout", "120")
    assert code == 0
    head, columns, row, *wrapped = out.splitlines()  # no line says the run stopped: it ended
    assert head.startswith("00_slow.ipynb: 0/2 (")
    assert row.split()[:3] == ["00.add", "0", "2"]
    sentence = " ".join([row.split(maxsplit=3)[3], *(line.strip() for line in wrapped)])
    assert "on the case '2 + 3' your code did not finish within 2 s" in sentence
    assert all(len(line) <= 100 for line in out.splitlines())


def test_ten_gigabytes_fail_inside_the_memory_limit(tmp_path, capsys):
    body = "    block = np.ones(10 * 1024**3 // 8)\n    return a + b"
    path = toy_notebook(tmp_path / "00_hungry.ipynb", body)
    start = time.perf_counter()
    code, out, _ = grade(capsys, path, "--json", "--memory", "2048", "--timeout", "60")
    assert code == 0 and time.perf_counter() - start < 60
    record = json.loads(out)["00.add"]
    assert record["score"] == 0
    assert "MemoryError" in record["feedback"][0]


def test_a_notebook_that_stops_before_the_exercise_says_where(tmp_path, capsys):
    path = toy_notebook(tmp_path / "00_stop.ipynb")
    nb = nbformat.read(path, 4)
    nb.cells.insert(2, new_code_cell("# set-up\nvalue = undefined_name + 1"))
    nbformat.write(nb, path)
    code, out, _ = grade(capsys, path, "--json")
    (feedback,) = json.loads(out)["00.add"]["feedback"]
    assert code == 0
    assert feedback == (
        "not graded: the notebook stopped with NameError: name 'undefined_name' is not defined "
        "at cell 3, which starts `value = undefined_name + 1`."
    )


def test_a_deleted_check_counts_as_zero_and_the_lesson_comes_from_the_check_lines(tmp_path, capsys):
    deleted = toy_notebook(tmp_path / "00_deleted.ipynb", after="pass")
    nb = nbformat.read(deleted, 4)
    nb.cells[2].source = nb.cells[2].source.replace('add = check("00.add", add)', "")
    nbformat.write(nb, deleted)
    code, out, _ = grade(capsys, deleted, "--json")
    assert code == 0
    assert json.loads(out)["00.add"]["feedback"][0].startswith("no check ran")
    # No lesson number in the file name: the exercises are the ones its check lines name.
    renamed = toy_notebook(tmp_path / "my_work.ipynb")
    code, out, _ = grade(capsys, renamed, "--json")
    assert json.loads(out)["00.add"]["score"] == 2


@pytest.mark.slow
def test_a_renamed_lesson_with_a_check_deleted_keeps_the_lessons_full_maximum(tmp_path, capsys):
    nb = nbformat.read(ROOT / "notebooks" / "02_choosing_the_next_waypoint.ipynb", 4)
    line = 'probabilistic_order = check("02.probabilistic_order", probabilistic_order)'
    (cell,) = [c for c in nb.cells if line in c.source]
    cell.source = cell.source.replace(line, "")
    nbformat.write(nb, tmp_path / "alice-lesson.ipynb")
    code, out, _ = grade(capsys, tmp_path / "alice-lesson.ipynb", "--json")
    report = json.loads(out)
    assert code == 0 and set(report) == {e.id for e in exercises(lessons=["02"])}
    assert report["02.probabilistic_order"]["score"] == 0
    assert report["02.tour_cost"]["score"] == report["02.tour_cost"]["max"]


def _one_line_error(code, out, err):
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("mwnav grade: error: ")
    return err


def test_bad_paths_exit_2_with_one_line(tmp_path, capsys):
    assert "does not exist" in _one_line_error(*grade(capsys, tmp_path / "nope.ipynb"))
    text = tmp_path / "00_notes.txt"
    text.write_text("hello")
    assert "ends in .ipynb" in _one_line_error(*grade(capsys, text))
    broken = tmp_path / "00_broken.ipynb"
    broken.write_text('{"cells": [')
    assert "JSON is broken" in _one_line_error(*grade(capsys, broken))
    old = tmp_path / "00_old.ipynb"
    old.write_text(json.dumps({"nbformat": 3, "worksheets": []}))
    assert "not an nbformat 4 notebook" in _one_line_error(*grade(capsys, old))
    (tmp_path / "empty").mkdir()
    assert "holds no *.ipynb" in _one_line_error(*grade(capsys, tmp_path / "empty"))
    assert "--timeout" in _one_line_error(*grade(capsys, broken, "--timeout", "0"))
    one = toy_notebook(tmp_path / "00_one.ipynb")
    assert "give a folder" in _one_line_error(*grade(capsys, one, "--csv", tmp_path / "s.csv"))


def test_a_folder_becomes_one_csv_table(tmp_path, capsys):
    folder = tmp_path / "submissions"
    toy_notebook(folder / "00_alice.ipynb")
    toy_notebook(folder / "00_bob.ipynb", "    return a - b")
    (folder / "00_carol.ipynb").write_text("not json")
    nbformat.write(new_notebook(cells=[]), folder / "00_dan.ipynb")
    (folder / "notes.txt").write_text("ignored")
    table = tmp_path / "scores.csv"
    code, out, _ = grade(capsys, folder, "--csv", table)
    assert code == 0 and "wrote" in out
    rows = list(csv.reader(table.open()))
    assert rows[0] == ["submission", "00.add", "total", "max", "problem"]
    body = {row[0]: row[1:] for row in rows[1:]}
    assert list(body) == ["00_alice.ipynb", "00_bob.ipynb", "00_carol.ipynb", "00_dan.ipynb"]
    assert body["00_alice.ipynb"] == ["2", "2", "2", ""]
    assert body["00_bob.ipynb"] == ["0", "0", "2", ""]
    assert body["00_carol.ipynb"][:3] == ["0", "0", "2"]  # its name says lesson 00: max 2
    assert "JSON is broken" in body["00_carol.ipynb"][3]
    assert body["00_dan.ipynb"] == ["0", "0", "2", ""]

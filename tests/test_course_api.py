"""The exercise API: check() reports in sentences, falls back, logs JSON, shows no traceback."""

import json
import linecache
import time

import pytest

from mwnav.course import UnknownExercise, check, exercise, exercises, run_check
from mwnav.course.lesson00 import reference_add


def test_a_right_answer_scores_full_marks_and_is_returned(capsys):
    def add(a, b):
        return a + b

    assert check("00.add", add) is add
    assert capsys.readouterr().out == "00.add (adding two numbers): 2/2, every case passes.\n"


def test_a_wrong_answer_gets_sentences_and_the_reference(capsys):
    returned = check("00.add", lambda a, b: a - b)
    out = capsys.readouterr().out
    assert returned is reference_add
    assert out.startswith("00.add (adding two numbers): 0/2.\n")
    assert "2 + 3 should be 5, yours is -1: add, do not subtract." in out
    assert "mwnav's own version" in out
    assert "Traceback" not in out


def test_partial_credit_is_the_share_of_cases_passed():
    result = run_check("00.add", lambda a, b: a + b if a > 0 else 0)
    assert (result.score, result.max, result.passed) == (1.0, 2.0, False)
    assert result.feedback == ("-4 + 1.5 should be -2.5, yours is 0: check the signs.",)


def test_a_failed_core_case_scores_nothing_whatever_else_passes():
    # 00.add marks no core case, so its first one is the core: failing it costs every mark.
    result = run_check("00.add", lambda a, b: a + b if a < 0 else 0)
    assert (result.score, result.max) == (0.0, 2.0)
    assert result.feedback[0].startswith("2 + 3 should be 5")


def test_eq_14s_printed_rk4_weights_score_nothing():
    # Weights 1, 2, 3, 1 pass h = 0 and leave the input alone, as any step does: no marks.
    from mwnav.robot import unicycle

    def printed(x, u, h):
        k1 = unicycle(x, u)
        k2 = unicycle(x + h / 2 * k1, u)
        k3 = unicycle(x + h / 2 * k2, u)
        return x + h / 6 * (k1 + 2 * k2 + 3 * k3 + unicycle(x + h * k3, u))

    result = run_check("04.rk4_step", printed)
    assert result.score == 0 and "eq. 14 prints 3 for k3" in result.feedback[0]


def test_the_core_cases_of_every_exercise_test_random_inputs_where_there_are_any():
    for ex in exercises():
        names = [(case.__doc__ or "").strip() for case in ex.cases]
        core = [(case.__doc__ or "").strip() for case in ex.core_cases()]
        if any("random" in name for name in names):
            assert all("random" in name for name in core), (ex.id, core)


def test_an_exception_is_feedback_naming_the_line_of_the_cell(capsys):
    source = "def add(a, b):\n    return a + c\n"
    # IPython keeps each cell's source in linecache, so the traceback knows the line's text.
    linecache.cache["<cell>"] = (len(source), None, source.splitlines(True), "<cell>")
    namespace = {}
    exec(compile(source, "<cell>", "exec"), namespace)
    result = run_check("00.add", namespace["add"])
    assert result.score == 0
    assert "your code raised NameError: name 'c' is not defined" in result.feedback[0]
    assert "(line 2 of your cell: 'return a + c')" in result.feedback[0]
    check("00.add", namespace["add"])
    assert "Traceback" not in capsys.readouterr().out


@pytest.mark.parametrize("answer", [None, ..., "stub"])
def test_work_not_started_is_not_done_yet(answer):
    if answer == "stub":

        def answer(a, b):
            raise NotImplementedError("Exercise 00.add: write your code here")

    result = run_check("00.add", answer)
    assert result.score == 0 and result.max == 2
    assert result.feedback[0].startswith("not done yet")


def test_every_check_appends_one_json_line_to_the_grade_log(tmp_path, monkeypatch, capsys):
    log = tmp_path / "grades.jsonl"
    monkeypatch.setenv("MWNAV_GRADE_LOG", str(log))
    check("00.add", lambda a, b: a + b)
    check("00.add", lambda a, b: a - b)
    records = [json.loads(line) for line in log.read_text().splitlines()]
    assert [r["exercise"] for r in records] == ["00.add", "00.add"]
    assert [(r["score"], r["max"]) for r in records] == [(2.0, 2.0), (0.0, 2.0)]
    assert records[0]["feedback"] == [] and "add, do not subtract" in records[1]["feedback"][0]


def test_an_unknown_id_says_how_to_fix_it():
    with pytest.raises(UnknownExercise, match="check the id in the check"):
        exercise("99.nothing")
    with pytest.raises(UnknownExercise):
        exercise("not an id")


def test_exercises_of_a_lesson_and_lesson_00_left_out_of_the_course():
    assert [e.id for e in exercises(lessons=["00"])] == ["00.add"]
    assert all(not e.id.startswith("00.") for e in exercises())


def test_a_check_that_runs_past_its_time_limit_fails_and_returns(monkeypatch):
    monkeypatch.setenv("MWNAV_CHECK_TIMEOUT", "0.5")
    source = "def add(a, b):\n    while True:\n        pass\n"
    linecache.cache["<loop>"] = (len(source), None, source.splitlines(True), "<loop>")
    namespace = {}
    exec(compile(source, "<loop>", "exec"), namespace)
    start = time.perf_counter()
    result = run_check("00.add", namespace["add"])
    assert time.perf_counter() - start < 5
    assert (result.score, result.max) == (0.0, 2.0)
    (feedback,) = result.feedback
    assert feedback.startswith("on the case '2 + 3' your code did not finish within 0.5 s (line ")
    assert "of your cell: 'while True:')" in feedback or "of your cell: 'pass')" in feedback
    assert feedback.endswith(": look for a loop that never ends (the cases after it were not run).")
    # The timer is gone afterwards: a slow right answer is not interrupted.
    monkeypatch.delenv("MWNAV_CHECK_TIMEOUT")
    assert run_check("00.add", lambda a, b: (time.sleep(0.6), a + b)[1]).passed

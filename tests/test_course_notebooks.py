"""The lessons as a course: their exercise cells, graded as the instructor and as a student.

The two ``slow`` tests run real notebooks through ``mwnav grade`` (own process, test mode): the
instructor's version must score full marks, the untouched student version must run top to
bottom and score below full on every exercise, each saying it is not done yet.
"""

import re
from pathlib import Path

import nbformat
import pytest

from mwnav.course import exercises
from mwnav.course.grade import GradeLimits, grade_notebook
from mwnav.course.mutants import exercise_cells
from mwnav.course.student import solution_blocks, student_notebook

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
IDS = [p.stem[:2] for p in NOTEBOOKS]
LIMITS = GradeLimits(timeout=600)
_CHECKS = re.compile(r"""\bcheck\(\s*["'](\d\d\.[a-z][a-z0-9_]*)["']""")


def _cells(path: Path) -> list[tuple[int, str, str]]:
    cells = exercise_cells(path)
    if not cells:
        pytest.skip(f"{path.name} has no exercise cells yet")
    return cells


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_exercise_cells_keep_the_conventions(path):
    """One exercise per cell, one solution block, the check of the notebook's own lesson."""
    declared = {e.id for e in exercises(lessons=[path.name[:2]])}
    cells = exercise_cells(path)
    for index, name, source in cells:
        where = f"{path.name}, cell {index}"
        assert len(solution_blocks(source)) == 1, f"{where}: one solution block per exercise"
        assert _CHECKS.findall(source) == [name], f"{where}: one check(...) line per cell"
        assert name in declared, f"{where}: {name} is not declared in lesson{path.name[:2]}.py"
    in_cells = sorted(name for _, name, _ in cells)
    assert in_cells == sorted(declared), f"{path.name}: declared exercises without a cell"


def test_at_least_14_exercises_and_2_per_lesson():
    per_lesson = {p.name[:2]: len(exercise_cells(p)) for p in NOTEBOOKS}
    assert all(count >= 2 for count in per_lesson.values()), per_lesson
    assert sum(per_lesson.values()) >= 14, per_lesson
    assert len(exercises()) == sum(per_lesson.values())


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_the_instructor_notebook_grades_at_full_marks(path):
    cells = _cells(path)
    report = grade_notebook(path, limits=LIMITS)
    assert report.problem == ""
    assert sorted(g.exercise for g in report.grades) == sorted(name for _, name, _ in cells)
    failed = [g for g in report.grades if g.score < g.max]
    assert not failed, failed


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_the_student_notebook_runs_and_every_exercise_scores_below_full(path, tmp_path):
    cells = _cells(path)
    student = tmp_path / path.name
    nbformat.write(student_notebook(nbformat.read(path, 4), name=path.name), student)
    report = grade_notebook(student, limits=LIMITS)
    assert report.problem == "", "the student notebook must run top to bottom"
    assert len(report.grades) == len(cells)
    for grade in report.grades:
        assert grade.score < grade.max, grade
        assert grade.feedback[0].startswith("not done yet"), grade
        assert "Traceback" not in grade.feedback

"""The grades of a submission: one record per exercise, as a table, JSON and CSV rows.

:mod:`mwnav.course.grade` fills a :class:`Report` per notebook; this module only shows them.
"""

from __future__ import annotations

import csv
import dataclasses
import textwrap
from pathlib import Path
from typing import Any, TextIO

__all__ = ["ExerciseGrade", "Report", "format_table", "write_csv"]


@dataclasses.dataclass(frozen=True)
class ExerciseGrade:
    """One exercise of one submission; ``feedback`` is one sentence per failed case."""

    exercise: str
    score: float
    max: float
    feedback: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if isinstance(self.feedback, str):  # one sentence given as a string
            object.__setattr__(self, "feedback", (self.feedback,) if self.feedback else ())

    def as_dict(self) -> dict[str, Any]:
        return {"score": self.score, "max": self.max, "feedback": list(self.feedback)}


@dataclasses.dataclass(frozen=True)
class Report:
    """The grades of one notebook, and what stopped its run early (empty when nothing did)."""

    notebook: Path
    grades: tuple[ExerciseGrade, ...]
    problem: str = ""
    seconds: float = 0.0

    @property
    def score(self) -> float:
        return round(sum(g.score for g in self.grades), 2)

    @property
    def max(self) -> float:
        return sum(g.max for g in self.grades)

    def as_dict(self) -> dict[str, dict[str, Any]]:
        """``{"exercise id": {"score": s, "max": m, "feedback": [sentence, ...]}}``."""
        return {g.exercise: g.as_dict() for g in self.grades}


def format_table(report: Report, *, width: int = 100) -> str:
    """The report as a plain-text table: exercise, score, max, feedback.

    Each sentence of the feedback starts a line of its own, wrapped to ``width`` characters
    under the feedback column, so a long sentence never runs off the screen.

    Examples
    --------
    >>> grades = (ExerciseGrade("00.add", 1.0, 2.0, ("-4 + 1.5 should be -2.5, yours is 0.",
    ...     "-1 + -1 should be -2, yours is 0: check the signs of both numbers you add.")),)
    >>> print(format_table(Report(Path("00_bob.ipynb"), grades, seconds=3.2), width=60))
    00_bob.ipynb: 1/2 (3.2 s)
    exercise  score   max  feedback
    00.add        1     2  -4 + 1.5 should be -2.5, yours is 0.
                           -1 + -1 should be -2, yours is 0: check
                             the signs of both numbers you add.
    """
    name = max([len("exercise"), *(len(g.exercise) for g in report.grades)])
    lines = [f"{report.notebook.name}: {report.score:g}/{report.max:g} ({report.seconds:.1f} s)"]
    if report.problem:
        lines.append(f"  {report.problem}")
    if not report.grades:
        lines.append("  no exercises: this notebook's lesson declares none")
        return "\n".join(lines)
    lines.append(f"{'exercise':<{name}}  {'score':>5}  {'max':>4}  feedback")
    indent = " " * (name + 15)
    for g in report.grades:
        head = f"{g.exercise:<{name}}  {g.score:>5g}  {g.max:>4g}  "
        for k, sentence in enumerate(g.feedback or ("every case passes",)):
            wrapped = textwrap.wrap(
                sentence, width, initial_indent=head if k == 0 else indent,
                subsequent_indent=indent + "  ", break_on_hyphens=False,
            )  # fmt: skip
            lines.extend(wrapped)
    return "\n".join(lines)


def write_csv(reports: list[Report], file: TextIO) -> None:
    """A row per submission, a column per exercise, a total, and what stopped the run."""
    names = sorted({g.exercise for r in reports for g in r.grades})
    writer = csv.writer(file, lineterminator="\n")
    writer.writerow(["submission", *names, "total", "max", "problem"])
    for report in reports:
        scores = {g.exercise: g.score for g in report.grades}
        writer.writerow(
            [
                report.notebook.name,
                *(f"{scores[n]:g}" if n in scores else "" for n in names),
                f"{report.score:g}",
                f"{report.max:g}",
                report.problem,
            ]
        )

"""Exercises: a piece of the lesson the student writes, checked on cases the lesson does not print.

An exercise is declared once, in the module of its lesson (``mwnav/course/lessonNN.py``), with the
function the student writes, the points it is worth, mwnav's own implementation (used by later
cells when the student's is not yet right) and a list of *cases*. A case is a small function that
calls the student's answer and returns ``None`` when it is right or one or two plain sentences
saying what is wrong and where to look::

    TOUR_COST = Exercise("02.tour_cost", "the cost of an order (eq. 2)", points=2,
                         reference=_reference_tour_cost)

    @TOUR_COST.case
    def straight_line(tour_cost):
        got = tour_cost([(0, 0), (3, 4)])
        if not close(got, 5.0):
            return (f"the cost of (0,0)->(3,4) should be 5.0 m, yours is {got:g}: "
                    "eq. 2 sums straight-line distances between consecutive cells")

In the notebook the student's cell ends with ``answer = check("02.tour_cost", answer)``: the
cases run, a short report is printed, and the call returns the student's function when every case
passes and mwnav's own otherwise (saying so in one line), so the cells below keep working.

An exception in the student's code is caught and reported as feedback for that case (its type,
message and the line of the student's cell it came from), never as a traceback. The score is the
exercise's points times the share of cases passed, and nothing while a core case (the main test,
``@EX.case(core=True)``; the first case if none is marked) fails. When the environment variable
``MWNAV_GRADE_LOG`` names a file, every check appends its result to it as one JSON line: that is
how ``mwnav grade`` collects the scores of a notebook it executes.
"""

from __future__ import annotations

import contextlib
import dataclasses
import importlib
import json
import math
import os
import re
import signal
import threading
import traceback
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from mwnav import checks
from mwnav.course.borrowed import borrowed, resolve

__all__ = [
    "CheckResult",
    "Exercise",
    "UnknownExercise",
    "check",
    "close",
    "exercise",
    "exercises",
    "run_check",
]

GRADE_LOG = "MWNAV_GRADE_LOG"  # the environment variable `mwnav grade` sets for a submission
CHECK_TIMEOUT = "MWNAV_CHECK_TIMEOUT"  # seconds one check may run, also set by `mwnav grade`
_ID = re.compile(r"^(\d\d)\.[a-z][a-z0-9_]*$")

Case = Callable[[Any], "str | None"]

# Every declared exercise by id, filled as lesson modules are imported (like pytest's plugin
# registry: a table of what exists, not a setting).
_REGISTRY: dict[str, Exercise] = {}


class UnknownExercise(KeyError):
    """An exercise id that no lesson declares."""

    def __str__(self) -> str:  # KeyError would quote the whole message
        return str(self.args[0])


@dataclasses.dataclass(frozen=True)
class CheckResult:
    """The outcome of one check: points scored out of ``max`` and one sentence per failed case."""

    exercise: str
    score: float
    max: float
    feedback: tuple[str, ...] = ()

    @property
    def passed(self) -> bool:
        """True when every case passed (full marks)."""
        return self.score >= self.max

    def as_dict(self) -> dict[str, Any]:
        """``{"score": s, "max": m, "feedback": [sentence, ...]}``: what ``mwnav grade`` reads."""
        return {"score": self.score, "max": self.max, "feedback": list(self.feedback)}


@dataclasses.dataclass
class Exercise:
    """One exercise: an id ``"NN.name"`` (NN the lesson), a title, points and its cases.

    Parameters
    ----------
    id : str
        ``"01.log_odds_update"``: the lesson's two digits, a dot, a snake_case name.
    title : str
        What the student writes, in a few words (shown in reports and grade tables).
    points : float
        The marks for passing every case.
    reference : callable
        mwnav's own implementation with the same signature, used downstream when the student's
        answer does not pass yet.
    forbidden : tuple of str
        Dotted names of the functions that already do what the student writes
        (``"mwnav.ordering.greedy"``, ``"numpy.unwrap"``): an answer that calls one of them, or
        the reference, scores nothing and is told so (:func:`mwnav.course.borrowed.borrowed`).
    """

    id: str
    title: str
    points: float
    reference: Callable[..., Any]
    forbidden: tuple[str, ...] = ()
    cases: list[Case] = dataclasses.field(default_factory=list)
    core: list[Case] = dataclasses.field(default_factory=list)

    def __post_init__(self) -> None:
        if not _ID.match(self.id):
            raise ValueError(f"exercise id {self.id!r}: use two digits, a dot, a snake_case name")
        checks.positive(self.points, f"Exercise {self.id}: points")
        if self.id in _REGISTRY:
            raise ValueError(f"exercise {self.id} is declared twice")
        _REGISTRY[self.id] = self

    def case(self, function: Case | None = None, *, core: bool = False) -> Any:
        """Decorator: add ``function(answer) -> None | feedback`` to the cases.

        ``@EX.case(core=True)`` marks the exercise's main test (random inputs, as a rule): while
        a core case fails the exercise scores nothing, so a wrong formula cannot collect marks
        from the edge cases any answer passes. Without a marked case the first case is the core.
        """

        def add(case: Case) -> Case:
            self.cases.append(case)
            if core:
                self.core.append(case)
            return case

        return add if function is None else add(function)

    def forbidden_functions(self) -> list[Any]:
        """The reference and the functions named in ``forbidden``, resolved (LookupError if not)."""
        return [self.reference, *(resolve(name) for name in self.forbidden)]

    def core_cases(self) -> list[Case]:
        """The cases that must pass for any marks: those marked ``core``, else the first."""
        return list(self.core) if self.core else self.cases[:1]


def exercise(exercise_id: str) -> Exercise:
    """The exercise with that id, importing its lesson's module on first use.

    Raises
    ------
    UnknownExercise
        When no lesson declares the id.
    """
    match = _ID.match(exercise_id) if isinstance(exercise_id, str) else None
    if match and exercise_id not in _REGISTRY:
        try:
            importlib.import_module(f"mwnav.course.lesson{match.group(1)}")
        except ModuleNotFoundError:
            pass
    if exercise_id not in _REGISTRY:
        raise UnknownExercise(
            f"no exercise {exercise_id!r}: check the id in the check(...) line of the cell "
            "(it reads like '01.log_odds_update')"
        )
    return _REGISTRY[exercise_id]


def exercises(lessons: Sequence[str] | None = None) -> list[Exercise]:
    """Every exercise of the given lessons (two-digit strings; default all), in id order."""
    import pkgutil

    import mwnav.course as course

    for info in pkgutil.iter_modules(course.__path__):
        if info.name.startswith("lesson") and (lessons is None or info.name[6:] in lessons):
            importlib.import_module(f"mwnav.course.{info.name}")
    # Lesson 00 is the pattern the docs and tests use, not a lesson of the course.
    chosen = [
        e
        for e in _REGISTRY.values()
        if (e.id[:2] in lessons if lessons is not None else e.id[:2] != "00")
    ]
    return sorted(chosen, key=lambda e: e.id)


def close(got: object, expected: float, *, tol: float = 1e-6) -> bool:
    """True when ``got`` is a real number within ``tol`` (absolute or relative) of ``expected``."""
    try:
        value = float(got)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return False
    return math.isclose(value, expected, rel_tol=tol, abs_tol=tol)


def _where(err: BaseException) -> str:
    """' (line N of your cell)' for the innermost frame outside mwnav and the libraries."""
    frames = traceback.extract_tb(err.__traceback__)
    for frame in reversed(frames):
        name = frame.filename.replace("\\", "/")
        if "/mwnav/" in name or "/site-packages/" in name or "/lib/python" in name:
            continue
        text = f": {frame.line.strip()!r}" if frame.line else ""
        return f" (line {frame.lineno} of your cell{text})"
    return ""


def _run_case(case: Case, answer: Any) -> str | None:
    try:
        return case(answer)
    except NotImplementedError:
        raise
    except Exception as err:  # the student's code failed: say so as feedback, never a traceback
        what = _case_name(case)
        message = str(err).strip().splitlines()[0][:160] if str(err).strip() else ""
        return (
            f"on the case '{what}' your code raised {type(err).__name__}"
            f"{': ' + message if message else ''}{_where(err)}."
        )


class _OutOfTime(BaseException):
    """A check ran past ``MWNAV_CHECK_TIMEOUT`` (a BaseException: no case's ``except`` eats it)."""


@contextlib.contextmanager
def _time_limit() -> Iterator[float]:
    """Interrupt the block after ``MWNAV_CHECK_TIMEOUT`` seconds; yields them (0: no limit).

    Only in the main thread (signals); elsewhere, and when the variable is unset, no limit.
    """
    try:
        seconds = float(os.environ.get(CHECK_TIMEOUT, "0"))
    except ValueError:
        seconds = 0.0
    if not seconds > 0 or threading.current_thread() is not threading.main_thread():
        yield 0.0
        return

    def ring(signum, frame):
        raise _OutOfTime

    previous = signal.signal(signal.SIGALRM, ring)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield seconds
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def _case_name(case: Case) -> str:
    return (case.__doc__ or case.__name__.replace("_", " ")).strip().splitlines()[0]


def run_check(exercise_id: str, answer: Any, *, own_work: bool = True) -> CheckResult:
    """Run every case of the exercise on ``answer`` and score it (prints nothing).

    An answer that calls one of the exercise's forbidden functions (its reference among them)
    scores nothing without running the cases; ``own_work=False`` runs the cases anyway (how the
    tests check that mwnav's own functions pass them).

    With ``MWNAV_CHECK_TIMEOUT`` set (``mwnav grade`` sets it), a check that runs longer stops:
    the case it was in and the ones after it fail, so a loop that never ends costs that
    exercise its marks and the notebook goes on.
    """
    ex = exercise(exercise_id)
    if answer is None or answer is Ellipsis:
        return CheckResult(ex.id, 0.0, float(ex.points), ("not done yet: write the solution.",))
    shortcut = borrowed(answer, ex.forbidden_functions()) if own_work else None
    if shortcut is not None:
        return CheckResult(ex.id, 0.0, float(ex.points), (
            f"your answer calls {shortcut}, which already does what this exercise asks: write "
            "it yourself.",
        ))  # fmt: skip
    failures: list[str] = []
    passed = 0
    core_failed = False
    core = ex.core_cases()
    try:
        with _time_limit() as seconds:
            for case in ex.cases:
                verdict = _run_case(case, answer)
                if verdict is None:
                    passed += 1
                else:
                    failures.append(str(verdict))
                    core_failed = core_failed or case in core
    except NotImplementedError:
        return CheckResult(
            ex.id,
            0.0,
            float(ex.points),
            ("not done yet: replace the `raise NotImplementedError` line with your code.",),
        )
    except _OutOfTime as err:
        what = _case_name(ex.cases[passed + len(failures)])
        failures.append(
            f"on the case '{what}' your code did not finish within {seconds:g} s{_where(err)}: "
            "look for a loop that never ends (the cases after it were not run)."
        )
        core_failed = True  # the cases not run count as failed, a core one among them or not
    share = 0.0 if core_failed or not ex.cases else passed / len(ex.cases)
    score = round(ex.points * share, 2)
    return CheckResult(ex.id, score, float(ex.points), tuple(failures))


def _log(result: CheckResult) -> None:
    path = os.environ.get(GRADE_LOG)
    if path:
        with open(path, "a", encoding="utf-8") as log:
            log.write(json.dumps({"exercise": result.exercise, **result.as_dict()}) + "\n")


def check(exercise_id: str, answer: Any) -> Any:
    """Check the student's ``answer``, print a short report, and return what later cells use.

    Returns ``answer`` when every case passes, else the exercise's reference implementation
    (saying so in one line), so a notebook runs top to bottom before its exercises are done.

    Examples
    --------
    >>> from mwnav.course import check
    >>> ok = check("00.add", lambda a, b: a + b)
    00.add (adding two numbers): 2/2, every case passes.
    >>> fallback = check("00.add", lambda a, b: a - b)
    00.add (adding two numbers): 0/2.
      - 2 + 3 should be 5, yours is -1: add, do not subtract.
      - ...
      The cells below use mwnav's own version until this one passes.
    >>> fallback(2, 2)
    4
    """
    result = run_check(exercise_id, answer)
    ex = exercise(exercise_id)
    _log(result)
    print(f"{ex.id} ({ex.title}): {result.score:g}/{result.max:g}", end="")
    if result.passed:
        print(", every case passes.")
        return answer
    print(".")
    for sentence in result.feedback:
        print(f"  - {sentence}")
    print("  The cells below use mwnav's own version until this one passes.")
    return ex.reference

"""``mwnav grade``: run a student's notebook in its own process and score its exercises.

Each notebook runs in a fresh Python process (:mod:`mwnav.course.runner`), in a temporary folder,
in a process group of its own, with ``MWNAV_GRADE_LOG`` set (every ``check(...)`` appends its
score there), ``MWNAV_TEST_MODE=1``, ``MPLBACKEND=Agg``, a time limit for the whole notebook (the
group is killed when it runs out), one for each check (``MWNAV_CHECK_TIMEOUT``: a function that
never returns fails its exercise and the notebook goes on) and a memory limit (``RLIMIT_AS``:
past it an allocation raises ``MemoryError``). The exercises a notebook should have come from
the lesson its file name starts with (``02_...ipynb`` -> lesson 02), or else from the
``check("NN.id", ...)`` lines it holds, so a check the run never reached counts as zero, with
feedback saying why::

    mwnav grade 02_choosing_the_next_waypoint.ipynb            # a table
    mwnav grade my.ipynb --json                                 # {"02.x": {"score": ...}}
    mwnav grade submissions/ --csv scores.csv                   # a row per submission

Exit 0 whenever the notebook could be graded, whatever its score; exit 2 with one line for a
path that is missing, unreadable or not a notebook.
"""

from __future__ import annotations

import dataclasses
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from mwnav import checks
from mwnav.arguments import UsageError
from mwnav.course.report import ExerciseGrade, Report, format_table, write_csv

__all__ = [
    "ExerciseGrade",
    "GradeLimits",
    "NotANotebook",
    "Report",
    "format_table",
    "grade_folder",
    "grade_notebook",
    "main",
    "write_csv",
]

_LESSON = re.compile(r"^(\d\d)(?!\d)")
_CHECK_IDS = re.compile(r"""\bcheck\(\s*["'](\d\d\.[a-z][a-z0-9_]*)["']""")


class NotANotebook(UsageError):
    """A path that is missing, unreadable, or not a Jupyter notebook (nbformat 4)."""


@dataclasses.dataclass(frozen=True)
class GradeLimits:
    """What one notebook may use: wall-clock seconds, address space, seconds per check.

    ``check_timeout`` bounds one ``check(...)`` call: past it that exercise loses the cases it
    had not finished and the notebook goes on; ``timeout`` bounds the whole notebook.
    """

    timeout: float = 300.0
    memory_mb: int = 4096
    check_timeout: float = 60.0

    def __post_init__(self) -> None:
        checks.positive(self.timeout, "GradeLimits.timeout", unit="s")
        checks.positive(self.check_timeout, "GradeLimits.check_timeout", unit="s")
        # Python and numpy need about 256 MB
        checks.integer(self.memory_mb, "GradeLimits.memory_mb", lo=256)


def read_notebook(path: Path | str) -> dict:
    """The notebook's JSON, or :class:`NotANotebook` saying in one line what is wrong.

    Examples
    --------
    >>> read_notebook("no/such/02_lesson.ipynb")
    Traceback (most recent call last):
    ...
    mwnav.course.grade.NotANotebook: 'no/such/02_lesson.ipynb' does not exist
    """
    path = Path(path)
    if not path.exists():
        raise NotANotebook(f"{str(path)!r} does not exist")
    if path.is_dir():
        raise NotANotebook(f"{str(path)!r} is a folder: grade it with --csv FILE")
    if path.suffix != ".ipynb":
        raise NotANotebook(f"{str(path)!r} is not a notebook: a Jupyter notebook ends in .ipynb")
    try:
        with open(path, encoding="utf-8") as file:
            data = json.load(file)
    except OSError as err:
        raise NotANotebook(f"{str(path)!r} cannot be read: {err.strerror or err}") from None
    except (ValueError, UnicodeDecodeError) as err:
        raise NotANotebook(
            f"{str(path)!r} is not a notebook: its JSON is broken ({str(err)[:80]})"
        ) from None
    cells = data.get("cells") if isinstance(data, dict) else None
    if not isinstance(data, dict) or data.get("nbformat") != 4 or not isinstance(cells, list):
        version = data.get("nbformat") if isinstance(data, dict) else None
        raise NotANotebook(
            f"{str(path)!r} is not an nbformat 4 notebook (nbformat {version!r}); "
            "save it from JupyterLab or Jupyter Notebook 5 or later"
        )
    for index, cell in enumerate(cells):
        if not (isinstance(cell, dict) and "cell_type" in cell and "source" in cell):
            raise NotANotebook(f"{str(path)!r}: cell {index + 1} has no cell_type or source")
    return data


def _source(cell: dict) -> str:
    source = cell["source"]
    return "".join(source) if isinstance(source, list) else str(source)


def expected_exercises(path: Path, notebook: dict | None) -> dict[str, float]:
    """``{id: max points}`` of the exercises this notebook should check, in id order.

    Every exercise of its lesson: the lesson is the number its file name starts with, or else
    the lesson of any ``check(...)`` line left in it, so deleting one check (or a file renamed
    by a course platform) never lowers the maximum.
    """
    from mwnav.course.exercise import UnknownExercise, exercise, exercises

    found = _LESSON.match(path.name)
    if found:
        return {e.id: float(e.points) for e in exercises(lessons=[found.group(1)])}
    chosen = {}
    for cell in (notebook or {}).get("cells", []):
        if cell["cell_type"] == "code":
            for name in _CHECK_IDS.findall(_source(cell)):
                try:
                    chosen[name] = float(exercise(name).points)
                except UnknownExercise:
                    continue
    lessons = sorted({name[:2] for name in chosen})
    chosen.update({e.id: float(e.points) for e in exercises(lessons=lessons)} if lessons else {})
    return dict(sorted(chosen.items()))


def _read_lines(path: Path) -> list[dict]:
    records = []
    if path.exists():
        for line in path.read_text(encoding="utf-8", errors="replace").splitlines():
            try:
                records.append(json.loads(line))
            except ValueError:
                continue  # a line cut short by the kill
    return records


def _kill_group(process: subprocess.Popen) -> None:
    try:
        os.killpg(process.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def _run(path: Path, folder: Path, limits: GradeLimits) -> tuple[str, float]:
    """Run the notebook in ``folder``; returns (how the run ended, seconds)."""
    env = dict(os.environ)
    env.update(
        MWNAV_GRADE_LOG=str(folder / "grades.jsonl"),
        # A check cannot outlast the notebook it runs in.
        MWNAV_CHECK_TIMEOUT=f"{min(limits.check_timeout, limits.timeout):g}",
        MWNAV_TEST_MODE="1",
        MPLBACKEND="Agg",
        # One thread each: a batch on a small machine stays fair, and fewer threads reserve
        # less address space under the memory limit.
        OMP_NUM_THREADS="1",
        OPENBLAS_NUM_THREADS="1",
        MKL_NUM_THREADS="1",
        # IPython's history and profile in the temporary folder: nothing of the grader's own
        # profile runs, and notebooks graded side by side do not share a history database.
        IPYTHONDIR=str(folder / ".ipython"),
    )
    command = [
        sys.executable,
        "-m",
        "mwnav.course.runner",
        str(folder / path.name),
        str(folder / "progress.jsonl"),
        "--memory",
        str(limits.memory_mb),
    ]
    start = time.perf_counter()
    with open(folder / "output.txt", "wb") as output:
        process = subprocess.Popen(
            command,
            cwd=folder,
            env=env,
            stdin=subprocess.DEVNULL,
            stdout=output,
            stderr=subprocess.STDOUT,
            start_new_session=True,  # its own process group: a kill reaches what it started
        )
        try:
            code = process.wait(timeout=limits.timeout)
            ended = "done" if code == 0 else ("error" if code == 1 else f"exit {code}")
        except subprocess.TimeoutExpired:
            ended = "timeout"
        finally:
            _kill_group(process)  # also the servers a finished notebook left running
            process.wait()
    return ended, time.perf_counter() - start


def _cell_text(record: dict | None) -> str:
    """'cell 7, which starts `x = 1`' (cells counted from 1, markdown included)."""
    if not record:
        return "before its first cell"
    line = record.get("first_line", "")
    return f"cell {record['cell'] + 1}" + (f", which starts `{line}`" if line else "")


def grade_notebook(path: Path | str, *, limits: GradeLimits | None = None) -> Report:
    """Run the notebook at ``path`` in its own process and folder and grade its exercises.

    Raises
    ------
    NotANotebook
        When ``path`` is missing, unreadable, or not an nbformat 4 notebook.
    """
    path = Path(path)
    limits = limits or GradeLimits()
    notebook = read_notebook(path)
    expected = expected_exercises(path, notebook)
    with tempfile.TemporaryDirectory(prefix="mwnav-grade-") as tmp:
        folder = Path(tmp)
        (folder / path.name).write_text(json.dumps(notebook), encoding="utf-8")
        ended, seconds = _run(path, folder, limits)
        logged = {r["exercise"]: r for r in _read_lines(folder / "grades.jsonl") if "exercise" in r}
        progress = _read_lines(folder / "progress.jsonl")
    started = [r for r in progress if "first_line" in r]
    errors = [r for r in progress if "error" in r]
    last = started[-1] if started else None
    if ended == "timeout":
        problem = f"did not finish within {limits.timeout:g} s: it was running {_cell_text(last)}"
    elif errors:
        where = _cell_text(next((r for r in started if r["cell"] == errors[0]["cell"]), None))
        problem = f"the notebook stopped with {errors[0]['error']} at {where}"
    elif ended != "done":
        problem = (
            f"the run ended ({ended}: over the {limits.memory_mb} MB memory limit, or killed) "
            f"at {_cell_text(last)}"
        )
    else:
        problem = ""
    grades = []
    for name, points in expected.items():
        record = logged.get(name)
        if record is not None:
            score = min(float(record.get("score", 0.0)), points)
            said = record.get("feedback") or ()
            sentences = (said,) if isinstance(said, str) else tuple(str(s) for s in said)
            grades.append(ExerciseGrade(name, score, points, sentences))
        elif problem:
            grades.append(ExerciseGrade(name, 0.0, points, f"not graded: {problem}."))
        else:
            grades.append(
                ExerciseGrade(
                    name,
                    0.0,
                    points,
                    f'no check ran: keep the line `... = check("{name}", ...)` at the end of '
                    "the exercise's cell and run the notebook top to bottom.",
                )
            )
    return Report(path, tuple(grades), problem, round(seconds, 2))


def grade_folder(folder: Path, *, limits: GradeLimits | None = None) -> list[Report]:
    """Grade every ``*.ipynb`` of ``folder`` in name order; a broken one gets a row of zeros."""
    paths = sorted(folder.glob("*.ipynb"))
    if not paths:
        raise NotANotebook(f"{str(folder)!r} holds no *.ipynb notebooks to grade")
    reports = []
    for path in paths:
        try:
            reports.append(grade_notebook(path, limits=limits))
        except NotANotebook as err:  # zeros for the exercises its name says it should have
            reason = f"not graded: {err}"
            zeros = [
                ExerciseGrade(e, 0.0, m, reason) for e, m in expected_exercises(path, None).items()
            ]
            reports.append(Report(path, tuple(zeros), reason))
        print(f"graded {path.name}: {reports[-1].score:g}/{reports[-1].max:g}", file=sys.stderr)
    return reports


def main(argv: list[str] | None = None) -> int:
    """``mwnav grade``; returns the exit code."""
    from mwnav.arguments import command_parser, float_range, int_range, output_file
    from mwnav.arguments import prepare_outputs as prepare

    parser = command_parser(
        "grade",
        "Run a notebook (or every notebook of a folder) in its own process and score its "
        "exercises.",
        epilog="exit codes: 0 graded, whatever the scores; 2 bad input: a missing, unreadable "
        "or non-notebook path, or a bad flag (one line on stderr); 3 internal error (one line; "
        "the traceback with mwnav --debug)",
    )
    parser.add_argument(
        "path",
        type=Path,
        help="a notebook, or a folder of notebooks (its table goes to --csv FILE, else stdout)",
    )
    parser.add_argument("--json", action="store_true", help="print the grades as JSON")
    parser.add_argument(
        "--csv", type=output_file(".csv"), metavar="FILE", help="folder mode: the score table"
    )
    parser.add_argument(
        "--timeout",
        type=float_range(0, 86400, open_lo=True),
        default=GradeLimits.timeout,
        metavar="SECONDS",
        help="seconds per notebook (default %(default)g)",
    )
    parser.add_argument(
        "--memory",
        type=int_range(256, 1024 * 1024),
        default=GradeLimits.memory_mb,
        metavar="MB",
        help="megabytes of address space per notebook (default %(default)d)",
    )
    parser.add_argument(
        "--check-timeout",
        type=float_range(0, 86400, open_lo=True),
        default=GradeLimits.check_timeout,
        metavar="SECONDS",
        help="seconds per check(...) call; past it that exercise scores what it had passed "
        "(default %(default)g)",
    )
    args = parser.parse_args(argv)
    limits = GradeLimits(
        timeout=args.timeout, memory_mb=args.memory, check_timeout=args.check_timeout
    )
    if args.path.is_dir():
        if not sorted(args.path.glob("*.ipynb")):
            raise NotANotebook(f"{str(args.path)!r} holds no *.ipynb notebooks to grade")
        prepare({"--csv": args.csv})
        reports = grade_folder(args.path, limits=limits)
        if args.csv:
            with open(args.csv, "w", newline="", encoding="utf-8") as file:
                write_csv(reports, file)
        if args.json:
            print(json.dumps({r.notebook.name: r.as_dict() for r in reports}, indent=1))
        elif args.csv:
            print(f"wrote {args.csv} ({len(reports)} submissions)")
        else:
            write_csv(reports, sys.stdout)
        return 0
    if args.csv:
        raise UsageError(f"--csv {str(args.csv)!r}: give a folder of notebooks, not one notebook")
    report = grade_notebook(args.path, limits=limits)
    print(json.dumps(report.as_dict(), indent=1) if args.json else format_table(report))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""The skeleton the ``mwnav table1|table2|fig6|fig7`` commands share.

Each command's ``main`` reads: parse its options (:func:`parse_args`: the experiment's own, then
those every experiment has, :func:`add_run_arguments`), build its tasks, and hand them to
:func:`run_experiment`, which runs (or resumes) them with :func:`~mwnav.experiments.runner.
run_tasks` (records in ``tasks.sqlite``, exported as ``tasks.csv``), aggregates the rows,
writes ``NAME.csv``, ``NAME.md`` and ``NAME.png`` beside them (each atomically), prints the table
and appends the run's provenance to ``runs.jsonl`` (:func:`record_run`).
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path

from mwnav.arguments import (
    MAX_JOBS,
    UsageError,
    float_range,
    int_range,
    job_count,
    output_dir,
    prepare_outputs,
    scheduler_address,
    world_seed,
)
from mwnav.experiments.costs import COSTS
from mwnav.experiments.report import write_csv, write_text
from mwnav.experiments.runner import RunReport, RunTask, Scalar, run_tasks
from mwnav.experiments.tasks_csv import refuse_directory

__all__ = [
    "GAMMAS",
    "add_run_arguments",
    "add_waypoints_argument",
    "add_cost_argument",
    "add_sweep_arguments",
    "cpu_model",
    "parse_args",
    "sweep_tasks",
    "world_seeds",
    "run_experiment",
    "record_run",
    "runs_log",
]

GAMMAS = (1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0)  # the gammas of Fig. 6 and Fig. 7 by default
MAX_WORLDS, MAX_REPEATS = 100_000, 10_000  # sanity bounds on counts
MAX_TOUR = 20  # tour points: the probabilistic sampler's ranks fit uint64 up to 20!


def add_run_arguments(
    parser: argparse.ArgumentParser, *, worlds: int, out: str
) -> argparse.ArgumentParser:
    """Add the options every experiment shares: worlds, seed, jobs, scheduler, out."""
    parser.add_argument(
        "--worlds",
        type=int_range(1, MAX_WORLDS),
        default=worlds,
        help=f"random worlds (default {worlds})",
    )
    parser.add_argument(
        "--seed",
        type=world_seed,
        default=0,
        help="first world seed (worlds are S, S+1, ...)",
    )
    parser.add_argument(
        "--jobs",
        type=job_count,
        default=1,
        help=f"local worker processes (default 1, at most {MAX_JOBS}: 4 per core)",
    )
    parser.add_argument(
        "--scheduler",
        type=scheduler_address,
        help="run on a Dask cluster at this address (tcp://host:port)",
    )
    parser.add_argument(
        "--out", type=output_dir, default=Path(out), help=f"output folder (default {out})"
    )
    return parser


def add_waypoints_argument(parser: argparse.ArgumentParser) -> None:
    """``--waypoints``: the numbers of tour points N of the ordering experiments."""
    parser.add_argument(
        "--waypoints",
        type=int_range(3, MAX_TOUR),
        nargs="+",
        default=[8, 9, 10, 11, 12],
        help=f"numbers of waypoints N, start and goal included, 3-{MAX_TOUR} (default 8-12)",
    )


def add_cost_argument(parser: argparse.ArgumentParser) -> None:
    """``--cost``: the distance between waypoints of the ordering experiments."""
    parser.add_argument(
        "--cost",
        choices=COSTS,
        default="hops",
        help="distance between waypoints: grid steps on the true obstacle map (hops, the "
        "default: the paper's distance between nodes), straight line (eq. 1-2) or Manhattan",
    )


def add_sweep_arguments(
    parser: argparse.ArgumentParser, *, gammas_help: str, repeats: int, repeats_help: str
) -> None:
    """The options of a sweep over N and gamma (Fig. 6 and 7): waypoints, gammas, repeats, cost."""
    add_waypoints_argument(parser)
    parser.add_argument(
        "--gammas", type=float_range(1.0), nargs="+", default=list(GAMMAS), help=gammas_help
    )
    parser.add_argument(
        "--repeats", type=int_range(1, MAX_REPEATS), default=repeats, help=repeats_help
    )
    add_cost_argument(parser)


def parse_args(parser: argparse.ArgumentParser, argv: Sequence[str] | None) -> argparse.Namespace:
    """Parse ``argv`` (default ``sys.argv[1:]``), check it, and create the ``--out`` folder.

    Errors are one line with exit code 2 (the parser is a :func:`mwnav.arguments.
    command_parser`), before any task runs.

    Examples
    --------
    >>> from mwnav.experiments import table2
    >>> from mwnav.experiments.command import parse_args, world_seeds
    >>> args = parse_args(table2.build_parser(), ["--worlds", "3", "--seed", "5", "--out", "/tmp"])
    >>> list(world_seeds(args)), args.jobs
    ([5, 6, 7], 1)
    """
    args = parser.parse_args(argv)
    if getattr(args, "out", None) is not None:
        prepare_outputs({"--out": Path(args.out)}, folders=["--out"])
    return args


def sweep_tasks(
    make_tasks: Callable[..., list[RunTask]],
    args: argparse.Namespace,
    parser: argparse.ArgumentParser,
) -> list[RunTask]:
    """The tasks of a sweep over N and gamma (Fig. 6, Fig. 7), from its options.

    The options were checked by their ``type=`` (gammas >= 1, repeats >= 1, every N >= 3);
    this adds gamma = 1 (the whole space, the reference) and returns ``make_tasks(waypoints,
    seeds, *, gammas, repeats, cost)`` with the Ns and the gammas sorted.
    """
    return make_tasks(
        sorted(set(args.waypoints)),
        list(world_seeds(args)),
        gammas=sorted({1.0, *map(float, args.gammas)}),
        repeats=args.repeats,
        cost=args.cost,
    )


def world_seeds(args: argparse.Namespace) -> Iterable[int]:
    """The world seeds of a run: ``--seed``, ``--seed + 1``, ... (``--worlds`` of them)."""
    return range(args.seed, args.seed + args.worlds)


def run_experiment(
    name: str,
    args: argparse.Namespace,
    argv: Sequence[str] | None,
    tasks: Sequence[RunTask],
    run_task: Callable[[RunTask], dict[str, Scalar]],
    aggregate: Callable[[list[dict]], list[dict]],
    markdown: Callable[[list[dict]], str],
    plot: Callable[[list[dict], Path], Path],
    *,
    unit: str = "tasks",
    settings: dict[str, Scalar] | None = None,
) -> int:
    """Run (or resume) the tasks, aggregate, write the outputs and record the run; exit code 0.

    Parameters
    ----------
    name : str
        The experiment: the command is ``mwnav NAME``, the outputs ``NAME.csv|md|png``.
    args : argparse.Namespace
        The parsed options; the shared ones (:func:`add_run_arguments`) are used here.
    argv : list of str, optional
        The command line as given to ``main`` (None: ``sys.argv[1:]``), for ``runs.jsonl``.
    tasks, run_task
        What to run: :func:`~mwnav.experiments.runner.run_tasks` runs them into the store
        ``args.out / "tasks.sqlite"`` (exported as ``tasks.csv``) on ``args.jobs`` processes or
        at ``args.scheduler``.
    aggregate, markdown, plot
        ``aggregate(rows) -> table`` (written as ``NAME.csv``), ``markdown(table) -> str``
        (written as ``NAME.md`` and printed) and ``plot(table, path)`` (``NAME.png``).
    unit : str
        What the closing summary line calls the tasks.
    settings : dict, optional
        What the rows depend on besides the tasks' fields: stored rows computed under other
        settings are recomputed (:func:`~mwnav.experiments.runner.run_tasks`).
    """
    tic = time.perf_counter()
    out = Path(args.out)
    runs_log(out)
    for suffix, what in ((".csv", "a results table"), (".md", "a report"), (".png", "a figure")):
        refuse_directory(out / f"{name}{suffix}", what)  # found before any task runs
    report = run_tasks(
        tasks,
        run_task,
        out / "tasks.csv",
        jobs=args.jobs,
        scheduler=args.scheduler,
        desc=name,
        settings=settings,
    )
    table = aggregate(report.rows)
    write_csv(out / f"{name}.csv", table)
    text = markdown(table)
    write_text(out / f"{name}.md", text)
    plot(table, out / f"{name}.png")
    print(text)
    wall = time.perf_counter() - tic
    command = f"mwnav {name} " + " ".join(sys.argv[1:] if argv is None else argv)
    record_run(out, command, report, wall)
    print(
        f"{report.computed} {unit} run, {report.skipped} resumed from {report.resumed_from}; "
        f"wall time {wall:.1f} s"
    )
    return 0


def _git(*args: str) -> str:
    try:
        done = subprocess.run(
            ["git", *args], capture_output=True, text=True, timeout=10, cwd=Path(__file__).parent
        )
    except (OSError, subprocess.SubprocessError):
        return ""
    return done.stdout.rstrip() if done.returncode == 0 else ""  # porcelain lines start with " "


def cpu_model() -> str:
    """The CPU's model name (from ``/proc/cpuinfo`` on Linux), for run records and benchmarks."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def runs_log(out: str | os.PathLike[str]) -> Path:
    """``out/runs.jsonl``; :class:`~mwnav.arguments.UsageError` if a directory is in its place.

    Called before a run starts as well, so that this is found before any work.
    """
    path = Path(out) / "runs.jsonl"
    if path.is_dir():
        raise UsageError(f"{path} is a directory, not the runs' log: move it away")
    return path


def _earlier_runs(path: Path) -> list[dict]:
    """The entries of ``runs.jsonl`` (provenance only: a damaged line is skipped, not fatal)."""
    entries = []
    lines = path.read_bytes().decode(errors="replace").splitlines() if path.exists() else []
    for line in lines:
        try:
            entry = json.loads(line)
        except ValueError:
            continue
        if isinstance(entry, dict) and {"commit", "uncommitted"} <= set(entry):
            entries.append({**entry, "uncommitted": list(entry["uncommitted"] or [])})
    return entries


def record_run(out: str | os.PathLike[str], command: str, report: RunReport, wall: float) -> dict:
    """Append this run's provenance to ``out/runs.jsonl`` and warn if the code has moved on.

    A resumed run reuses rows computed by earlier runs; when those ran at another commit (or
    with uncommitted changes), their rows may differ from what this code would compute, so a
    note on stderr says to delete the folder to recompute.
    """
    path = runs_log(out)
    earlier = _earlier_runs(path)
    dirty = _git("status", "--porcelain", "--", ":/mwnav").splitlines()
    entry = {
        "command": command,
        "commit": _git("rev-parse", "--short", "HEAD"),
        "uncommitted": sorted(x[3:] for x in dirty),
        "finished": datetime.datetime.now().isoformat(timespec="seconds"),
        "machine": f"{cpu_model()}, {os.cpu_count()} CPUs, {platform.system()}",
        "python": platform.python_version(),
        "computed": report.computed,
        "resumed": report.skipped,
        "wall_s": round(wall, 1),
    }
    stale = {(e["commit"], tuple(e["uncommitted"])) for e in earlier if e.get("computed")}
    stale.discard((entry["commit"], tuple(entry["uncommitted"])))
    if report.skipped and stale:
        print(
            f"note: {report.skipped} rows were computed by runs at other code versions "
            f"{sorted(c for c, _ in stale)} (now {entry['commit']}); delete {Path(out)} to "
            "recompute them with this code",
            file=sys.stderr,
        )
    with path.open("a") as f:
        f.write(json.dumps(entry) + "\n")
    return entry

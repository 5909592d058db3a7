"""Run an experiment's tasks anywhere, store each result as it lands, and resume after a stop.

An experiment is a list of :class:`RunTask` records and one module-level function
``fn(task) -> dict`` that turns a task into a row of scalars. :func:`run_tasks` runs the tasks
in-process (``jobs=1``), on local processes (``jobs > 1``, :func:`~mwnav.experiments.workers.
worker_pool`: they never outlive the command) or on a Dask distributed cluster
(``scheduler="tcp://host:port"``). Each row is stored as soon as its task finishes, in its own
transaction of the results store beside the CSV (:class:`~mwnav.experiments.store.
ResultsStore`), so a run stopped at any moment, ``kill -9`` included, loses at most the tasks in
flight; a rerun skips what is stored. The workers return their rows; this process alone writes.
At the end the CSV is exported from the store.

Results are identical however the tasks run because each task draws its randomness from
:attr:`RunTask.seed`, a hash of its own fields, never from the order of execution.
"""

from __future__ import annotations

import hashlib
import os
import sys
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import as_completed
from contextlib import closing, contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mwnav.experiments.report import markdown_table, write_csv  # moved; still importable here
from mwnav.experiments.store import ResultsMismatch, ResultsStore
from mwnav.experiments.workers import worker_pool
from mwnav.test_mode import under_test

__all__ = [
    "RunTask",
    "RunReport",
    "ResultsMismatch",
    "run_tasks",
    "quiet",
    "markdown_table",
    "write_csv",
]

Scalar = int | float | str | bool
_TASK_COLUMNS = ("key", "experiment", "world_seed", "repeat")


@dataclass(frozen=True)
class RunTask:
    """One unit of work: an experiment, a world seed, parameters and a repeat index.

    Parameters are kept as sorted ``(name, value)`` pairs so that a task is hashable, picklable
    and has one canonical :attr:`key`.

    Examples
    --------
    >>> from mwnav.experiments.runner import RunTask
    >>> t = RunTask.make("table2", 3, repeat=1, method="greedy", n=8)
    >>> t.key
    'table2|world=3|repeat=1|method=greedy|n=8'
    >>> t.seed == RunTask.make("table2", 3, repeat=1, n=8, method="greedy").seed
    True
    >>> t.param("n"), t.as_dict()["method"]
    (8, 'greedy')
    """

    experiment: str
    world_seed: int
    params: tuple[tuple[str, Scalar], ...] = ()
    repeat: int = 0

    def __post_init__(self) -> None:
        if not self.experiment or "|" in self.experiment:
            raise ValueError(
                f"RunTask.experiment must be a non-empty name without '|', got {self.experiment!r}"
            )
        for name, value in (("world_seed", self.world_seed), ("repeat", self.repeat)):
            if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 0:
                raise ValueError(f"RunTask.{name} must be an int >= 0, got {value!r}")
        names = [k for k, _ in self.params]
        if names != sorted(set(names)):
            raise ValueError(
                f"RunTask.params must be sorted unique (name, value) pairs, got {names}"
            )
        for k, v in self.params:
            if k in _TASK_COLUMNS or not isinstance(v, Scalar):
                raise ValueError(
                    f"RunTask.params[{k!r}] must be a scalar (int, float, str, bool) "
                    f"under a name other than {_TASK_COLUMNS}, got {v!r}"
                )

    @classmethod
    def make(
        cls, experiment: str, world_seed: int, *, repeat: int = 0, **params: Scalar
    ) -> RunTask:
        """A task with keyword parameters (sorted for you)."""
        return cls(experiment, int(world_seed), tuple(sorted(params.items())), int(repeat))

    @classmethod
    def from_row(cls, row: Mapping[str, Any], params: Sequence[str]) -> RunTask:
        """The task a results row records, given the names of its parameters.

        Examples
        --------
        >>> from mwnav.experiments.runner import RunTask
        >>> t = RunTask.make("table2", 3, n=8)
        >>> RunTask.from_row({**t.as_dict(), "tour_cost": 1.0}, ["n"]) == t
        True
        """
        pairs = tuple((k, row[k]) for k in params)
        return cls(row["experiment"], row["world_seed"], pairs, row["repeat"])

    @property
    def key(self) -> str:
        """The canonical identity of the task: the resume key in the CSV."""
        parts = [self.experiment, f"world={self.world_seed}", f"repeat={self.repeat}"]
        return "|".join(parts + [f"{k}={v}" for k, v in self.params])

    @property
    def seed(self) -> int:
        """A 63-bit seed hashed from :attr:`key` (Python's ``hash`` is salted per process)."""
        return int.from_bytes(hashlib.sha256(self.key.encode()).digest()[:8], "big") >> 1

    def rng(self) -> np.random.Generator:
        """A generator seeded by :attr:`seed`."""
        return np.random.default_rng(self.seed)

    def param(self, name: str) -> Scalar:
        """One parameter's value (``KeyError`` naming the known ones if absent)."""
        for k, v in self.params:
            if k == name:
                return v
        raise KeyError(
            f"task {self.key} has no parameter {name!r}; it has {[k for k, _ in self.params]}"
        )

    def as_dict(self) -> dict[str, Scalar]:
        """The task's columns: key, experiment, world_seed, repeat and the parameters."""
        head = {"key": self.key, "experiment": self.experiment, "world_seed": self.world_seed}
        return {**head, "repeat": self.repeat, **dict(self.params)}


@dataclass
class RunReport:
    """What :func:`run_tasks` did.

    Attributes
    ----------
    rows : list of dict
        One row per task, in the order of the tasks given, as stored (so a fresh run and a
        resumed one give identical rows).
    computed, skipped : int
        Tasks run now, and tasks found done in the store.
    wall : float
        Wall-clock seconds of this call.
    path : Path
        The CSV export.
    columns : list of str
        The columns of the rows.
    store : Path
        The results store (``path`` with the suffix ``.sqlite``).
    resumed_from : str
        Where the skipped tasks' records were found: the store, or the files a damaged or new
        store took them from (:meth:`~mwnav.experiments.store.ResultsStore.found_in`).
    """

    rows: list[dict[str, Scalar]]
    computed: int
    skipped: int
    wall: float
    path: Path
    columns: list[str] = field(default_factory=list)
    store: Path | None = None
    resumed_from: str = ""


def quiet() -> bool:
    """True when progress bars should stay silent: under test or when stderr is not a terminal."""
    return under_test() or not sys.stderr.isatty()


@contextmanager
def _dask_client(address: str) -> Iterator[Any]:
    try:
        from distributed import Client
    except ImportError as err:  # pragma: no cover - the dask extra is part of the dev set-up
        raise ImportError("--scheduler needs Dask: pip install 'mwnav[dask]'") from err
    client = Client(address)
    try:
        yield client
    finally:
        client.close()


def _execute(
    fn: Callable[[RunTask], dict], todo: list[RunTask], jobs: int, scheduler: str | None
) -> Iterator[tuple[RunTask, dict]]:
    """Yield (task, result) as tasks finish, on the chosen backend (close it to stop early)."""
    if scheduler:
        from distributed import as_completed as dask_completed

        with _dask_client(scheduler) as client:
            futures = {client.submit(fn, t, pure=False): t for t in todo}
            try:
                for future in dask_completed(futures):
                    yield futures[future], future.result()
            finally:
                client.cancel(list(futures))
    elif jobs == 1 or len(todo) <= 1:
        for t in todo:
            yield t, fn(t)
    else:
        with worker_pool(jobs) as pool:
            futures = {pool.submit(fn, t): t for t in todo}
            for future in as_completed(futures):
                yield futures[future], future.result()


def run_tasks(
    tasks: Sequence[RunTask],
    fn: Callable[[RunTask], dict[str, Scalar]],
    path: str | os.PathLike[str],
    *,
    jobs: int = 1,
    scheduler: str | None = None,
    desc: str | None = None,
    settings: Mapping[str, Any] | None = None,
) -> RunReport:
    """Run the tasks not yet stored, store each result as it finishes, return all rows.

    Parameters
    ----------
    tasks : sequence of RunTask
        All the tasks of the experiment; they must share their parameter names.
    fn : callable
        A module-level (picklable) function ``fn(task) -> dict`` of scalar results.
    path : path-like
        The CSV export (``OUT/tasks.csv``); the store is beside it with the suffix ``.sqlite``.
        Both are created with their folder when missing. A CSV without a store (results
        written before the store existed) is imported into a new store first.
    jobs : int
        Local worker processes (1 runs in this process).
    scheduler : str, optional
        A Dask scheduler address (``tcp://host:port``): the tasks run on that cluster instead.
    desc : str, optional
        Label of the progress bar.
    settings : mapping, optional
        What ``fn``'s results depend on besides the tasks' own fields (hashed into each
        record): a stored record computed under other settings is recomputed, not reused, and a
        note on stderr says how many.

    Examples
    --------
    >>> import tempfile
    >>> from mwnav.experiments.runner import RunTask, run_tasks
    >>> from mwnav.experiments.table2 import run_task
    >>> params = dict(method="greedy", n=6, gamma=0.0, cost="euclidean")
    >>> tasks = [RunTask.make("table2", s, **params) for s in range(2)]
    >>> with tempfile.TemporaryDirectory() as d:
    ...     first = run_tasks(tasks, run_task, f"{d}/t.csv")
    ...     again = run_tasks(tasks, run_task, f"{d}/t.csv")
    >>> first.computed, again.computed, again.skipped, first.rows == again.rows
    (2, 0, 2, True)
    """
    tasks = list(tasks)
    if not (isinstance(jobs, int) and jobs >= 1):
        raise ValueError(f"jobs must be an int >= 1, got {jobs!r}")
    keys = [t.key for t in tasks]
    if len(set(keys)) != len(keys):
        raise ValueError("run_tasks got duplicate tasks (same key twice)")
    names = {tuple(k for k, _ in t.params) for t in tasks}
    if len(names) > 1:
        raise ValueError(f"tasks of one run must share their parameter names, got {sorted(names)}")
    params = list(next(iter(names))) if names else []
    task_columns = list(_TASK_COLUMNS) + params
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tic = time.perf_counter()
    with ResultsStore(
        path.with_suffix(".sqlite"),
        task_columns=task_columns,
        settings=settings or {},
        key_of=lambda row: RunTask.from_row(row, params).key,
        export=path,
    ) as store:
        done = store.records()
        todo = [t for t in tasks if t.key not in done]
        resumed_from = store.found_in(t.key for t in tasks if t.key in done)
        if store.stale:
            print(
                f"note: {store.stale} records in {store.path} were computed under other "
                "settings: the tasks among them are recomputed, not reused",
                file=sys.stderr,
            )
        _run_into(store, fn, todo, jobs, scheduler, desc or path.stem, task_columns)
        done = store.records()
        store.export(path, order=keys)
        columns = list(store.columns or task_columns)
    return RunReport(
        rows=[done[k] for k in keys],
        computed=len(todo),
        skipped=len(tasks) - len(todo),
        wall=time.perf_counter() - tic,
        path=path,
        columns=columns,
        store=store.path,
        resumed_from=resumed_from,
    )


def _run_into(
    store: ResultsStore,
    fn: Callable[[RunTask], dict],
    todo: list[RunTask],
    jobs: int,
    scheduler: str | None,
    desc: str,
    task_columns: list[str],
) -> None:
    """Run ``todo`` and store each row as it arrives (this process is the only writer)."""
    from tqdm.auto import tqdm

    bar = tqdm(total=len(todo), desc=desc, disable=quiet() or not todo, unit="task")
    with closing(_execute(fn, todo, jobs, scheduler)) as results:  # closed: workers stopped
        for task, result in results:
            clash = set(result) & set(task_columns)
            if clash:
                raise ValueError(f"{fn.__name__} returned {sorted(clash)}: names of task columns")
            store.put(task.key, {**task.as_dict(), **result})
            bar.update(1)
    bar.close()

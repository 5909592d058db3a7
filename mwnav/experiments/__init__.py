"""The paper's experiments (Section V): Table I, Table II, Fig. 6 and Fig. 7, and their runner.

Each experiment is a module with ``main(argv) -> int`` (the ``mwnav table1|table2|fig6|fig7``
commands), a ``make_tasks`` that lists its independent tasks, a module-level ``run_task``, an
``aggregate`` that turns the per-task rows into the table, and its ``markdown`` and ``plot``.
Every ``main`` reads the same: parse the options, build the tasks, and hand them to
:func:`mwnav.experiments.command.run_experiment` (run, aggregate, write, record).
:mod:`mwnav.experiments.runner` runs the tasks on local processes (:mod:`~mwnav.experiments.
workers`: they never outlive the command) or a Dask cluster and resumes an interrupted run from
the results store (:mod:`~mwnav.experiments.store`, with :mod:`~mwnav.experiments.tasks_csv`
and :mod:`~mwnav.experiments.salvage` for what it imports and recovers);
:mod:`mwnav.experiments.report` writes the CSV, markdown and figures;
:mod:`mwnav.experiments.paper` holds the published numbers printed beside ours;
:mod:`mwnav.experiments.costs` the distances the ordering experiments rank by (grid steps on the
true obstacle map, the paper's reading, or the straight and Manhattan lines);
:mod:`mwnav.experiments.profiles` Table I's two settings profiles (mwnav's, the authors').
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from mwnav.lazy import lazy_exports

# Where each name lives: imported on first use (module ``__getattr__``), so that a light
# module of the package (read by ``mwnav --help`` or a usage check) does not load the rest.
_WHERE = {
    "RunReport": "runner",
    "RunTask": "runner",
    "run_tasks": "runner",
}

if TYPE_CHECKING:  # for type checkers and editors: the same names, imported eagerly
    from mwnav.experiments.runner import RunReport, RunTask, run_tasks

__all__ = ["RunReport", "RunTask", "run_tasks"]

__getattr__, __dir__ = lazy_exports(__name__, _WHERE, __all__)

"""Table II: accuracy and computation time of the waypoint-ordering methods (Section V-C).

``mwnav table2`` orders the waypoints of random paper worlds with best_cost (the paper's BCP),
probabilistic (Algorithm 1, errata fixed, ``repeats`` runs per world with different seeds),
greedy, and exact (Held-Karp, beyond the paper), all on the same instances: the robot at the start
(0, 0), the goal (9, 9), and by default grid-step costs (``--cost hops``: the fewest steps on the
obstacle map, Section IV's distance and the authors' A* ranking; ``--cost euclidean`` is eq. 1-2
as printed). Accuracy is the share of runs whose tour cost equals the optimum within 1e-9; the
markdown adds where the paper's accuracies fall among 10-world samples of ours.
``--sampler literal`` also runs best_cost and probabilistic as printed (a materialised list of
all orders, :mod:`mwnav.ordering.literal`) and measures every call's peak memory
(:mod:`mwnav.experiments.table2_extras`).

What "number of waypoints" counts
---------------------------------
We read the paper's N as *every* point of the tour: the start, N - 2 intermediate waypoints and
the goal. Algorithm 1 permutes ``[cur_node] + current_waypoints`` with the first and the last
fixed, so N points give (N - 2)! orders, and the paper's own numbers fit only this reading:

* memory: 14 waypoints needed 72.5 GB and 13 needed 5.2 GB. A Python list of 12! = 4.8e8 tuples
  of 12 cells takes about 4.8e8 * 144 B = 69 GB, and 11! tuples of 11 about 5.4 GB; 14! orders
  (8.7e10) would not fit in any of those.
* time: BCP took 31 s at N = 12, about 9 microseconds for each of 10! = 3.6e6 orders in Python;
  12! = 4.8e8 orders would take over an hour.

So ``--waypoints 8 ... 12`` builds ``GridWorld.random(seed, n_waypoints=N - 2)``; N = 12 is the
10-waypoint world of Table I.

The accuracy reference is exact's optimum: it equals best_cost's (a test in the ordering module,
and this table checks it again wherever both ran), and it costs milliseconds where best_cost
enumerates 10! orders. best_cost itself can be timed on fewer worlds at large N
(``--bcp-worlds``); the markdown says on how many.
"""

from __future__ import annotations

import tracemalloc
from collections.abc import Sequence
from functools import partial
from pathlib import Path

import numpy as np

from mwnav.arguments import Parser, command_parser, float_range, int_range
from mwnav.experiments import paper
from mwnav.experiments.command import (
    MAX_REPEATS,
    MAX_WORLDS,
    add_cost_argument,
    add_run_arguments,
    add_waypoints_argument,
    parse_args,
    run_experiment,
    world_seeds,
)
from mwnav.experiments.costs import ordering_cost
from mwnav.experiments.ordering_calls import solve
from mwnav.experiments.report import cost_note, markdown_report, saved_figure
from mwnav.experiments.runner import RunTask
from mwnav.experiments.table2_extras import (
    LITERAL,
    SAMPLERS,
    samplers_section,
    spread_columns,
    spread_section,
)
from mwnav.ordering.literal import MAX_LITERAL
from mwnav.world import GridWorld

__all__ = [
    "main",
    "build_parser",
    "make_tasks",
    "run_task",
    "aggregate",
    "instance",
    "world",
    "ordering_task",
    "optima",
    "TOL",
    "METHODS",
]

TOL = 1e-9  # costs "equal" within this (sums of square roots differ in the last bits)
METHODS = ("best_cost", "probabilistic", "greedy", "exact", *LITERAL)
EXPERIMENT = "table2"


def world(n: int, world_seed: int) -> GridWorld:
    """The paper world with N = ``n`` tour points (start, ``n - 2`` waypoints, goal).

    Examples
    --------
    >>> from mwnav.experiments.table2 import world
    >>> len(world(8, 0).waypoints)
    6
    """
    if n < 2:
        raise ValueError(
            f"the number of waypoints counts start and goal, so it must be >= 2, got {n}"
        )
    return GridWorld.random(world_seed, n_waypoints=n - 2)


def instance(n: int, world_seed: int) -> tuple[tuple[int, int], list, tuple[int, int]]:
    """Start, intermediate waypoints and goal of the paper world with N = ``n`` tour points.

    Examples
    --------
    >>> from mwnav.experiments.table2 import instance
    >>> start, waypoints, goal = instance(8, 0)
    >>> start, len(waypoints), goal
    ((0, 0), 6, (9, 9))
    """
    w = world(n, world_seed)
    return w.start, list(w.waypoints), w.goal


def ordering_task(
    experiment: str,
    seed: int,
    method: str,
    n: int,
    *,
    gamma: float = 0.0,
    repeat: int = 0,
    cost: str = "hops",
) -> RunTask:
    """One call of an ordering method, as :func:`run_task` reads it (gamma 0: not applicable).

    Examples
    --------
    >>> from mwnav.experiments.table2 import ordering_task
    >>> ordering_task("table2", 3, "probabilistic", 8, gamma=2, repeat=1).key
    'table2|world=3|repeat=1|cost=hops|gamma=2.0|method=probabilistic|n=8'
    """
    return RunTask.make(
        experiment, seed, repeat=repeat, method=method, n=n, gamma=float(gamma), cost=cost
    )


def optima(rows: Sequence[dict]) -> dict[tuple[int, int], float]:
    """Exact's tour cost (the optimum) by ``(n, world_seed)``, from the rows of exact's tasks."""
    return {(r["n"], r["world_seed"]): r["tour_cost"] for r in rows if r["method"] == "exact"}


def run_task(task: RunTask) -> dict:
    """One ordering call of one world: its cost, examined orders, time and order."""
    method, n, gamma = task.param("method"), int(task.param("n")), float(task.param("gamma"))
    w = world(n, task.world_seed)
    start, waypoints, goal = w.start, list(w.waypoints), w.goal
    # greedy and exact take micro- to milliseconds: average several calls for a steady time.
    min_time = 0.02 if method in ("greedy", "exact") else 0.0
    result, seconds = solve(
        method,
        start,
        waypoints,
        goal,
        gamma=gamma,
        seed=task.seed,
        cost=(cost_of := ordering_cost(str(task.param("cost")), w)),
        min_time=min_time,
    )
    row = {
        "tour_cost": float(result.cost),
        "examined": int(result.examined),
        "time_s": seconds,
        "order": " ".join(f"{i},{j}" for i, j in result.order),
    }
    if dict(task.params).get("peak_memory"):  # a second, traced call: the timed one ran untraced
        tracemalloc.start()
        solve(method, start, waypoints, goal, gamma=gamma, seed=task.seed, cost=cost_of)
        row["peak_mb"] = tracemalloc.get_traced_memory()[1] / 1e6
        tracemalloc.stop()
    return row


def make_tasks(
    waypoints: Sequence[int],
    seeds: Sequence[int],
    *,
    gamma: float = 2.0,
    repeats: int = 10,
    bcp_worlds: int | None = None,
    bcp_from: int = 11,
    cost: str = "hops",
    sampler: str = "streaming",
) -> list[RunTask]:
    """The tasks of Table II: for each N and world, exact, greedy, best_cost and the repeats.

    ``sampler="literal"`` adds best_cost and probabilistic as printed (:data:`LITERAL`) and
    measures every task's peak memory (``peak_memory=1`` in each task's parameters).

    best_cost runs on the first ``bcp_worlds`` worlds only when ``N >= bcp_from`` (None: all).
    Non-probabilistic tasks carry ``gamma=0.0`` (not applicable) so that changing ``--gamma``
    reruns only the probabilistic tasks. ``cost`` is "hops" (the paper's reading),
    "euclidean" or "manhattan" (:mod:`mwnav.experiments.costs`).
    """
    if sampler not in SAMPLERS:
        raise ValueError(f"unknown sampler {sampler!r}: choose one of {SAMPLERS}")
    literal = sampler == "literal"
    bcps = ("best_cost", LITERAL[0]) if literal else ("best_cost",)
    tasks = []
    for n in waypoints:
        for k, seed in enumerate(seeds):
            for method in ("exact", "greedy", *bcps):
                if method not in bcps or bcp_worlds is None or n < bcp_from or k < bcp_worlds:
                    tasks.append(ordering_task(EXPERIMENT, seed, method, n, cost=cost))
            for method in ("probabilistic", LITERAL[1]) if literal else ("probabilistic",):
                tasks += [
                    ordering_task(EXPERIMENT, seed, method, n, gamma=gamma, repeat=r, cost=cost)
                    for r in range(repeats)
                ]
    if literal:
        tasks = [RunTask.make(t.experiment, t.world_seed, repeat=t.repeat, peak_memory=1,
                              **dict(t.params)) for t in tasks]  # fmt: skip
    return tasks


def aggregate(rows: Sequence[dict]) -> list[dict]:
    """Per N and method: accuracy (%), mean time (s), worlds and runs, mean excess cost (%)."""
    best = optima(rows)
    out = []
    for n in sorted({r["n"] for r in rows}):
        for method in METHODS:
            mine = [r for r in rows if r["n"] == n and r["method"] == method]
            if not mine:
                continue
            ref = np.array([best[(n, r["world_seed"])] for r in mine])
            cost = np.array([r["tour_cost"] for r in mine])
            if np.any(cost < ref - TOL):
                raise AssertionError(f"{method} beat exact's optimum at N={n}: exact is wrong")
            out.append(
                {
                    "waypoints": n,
                    "method": method,
                    "accuracy_pct": 100.0 * float(np.mean(np.abs(cost - ref) <= TOL)),
                    "mean_time_s": float(np.mean([r["time_s"] for r in mine])),
                    "worlds": len({r["world_seed"] for r in mine}),
                    "runs": len(mine),
                    "excess_cost_pct": 100.0 * float(np.mean(cost / ref - 1.0)),
                    "examined": float(np.mean([r["examined"] for r in mine])),
                    "peak_mb": float(np.mean([float(r.get("peak_mb", np.nan)) for r in mine])),
                    **spread_columns(rows, best, method, n),
                }
            )
    return out


def _fmt_time(seconds: float) -> str:
    return f"{seconds:.2g}" if seconds < 0.01 else f"{seconds:.3f}"


def markdown(table: Sequence[dict], *, gamma: float, cost: str = "hops", note: str = "") -> str:
    """Table II with the paper's values in the column beside ours."""
    by = {(r["waypoints"], r["method"]): r for r in table}
    header = ["N (start+goal incl.)"]
    for label in ("BCP", "Probabilistic", "Greedy"):
        header += [f"{label} acc % (ours)", "(paper)", f"{label} time s (ours)", "(paper)"]
    header += ["Exact acc % (ours)", "Exact time s (ours)"]
    body, timed_on = [], []
    for n in sorted({r["waypoints"] for r in table}):
        p = paper.TABLE2.get(n)
        cells = [str(n)]
        for method, acc, sec in (("best_cost", 0, 1), ("probabilistic", 2, 3), ("greedy", 4, 5)):
            r = by.get((n, method))
            ours = (f"{r['accuracy_pct']:.0f}", _fmt_time(r["mean_time_s"])) if r else ("-", "-")
            cells += [ours[0], f"{p[acc]:g}" if p else "-", ours[1], f"{p[sec]:g}" if p else "-"]
        r = by[(n, "exact")]
        cells += [f"{r['accuracy_pct']:.0f}", _fmt_time(r["mean_time_s"])]
        body.append(cells)
        b = by.get((n, "best_cost"))
        if b and b["worlds"] < r["worlds"]:
            timed_on.append(f"N={n}: best_cost run on {b['worlds']} of {r['worlds']} worlds")
    prob = [r for r in table if r["method"] == "probabilistic"]
    runs = f"{prob[0]['runs'] // prob[0]['worlds']} runs per world" if prob else ""
    notes = [
        f"Probabilistic: gamma = {gamma:g}, {runs}. Accuracy: tour cost equal to the optimum "
        f"within {TOL:g} (reference: exact's optimum, identical to best_cost's wherever both ran).",
        "N counts the start and the goal (N - 2 intermediate waypoints, (N - 2)! orders): see "
        "`mwnav.experiments.table2` for why the paper's memory and time figures imply this.",
        cost_note(cost, otherwise="; not the paper's reading (grid steps, `--cost hops`).")
        + " Times are wall seconds per call on this machine in Python (after one warm-up call "
        "for best_cost, greedy and exact, whose tables are cached per process); "
        f"the paper's are on an {paper.MACHINE} with a list of all permutations in memory.",
    ]
    if timed_on:
        notes.append("best_cost timed on fewer worlds: " + "; ".join(timed_on) + ".")
    if note:
        notes.append(note)
    title = "Table II: accuracy and average computation time of the ordering methods"
    text = markdown_report(title, header, body, notes)
    return text + spread_section(table) + samplers_section(table)


def plot(table: Sequence[dict], path: Path) -> Path:
    """Accuracy and time against N, ours (solid) and the paper's (dashed)."""
    colours = {"best_cost": "C0", "probabilistic": "C1", "greedy": "C2", "exact": "C3"}
    cols = {"best_cost": (0, 1), "probabilistic": (2, 3), "greedy": (4, 5)}
    with saved_figure(path, figsize=(10, 4)) as fig:
        acc_ax, time_ax = fig.subplots(1, 2)
        for method, colour in colours.items():
            rows = sorted((r for r in table if r["method"] == method), key=lambda r: r["waypoints"])
            ns = [r["waypoints"] for r in rows]
            acc_ax.plot(ns, [r["accuracy_pct"] for r in rows], "o-", color=colour, label=method)
            time_ax.semilogy(ns, [r["mean_time_s"] for r in rows], "o-", color=colour, label=method)
            if method in cols:
                pn = [n for n in ns if n in paper.TABLE2]
                a, t = cols[method]
                acc_ax.plot(pn, [paper.TABLE2[n][a] for n in pn], "s--", color=colour, alpha=0.6)
                time_ax.semilogy(
                    pn, [paper.TABLE2[n][t] for n in pn], "s--", color=colour, alpha=0.6
                )
        acc_ax.set(
            xlabel="number of waypoints N (start and goal included)",
            ylabel="accuracy (%)",
            title="accuracy (solid: ours, dashed: paper)",
            ylim=(-5, 105),
        )
        time_ax.set(
            xlabel="number of waypoints N", ylabel="seconds per call", title="computation time"
        )
        ns = sorted({r["waypoints"] for r in table})
        for ax in (acc_ax, time_ax):
            ax.set_xticks(ns)
        acc_ax.legend()
    return path


def build_parser() -> Parser:
    """The options of ``mwnav table2``."""
    p = command_parser("table2", __doc__)
    add_waypoints_argument(p)
    p.add_argument(
        "--gamma", type=float_range(1.0), default=2.0, help="probabilistic gamma, >= 1 (default 2)"
    )
    add_cost_argument(p)
    p.add_argument(
        "--repeats",
        type=int_range(1, MAX_REPEATS),
        default=10,
        help="probabilistic runs per world (10)",
    )
    p.add_argument(
        "--bcp-worlds",
        type=int_range(1, MAX_WORLDS),
        default=None,
        help="run best_cost on only this many worlds when N >= 11 (default: all)",
    )
    p.add_argument(
        "--sampler",
        choices=SAMPLERS,
        default="streaming",
        help="literal: also run best_cost and probabilistic as printed (a list of all orders, "
        "shuffled and sliced) and measure every call's peak memory",
    )
    return add_run_arguments(p, worlds=10, out="results/table2")


def main(argv: list[str] | None = None) -> int:
    """``mwnav table2``: run (or resume); write tasks.csv, table2.csv, table2.md, table2.png."""
    parser = build_parser()
    args = parse_args(parser, argv)
    if args.sampler == "literal" and max(args.waypoints) - 2 > MAX_LITERAL:
        parser.error(
            f"--sampler literal holds a list of all (N - 2)! orders: --waypoints at most "
            f"{MAX_LITERAL + 2} (about 0.5 GB), got {max(args.waypoints)}"
        )
    tasks = make_tasks(
        sorted(set(args.waypoints)),
        list(world_seeds(args)),
        gamma=args.gamma,
        repeats=args.repeats,
        bcp_worlds=args.bcp_worlds,
        cost=args.cost,
        sampler=args.sampler,
    )
    markdown_of = partial(markdown, gamma=args.gamma, cost=args.cost)
    return run_experiment(EXPERIMENT, args, argv, tasks, run_task, aggregate, markdown_of, plot)

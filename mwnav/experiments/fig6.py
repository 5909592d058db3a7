"""Fig. 6: accuracy and relative computation time of the probabilistic method against gamma.

For each number of waypoints N (start and goal included, as in :mod:`mwnav.experiments.table2`)
and each gamma, the probabilistic method runs ``--repeats`` times on each world with different
seeds. Accuracy is the share of runs that reach the optimum (exact's cost, within 1e-9).

The paper's dotted line is "the relative (to gamma = 1) % of computation used", which it
describes as falling exponentially and then levelling off: a time. So the dotted line here is
the measured time as the caption has it, the median time of probabilistic(gamma) over the
median time of probabilistic(1) at the same N (100 % at gamma = 1: ``time_vs_gamma1_pct``).
The time relative to best_cost (the paper's BCP, one run per world; ``relative_time_pct``) is
the second, dash-dotted line. The share of orders examined, ``ceil(n!/gamma)/n!`` (1/gamma up
to rounding), is drawn beside them as a thin grey line labelled as such: the time falls more
slowly than the share wherever fixed per-call work (costing the tour matrix, decoding random
ranks) is not negligible against the orders themselves.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import partial
from pathlib import Path

import numpy as np

from mwnav.arguments import Parser, command_parser
from mwnav.experiments import paper
from mwnav.experiments.command import (
    GAMMAS,
    add_run_arguments,
    add_sweep_arguments,
    parse_args,
    run_experiment,
    sweep_tasks,
)
from mwnav.experiments.report import cost_note, markdown_report, saved_figure
from mwnav.experiments.runner import RunTask
from mwnav.experiments.table2 import TOL, optima, ordering_task, run_task

__all__ = ["main", "build_parser", "make_tasks", "aggregate", "GAMMAS"]

EXPERIMENT = "fig6"


def make_tasks(
    waypoints: Sequence[int],
    seeds: Sequence[int],
    *,
    gammas: Sequence[float],
    repeats: int,
    cost: str = "hops",
) -> list[RunTask]:
    """Per N and world: exact (the optimum), best_cost (the time reference), probabilistic runs."""
    tasks = []
    for n in waypoints:
        for seed in seeds:
            tasks.append(ordering_task(EXPERIMENT, seed, "exact", n, cost=cost))
            tasks.append(ordering_task(EXPERIMENT, seed, "best_cost", n, cost=cost))
            tasks += [
                ordering_task(EXPERIMENT, seed, "probabilistic", n, gamma=g, repeat=r, cost=cost)
                for g in gammas
                for r in range(repeats)
            ]
    return tasks


def aggregate(rows: Sequence[dict]) -> list[dict]:
    """Per N and gamma: accuracy, orders examined and time (% of gamma = 1), time (% of BCP).

    Times are medians over the runs (one call each), so that a run slowed by another process on
    the machine does not move the curve; ``time_vs_gamma1_pct`` is the median time of the
    probabilistic runs over their median at gamma = 1 (the caption's reference),
    ``relative_time_pct`` over the median time of best_cost on the same worlds.
    """
    best = optima(rows)
    prob = [r for r in rows if r["method"] == "probabilistic"]
    out = []
    for n in sorted({r["n"] for r in prob}):
        at = {
            g: [r for r in prob if r["n"] == n and r["gamma"] == g]
            for g in sorted({r["gamma"] for r in prob if r["n"] == n})
        }
        if 1.0 not in at:
            raise ValueError(f"fig6 needs gamma = 1 (the whole space) for N={n}")
        bcp = [r["time_s"] for r in rows if r["method"] == "best_cost" and r["n"] == n]
        if not bcp:
            raise ValueError(f"fig6 needs best_cost runs (the time reference) for N={n}")
        base_examined = np.mean([r["examined"] for r in at[1.0]])
        base_time = float(np.median(bcp))
        gamma1_time = float(np.median([r["time_s"] for r in at[1.0]]))
        for gamma, mine in at.items():
            ok = [abs(r["tour_cost"] - best[(n, r["world_seed"])]) <= TOL for r in mine]
            examined = float(np.mean([r["examined"] for r in mine]))
            seconds = float(np.median([r["time_s"] for r in mine]))
            out.append(
                {
                    "waypoints": n,
                    "gamma": gamma,
                    "accuracy_pct": 100.0 * float(np.mean(ok)),
                    "examined": examined,
                    "relative_examined_pct": 100.0 * examined / base_examined,
                    "median_time_s": seconds,
                    "best_cost_median_time_s": base_time,
                    "relative_time_pct": 100.0 * seconds / base_time,
                    "time_vs_gamma1_pct": 100.0 * seconds / gamma1_time,
                    "runs": len(mine),
                }
            )
    return out


def markdown(table: Sequence[dict], *, cost: str = "hops") -> str:
    """One row per gamma; accuracy and relative computation per N; the paper's claims below."""
    ns = sorted({r["waypoints"] for r in table})
    by = {(r["waypoints"], r["gamma"]): r for r in table}
    header = ["gamma", "share of space %"]
    for n in ns:
        header += [f"N={n} acc %", f"N={n} examined %", f"N={n} time %", f"N={n} vs BCP %"]
    body = []
    for gamma in sorted({r["gamma"] for r in table}):
        cells = [f"{gamma:g}", f"{100 / gamma:.1f}"]
        for n in ns:
            r = by.get((n, gamma))
            cells += (
                [
                    f"{r['accuracy_pct']:.0f}",
                    f"{r['relative_examined_pct']:.1f}",
                    f"{r['time_vs_gamma1_pct']:.0f}",
                    f"{r['relative_time_pct']:.0f}",
                ]
                if r
                else ["-", "-", "-", "-"]
            )
        body.append(cells)
    notes = [
        "Accuracy: share of runs whose cost equals the optimum (exact's) within "
        f"{TOL:g}. examined %: orders examined relative to gamma = 1 (the whole space), i.e. "
        "1/gamma up to rounding. time %: median wall time of probabilistic(gamma) over its "
        "median at gamma = 1 (100 % at gamma = 1, the caption's reference); vs BCP %: over the "
        "median time of best_cost (the paper's BCP) on the same worlds; one call per run.",
        "N counts the start and the goal (N - 2 intermediate waypoints), as in Table II.",
        cost_note(cost),
    ]
    for n, (gamma, acc) in paper.FIG6_CLAIMS.items():
        near = min((g for (m, g) in by if m == n), key=lambda g: abs(g - gamma), default=None)
        ours = (
            f"ours at gamma = {near:g}: {by[(n, near)]['accuracy_pct']:.0f} %"
            if near
            else "not run"
        )
        notes.append(f"Paper (Sec. VI): about {acc:.0f} % at N = {n}, gamma = {gamma:.2g}; {ours}.")
    runs = table[0]["runs"] if table else 0
    notes.append(f"{runs} runs per (N, gamma) (worlds x repeats).")
    title = "Fig. 6: probabilistic accuracy and relative computation against gamma"
    return markdown_report(title, header, body, notes)


def plot(table: Sequence[dict], path: Path) -> Path:
    """Accuracy (solid), time vs gamma = 1 (dotted) and vs best_cost (dash-dot), share (grey)."""
    with saved_figure(path, figsize=(6.5, 4.5)) as fig:
        ax = fig.subplots()
        for k, n in enumerate(sorted({r["waypoints"] for r in table})):
            rows = sorted((r for r in table if r["waypoints"] == n), key=lambda r: r["gamma"])
            g = [r["gamma"] for r in rows]
            ax.plot(g, [r["accuracy_pct"] for r in rows], "o-", color=f"C{k}", label=f"N = {n}")
            ax.plot(g, [r["time_vs_gamma1_pct"] for r in rows], ":", color=f"C{k}")
            ax.plot(g, [r["relative_time_pct"] for r in rows], "-.", color=f"C{k}", lw=0.8)
        gammas = sorted({r["gamma"] for r in table})
        ax.plot(
            gammas,
            [100.0 / g for g in gammas],
            "-",
            color="0.6",
            lw=1,
            label="orders examined (1/gamma)",
        )
        ax.plot([], [], "k:", label="time / time at gamma = 1")
        ax.plot([], [], "k-.", lw=0.8, label="time / best_cost time")
        top = max([105.0, *(r["relative_time_pct"] * 1.05 for r in table)])
        ax.set(
            xlabel="gamma (search-space limiting factor)",
            ylabel="%",
            ylim=(-5, top),
            title="accuracy (solid), time relative to gamma = 1 (dotted) and to best_cost",
        )
        ax.legend(fontsize="small")
    return path


def build_parser() -> Parser:
    """The options of ``mwnav fig6``."""
    p = command_parser("fig6", __doc__)
    add_sweep_arguments(
        p,
        gammas_help="gamma values; 1 is always added as the reference",
        repeats=10,
        repeats_help="probabilistic runs per world (10)",
    )
    return add_run_arguments(p, worlds=10, out="results/fig6")


def main(argv: list[str] | None = None) -> int:
    """``mwnav fig6``: run (or resume), then write tasks.csv, fig6.csv, fig6.md, fig6.png."""
    parser = build_parser()
    args = parse_args(parser, argv)
    tasks = sweep_tasks(make_tasks, args, parser)
    return run_experiment(
        EXPERIMENT, args, argv, tasks, run_task, aggregate, partial(markdown, cost=args.cost), plot
    )

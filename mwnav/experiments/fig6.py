"""Fig. 6: accuracy and relative computation of the probabilistic method against gamma.

For each number of waypoints N (start and goal included, as in :mod:`mwnav.experiments.table2`)
and each gamma, the probabilistic method runs ``--repeats`` times on each world with different
seeds. Accuracy is the share of runs that reach the optimum (exact's cost, within 1e-9);
relative computation is the number of orders examined, and the wall time, as a percentage of
gamma = 1 (the whole space, i.e. best_cost), as the paper's dotted lines show.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from functools import partial
from pathlib import Path

import numpy as np

from mwnav.experiments import paper
from mwnav.experiments.command import (
    GAMMAS,
    add_run_arguments,
    add_sweep_arguments,
    parse_args,
    run_experiment,
    sweep_tasks,
)
from mwnav.experiments.report import cost_note, markdown_report, plot_against_gamma
from mwnav.experiments.runner import Task
from mwnav.experiments.table2 import TOL, optima, ordering_task, run_task

__all__ = ["main", "build_parser", "make_tasks", "aggregate", "GAMMAS"]

EXPERIMENT = "fig6"


def make_tasks(
    waypoints: Sequence[int],
    seeds: Sequence[int],
    *,
    gammas: Sequence[float],
    repeats: int,
    cost: str = "euclidean",
) -> list[Task]:
    """Per N and world: exact (the reference) and ``repeats`` probabilistic runs per gamma."""
    tasks = []
    for n in waypoints:
        for seed in seeds:
            tasks.append(ordering_task(EXPERIMENT, seed, "exact", n, cost=cost))
            tasks += [
                ordering_task(EXPERIMENT, seed, "probabilistic", n, gamma=g, repeat=r, cost=cost)
                for g in gammas
                for r in range(repeats)
            ]
    return tasks


def aggregate(rows: Sequence[dict]) -> list[dict]:
    """Per N and gamma: accuracy (%), examined and time relative to gamma = 1 (%)."""
    best = optima(rows)
    prob = [r for r in rows if r["method"] == "probabilistic"]
    out = []
    for n in sorted({r["n"] for r in prob}):
        at = {
            g: [r for r in prob if r["n"] == n and r["gamma"] == g]
            for g in sorted({r["gamma"] for r in prob if r["n"] == n})
        }
        if 1.0 not in at:
            raise ValueError(f"fig6 needs gamma = 1 (the reference) for N={n}")
        base_examined = np.mean([r["examined"] for r in at[1.0]])
        base_time = np.mean([r["time_s"] for r in at[1.0]])
        for gamma, mine in at.items():
            ok = [abs(r["tour_cost"] - best[(n, r["world_seed"])]) <= TOL for r in mine]
            examined = float(np.mean([r["examined"] for r in mine]))
            seconds = float(np.mean([r["time_s"] for r in mine]))
            out.append(
                {
                    "waypoints": n,
                    "gamma": gamma,
                    "accuracy_pct": 100.0 * float(np.mean(ok)),
                    "examined": examined,
                    "relative_examined_pct": 100.0 * examined / base_examined,
                    "mean_time_s": seconds,
                    "relative_time_pct": 100.0 * seconds / base_time,
                    "runs": len(mine),
                }
            )
    return out


def markdown(table: Sequence[dict], *, cost: str = "euclidean") -> str:
    """One row per gamma; accuracy and relative computation per N; the paper's claims below."""
    ns = sorted({r["waypoints"] for r in table})
    by = {(r["waypoints"], r["gamma"]): r for r in table}
    header = ["gamma", "share of space %"]
    for n in ns:
        header += [f"N={n} acc %", f"N={n} examined %", f"N={n} time %"]
    body = []
    for gamma in sorted({r["gamma"] for r in table}):
        cells = [f"{gamma:g}", f"{100 / gamma:.1f}"]
        for n in ns:
            r = by.get((n, gamma))
            cells += (
                [
                    f"{r['accuracy_pct']:.0f}",
                    f"{r['relative_examined_pct']:.1f}",
                    f"{r['relative_time_pct']:.1f}",
                ]
                if r
                else ["-", "-", "-"]
            )
        body.append(cells)
    notes = [
        "Accuracy: share of runs whose cost equals the optimum (exact's) within "
        f"{TOL:g}; examined and time are relative to gamma = 1 (the whole space).",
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
    """Accuracy (solid) and relative examined orders (dotted) against gamma, a colour per N."""
    return plot_against_gamma(
        table,
        path,
        solid="accuracy_pct",
        dotted="relative_examined_pct",
        xlabel="gamma (search-space limiting factor)",
        ylabel="%",
        ylim=(-5, 105),
        title="accuracy (solid) and computation relative to gamma = 1 (dotted)",
    )


def build_parser() -> argparse.ArgumentParser:
    """The options of ``mwnav fig6``."""
    p = argparse.ArgumentParser(prog="mwnav fig6", description=__doc__.split("\n")[0])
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

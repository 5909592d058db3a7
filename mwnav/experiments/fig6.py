"""Fig. 6: accuracy and relative computation of the probabilistic method against gamma.

For each number of waypoints N (start and goal included, as in :mod:`mwnav.experiments.table2`)
and each gamma, the probabilistic method runs ``--repeats`` times on each world with different
seeds. Accuracy is the share of runs that reach the optimum (exact's cost, within 1e-9);
relative computation is the number of orders examined, and the wall time, as a percentage of
gamma = 1 (the whole space, i.e. best_cost), as the paper's dotted lines show.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from mwnav.experiments import paper
from mwnav.experiments.runner import (
    Task,
    add_run_arguments,
    check_run_arguments,
    markdown_table,
    record_run,
    run_tasks,
    world_seeds,
    write_csv,
)
from mwnav.experiments.table2 import TOL, run_task

__all__ = ["main", "build_parser", "make_tasks", "aggregate", "GAMMAS"]

GAMMAS = (1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0)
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
            tasks.append(Task.make(EXPERIMENT, seed, method="exact", n=n, gamma=0.0, cost=cost))
            for gamma in gammas:
                for r in range(repeats):
                    tasks.append(
                        Task.make(
                            EXPERIMENT,
                            seed,
                            repeat=r,
                            method="probabilistic",
                            n=n,
                            gamma=float(gamma),
                            cost=cost,
                        )
                    )
    return tasks


def aggregate(rows: Sequence[dict]) -> list[dict]:
    """Per N and gamma: accuracy (%), examined and time relative to gamma = 1 (%)."""
    best = {(r["n"], r["world_seed"]): r["tour_cost"] for r in rows if r["method"] == "exact"}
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
        f"{cost.capitalize()} costs" + (" (the paper's)." if cost == "euclidean" else "."),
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
    title = "# Fig. 6: probabilistic accuracy and relative computation against gamma\n\n"
    return title + markdown_table(header, body) + "\n\n" + "\n".join(f"- {t}" for t in notes) + "\n"


def plot(table: Sequence[dict], path: Path) -> Path:
    """Accuracy (solid) and relative examined orders (dotted) against gamma, a colour per N."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.5, 4.5), layout="constrained")
    ax = fig.subplots()
    for k, n in enumerate(sorted({r["waypoints"] for r in table})):
        rows = sorted((r for r in table if r["waypoints"] == n), key=lambda r: r["gamma"])
        g = [r["gamma"] for r in rows]
        ax.plot(g, [r["accuracy_pct"] for r in rows], "o-", color=f"C{k}", label=f"N = {n}")
        ax.plot(g, [r["relative_examined_pct"] for r in rows], ":", color=f"C{k}")
    ax.set(
        xlabel="gamma (search-space limiting factor)",
        ylabel="%",
        ylim=(-5, 105),
        title="accuracy (solid) and computation relative to gamma = 1 (dotted)",
    )
    ax.legend()
    fig.savefig(path, dpi=110)
    return path


def build_parser() -> argparse.ArgumentParser:
    """The options of ``mwnav fig6``."""
    p = argparse.ArgumentParser(prog="mwnav fig6", description=__doc__.split("\n")[0])
    p.add_argument(
        "--waypoints",
        type=int,
        nargs="+",
        default=[8, 9, 10, 11, 12],
        help="numbers of waypoints N, start and goal included (default 8-12)",
    )
    p.add_argument(
        "--gammas",
        type=float,
        nargs="+",
        default=list(GAMMAS),
        help="gamma values; 1 is always added as the reference",
    )
    p.add_argument("--repeats", type=int, default=10, help="probabilistic runs per world (10)")
    p.add_argument(
        "--cost",
        choices=("euclidean", "manhattan"),
        default="euclidean",
        help="distance between waypoints (default euclidean, the paper's)",
    )
    add_run_arguments(p, worlds=10, out="results/fig6")
    return p


def main(argv: list[str] | None = None) -> int:
    """``mwnav fig6``: run (or resume), then write tasks.csv, fig6.csv, fig6.md, fig6.png."""
    parser = build_parser()
    args = parser.parse_args(argv)
    check_run_arguments(args, parser)
    if min(args.gammas) < 1 or args.repeats < 1 or min(args.waypoints) < 3:
        parser.error("--gammas must be >= 1, --repeats >= 1 and every --waypoints >= 3")
    tic = time.perf_counter()
    gammas = sorted({1.0, *map(float, args.gammas)})
    tasks = make_tasks(
        sorted(set(args.waypoints)),
        list(world_seeds(args)),
        gammas=gammas,
        repeats=args.repeats,
        cost=args.cost,
    )
    report = run_tasks(
        tasks,
        run_task,
        args.out / "tasks.csv",
        jobs=args.jobs,
        scheduler=args.scheduler,
        desc="fig6",
    )
    table = aggregate(report.rows)
    write_csv(args.out / "fig6.csv", table)
    text = markdown(table, cost=args.cost)
    (args.out / "fig6.md").write_text(text)
    plot(table, args.out / "fig6.png")
    print(text)
    wall = time.perf_counter() - tic
    record_run(
        args.out, "mwnav fig6 " + " ".join(sys.argv[1:] if argv is None else argv), report, wall
    )
    print(
        f"{report.computed} tasks run, {report.skipped} resumed from {report.path}; "
        f"wall time {wall:.1f} s"
    )
    return 0

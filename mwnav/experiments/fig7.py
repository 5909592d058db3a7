"""Fig. 7: the average number of optimal-cost orders inside the probabilistic method's sample.

The paper explains Table II's high probabilistic accuracies by ties: a grid world has many orders
with the same (optimal) cost, so a random fraction of the space often contains one. Fig. 7 counts
them: for each number of waypoints N (start and goal included) and each gamma, the orders the
probabilistic method examines are drawn exactly as it draws them, and those whose cost equals the
optimum (exact's) within 1e-9 are counted. The paper averages over 40 iterations; here an
iteration is a (world, repeat) pair, ``--worlds 10 --repeats 4`` by default.

:func:`count_optimal` reuses :mod:`mwnav.ordering`'s own sampler (``_sample_ranks`` and
``_unrank``, seeded as :func:`mwnav.ordering.probabilistic` seeds them) so that the counted sample
is the examined sample; the tests check that its best order has probabilistic's cost.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Sequence
from fractions import Fraction
from pathlib import Path

import numpy as np

from mwnav import ordering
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
from mwnav.experiments.table2 import TOL, instance

__all__ = ["main", "build_parser", "count_optimal", "make_tasks", "run_task", "aggregate"]

EXPERIMENT = "fig7"
GAMMAS = (1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0)


def _matrix(nodes: list, cost: str) -> np.ndarray:
    pts = np.array(nodes, dtype=float)
    d = pts[:, None, :] - pts[None, :, :]
    if cost == "euclidean":
        return np.hypot(d[..., 0], d[..., 1])
    if cost == "manhattan":
        return np.abs(d).sum(axis=-1)
    raise ValueError(f"unknown cost {cost!r}: choose 'euclidean' or 'manhattan'")


def count_optimal(
    start,
    waypoints,
    goal,
    *,
    gamma: float,
    rng,
    optimum: float,
    cost: str = "euclidean",
    tol: float = TOL,
) -> tuple[int, int, float]:
    """Among the orders probabilistic would examine: ``(optimal ones, examined, best cost)``.

    Parameters
    ----------
    start, waypoints, goal
        The instance, as for :func:`mwnav.ordering.probabilistic`.
    gamma : float
        Search-space divisor (>= 1).
    rng : numpy Generator or int
        The same seed given to ``probabilistic`` draws the same sample.
    optimum : float
        The optimal tour cost (e.g. ``ordering.exact(...).cost``).
    cost : {"euclidean", "manhattan"}
        The distance between waypoints.

    Examples
    --------
    >>> from mwnav.experiments.fig7 import count_optimal
    >>> wps = [(0, 1), (1, 0), (1, 1)]  # (0,1) and (1,0) swap at equal cost
    >>> best = mwnav.ordering.exact((0, 0), wps, (2, 2)).cost
    >>> count_optimal((0, 0), wps, (2, 2), gamma=1, rng=0, optimum=best)[:2]
    (2, 6)
    """
    waypoints = list(waypoints)
    n = len(waypoints)
    nodes = [tuple(start), *map(tuple, waypoints), tuple(goal)]
    matrix = _matrix(nodes, cost)
    if n == 0:
        cost = float(matrix[0, -1])
        return int(abs(cost - optimum) <= tol), 1, cost
    total = math.factorial(n)
    # The same count and the same generator protocol as ordering.probabilistic.
    count = max(1, math.ceil(Fraction(total) / Fraction(float(gamma))))
    generator = np.random.default_rng(rng)
    hits, examined, best = 0, 0, math.inf
    for ranks in ordering._sample_ranks(total, count, generator):
        perm = ordering._unrank(ranks, n).astype(np.intp) + 1  # rows: places; node indices
        legs = np.vstack([np.zeros(len(ranks), np.intp), perm, np.full(len(ranks), n + 1)])
        costs = matrix[legs[:-1], legs[1:]].sum(axis=0)
        hits += int(np.count_nonzero(np.abs(costs - optimum) <= tol))
        examined += len(ranks)
        best = min(best, float(costs.min()))
    return hits, examined, best


def run_task(task: Task) -> dict:
    """Optimal orders in one sample; the exact reference is recomputed (milliseconds)."""
    n, gamma, cost = int(task.param("n")), float(task.param("gamma")), str(task.param("cost"))
    start, waypoints, goal = instance(n, task.world_seed)
    optimum = ordering.exact(start, waypoints, goal, cost=cost).cost
    tic = time.perf_counter()
    hits, examined, best = count_optimal(
        start, waypoints, goal, gamma=gamma, rng=task.seed, optimum=optimum, cost=cost
    )
    return {
        "optimal": hits,
        "examined": examined,
        "best_cost": best,
        "optimum": optimum,
        "time_s": time.perf_counter() - tic,
    }


def make_tasks(
    waypoints: Sequence[int],
    seeds: Sequence[int],
    *,
    gammas: Sequence[float],
    repeats: int,
    cost: str = "euclidean",
) -> list[Task]:
    """Per N, world, gamma and repeat: one sample (gamma = 1 needs one repeat: it is the space)."""
    return [
        Task.make(EXPERIMENT, seed, repeat=r, n=n, gamma=float(g), cost=cost)
        for n in waypoints
        for g in gammas
        for seed in seeds
        for r in range(1 if g == 1 else repeats)
    ]


def aggregate(rows: Sequence[dict]) -> list[dict]:
    """Per N and gamma: mean, min and max optimal orders in the sample, and the expectation.

    The expectation is the number in the whole space divided by gamma (every order is examined
    with probability ``ceil(n!/gamma)/n!``), from the gamma = 1 rows of the same worlds.
    """
    whole = {(r["n"], r["world_seed"]): r["optimal"] for r in rows if r["gamma"] == 1.0}
    out = []
    for n in sorted({r["n"] for r in rows}):
        for gamma in sorted({r["gamma"] for r in rows if r["n"] == n}):
            mine = [r for r in rows if r["n"] == n and r["gamma"] == gamma]
            counts = [r["optimal"] for r in mine]
            share = [r["examined"] / math.factorial(n - 2) for r in mine]
            expected = [
                whole[(n, r["world_seed"])] * s
                for r, s in zip(mine, share, strict=True)
                if (n, r["world_seed"]) in whole
            ]
            out.append(
                {
                    "waypoints": n,
                    "gamma": gamma,
                    "mean_optimal": float(np.mean(counts)),
                    "min_optimal": int(min(counts)),
                    "max_optimal": int(max(counts)),
                    "expected_optimal": float(np.mean(expected)) if expected else float("nan"),
                    "share_with_optimum_pct": 100.0 * float(np.mean([c > 0 for c in counts])),
                    "iterations": len(mine),
                }
            )
    return out


def markdown(table: Sequence[dict], *, cost: str = "euclidean") -> str:
    """One row per gamma: mean optimal orders in the sample per N (expected in brackets)."""
    ns = sorted({r["waypoints"] for r in table})
    by = {(r["waypoints"], r["gamma"]): r for r in table}
    header = (
        ["gamma"] + [f"N={n}: mean (expected)" for n in ns] + [f"N={n}: has opt. %" for n in ns]
    )
    body = []
    for gamma in sorted({r["gamma"] for r in table}):
        row = [f"{gamma:g}"]
        row += [
            f"{by[(n, gamma)]['mean_optimal']:.2f} ({by[(n, gamma)]['expected_optimal']:.2f})"
            if (n, gamma) in by
            else "-"
            for n in ns
        ]
        row += [
            f"{by[(n, gamma)]['share_with_optimum_pct']:.0f}" if (n, gamma) in by else "-"
            for n in ns
        ]
        body.append(row)
    its = max((r["iterations"] for r in table if r["gamma"] != 1.0), default=0)
    notes = [
        f"Mean number of orders in the examined sample whose cost is optimal within {TOL:g}, over "
        f"{its} iterations (worlds x repeats) per point; gamma = 1 is the whole space (once per "
        "world). Expected: the whole space's count times the examined share.",
        "has opt. %: share of samples holding at least one optimal order, i.e. the probabilistic "
        "method's accuracy (compare Fig. 6 and Table II).",
        "N counts the start and the goal (N - 2 intermediate waypoints), as in Table II. The paper "
        "gives Fig. 7 only as a plot, so there are no numbers to set beside these.",
        f"{cost.capitalize()} costs" + (" (the paper's)." if cost == "euclidean" else "."),
    ]
    title = "# Fig. 7: optimal-cost orders inside the reduced search space\n\n"
    return title + markdown_table(header, body) + "\n\n" + "\n".join(f"- {t}" for t in notes) + "\n"


def plot(table: Sequence[dict], path: Path) -> Path:
    """Mean optimal orders in the sample against gamma, a colour per N (log scale)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.5, 4.5), layout="constrained")
    ax = fig.subplots()
    for k, n in enumerate(sorted({r["waypoints"] for r in table})):
        rows = sorted((r for r in table if r["waypoints"] == n), key=lambda r: r["gamma"])
        g = [r["gamma"] for r in rows]
        ax.plot(g, [r["mean_optimal"] for r in rows], "o-", color=f"C{k}", label=f"N = {n}")
        ax.plot(g, [r["expected_optimal"] for r in rows], ":", color=f"C{k}")
    ax.set(
        xlabel="gamma",
        ylabel="optimal orders in the sample",
        yscale="log",
        title="mean (solid) and expected (dotted) optimal orders examined",
    )
    ax.legend()
    fig.savefig(path, dpi=110)
    return path


def build_parser() -> argparse.ArgumentParser:
    """The options of ``mwnav fig7``."""
    p = argparse.ArgumentParser(prog="mwnav fig7", description=__doc__.split("\n")[0])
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
        help="gamma values; 1 (the whole space) is always added",
    )
    p.add_argument("--repeats", type=int, default=4, help="samples per world and gamma (4)")
    p.add_argument(
        "--cost",
        choices=("euclidean", "manhattan"),
        default="euclidean",
        help="distance between waypoints (default euclidean, the paper's)",
    )
    add_run_arguments(p, worlds=10, out="results/fig7")
    return p


def main(argv: list[str] | None = None) -> int:
    """``mwnav fig7``: run (or resume), then write tasks.csv, fig7.csv, fig7.md, fig7.png."""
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
        desc="fig7",
    )
    table = aggregate(report.rows)
    write_csv(args.out / "fig7.csv", table)
    text = markdown(table, cost=args.cost)
    (args.out / "fig7.md").write_text(text)
    plot(table, args.out / "fig7.png")
    print(text)
    wall = time.perf_counter() - tic
    record_run(
        args.out, "mwnav fig7 " + " ".join(sys.argv[1:] if argv is None else argv), report, wall
    )
    print(
        f"{report.computed} tasks run, {report.skipped} resumed from {report.path}; "
        f"wall time {wall:.1f} s"
    )
    return 0

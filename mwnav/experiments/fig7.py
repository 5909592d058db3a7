"""Fig. 7: the average number of optimal-cost orders inside the probabilistic method's sample.

The paper explains Table II's high probabilistic accuracies by ties: a grid world has many orders
with the same (optimal) cost, so a random fraction of the space often contains one. Fig. 7 counts
them: for each number of waypoints N (start and goal included) and each gamma, the orders the
probabilistic method examines are drawn exactly as it draws them, and those whose cost equals the
optimum (exact's) within 1e-9 are counted. The paper averages over 40 iterations; here an
iteration is a (world, repeat) pair, ``--worlds 10 --repeats 4`` by default.

:func:`count_optimal` draws its sample with
:func:`mwnav.ordering.permutations.sample_orders`, the sampler
:func:`mwnav.ordering.probabilistic` examines, so that the counted sample is the examined sample;
the tests check that its best order has probabilistic's cost.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from functools import partial
from pathlib import Path

import numpy as np

from mwnav import ordering
from mwnav.arguments import Parser, command_parser
from mwnav.experiments.command import (
    add_run_arguments,
    add_sweep_arguments,
    parse_args,
    run_experiment,
    sweep_tasks,
)
from mwnav.experiments.costs import cost_matrix, ordering_cost
from mwnav.experiments.report import cost_note, markdown_report, plot_against_gamma
from mwnav.experiments.runner import RunTask
from mwnav.experiments.table2 import TOL, world
from mwnav.ordering.permutations import sample_orders
from mwnav.world import GridWorld

__all__ = ["main", "build_parser", "count_optimal", "make_tasks", "run_task", "aggregate"]

EXPERIMENT = "fig7"


def count_optimal(
    start,
    waypoints,
    goal,
    *,
    gamma: float,
    rng,
    optimum: float,
    cost: str = "euclidean",
    world: GridWorld | None = None,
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
    cost : {"euclidean", "manhattan", "hops"}
        The distance between waypoints (:mod:`mwnav.experiments.costs`).
    world : GridWorld, optional
        The world whose obstacles ``"hops"`` steps around (needed only for it).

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
    matrix = cost_matrix(nodes, cost, world)
    if n == 0:
        cost = float(matrix[0, -1])
        return int(abs(cost - optimum) <= tol), 1, cost
    hits, examined, best = 0, 0, math.inf
    for ranks, orders in sample_orders(n, gamma, rng):  # what ordering.probabilistic examines
        perm = orders.T + 1  # rows: places; node indices
        legs = np.vstack([np.zeros(len(ranks), np.intp), perm, np.full(len(ranks), n + 1)])
        costs = matrix[legs[:-1], legs[1:]].sum(axis=0)
        hits += int(np.count_nonzero(np.abs(costs - optimum) <= tol))
        examined += len(ranks)
        best = min(best, float(costs.min()))
    return hits, examined, best


def run_task(task: RunTask) -> dict:
    """Optimal orders in one sample; the exact reference is recomputed (milliseconds)."""
    n, gamma, cost = int(task.param("n")), float(task.param("gamma")), str(task.param("cost"))
    w = world(n, task.world_seed)
    start, waypoints, goal = w.start, list(w.waypoints), w.goal
    optimum = ordering.exact(start, waypoints, goal, cost=ordering_cost(cost, w)).cost
    tic = time.perf_counter()
    hits, examined, best = count_optimal(
        start, waypoints, goal, gamma=gamma, rng=task.seed, optimum=optimum, cost=cost, world=w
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
    cost: str = "hops",
) -> list[RunTask]:
    """Per N, world, gamma and repeat: one sample (gamma = 1 needs one repeat: it is the space)."""
    return [
        RunTask.make(EXPERIMENT, seed, repeat=r, n=n, gamma=float(g), cost=cost)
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


def markdown(table: Sequence[dict], *, cost: str = "hops") -> str:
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
        cost_note(cost),
    ]
    title = "Fig. 7: optimal-cost orders inside the reduced search space"
    return markdown_report(title, header, body, notes)


def plot(table: Sequence[dict], path: Path) -> Path:
    """Mean optimal orders in the sample against gamma, a colour per N (log scale)."""
    return plot_against_gamma(
        table,
        path,
        solid="mean_optimal",
        dotted="expected_optimal",
        xlabel="gamma",
        ylabel="optimal orders in the sample",
        yscale="log",
        title="mean (solid) and expected (dotted) optimal orders examined",
    )


def build_parser() -> Parser:
    """The options of ``mwnav fig7``."""
    p = command_parser("fig7", __doc__)
    add_sweep_arguments(
        p,
        gammas_help="gamma values; 1 (the whole space) is always added",
        repeats=4,
        repeats_help="samples per world and gamma (4)",
    )
    return add_run_arguments(p, worlds=10, out="results/fig7")


def main(argv: list[str] | None = None) -> int:
    """``mwnav fig7``: run (or resume), then write tasks.csv, fig7.csv, fig7.md, fig7.png."""
    parser = build_parser()
    args = parse_args(parser, argv)
    tasks = sweep_tasks(make_tasks, args, parser)
    return run_experiment(
        EXPERIMENT, args, argv, tasks, run_task, aggregate, partial(markdown, cost=args.cost), plot
    )

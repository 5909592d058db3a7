"""``mwnav bench ordering``: time, peak memory and cost gap of the waypoint-ordering methods.

Instances are paper worlds (:meth:`GridWorld.random`, 10 x 10, 25-35 obstacles) with ``n``
waypoints; costs are Euclidean, as in the paper. Each method is timed per call (median over
instances and repeats), its peak memory traced once with :mod:`tracemalloc`, and its cost
compared with the optimum of ``exact``. ``best_cost`` and ``probabilistic`` (gamma = 2) are
O(n!), so they run only up to ``--max-factorial`` waypoints (a dash in the table past that).

When ``fast_tsp`` is installed its exact solver (C++ Held-Karp) runs on the same instances as a
reference. It solves closed tours on integer distances, so the open path start -> ... -> goal is
encoded with a dummy node at distance 0 from start and goal and 65535 from every other node, and
distances are scaled by ``65534 / greedy cost`` and rounded (every distance and the optimal path
then fit its uint16 limit, and any tour through a 65535 edge is worse). The true cost of its tour
is checked against ours.
"""

from __future__ import annotations

import argparse
import itertools
import os
import platform
import statistics
import time
import tracemalloc
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial

import numpy as np

from mwnav import ordering
from mwnav.world import GridWorld

METHODS = ordering.METHODS
_SLOW = 1.0  # s: a call slower than this is not repeated


@dataclass
class Row:
    """Measurements for one waypoint count."""

    n: int
    times: dict[str, list[float]] = field(default_factory=dict)
    peaks: dict[str, float] = field(default_factory=dict)
    gaps: dict[str, list[float]] = field(default_factory=dict)
    tsp_gap: list[float] = field(default_factory=list)


def _instances(n: int, count: int, seed: int) -> list[tuple]:
    worlds = [
        GridWorld.random(np.random.default_rng([seed, n, k]), n_waypoints=n) for k in range(count)
    ]
    return [(w.start, list(w.waypoints), w.goal) for w in worlds]


def _timed(fn: Callable[[], object], repeats: int) -> tuple[list[float], list[object]]:
    times, results = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        results.append(fn())
        times.append(time.perf_counter() - t0)
        if times[-1] > _SLOW:
            break
    return times, results


def _peak(fn: Callable[[], object]) -> float:
    tracemalloc.start()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1] / 1e6
    finally:
        tracemalloc.stop()


def _gamma_two(method, start, waypoints, goal, seeds):
    return method(start, waypoints, goal, gamma=2.0, rng=next(seeds))


def _fast_tsp_matrix(start, waypoints, goal) -> list[list[int]]:
    """Integer distances for fast_tsp, the open path closed by a dummy node (see module doc)."""
    nodes = [start, *waypoints, goal]
    scale = 65534 / ordering.greedy(start, waypoints, goal).cost  # >= the optimal path
    m = len(nodes)
    dist = np.full((m + 1, m + 1), 65535, dtype=np.int64)
    dist[:m, :m] = np.rint(ordering._cost_matrix(nodes, "euclidean") * scale)
    dist[m, m] = dist[m, 0] = dist[0, m] = dist[m, m - 1] = dist[m - 1, m] = 0
    return dist.tolist()


def _fast_tsp_order(tour: list[int], start, waypoints, goal) -> list:
    """The waypoints and goal in the order of fast_tsp's closed tour through the dummy."""
    nodes, m = [start, *waypoints, goal], len(waypoints) + 2
    k = tour.index(m)
    path = tour[k + 1 :] + tour[:k]  # between the dummy's two neighbours
    if path[0] != 0:
        path.reverse()
    if path[0] != 0 or path[-1] != m - 1:
        raise RuntimeError(f"fast_tsp did not keep start and goal at the ends: {tour}")
    return [nodes[i] for i in path[1:]]


def measure(n: int, *, instances: int, repeats: int, seed: int, max_factorial: int) -> Row:
    """Time, trace and compare every method (and fast_tsp if present) on ``n`` waypoints."""
    try:
        import fast_tsp
    except ImportError:  # optional: the `bench` extra
        fast_tsp = None
    row = Row(n)
    cases = _instances(n, instances, seed)
    runners: dict[str, Callable] = {
        "greedy": ordering.greedy,
        "exact": ordering.exact,
    }
    if n <= max_factorial:
        runners["best_cost"] = ordering.best_cost
        runners["probabilistic"] = ordering.probabilistic
    for k, (start, waypoints, goal) in enumerate(cases):
        optimum = ordering.exact(start, waypoints, goal).cost
        for name, method in runners.items():
            if name == "probabilistic":  # a new seed per call: the gap is an average over draws
                seeds = itertools.count(1000 * k)
                call = partial(_gamma_two, method, start, waypoints, goal, seeds)
            else:
                call = partial(method, start, waypoints, goal)
            times, results = _timed(call, repeats)
            row.times.setdefault(name, []).extend(times)
            gaps = [100 * (r.cost - optimum) / optimum for r in results]
            row.gaps.setdefault(name, []).extend(gaps)
            if name in ("best_cost", "exact") and max(gaps) > 1e-9:
                raise AssertionError(f"{name} missed the optimum at n={n}: gap {max(gaps)} %")
            if k == 0:
                row.peaks[name] = _peak(call)
        if fast_tsp is not None:  # only its solver is timed, not our matrix preparation
            dist = _fast_tsp_matrix(start, waypoints, goal)
            times, tours = _timed(partial(fast_tsp.solve_tsp_exact, dist), repeats)
            row.times.setdefault("fast_tsp", []).extend(times)
            for tour in tours:
                theirs = ordering.tour_cost(start, _fast_tsp_order(tour, start, waypoints, goal))
                row.tsp_gap.append(100 * (theirs - optimum) / optimum)
    return row


def _ms(values: list[float] | None) -> str:
    if not values:
        return "—"
    ms = 1e3 * statistics.median(values)
    return f"{ms:.3g}" if ms < 1000 else f"{ms:,.0f}"


def table(rows: list[Row]) -> str:
    """The measurements as two markdown tables (time; memory and cost gap)."""
    tsp = any(r.times.get("fast_tsp") for r in rows)
    head = "| n | greedy | best_cost | probabilistic γ=2 | exact |"
    head += " fast-tsp exact | exact / fast-tsp |" if tsp else ""
    lines = ["Median time per call (ms)", "", head, "|" + "---|" * (head.count("|") - 1)]
    for r in rows:
        cells = [str(r.n)] + [_ms(r.times.get(m)) for m in METHODS]
        if tsp:
            ours, theirs = r.times.get("exact"), r.times.get("fast_tsp")
            ratio = statistics.median(ours) / statistics.median(theirs) if theirs else None
            cells += [_ms(theirs), "—" if ratio is None else f"{ratio:.2g}"]
        lines.append("| " + " | ".join(cells) + " |")
    head = (
        "| n | peak MB greedy | best_cost | probabilistic | exact | greedy gap % | "
        "probabilistic gap % | probabilistic optimal % |"
    )
    head += " fast-tsp max gap % |" if tsp else ""
    lines += ["", "Peak traced memory (MB) and mean cost above the optimum", "", head]
    lines.append("|" + "---|" * (head.count("|") - 1))
    for r in rows:
        peaks = [f"{r.peaks[m]:.3g}" if m in r.peaks else "—" for m in METHODS]
        gaps = [
            f"{statistics.mean(r.gaps[m]):.2f}" if m in r.gaps else "—"
            for m in ("greedy", "probabilistic")
        ]
        hits = r.gaps.get("probabilistic")
        hit = f"{100 * np.mean(np.asarray(hits) < 1e-9):.0f}" if hits else "—"
        cells = [str(r.n), *peaks, *gaps, hit]
        if tsp:
            cells.append(f"{max(r.tsp_gap):.2g}" if r.tsp_gap else "—")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run the ordering benchmark and print its tables; returns the exit code."""
    parser = argparse.ArgumentParser(
        prog="mwnav bench ordering", description=__doc__.split("\n")[0]
    )
    parser.add_argument(
        "--sizes",
        type=int,
        nargs="+",
        default=[8, 10, 11, 12, 14, 16, 20],
        help="waypoint counts (default: 8 10 11 12 14 16 20)",
    )
    parser.add_argument("--repeats", type=int, default=3, help="calls per instance (default 3)")
    parser.add_argument("--instances", type=int, default=3, help="worlds per size (default 3)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the worlds (default 0)")
    parser.add_argument(
        "--max-factorial",
        type=int,
        default=11,
        help="largest n for best_cost and probabilistic (default 11)",
    )
    args = parser.parse_args(argv)
    if args.repeats < 1 or args.instances < 1 or min(args.sizes) < 1 or max(args.sizes) > 22:
        parser.error("repeats and instances must be >= 1 and sizes between 1 and 22")
    t0 = time.perf_counter()
    rows = []
    for n in args.sizes:
        rows.append(
            measure(
                n,
                instances=args.instances,
                repeats=args.repeats,
                seed=args.seed,
                max_factorial=args.max_factorial,
            )
        )
        print(f"n={n} done ({time.perf_counter() - t0:.0f} s)", flush=True)
    print()
    print(table(rows))
    print(
        f"\n{args.instances} paper worlds per n (seed {args.seed}), {args.repeats} calls each "
        f"(once if a call takes > {_SLOW:g} s); Euclidean costs; {platform.machine()}, "
        f"{os.cpu_count()} cores, numpy {np.__version__}; total {time.perf_counter() - t0:.0f} s."
        f" best_cost and probabilistic only up to n = {args.max_factorial} (O(n!))."
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

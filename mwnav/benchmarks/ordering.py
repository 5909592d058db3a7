"""``mwnav bench ordering``: time, peak memory and cost gap of the waypoint-ordering methods.

Exact rows (``--sizes``, default 8-20 waypoints) use paper worlds (:meth:`GridWorld.random`,
10 x 10, 25-35 obstacles); heuristic rows (``--large``, default 30, 50, 100) use 30 x 30 worlds.
Costs are Euclidean, as in the paper. Each method is timed per call (median over instances and
repeats), its peak memory traced once with :mod:`tracemalloc`, and its cost compared with the
optimum of ``exact`` (exact rows) or with the best tour any solver found (heuristic rows).
``best_cost`` and ``probabilistic`` (gamma = 2) are O(n!), so they run only up to
``--max-factorial`` waypoints (a dash in the table past that).

References, when installed (the ``bench`` extra): fast-tsp's exact solver (C++ Held-Karp) on
the exact rows, fast-tsp's ``find_tour`` with a one-second budget and elkai (LKH-3) on the
heuristic rows. Both solve closed tours on integer distances (costs scaled by
``65534 / greedy cost`` and rounded). The exact solver gets the fair encoding of the open path,
n + 1 nodes: start and goal merged into one node whose row holds the costs from the start and
whose column the costs into the goal, so a closed tour through it is exactly an open path
start -> ... -> goal (asymmetric, which its Held-Karp takes). ``find_tour`` needs symmetric
distances, so there the open path gets a dummy node at distance 0 from start and goal and 65535
from the rest (n + 3 nodes); a local search hardly notices two more nodes. The true cost of
every returned tour is what the gap columns compare.
"""

from __future__ import annotations

import itertools
import os
import platform
import statistics
import time
import tracemalloc
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial

import numpy as np

from mwnav import ordering
from mwnav.arguments import Parser, command_parser, int_range, world_seed
from mwnav.ordering.heuristic import fast_tsp_matrix, open_path
from mwnav.ordering.problem import path_cost, problem
from mwnav.world import GridWorld

EXACT_METHODS = ("greedy", "best_cost", "probabilistic", "exact")
_SLOW = 1.0  # s: a call slower than this is not repeated
_FAR = 65535


@dataclass
class Row:
    """Measurements for one waypoint count."""

    n: int
    times: dict[str, list[float]] = field(default_factory=dict)
    peaks: dict[str, float] = field(default_factory=dict)
    gaps: dict[str, list[float]] = field(default_factory=dict)


def _instances(n: int, count: int, seed: int, size: int = 10) -> list[tuple]:
    worlds = [
        GridWorld.random(np.random.default_rng([seed, n, k]), size=size, n_waypoints=n)
        for k in range(count)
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


def _elkai(elkai, dist: list[list[float]]) -> list[int]:
    return elkai.DistanceMatrix(dist).solve_tsp(runs=1)[:-1]


def merged_matrix(matrix: np.ndarray, scale_to: float) -> list[list[int]]:
    """The open path start -> waypoints -> goal as a closed tour over n + 1 integer nodes.

    Node 0 is start and goal merged: ``D[0, j]`` = cost(start, waypoint j), ``D[j, 0]`` =
    cost(waypoint j, goal); so a closed tour 0 -> a -> ... -> z -> 0 costs exactly the open path.
    """
    m = len(matrix)
    d = np.zeros((m - 1, m - 1))
    d[1:, 1:] = matrix[1:-1, 1:-1]
    d[0, 1:], d[1:, 0] = matrix[0, 1:-1], matrix[1:-1, -1]
    dist = np.rint(np.minimum(d * (_FAR - 1) / scale_to, _FAR - 1)).astype(np.int64)
    np.fill_diagonal(dist, 0)
    return dist.tolist()


def merged_path(tour: list[int], m: int) -> list[int]:
    """The node sequence 0 ... m - 1 of a closed tour over the merged encoding, read forwards."""
    k = tour.index(0)
    return [0, *tour[k + 1 :], *tour[:k], m - 1]


def measure(n: int, *, instances: int, repeats: int, seed: int, max_factorial: int) -> Row:
    """Time, trace and compare the exact-row methods (and fast-tsp's exact solver if present)."""
    try:
        import fast_tsp
    except ImportError:  # the reference is optional
        fast_tsp = None
    row = Row(n)
    runners: dict[str, Callable] = {"greedy": ordering.greedy, "exact": ordering.exact}
    if n <= max_factorial:
        runners["best_cost"] = ordering.best_cost
        runners["probabilistic"] = ordering.probabilistic
    for k, (start, waypoints, goal) in enumerate(_instances(n, instances, seed)):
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
            nodes, matrix = problem(start, waypoints, goal, "euclidean")
            dist = merged_matrix(matrix, ordering.greedy(start, waypoints, goal).cost)
            with warnings.catch_warnings():  # its advice against n > 20: measured anyway
                warnings.simplefilter("ignore", UserWarning)
                times, tours = _timed(partial(fast_tsp.solve_tsp_exact, dist), repeats)
            row.times.setdefault("fast_tsp", []).extend(times)
            for tour in tours:
                theirs = path_cost(matrix, merged_path(list(tour), len(nodes)))
                row.gaps.setdefault("fast_tsp", []).append(100 * (theirs - optimum) / optimum)
    return row


def measure_large(n: int, *, instances: int, repeats: int, seed: int, size: int = 30) -> Row:
    """Heuristic rows: greedy, heuristic, and fast-tsp's find_tour (1 s) and elkai if present."""
    try:
        import elkai
    except ImportError:
        elkai = None
    import fast_tsp

    row = Row(n)
    for start, waypoints, goal in _instances(n, instances, seed, size):
        nodes, matrix = problem(start, waypoints, goal, "euclidean")
        m, costs = len(nodes), {}
        for name in ("greedy", "heuristic"):
            method = getattr(ordering, name)
            times, results = _timed(partial(method, start, waypoints, goal), repeats)
            row.times.setdefault(name, []).extend(times)
            costs[name] = [r.cost for r in results]
        scale_to = ordering.greedy(start, waypoints, goal).cost
        dist = fast_tsp_matrix(matrix, scale_to)
        call = partial(fast_tsp.find_tour, dist, duration_seconds=1.0, max_threads=1)
        times, tours = _timed(call, 1)
        row.times.setdefault("find_tour 1 s", []).extend(times)
        costs["find_tour 1 s"] = [path_cost(matrix, open_path(list(t), m)) for t in tours]
        if elkai is not None:
            far = (np.asarray(dist, dtype=float) / (_FAR - 1) * scale_to).tolist()
            times, tours = _timed(partial(_elkai, elkai, far), repeats)
            row.times.setdefault("elkai", []).extend(times)
            costs["elkai"] = [path_cost(matrix, open_path(list(t), m)) for t in tours]
        best = min(min(v) for v in costs.values())
        for name, values in costs.items():
            row.gaps.setdefault(name, []).extend(100 * (c - best) / best for c in values)
    return row


def measure_replans(n: int, *, starts: int, seed: int) -> tuple[float, float]:
    """Seconds for ``starts`` replans of ``n`` waypoints: exact from scratch, and the planner."""
    from mwnav.ordering.planner import OrderingPlanner

    rng = np.random.default_rng([seed, n])
    flat = rng.choice(900, n + 1 + starts, replace=False)  # a 30 x 30 grid
    cells = [(int(c // 30), int(c % 30)) for c in flat]
    waypoints, goal, origins = cells[:n], cells[n], cells[n + 1 :]
    t0 = time.perf_counter()
    scratch = [ordering.order_waypoints(s, waypoints, goal, method="exact") for s in origins]
    t1 = time.perf_counter()
    planner = OrderingPlanner(method="exact")
    reused = [planner.next_order(s, waypoints, goal) for s in origins]
    t2 = time.perf_counter()
    if reused != scratch or planner.builds != 1:
        raise AssertionError(f"the planner's orders differ from exact's at n={n}")
    return t1 - t0, t2 - t1


def measure_heuristic_replans(n: int, *, seed: int, size: int = 30) -> tuple[float, ...]:
    """A mission's replans with the heuristic: the robot reaches the first waypoint each time
    (every third replan it is on its way instead, same waypoints). Returns the median ms of a
    fresh heuristic and of :class:`OrderingPlanner`, the largest and mean cost of the planner's
    tours above the fresh ones (%), and the planner's builds and reuses."""
    from mwnav.ordering.heuristic import EXACT_BELOW
    from mwnav.ordering.planner import OrderingPlanner

    rng = np.random.default_rng([seed, n, 1])
    flat = rng.choice(size * size, n + 2, replace=False)
    cells = [(int(c // size), int(c % size)) for c in flat]
    remaining, goal, start = cells[:n], cells[n], cells[n + 1]
    planner, fresh_t, ours_t, gaps, k = OrderingPlanner(method="heuristic"), [], [], [], 0
    while len(remaining) >= EXACT_BELOW:
        t0 = time.perf_counter()
        fresh = ordering.heuristic(start, remaining, goal).cost
        t1 = time.perf_counter()
        order = planner.next_order(start, remaining, goal)
        t2 = time.perf_counter()
        fresh_t.append(t1 - t0)
        ours_t.append(t2 - t1)
        gaps.append(100 * (ordering.tour_cost(start, order) - fresh) / fresh)
        k += 1
        if k % 3:
            start = order[0]
            remaining.remove(start)
        else:
            x, y = order[0]
            start = (min(size - 1, x + 1), y)
    return (
        1e3 * statistics.median(fresh_t),
        1e3 * statistics.median(ours_t),
        max(gaps),
        statistics.mean(gaps),
        planner.builds,
        planner.reuses,
    )


def _ms(values: list[float] | None) -> str:
    if not values:
        return "—"
    ms = 1e3 * statistics.median(values)
    return f"{ms:.3g}" if ms < 1000 else f"{ms:,.0f}"


def _line(cells: list[str]) -> str:
    return "| " + " | ".join(cells) + " |"


def table(rows: list[Row]) -> str:
    """The exact rows as two markdown tables (time; memory and cost gap)."""
    tsp = any(r.times.get("fast_tsp") for r in rows)
    head = ["n", "greedy", "best_cost", "probabilistic γ=2", "exact"]
    head += ["fast-tsp exact (n + 1 nodes)", "exact / fast-tsp"] if tsp else []
    lines = ["Median time per call (ms)", "", _line(head), "|" + "---|" * len(head)]
    for r in rows:
        cells = [str(r.n)] + [_ms(r.times.get(m)) for m in EXACT_METHODS]
        if tsp:
            ours, theirs = r.times.get("exact"), r.times.get("fast_tsp")
            ratio = statistics.median(ours) / statistics.median(theirs) if theirs else None
            cells += [_ms(theirs), "—" if ratio is None else f"{ratio:.2f}"]
        lines.append(_line(cells))
    head = ["n", "peak MB greedy", "best_cost", "probabilistic", "exact", "greedy gap %"]
    head += ["probabilistic gap %", "probabilistic optimal %"]
    head += ["fast-tsp max gap %"] if tsp else []
    lines += ["", "Peak traced memory (MB) and mean cost above the optimum", "", _line(head)]
    lines.append("|" + "---|" * len(head))
    for r in rows:
        peaks = [f"{r.peaks[m]:.3g}" if m in r.peaks else "—" for m in EXACT_METHODS]
        gaps = [
            f"{statistics.mean(r.gaps[m]):.2f}" if m in r.gaps else "—"
            for m in ("greedy", "probabilistic")
        ]
        hits = r.gaps.get("probabilistic")
        hit = f"{100 * np.mean(np.asarray(hits) < 1e-9):.0f}" if hits else "—"
        cells = [str(r.n), *peaks, *gaps, hit]
        if tsp:
            cells.append(f"{max(r.gaps['fast_tsp']):.2g}" if r.gaps.get("fast_tsp") else "—")
        lines.append(_line(cells))
    return "\n".join(lines)


def large_table(rows: list[Row]) -> str:
    """The heuristic rows: median ms and max gap % above the best known tour, per solver."""
    names = [m for m in ("greedy", "heuristic", "find_tour 1 s", "elkai") if rows[0].times.get(m)]
    head = ["n"] + [f"{m} {col}" for m in names for col in ("ms", "max gap %")]
    lines = ["Many waypoints: median ms per call and max cost gap vs the best known tour (%)", ""]
    lines += [_line(head), "|" + "---|" * len(head)]
    for r in rows:
        cells = [str(r.n)]
        for m in names:
            cells += [_ms(r.times.get(m)), f"{max(r.gaps[m]):.2f}"]
        lines.append(_line(cells))
    return "\n".join(lines)


def build_parser() -> Parser:
    """The argument parser of ``mwnav bench ordering``: every count checked while parsing."""
    p = command_parser("bench ordering", __doc__)
    p.add_argument(
        "--sizes", type=int_range(1, ordering.MAX_EXACT), nargs="*",
        default=[8, 10, 11, 12, 14, 15, 16, 17, 18, 19, 20],
        help=f"waypoint counts of the exact rows, 1-{ordering.MAX_EXACT} "
        "(default: 8 10 11 12 14-20)",
    )  # fmt: skip
    p.add_argument(
        "--large", type=int_range(3, 400), nargs="*", default=[30, 50, 100],
        help="waypoint counts of the heuristic rows on 30 x 30 worlds, 3-400 (a 30 x 30 "
        "world's free cells; default: 30 50 100)",
    )  # fmt: skip
    p.add_argument(
        "--replans", type=int_range(1, 20), nargs="*", default=[14, 18],
        help="waypoint counts of the replanning rows, 20 starts each, 1-20 (default: 14 18)",
    )  # fmt: skip
    p.add_argument(
        "--heuristic-replans", type=int_range(13, 400), nargs="*", default=[30, 50, 100],
        help="waypoint counts of the heuristic replanning rows, 13-400 (default: 30 50 100)",
    )  # fmt: skip
    p.add_argument(
        "--repeats", type=int_range(1, 10_000), default=3, help="calls per instance (default 3)"
    )
    p.add_argument(
        "--instances", type=int_range(1, 10_000), default=3, help="worlds per size (default 3)"
    )
    p.add_argument("--seed", type=world_seed, default=0, help="seed of the worlds (default 0)")
    p.add_argument(
        "--max-factorial", type=int_range(1, 12), default=11,
        help="largest n for best_cost and probabilistic, 1-12: O(n!) (default 11)",
    )  # fmt: skip
    return p


def main(argv: list[str] | None = None) -> int:
    """Run the ordering benchmark and print its tables; returns the exit code."""
    args = build_parser().parse_args(argv)
    t0 = time.perf_counter()
    rows, large = [], []
    common = {"instances": args.instances, "repeats": args.repeats, "seed": args.seed}
    for n in args.sizes:
        rows.append(measure(n, max_factorial=args.max_factorial, **common))
        print(f"n={n} done ({time.perf_counter() - t0:.0f} s)", flush=True)
    for n in args.large:
        large.append(measure_large(n, **common))
        print(f"n={n} done ({time.perf_counter() - t0:.0f} s)", flush=True)
    print()
    if rows:
        print(table(rows) + "\n")
    if large:
        print(large_table(large) + "\n")
    if args.replans:
        head = ["n", "replans", "exact from scratch ms", "OrderingPlanner ms", "x faster"]
        lines = ["Replanning from 20 starts, same waypoints and goal", "", _line(head)]
        lines.append("|" + "---|" * len(head))
        for n in args.replans:
            scratch, reused = measure_replans(n, starts=20, seed=args.seed)
            cells = [str(n), "20", f"{1e3 * scratch:.0f}", f"{1e3 * reused:.0f}"]
            lines.append(_line([*cells, f"{scratch / reused:.1f}"]))
        print("\n".join(lines) + "\n")
    if args.heuristic_replans:
        head = ["n", "replans", "fresh heuristic ms", "OrderingPlanner ms", "x faster"]
        head += ["max % above fresh", "mean % above fresh", "builds / reuses"]
        lines = [
            "Heuristic replanning on 30 x 30 worlds: the first waypoint reached each time, or "
            "every third replan on the way there",
            "",
            _line(head),
            "|" + "---|" * len(head),
        ]
        for n in args.heuristic_replans:
            fresh, ours, worst, mean, builds, reuses = measure_heuristic_replans(n, seed=args.seed)
            cells = [str(n), str(builds + reuses), f"{fresh:.3g}", f"{ours:.3g}"]
            cells += [f"{fresh / ours:.0f}", f"{worst:.2f}", f"{mean:.2f}", f"{builds} / {reuses}"]
            lines.append(_line(cells))
        print("\n".join(lines) + "\n")
    print(
        f"{args.instances} worlds per n (seed {args.seed}), {args.repeats} calls each "
        f"(once if a call takes > {_SLOW:g} s; find_tour once, 1 s); Euclidean costs; "
        f"{platform.machine()}, {os.cpu_count()} cores, numpy {np.__version__}; "
        f"load average {os.getloadavg()[0]:.1f} at the end; total {time.perf_counter() - t0:.0f} s."
        f" best_cost and probabilistic only up to n = {args.max_factorial} (O(n!))."
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

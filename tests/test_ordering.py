"""Waypoint ordering: every method against brute force, ties, sampling, memory and errors."""

from __future__ import annotations

import itertools
import math
import tracemalloc

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mwnav import order_waypoints, tour_cost
from mwnav import ordering as o
from mwnav.ordering import held_karp_textbook
from mwnav.ordering.permutations import sample_ranks, unrank
from mwnav.ordering.problem import path_cost, problem

METHODS = ["greedy", "best_cost", "probabilistic", "exact", "heuristic"]
ALL = [*METHODS, "auto"]


def matrix_cost(cells, seed, *, symmetric=True, levels=5, inf_share=0.0):
    """A callable cost: a seeded random lookup table over ``cells`` (small ints, so ties occur)."""
    rng = np.random.default_rng(seed)
    table = rng.integers(1, levels + 1, size=(len(cells), len(cells))).astype(float)
    table[rng.random(table.shape) < inf_share] = math.inf
    if symmetric:
        table = np.minimum(table, table.T)
    index = {c: k for k, c in enumerate(cells)}
    return lambda a, b: float(table[index[a], index[b]])


def brute_force(start, waypoints, goal, cost):
    """The cheapest order and its cost, the slow and obvious way (first in itertools order)."""
    best, best_order = math.inf, None
    for perm in itertools.permutations(waypoints):
        order = [*perm, goal]
        c = tour_cost(start, order, cost)
        if best_order is None or c < best - 1e-9 * max(1.0, abs(best)):
            best, best_order = c, order
    return best, best_order


def textbook(start, waypoints, goal, cost):
    """The order by the textbook Held-Karp recurrence, the goal appended, and its cost."""
    nodes, matrix = problem(start, waypoints, goal, cost)
    seq = held_karp_textbook.solve(matrix[0, 1:-1], matrix[1:-1, 1:-1], matrix[1:-1, -1])
    full = [0, *(a + 1 for a in seq), len(nodes) - 1]
    return [nodes[k] for k in full[1:]], path_cost(matrix, full)


@st.composite
def instances(draw, max_waypoints=8):
    n = draw(st.integers(0, max_waypoints))
    cells = draw(
        st.lists(
            st.tuples(st.integers(0, 9), st.integers(0, 9)),
            min_size=n + 2,
            max_size=n + 2,
            unique=True,
        )
    )
    kind = draw(st.sampled_from(["euclidean", "manhattan", "callable"]))
    cost = matrix_cost(cells, draw(st.integers(0, 2**31))) if kind == "callable" else kind
    return cells[0], cells[2:], cells[1], cost


@given(instances())
@settings(max_examples=60, deadline=None)
def test_exact_equals_best_cost(case):
    start, waypoints, goal, cost = case
    reference = o.best_cost(start, waypoints, goal, cost=cost)
    result = o.exact(start, waypoints, goal, cost=cost)
    assert result.cost == pytest.approx(reference.cost, rel=1e-12, abs=1e-12)
    assert result.order == reference.order  # same tie-break: lexicographic in input order
    assert result.order[-1] == goal and sorted(result.order[:-1]) == sorted(waypoints)
    assert (result.order, result.cost) == textbook(start, waypoints, goal, cost)


@given(instances(max_waypoints=6))
@settings(max_examples=40, deadline=None)
def test_best_cost_matches_brute_force_and_tour_cost(case):
    start, waypoints, goal, cost = case
    expected_cost, expected_order = brute_force(start, waypoints, goal, cost)
    result = o.best_cost(start, waypoints, goal, cost=cost)
    assert result.cost == pytest.approx(expected_cost, rel=1e-12)
    assert result.order == expected_order
    assert result.examined == math.factorial(len(waypoints))


@given(instances(max_waypoints=7), st.integers(0, 2**32 - 1))
@settings(max_examples=40, deadline=None)
def test_probabilistic_gamma_one_is_best_cost(case, seed):
    start, waypoints, goal, cost = case
    reference = o.best_cost(start, waypoints, goal, cost=cost)
    result = o.probabilistic(start, waypoints, goal, cost=cost, gamma=1, rng=seed)
    assert (result.order, result.cost) == (reference.order, reference.cost)  # exactly
    assert result.examined == math.factorial(len(waypoints))


@pytest.mark.parametrize("cost", ["euclidean", "manhattan", "callable"])
def test_every_method_reports_the_cost_of_its_order(cost):
    rng = np.random.default_rng(5)
    cells = [(int(c // 10), int(c % 10)) for c in rng.choice(100, 9, replace=False)]
    cost = matrix_cost(cells, 3, symmetric=False) if cost == "callable" else cost
    for method in METHODS:
        result = getattr(o, method)(cells[0], cells[2:], cells[1], cost=cost)
        assert result.cost == tour_cost(cells[0], result.order, cost)  # bit for bit


@pytest.mark.parametrize("low_bits", [0, 1, 2, 4])
def test_exact_block_layout_agrees(low_bits):
    """The blocked layout that large instances use (low_bits < n), forced onto small ones."""
    rng = np.random.default_rng(low_bits)
    for trial in range(8):
        n = int(rng.integers(1, 8))
        cells = [(int(c // 10), int(c % 10)) for c in rng.choice(100, n + 2, replace=False)]
        cost = matrix_cost(cells, trial, symmetric=False) if trial % 2 else "euclidean"
        reference = o.best_cost(cells[0], cells[2:], cells[1], cost=cost)
        result = o.exact(cells[0], cells[2:], cells[1], cost=cost, low_bits=low_bits)
        assert (result.order, result.cost) == (reference.order, reference.cost)


def test_exact_past_twelve_matches_single_row_layout():
    rng = np.random.default_rng(13)
    cells = [(int(c // 20), int(c % 20)) for c in rng.choice(400, 15, replace=False)]
    blocked = o.exact(cells[0], cells[2:], cells[1], low_bits=9)  # 13 waypoints: high and low
    single = o.exact(cells[0], cells[2:], cells[1], low_bits=13)
    assert (blocked.order, blocked.cost) == (single.order, single.cost)
    assert blocked.cost == pytest.approx(textbook(cells[0], cells[2:], cells[1], "euclidean")[1])
    assert blocked.cost <= o.greedy(cells[0], cells[2:], cells[1]).cost


def test_ties_go_to_the_order_first_in_the_input():
    # Both orders cost sqrt(5) + 2 + sqrt(5), summed in the same order: an exact tie.
    start, goal = (0, 1), (4, 1)
    for waypoints in ([(2, 2), (2, 0)], [(2, 0), (2, 2)]):
        for method in METHODS:
            order = order_waypoints(start, waypoints, goal, method=method, gamma=1, rng=0)
            assert order == [*waypoints, goal], method


def test_unreachable_pairs_are_inf_and_handled():
    cells = [(0, 0), (5, 5), (1, 0), (2, 0), (3, 0)]
    finite = {frozenset(p) for p in [((0, 0), (2, 0)), ((2, 0), (1, 0)), ((1, 0), (3, 0))]}
    finite.add(frozenset([(3, 0), (5, 5)]))

    def cost(a, b):
        return 1.0 if frozenset([a, b]) in finite else math.inf

    for method in ["best_cost", "exact", "probabilistic"]:
        result = getattr(o, method)(
            cells[0],
            cells[2:],
            cells[1],
            cost=cost,
            **({"gamma": 1, "rng": 0} if method == "probabilistic" else {}),
        )
        assert result.order == [(2, 0), (1, 0), (3, 0), (5, 5)] and result.cost == 4.0
    nowhere = o.exact(cells[0], cells[2:], cells[1], cost=lambda a, b: math.inf)
    assert nowhere.cost == math.inf and nowhere.order == [*cells[2:], cells[1]]
    assert o.best_cost(cells[0], cells[2:], cells[1], cost=lambda a, b: math.inf).order == (
        nowhere.order
    )


def test_callable_is_called_o_n_squared_times():
    cells = [(i, (3 * i) % 7) for i in range(9)]
    calls = []

    def cost(a, b):
        calls.append((a, b))
        return math.dist(a, b)

    o.exact(cells[0], cells[2:], cells[1], cost=cost)
    n = 7
    assert len(calls) == (n + 1) ** 2 - n  # from start/waypoints to waypoints/goal, no self-loops
    assert (cells[1], cells[0]) not in calls  # never from the goal back to the start


def test_greedy_picks_the_nearest_goal_last_start_absent():
    start, goal = (0, 0), (9, 0)
    waypoints = [(6, 0), (1, 0), (0, 3), (2, 0)]
    result = o.greedy(start, waypoints, goal)
    assert result.order == [(1, 0), (2, 0), (0, 3), (6, 0), (9, 0)]
    assert start not in result.order and result.order[-1] == goal
    assert result.examined == 1
    # Each step is the nearest of those left, from where the robot then is.
    here, left = start, set(waypoints)
    for cell in result.order[:-1]:
        assert math.dist(here, cell) == min(math.dist(here, c) for c in left)
        here = cell
        left.remove(cell)
    # The trap: greedy is worse than the optimum here.
    assert result.cost > o.exact(start, waypoints, goal).cost + 1.0


def test_probabilistic_examines_ceil_share_of_distinct_orders():
    start, goal = (0, 0), (9, 9)
    for n, gamma in [(5, 4), (6, 4), (7, 4), (8, 4), (6, 2.5), (6, 7), (4, 1000)]:
        waypoints = [(k, (2 * k + 1) % 9) for k in range(1, n + 1)]
        result = o.probabilistic(start, waypoints, goal, gamma=gamma, rng=n)
        total = math.factorial(n)
        assert result.examined == max(1, math.ceil(total / gamma))
        # Record the orders the same draw examines: all distinct, and the result is their best.
        ranks = np.concatenate(list(sample_ranks(total, result.examined, np.random.default_rng(n))))
        assert len(ranks) == result.examined == len(set(ranks.tolist()))
        assert ranks.min() >= 0 and ranks.max() < total
        orders = unrank(ranks, n)
        costs = [tour_cost(start, [waypoints[k] for k in p] + [goal]) for p in orders]
        assert result.cost == min(costs)
        assert result.order[:-1] in [[waypoints[k] for k in p] for p in orders]


def test_unrank_is_lexicographic():
    for n in range(1, 7):
        decoded = unrank(np.arange(math.factorial(n)), n).tolist()
        assert decoded == [list(p) for p in itertools.permutations(range(n))]


def test_sampled_orders_are_equally_likely():
    total, count, draws = 24, 6, 1200  # 4 waypoints, gamma = 4
    hits = np.zeros(total, int)
    for seed in range(draws):
        ranks = np.concatenate(list(sample_ranks(total, count, np.random.default_rng(seed))))
        assert len(set(ranks.tolist())) == count
        hits[ranks] += 1
    expected, sigma = draws * count / total, math.sqrt(draws * 0.25 * 0.75)
    assert np.all(np.abs(hits - expected) < 5 * sigma), hits
    # Not the same few orders every time: the first examined order varies with the seed.
    firsts = {int(next(sample_ranks(total, count, np.random.default_rng(s)))[0]) for s in range(60)}
    assert len(firsts) > 15


def test_probabilistic_reproducible_with_seed_or_generator():
    wps = [(k, (5 * k) % 8) for k in range(1, 8)]
    a = o.probabilistic((0, 0), wps, (9, 9), gamma=8, rng=42)
    b = o.probabilistic((0, 0), wps, (9, 9), gamma=8, rng=np.random.default_rng(42))
    assert a == b
    costs = {o.probabilistic((0, 0), wps, (9, 9), gamma=50, rng=s).cost for s in range(20)}
    assert len(costs) > 1  # a different seed, a different sample


def test_zero_and_one_waypoints():
    for method in ALL:
        assert order_waypoints((0, 0), [], (3, 4), method=method) == [(3, 4)]
        assert order_waypoints((0, 0), [(1, 1)], (3, 4), method=method) == [(1, 1), (3, 4)]
    for method in METHODS:
        assert getattr(o, method)((0, 0), [], (3, 4)).cost == 5.0


@pytest.mark.parametrize(
    ("gamma", "error"),
    [(0.5, ValueError), (0, ValueError), (-2, ValueError), (math.nan, ValueError)]
    + [(math.inf, ValueError), (True, TypeError), ("2", TypeError)],
)
@pytest.mark.parametrize("method", ALL)
def test_bad_gamma_for_every_method(gamma, error, method):
    with pytest.raises(error, match="gamma must be a finite real number >= 1"):
        order_waypoints((0, 0), [(1, 1)], (2, 2), method=method, gamma=gamma)


def test_unknown_method_and_cost_list_the_known_ones():
    with pytest.raises(ValueError, match="unknown method 'bcp'.*'greedy'.*'heuristic'.*'auto'"):
        order_waypoints((0, 0), [(1, 1)], (2, 2), method="bcp")
    for method in ALL:
        with pytest.raises(ValueError, match="unknown cost 'taxicab'.*'euclidean', 'manhattan'"):
            order_waypoints((0, 0), [(1, 1)], (2, 2), cost="taxicab", method=method)
    with pytest.raises(ValueError, match="unknown cost 'taxicab'"):
        tour_cost((0, 0), [(1, 1)], "taxicab")
    with pytest.raises(ValueError, match="cost must be 'euclidean', 'manhattan' or a callable"):
        order_waypoints((0, 0), [(1, 1)], (2, 2), cost=3)


@pytest.mark.parametrize(
    ("start", "waypoints", "goal", "message"),
    [
        ((0, 0), [(1.5, 2)], (2, 2), r"waypoints\[0\] must be a pair of ints.*1\.5 is a float"),
        ((0, 0), [(1, 1), (True, 2)], (2, 2), r"waypoints\[1\] must be .*True is a bool"),
        ((0, 0), [(1, 1), (2, 2), (3, 3), (math.nan, 0)], (2, 2), r"waypoints\[3\].*is a NaN"),
        ((0.0, 0), [(1, 1)], (2, 2), r"start must be a pair of ints.*0\.0 is a float"),
        ("ab", [(1, 1)], (2, 2), r"start must be a pair of ints \(i, j\), got 'ab'"),
        ((0, 0), [(1, 1)], (2, 2, 3), r"goal must be a pair .*\(2, 2, 3\): 3 elements"),
        ((0, 0), (1, 1), (2, 2), r"waypoints\[0\] must be a pair of ints \(i, j\), got 1"),
        ((0, 0), "ab", (2, 2), r"waypoints must be a sequence of cells"),
    ],
)
def test_bad_cells(start, waypoints, goal, message):
    for method in ALL:
        with pytest.raises(TypeError, match=message):
            order_waypoints(start, waypoints, goal, method=method)
    if "goal" not in message:  # tour_cost calls the waypoints and the goal "order"
        with pytest.raises(TypeError, match=message.replace("waypoints", "order")):
            tour_cost(start, [*waypoints, goal] if isinstance(waypoints, list) else waypoints)


def test_nan_cost_is_an_error():
    with pytest.raises(ValueError, match=r"returned nan"):
        o.exact((0, 0), [(1, 1)], (2, 2), cost=lambda a, b: math.nan)


def test_tour_cost():
    assert tour_cost((0, 0), []) == 0.0
    assert tour_cost((0, 0), [(0, 3), (4, 3)]) == 7.0
    assert tour_cost((0, 0), [(3, 4)], "manhattan") == 7.0
    assert tour_cost((0, 0), [(1, 0), (1, 1)], lambda a, b: 10.0) == 20.0


def _peak_bytes(fn) -> int:
    tracemalloc.start()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


@pytest.mark.slow
def test_eleven_waypoints_stay_under_ten_megabytes():
    rng = np.random.default_rng(11)
    cells = [(int(c // 10), int(c % 10)) for c in rng.choice(100, 13, replace=False)]
    start, goal, waypoints = cells[0], cells[1], cells[2:]
    out = {}
    peak = _peak_bytes(lambda: out.setdefault("bcp", o.best_cost(start, waypoints, goal)))
    assert out["bcp"].examined == math.factorial(11) and peak < 10e6, peak
    # Memory does not depend on gamma (O(n) state); a large gamma keeps the test short.
    peak = _peak_bytes(
        lambda: out.setdefault("p", o.probabilistic(start, waypoints, goal, gamma=200, rng=1))
    )
    assert out["p"].examined == math.ceil(math.factorial(11) / 200) and peak < 10e6, peak
    assert out["p"].cost >= out["bcp"].cost == pytest.approx(o.exact(start, waypoints, goal).cost)


def test_benchmark_runs_and_prints_its_tables(capsys):
    from mwnav.benchmarks import ordering as bench

    row = bench.measure(5, instances=2, repeats=1, seed=3, max_factorial=5)
    assert set(row.times) >= set(bench.EXACT_METHODS) and all(t > 0 for t in row.times["exact"])
    assert max(row.gaps["exact"]) < 1e-9 and min(row.gaps["greedy"]) >= 0
    assert all(abs(g) < 1e-9 for g in row.gaps.get("fast_tsp", []))  # fast-tsp agrees
    args = ["--sizes", "3", "9", "--large", "14", "--replans", "6"]
    args += ["--repeats", "1", "--instances", "1"]
    assert bench.main([*args, "--max-factorial", "3"]) == 0
    out = capsys.readouterr().out
    assert "| 3 |" in out and "| 9 |" in out and "—" in out  # best_cost skipped at 9
    assert "| 14 |" in out and "heuristic max gap %" in out and "| 6 | 20 |" in out


@given(instances(max_waypoints=7))
@settings(max_examples=40, deadline=None)
def test_merged_start_goal_encoding_is_the_open_path(case):
    """The benchmark's n + 1 node encoding: every closed tour costs its open path, so the
    cheapest closed tour (brute force over them) is the cheapest open path."""
    from mwnav.benchmarks.ordering import merged_path

    start, waypoints, goal, cost = case
    if not waypoints:  # one merged node: no tour, nothing to encode
        return
    nodes, matrix = o.problem.problem(start, waypoints, goal, cost)
    n, m = len(waypoints), len(waypoints) + 2
    merged = np.zeros((n + 1, n + 1))
    merged[1:, 1:], merged[0, 1:], merged[1:, 0] = (
        matrix[1:-1, 1:-1],
        matrix[0, 1:-1],
        matrix[1:-1, -1],
    )
    best = math.inf
    for perm in itertools.permutations(range(1, n + 1)):
        tour = [0, *perm]
        closed = sum(merged[a, b] for a, b in itertools.pairwise([*tour, 0]))
        seq = merged_path(tour[2:] + tour[:2], m)  # any rotation reads the same path
        assert seq == [0, *perm, m - 1]
        assert closed == pytest.approx(o.problem.path_cost(matrix, seq), rel=1e-12)
        best = min(best, closed)
    assert best == pytest.approx(brute_force(start, waypoints, goal, cost)[0], rel=1e-12)

"""method='heuristic' and 'auto': valid orders, never worse than greedy, near the optimum."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mwnav import ordering as o
from mwnav.ordering.greedy import greedy_sequence
from mwnav.ordering.heuristic import HeuristicConfig, fast_tsp_matrix, open_path, search
from mwnav.ordering.local_search import improve
from mwnav.ordering.problem import path_cost, problem


def _instance(n, seed, size=30):
    rng = np.random.default_rng(seed)
    flat = rng.choice(size * size, n + 2, replace=False)
    cells = [(int(c // size), int(c % size)) for c in flat]
    return cells[0], cells[2:], cells[1]


@pytest.mark.parametrize("n", [13, 16, 18])
def test_heuristic_finds_the_optimum_where_exact_can_check(n):
    for seed in range(2):
        start, waypoints, goal = _instance(n, seed)
        best = o.exact(start, waypoints, goal).cost
        got = o.heuristic(start, waypoints, goal)
        assert sorted(got.order[:-1]) == sorted(waypoints) and got.order[-1] == goal
        assert got.cost == pytest.approx(best, rel=1e-3)  # fast-tsp + polish: optimal here


@pytest.mark.parametrize("n", [40, 100])
def test_heuristic_is_valid_and_far_better_than_greedy(n):
    start, waypoints, goal = _instance(n, 5)
    got = o.heuristic(start, waypoints, goal)
    assert sorted(got.order[:-1]) == sorted(waypoints) and got.order[-1] == goal
    assert got.cost == o.tour_cost(start, got.order)
    assert got.cost < 0.95 * o.greedy(start, waypoints, goal).cost


def test_asymmetric_and_inf_costs_use_the_numpy_local_search():
    start, waypoints, goal = _instance(14, 2)
    nodes = [start, *waypoints, goal]
    rng = np.random.default_rng(0)
    table = rng.uniform(1, 10, size=(16, 16))
    table[rng.random(table.shape) < 0.05] = math.inf
    index = {c: k for k, c in enumerate(nodes)}

    def cost(a, b):
        return float(table[index[a], index[b]])

    # Without restarts the search is the numpy descent from the greedy path, move for move
    # (fast-tsp, which cannot take asymmetric costs, would start it elsewhere).
    _, matrix = problem(start, waypoints, goal, cost)
    plain = search(matrix, config=HeuristicConfig(kicks=0))
    assert plain == improve(matrix, greedy_sequence(matrix)) and plain[1] > 0
    got = o.heuristic(start, waypoints, goal, cost=cost)
    best = o.exact(start, waypoints, goal, cost=cost).cost
    assert got.cost <= o.greedy(start, waypoints, goal, cost=cost).cost
    assert got.cost <= 1.15 * best  # local search: near, not guaranteed
    assert sorted(got.order[:-1]) == sorted(waypoints)


def test_local_search_moves_improve_asymmetric_paths_exactly():
    rng = np.random.default_rng(4)
    for trial in range(20):
        m = int(rng.integers(4, 12))
        matrix = rng.uniform(0, 5, size=(m, m))
        seq = [0, *(rng.permutation(m - 2) + 1).tolist(), m - 1]
        got, moves = improve(matrix, seq, kicks=3, rng=trial)
        assert got[0] == 0 and got[-1] == m - 1 and sorted(got) == list(range(m))
        assert path_cost(matrix, got) <= path_cost(matrix, seq) + 1e-12
        assert moves >= 0


def test_small_instances_are_exact():
    start, waypoints, goal = _instance(9, 1)
    assert o.heuristic(start, waypoints, goal).order == o.exact(start, waypoints, goal).order


def test_the_fast_tsp_encoding_keeps_start_and_goal_at_the_ends():
    start, waypoints, goal = _instance(25, 3)
    nodes, matrix = problem(start, waypoints, goal, "euclidean")
    dist = np.array(fast_tsp_matrix(matrix, o.greedy(start, waypoints, goal).cost))
    m = len(nodes)
    assert dist.shape == (m + 1, m + 1) and (dist == dist.T).all() and dist.max() <= 65535
    assert dist[m, 0] == dist[m, m - 1] == 0 and (dist[m, 1 : m - 1] == 65535).all()
    assert open_path([m, 0, 3, 1, 2, m - 1], m) == [0, 3, 1, 2, m - 1]
    assert open_path([1, 2, m - 1, m, 0, 3], m) == [0, 3, 1, 2, m - 1]
    assert open_path([m, 0, 1, m - 1, 2, 3], m) is None


def test_auto_is_exact_up_to_its_limit_and_heuristic_beyond():
    # What a result examined tells the methods apart: exact counts its n 2^(n-1) states, the
    # heuristic its polishing moves plus one.
    n = o.AUTO_EXACT_MAX
    start, waypoints, goal = _instance(n, 0)
    auto = o.order(start, waypoints, goal, method="auto")
    assert auto == o.exact(start, waypoints, goal) and auto.examined == n << (n - 1)
    start, waypoints, goal = _instance(n + 1, 0)
    auto = o.order(start, waypoints, goal, method="auto")
    assert auto.examined < 1000 and sorted(auto.order[:-1]) == sorted(waypoints)
    assert auto.cost <= o.greedy(start, waypoints, goal).cost


def test_heuristic_config_is_checked():
    with pytest.raises(
        ValueError, match="HeuristicConfig.seconds must be a finite real number > 0 s"
    ):
        HeuristicConfig(seconds=math.inf)
    with pytest.raises(ValueError, match="HeuristicConfig.kicks must be an int >= 0, got -1"):
        HeuristicConfig(kicks=-1)
    with pytest.raises(ValueError, match="HeuristicConfig.max_seconds"):
        HeuristicConfig(max_seconds=True)

"""OrderingPlanner with the heuristic: replans reuse the previous tour, polished at its head."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mwnav import ordering as o
from mwnav.ordering.heuristic import EXACT_BELOW, HeuristicConfig
from mwnav.ordering.local_search import apply_move, best_head_move, polish_head
from mwnav.ordering.planner import OrderingPlanner
from mwnav.ordering.problem import path_cost


def _cells(rng, count, size=30):
    flat = rng.choice(size * size, count, replace=False)
    return [(int(c // size), int(c % size)) for c in flat]


def _near(rng, cell, size=30):
    """A cell within two of ``cell``: where the robot is on its way."""
    i, j = (int(np.clip(c + rng.integers(-2, 3), 0, size - 1)) for c in cell)
    return i, j


def test_head_moves_change_the_cost_by_what_they_claim():
    rng = np.random.default_rng(0)
    for _ in range(200):
        m = int(rng.integers(4, 12))
        matrix = rng.random((m, m)) * 10  # asymmetric: reversed stretches cost differently
        seq = [0, *rng.permutation(np.arange(1, m - 1)).tolist(), m - 1]
        delta, move = best_head_move(matrix, np.asarray(seq), 3)
        if not move:
            continue
        after = apply_move(np.asarray(seq), move).tolist()
        assert sorted(after) == list(range(m)) and after[0] == 0 and after[-1] == m - 1
        assert path_cost(matrix, after) - path_cost(matrix, seq) == pytest.approx(delta)
        assert delta < 0


def test_polish_head_never_makes_a_path_worse_and_handles_inf():
    rng = np.random.default_rng(1)
    for _ in range(50):
        m = int(rng.integers(3, 15))
        matrix = rng.random((m, m))
        matrix[rng.random((m, m)) < 0.1] = math.inf
        seq = [0, *rng.permutation(np.arange(1, m - 1)).tolist(), m - 1]
        got, moves = polish_head(matrix, seq)
        assert sorted(got) == list(range(m)) and got[0] == 0 and got[-1] == m - 1
        before, after = path_cost(matrix, seq), path_cost(matrix, got)
        assert after <= before or (math.isinf(before) and math.isinf(after))
        assert moves <= m - 2


@pytest.mark.parametrize("cost", ["euclidean", "manhattan"])
def test_replans_reuse_the_tour_and_stay_within_one_percent_of_a_fresh_search(cost):
    # fast-tsp's search is bounded by wall-clock time: a longer budget for the planner's first
    # tour and for the fresh ones, so that a loaded machine does not decide the comparison
    config = HeuristicConfig(seconds=0.05)
    rng = np.random.default_rng(["euclidean", "manhattan"].index(cost))
    worst = 0.0
    for _ in range(2):
        every = _cells(rng, 32)
        remaining, goal, start = every[:30], every[30], every[31]
        planner = OrderingPlanner(method="heuristic", heuristic=config)
        calls = 0
        while len(remaining) > EXACT_BELOW:
            order = planner.next_order(start, remaining, goal, cost)
            calls += 1
            assert sorted(order[:-1]) == sorted(remaining) and order[-1] == goal
            got = o.tour_cost(start, order, cost)
            fresh = o.heuristic(start, remaining, goal, cost=cost, config=config).cost
            greedy = o.greedy(start, remaining, goal, cost=cost).cost
            assert got <= greedy + 1e-9
            worst = max(worst, got / fresh - 1)
            if calls % 3:  # the first waypoint reached: the robot starts from it
                start = order[0]
                remaining.remove(order[0])
            else:  # replanned on the way there (the map changed), same waypoints
                start = _near(rng, order[0])
        assert planner.builds == 1 and planner.reuses == calls - 1
    assert worst <= 0.01


def test_a_waypoint_left_out_of_the_middle_searches_afresh():
    rng = np.random.default_rng(3)
    every = _cells(rng, 32)
    remaining, goal, start = every[:30], every[30], every[31]
    planner = OrderingPlanner(method="heuristic")
    order = planner.next_order(start, remaining, goal)
    remaining.remove(order[10])  # given up as unreachable
    got = planner.next_order(start, remaining, goal)
    assert (planner.builds, planner.reuses) == (2, 0)
    assert o.tour_cost(start, got) <= o.greedy(start, remaining, goal).cost


def test_a_changed_cost_new_goal_or_new_waypoint_searches_afresh():
    rng = np.random.default_rng(5)
    every = _cells(rng, 30)
    waypoints, goal = every[:25], every[25]
    table = rng.random((30, 30)) + 1.0
    table = table + table.T  # symmetric: fast-tsp's search
    index = {c: k for k, c in enumerate(every)}

    def cost(a, b):
        return float(table[index[a], index[b]])

    planner = OrderingPlanner(method="heuristic")
    order = planner.next_order(every[26], waypoints, goal, cost)
    left = [c for c in waypoints if c != order[0]]  # the first reached
    order = planner.next_order(order[0], left, goal, cost)
    assert (planner.builds, planner.reuses) == (1, 1)
    table[index[left[3]], index[left[4]]] += 5.0  # the map changed between two waypoints
    planner.next_order(every[27], left, goal, cost)
    assert (planner.builds, planner.reuses) == (2, 1)
    planner.next_order(every[27], left, every[28], cost)  # another goal
    order = planner.next_order(every[27], [*left, every[29]], every[28], cost)  # a new one
    assert (planner.builds, planner.reuses) == (4, 1)
    table[index[every[26]], :] += 1.0  # only costs from a start changed: the tour holds
    planner.next_order(every[26], [*left, every[29]], every[28], cost)
    assert (planner.builds, planner.reuses) == (4, 2)


def test_auto_reuses_the_tour_beyond_the_exact_limit_then_builds_a_table():
    rng = np.random.default_rng(9)
    every = _cells(rng, o.AUTO_EXACT_MAX + 4)
    remaining, goal, start = every[: o.AUTO_EXACT_MAX + 2], every[-2], every[-1]
    planner = OrderingPlanner()  # auto
    for _ in range(3):
        order = planner.next_order(start, remaining, goal)
        start = order[0]
        remaining.remove(start)
    assert (planner.builds, planner.reuses) == (2, 1)  # tour, reused tour, then a table


def test_the_benchmark_row_reports_reuses_and_gaps():
    from mwnav.benchmarks.ordering import measure_heuristic_replans

    # 16, 15, 14, 14 (on the way), 13 waypoints: one search, four reuses
    fresh_ms, ours_ms, worst, mean, builds, reuses = measure_heuristic_replans(16, seed=0)
    assert (builds, reuses) == (1, 4) and fresh_ms > 0 and ours_ms > 0
    assert mean <= worst <= 1.0


def test_the_planners_heuristic_settings_are_checked():
    with pytest.raises(TypeError, match="heuristic must be a HeuristicConfig, got 0.05"):
        OrderingPlanner(heuristic=0.05)

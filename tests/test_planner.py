"""OrderingPlanner: table reuse across replans equals exact from scratch; rebuilt on a change."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mwnav import ordering as o
from mwnav.ordering.planner import OrderingPlanner


def _cells(rng, count, size=12):
    flat = rng.choice(size * size, count, replace=False)
    return [(int(c // size), int(c % size)) for c in flat]


def _table_cost(cells, seed, levels=4):
    """A callable cost over ``cells`` with ties and some inf, and the table to change it."""
    rng = np.random.default_rng(seed)
    table = rng.integers(1, levels + 1, size=(len(cells), len(cells))).astype(float)
    table[rng.random(table.shape) < 0.1] = math.inf
    index = {c: k for k, c in enumerate(cells)}
    return table, lambda a, b: float(table[index[a], index[b]])


@pytest.mark.parametrize("kind", ["euclidean", "manhattan", "callable"])
def test_replans_reuse_the_table_and_equal_exact_from_scratch(kind):
    rng = np.random.default_rng(["euclidean", "manhattan", "callable"].index(kind))
    for _ in range(4):
        n = int(rng.integers(3, 10))
        every = _cells(rng, n + 8)
        waypoints, goal, starts = every[:n], every[n], every[n + 1 :]
        cost = _table_cost(every, int(rng.integers(1 << 30)))[1] if kind == "callable" else kind
        planner = OrderingPlanner(method="exact")
        remaining = list(waypoints)
        for k, start in enumerate(starts):
            got = planner.next_order(start, remaining, goal, cost)
            assert got == o.order_waypoints(start, remaining, goal, method="exact", cost=cost)
            if len(remaining) > 1 and k % 2:
                remaining.pop(int(rng.integers(len(remaining))))  # a waypoint reached
        assert planner.builds == 1 and planner.reuses == len(starts) - 1


def test_a_changed_cost_rebuilds_the_table():
    rng = np.random.default_rng(7)
    every = _cells(rng, 10)
    waypoints, goal = every[:7], every[7]
    table, cost = _table_cost(every, 3)
    planner = OrderingPlanner(method="exact")
    planner.next_order(every[8], waypoints, goal, cost)
    planner.next_order(every[9], waypoints, goal, cost)
    assert (planner.builds, planner.reuses) == (1, 1)
    table[2, 4] = 7.5  # a leg between two waypoints got longer (the map changed)
    got = planner.next_order(every[9], waypoints, goal, cost)
    assert planner.builds == 2 and got == o.order_waypoints(every[9], waypoints, goal, cost=cost)
    table[5, 7] = 9.0  # the way from a waypoint to the goal got longer
    got = planner.next_order(every[8], waypoints[1:], goal, cost)
    assert planner.builds == 3
    assert got == o.order_waypoints(every[8], waypoints[1:], goal, cost=cost)
    table[8, :] = 1.0  # only the costs from the start changed: no rebuild
    planner.next_order(every[8], waypoints[1:], goal, cost)
    assert planner.builds == 3


def test_a_new_goal_new_waypoint_or_new_order_rebuilds():
    waypoints, goal = [(1, 0), (2, 0), (3, 0), (4, 1)], (5, 5)
    planner = OrderingPlanner(method="exact")
    planner.next_order((0, 0), waypoints, goal)
    planner.next_order((0, 0), waypoints, (6, 6))
    planner.next_order((0, 0), [*waypoints, (7, 7)], (6, 6))
    reordered = list(reversed(waypoints))  # ties go to the first given: a different tie-break
    assert planner.next_order((0, 0), reordered, (6, 6)) == o.order_waypoints(
        (0, 0), reordered, (6, 6)
    )
    assert planner.builds == 4 and planner.reuses == 0


@pytest.mark.parametrize("method", ["greedy", "best_cost", "heuristic"])
def test_methods_without_a_table_call_order_waypoints(method):
    planner = OrderingPlanner(method=method)
    waypoints, goal = [(5, 0), (1, 0), (2, 0), (7, 1)], (9, 0)
    got = planner.next_order((0, 0), waypoints, goal, "euclidean")
    assert got == o.order_waypoints((0, 0), waypoints, goal, method=method)
    assert planner.builds == planner.reuses == 0


def test_probabilistic_and_auto():
    waypoints, goal = [(5, 0), (1, 0), (2, 0), (7, 1)], (9, 0)
    planner = OrderingPlanner(method="probabilistic", gamma=1, rng=3)
    assert planner.next_order((0, 0), waypoints, goal) == o.order_waypoints((0, 0), waypoints, goal)
    auto = OrderingPlanner()  # auto: a table while exact is fast
    auto.next_order((0, 0), waypoints, goal)
    auto.next_order((1, 1), waypoints[1:], goal)
    assert (auto.builds, auto.reuses) == (1, 1)
    many = [(i, j) for i in range(1, 9) for j in range(0, 6, 2)][: o.AUTO_EXACT_MAX + 2]
    assert len(many) == o.AUTO_EXACT_MAX + 2
    assert sorted(auto.next_order((0, 0), many, goal)[:-1]) == sorted(many)  # the heuristic
    assert auto.builds == 2  # a table, then a heuristic tour


def test_arguments_are_checked():
    with pytest.raises(ValueError, match="unknown method 'fast'"):
        OrderingPlanner(method="fast")
    with pytest.raises(ValueError, match="gamma must be a finite real number >= 1"):
        OrderingPlanner(gamma=0.5)
    planner = OrderingPlanner()
    with pytest.raises(TypeError, match=r"remaining\[1\] must be a pair of ints"):
        planner.next_order((0, 0), [(1, 1), (2.5, 1)], (3, 3))
    with pytest.raises(TypeError, match="start must be a pair of ints"):
        planner.next_order((0, True), [(1, 1)], (3, 3))
    with pytest.raises(ValueError, match="unknown cost 'crow'"):
        planner.next_order((0, 0), [(1, 1)], (3, 3), "crow")
    assert planner.next_order((0, 0), [], (3, 3)) == [(3, 3)]

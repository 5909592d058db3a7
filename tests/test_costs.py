"""Grid-step (hops) costs of the ordering experiments against networkx and the other costs."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest

from mwnav import ordering
from mwnav.experiments import costs, fig7, table2
from mwnav.world import GridWorld


def _graph(world: GridWorld) -> nx.Graph:
    free = [
        (i, j)
        for i in range(world.size)
        for j in range(world.size)
        if (i, j) not in world.obstacles
    ]
    g = nx.Graph()
    g.add_nodes_from(free)
    for i, j in free:
        for nxt in ((i + 1, j), (i, j + 1)):
            if nxt in g:
                g.add_edge((i, j), nxt)
    return g


@pytest.mark.parametrize("seed", range(6))
def test_grid_steps_equal_networkx_shortest_paths(seed):
    world = GridWorld.random(seed, n_waypoints=6)
    lengths = nx.single_source_shortest_path_length(_graph(world), world.start)
    steps = costs.grid_steps(world, world.start)
    for i in range(world.size):
        for j in range(world.size):
            assert steps[i, j] == lengths.get((i, j), np.inf)


def test_hops_are_at_least_manhattan_and_symmetric():
    world = table2.world(10, 4)
    nodes = [world.start, *world.waypoints, world.goal]
    hops = costs.cost_matrix(nodes, "hops", world)
    manhattan = costs.cost_matrix(nodes, "manhattan")
    assert np.all(hops >= manhattan) and np.any(hops > manhattan)  # obstacles force detours
    assert np.array_equal(hops, hops.T)
    lookup = costs.ordering_cost("hops", world)
    assert all(lookup(a, b) == hops[x, y] for x, a in enumerate(nodes) for y, b in enumerate(nodes))


def test_hops_need_the_world_and_names_are_checked():
    with pytest.raises(ValueError, match="pass world="):
        costs.cost_matrix([(0, 0), (1, 1)], "hops")
    with pytest.raises(ValueError, match="unknown cost 'taxi'"):
        costs.ordering_cost("taxi", GridWorld.random(0, n_waypoints=2))


def test_a_blocked_source_reaches_nothing():
    world = GridWorld(3, (0, 0), (2, 2), [], [(1, 1)])
    assert np.all(np.isinf(costs.grid_steps(world, (1, 1))))


@pytest.mark.parametrize("seed", [0, 3])
def test_exact_equals_best_cost_and_fig7_sample_with_hops(seed):
    world = table2.world(9, seed)
    start, wps, goal = world.start, list(world.waypoints), world.goal
    lookup = costs.ordering_cost("hops", world)
    best = ordering.exact(start, wps, goal, cost=lookup)
    assert ordering.best_cost(start, wps, goal, cost=lookup).cost == best.cost
    result = ordering.probabilistic(start, wps, goal, cost=lookup, gamma=2.0, rng=7)
    hits, examined, cheapest = fig7.count_optimal(
        start, wps, goal, gamma=2.0, rng=7, optimum=best.cost, cost="hops", world=world
    )
    assert examined == result.examined and cheapest == result.cost
    assert (hits > 0) == (result.cost == best.cost)
    whole, _, _ = fig7.count_optimal(
        start, wps, goal, gamma=1.0, rng=0, optimum=best.cost, cost="hops", world=world
    )
    assert whole >= 1

"""Hop distances and connectivity from scipy: the same numbers as networkx on the same graph."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest

from mwnav.mapping import KnownMap
from mwnav.mapping.grid_search import free_adjacency, free_components, hop_distances


@pytest.mark.parametrize("seed", range(5))
def test_hops_and_components_equal_networkx_breadth_first_search(seed):
    rng = np.random.default_rng(seed)
    size = int(rng.integers(5, 25))
    blocked = rng.random((size, size)) < rng.uniform(0.2, 0.5)
    graph = nx.grid_2d_graph(size, size)
    graph.remove_nodes_from(zip(*np.nonzero(blocked), strict=True))
    labels = free_components(blocked)
    adjacency = free_adjacency(blocked)
    sources = [c for c in graph if rng.random() < 0.2][:6]
    hops = hop_distances(adjacency, [i * size + j for i, j in sources])
    for k, source in enumerate(sources):
        expected = nx.single_source_shortest_path_length(graph, source)
        for i in range(size):
            for j in range(size):
                got = hops[k, i * size + j]
                if (i, j) in expected:
                    assert got == expected[(i, j)]
                    assert labels[i, j] == labels[source] != 0
                else:
                    assert np.isinf(got)
                    assert labels[i, j] != labels[source]
    assert not labels[blocked].any()


def test_known_map_costs_and_reachability_follow_the_map():
    m = KnownMap(6, protected=[(0, 0), (5, 5)])
    assert m.path_length((0, 0), (5, 5)) == 10.0 and m.is_reachable((0, 0), (5, 5))
    m.block([(0, 1), (1, 1), (2, 1), (3, 1), (4, 1)])  # a wall with a gap at (5, 1)
    assert m.path_length((0, 0), (0, 2)) == 12.0  # around through the gap
    m.block([(5, 1)])
    assert not m.is_reachable((0, 0), (5, 5)) and m.is_reachable((0, 0), (4, 0))
    assert m.path_cost()((0, 0), (5, 5)) == float("inf")
    assert m.is_reachable((1, 1), (1, 1)) and not m.is_reachable((0, 0), (1, 1))
    assert not m.is_reachable((0, 0), (9, 9))  # off the grid

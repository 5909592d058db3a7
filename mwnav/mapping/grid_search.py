"""Connectivity and hop distances on the free cells of a grid, in compiled code (scipy).

The known map's graph (:attr:`mwnav.mapping.KnownMap.graph`) is a networkx graph, which is the
clearest way to show A* and to draw the map. Two questions the navigator asks on every replan,
though, need the whole graph at once: *can the robot still reach this waypoint?* and *how many
grid steps from here to each waypoint?* A breadth-first search in Python over a 200 x 200 grid
(40 000 cells) takes about half a second; scipy answers the first with a labelling of the free
cells' connected components (:func:`scipy.ndimage.label`) and the second with a breadth-first
search in C over a sparse adjacency matrix (:func:`scipy.sparse.csgraph.shortest_path`), in
milliseconds. Both are exact: hop counts are integers, the same numbers networkx finds.

Cell ``(i, j)`` of a ``size x size`` grid is node ``i * size + j``. :class:`NoPath` is the error
of a search that finds no way between two cells.

Examples
--------
>>> blocked = np.zeros((3, 3), dtype=bool)
>>> blocked[1, :2] = True  # a wall with a gap at (1, 2)
>>> labels = free_components(blocked)
>>> bool(labels[0, 0] == labels[2, 0])
True
>>> hops = hop_distances(free_adjacency(blocked), [0])  # from cell (0, 0)
>>> float(hops.reshape(3, 3)[2, 0])
6.0
"""

from __future__ import annotations

from collections.abc import Sequence

import networkx as nx
import numpy as np
from scipy import ndimage, sparse
from scipy.sparse import csgraph

from mwnav.interfaces import Cell

__all__ = ["NoPath", "free_adjacency", "free_components", "hop_distances"]

# 4-connectivity: a cell's neighbours share an edge with it, as in the known map's graph.
_FOUR = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]])


class NoPath(nx.NetworkXNoPath):
    """No path between two cells on the known map.

    Attributes
    ----------
    source, target : tuple of int
        The two cells.
    """

    def __init__(self, source: Cell, target: Cell, reason: str | None = None) -> None:
        self.source = source
        self.target = target
        if reason is None:
            reason = (
                f"the target {target} is walled in on the known map (blocked cells cut it off "
                f"from {source})"
            )
        super().__init__(f"no path from cell {source} to cell {target}: {reason}")


def free_components(blocked: np.ndarray) -> np.ndarray:
    """Labels of the free cells' 4-connected components (``0`` on blocked cells).

    Two free cells are joined by a path of free cells exactly when their labels are equal.
    """
    labels, _ = ndimage.label(~blocked, structure=_FOUR)
    return labels


def free_adjacency(blocked: np.ndarray) -> sparse.csr_matrix:
    """The 4-neighbour graph of the free cells as a symmetric sparse matrix of ones."""
    size_i, size_j = blocked.shape
    free = ~blocked
    node = np.arange(size_i * size_j).reshape(size_i, size_j)
    # An edge joins two free neighbours: below one another (i, i + 1) or side by side (j, j + 1).
    down = free[:-1, :] & free[1:, :]
    right = free[:, :-1] & free[:, 1:]
    a = np.concatenate([node[:-1, :][down], node[:, :-1][right]])
    b = np.concatenate([node[1:, :][down], node[:, 1:][right]])
    ones = np.ones(2 * a.size)
    n = size_i * size_j
    return sparse.csr_matrix((ones, (np.r_[a, b], np.r_[b, a])), shape=(n, n))


def hop_distances(adjacency: sparse.csr_matrix, sources: Sequence[int]) -> np.ndarray:
    """Grid steps from each source node to every node, ``inf`` where no path; shape (S, n).

    A single source gives shape (n,).
    """
    return csgraph.shortest_path(adjacency, unweighted=True, directed=False, indices=sources)

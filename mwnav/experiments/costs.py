"""The distances between waypoints that the ordering experiments can rank tours by.

Three readings of the paper's "distance between nodes":

- ``"euclidean"``: the straight line between cell indices, as eq. 1-2 write it;
- ``"manhattan"``: ``|di| + |dj|``, the grid distance with no obstacles;
- ``"hops"``: the minimal number of 4-connected grid steps between two cells on the world's
  *true* obstacle map, found by breadth-first search. Section IV defines the distance between
  nodes as the minimal number of edges on the grid graph, and the authors' code ranks
  waypoints by the length of A* paths on the obstacle map; on a 4-connected unit grid both are
  this number.

The experiments may read the ground truth (they score orderings, they do not navigate); the
navigator never does: it ranks on what its LiDAR has mapped.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Sequence

import numpy as np

from mwnav.interfaces import Cell
from mwnav.ordering.problem import COSTS as ORDERING_COSTS
from mwnav.world import GridWorld

__all__ = ["COSTS", "grid_steps", "cost_matrix", "ordering_cost"]

COSTS = (*ORDERING_COSTS, "hops")  # the ordering's costs, and grid steps on the true map


def grid_steps(world: GridWorld, source: Cell) -> np.ndarray:
    """Grid steps from ``source`` to every cell of ``world`` (inf: blocked or cut off).

    Parameters
    ----------
    world : GridWorld
        Its obstacles are the true ones.
    source : (int, int)
        A free cell.

    Examples
    --------
    >>> import mwnav
    >>> from mwnav.experiments.costs import grid_steps
    >>> wall = mwnav.GridWorld(3, (0, 0), (2, 0), [], [(1, 0), (1, 1)])
    >>> int(grid_steps(wall, (0, 0))[2, 0])  # around the wall: up, across, down
    6
    """
    size = world.size
    steps = np.full((size, size), np.inf)
    if source in world.obstacles:
        return steps
    steps[source] = 0
    queue = deque([source])
    while queue:
        i, j = queue.popleft()
        for a, b in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
            if 0 <= a < size and 0 <= b < size and steps[a, b] == np.inf:
                if (a, b) not in world.obstacles:
                    steps[a, b] = steps[i, j] + 1
                    queue.append((a, b))
    return steps


def cost_matrix(nodes: Sequence[Cell], cost: str, world: GridWorld | None = None) -> np.ndarray:
    """``C[a, b]``: the distance from ``nodes[a]`` to ``nodes[b]`` under ``cost``.

    ``world`` is needed only for ``"hops"`` (its obstacles block steps).

    Examples
    --------
    >>> import mwnav
    >>> from mwnav.experiments.costs import COSTS, cost_matrix
    >>> wall = mwnav.GridWorld(3, (0, 0), (2, 0), [], [(1, 0), (1, 1)])
    >>> [cost_matrix([(0, 0), (2, 0)], c, wall)[0, 1] for c in COSTS]
    [np.float64(2.0), np.float64(2.0), np.float64(6.0)]
    """
    pts = np.array(nodes, dtype=float).reshape(-1, 2)
    d = pts[:, None, :] - pts[None, :, :]
    if cost == "euclidean":
        return np.hypot(d[..., 0], d[..., 1])
    if cost == "manhattan":
        return np.abs(d).sum(axis=-1)
    if cost == "hops":
        if world is None:
            raise ValueError("cost 'hops' counts steps on a world's obstacle map: pass world=")
        rows = [grid_steps(world, tuple(a)) for a in nodes]
        return np.array([[row[tuple(b)] for b in nodes] for row in rows])
    raise ValueError(f"unknown cost {cost!r}: choose one of {COSTS}")


def ordering_cost(cost: str, world: GridWorld) -> str | Callable[[Cell, Cell], float]:
    """What :mod:`mwnav.ordering` takes as ``cost=``: the name, or a lookup for ``"hops"``.

    For hops the steps from the start and from every waypoint are found once (one BFS each);
    the returned function looks pairs up, so timing an ordering call does not time the BFS.

    Examples
    --------
    >>> import mwnav
    >>> from mwnav.experiments.costs import ordering_cost
    >>> world = mwnav.GridWorld.random(0, n_waypoints=4)
    >>> steps = ordering_cost("hops", world)
    >>> steps(world.start, world.goal) >= 18  # at least the Manhattan distance of a 10x10 grid
    True
    """
    if cost in ORDERING_COSTS:
        return cost
    if cost != "hops":
        raise ValueError(f"unknown cost {cost!r}: choose one of {COSTS}")
    sources = [world.start, *world.waypoints]
    table = {s: grid_steps(world, s) for s in sources}

    def steps(a: Cell, b: Cell) -> float:
        if a not in table:  # a cell the world did not name (e.g. the goal as a source)
            table[a] = grid_steps(world, a)
        return float(table[a][b])

    return steps

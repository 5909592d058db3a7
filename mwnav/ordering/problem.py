"""What every ordering method shares: argument checks, the cost matrix, tour costs and ties.

An instance is a start, intermediate waypoints and a goal, all grid cells (pairs of ints,
checked by :func:`mwnav.interfaces.as_cell`), and a cost: ``"euclidean"``, ``"manhattan"`` or a
callable ``cost(a, b) -> float`` (``inf`` for no path, never nan). Nodes are numbered start 0,
waypoints ``1..n`` in input order, goal ``n + 1``; ``C[a, b]`` is the cost from node a to b.

Ties: costs within ``TIE_TOL * max(1, |cost|)`` are equal, and among equal orders the one that
comes first lexicographically in the indices of the waypoints (as given) wins, in every exact
method. Costs of an order are always summed from the start to the goal, so a result's ``cost``
equals :func:`tour_cost` of its order exactly.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np

from mwnav.interfaces import Cell, as_cell
from mwnav.ordering.permutations import check_gamma

__all__ = [
    "COSTS",
    "TIE_TOL",
    "Cost",
    "OrderResult",
    "check_gamma",
    "cost_matrix",
    "path_cost",
    "problem",
    "tour_cost",
]

Cost = str | Callable[[Cell, Cell], float]
COSTS = ("euclidean", "manhattan")
TIE_TOL = 1e-9


@dataclass(frozen=True)
class OrderResult:
    """An order (waypoints in visiting order, then the goal), its cost and the work it took.

    ``examined`` counts complete orders costed (greedy 1, best_cost n!, probabilistic
    ``ceil(n!/gamma)``, heuristic the local-search moves evaluated); for ``exact`` it counts the
    dynamic programme's states, ``n * 2^(n-1)``.
    """

    order: list[Cell]
    cost: float
    examined: int


def check_cost(cost: object) -> Cost:
    """``cost`` if it is one of :data:`COSTS` or a callable, else a ValueError naming both."""
    if isinstance(cost, str):
        if cost not in COSTS:
            raise ValueError(
                f"unknown cost {cost!r}: choose 'euclidean', 'manhattan' or a callable cost(a, b)"
            )
        return cost
    if not callable(cost):
        raise ValueError(
            f"cost must be 'euclidean', 'manhattan' or a callable cost(a, b), got {cost!r}"
        )
    return cost


def cells(waypoints: object, name: str = "waypoints") -> list[Cell]:
    """Each element of ``waypoints`` checked as a cell named ``waypoints[k]``."""
    if isinstance(waypoints, str | bytes) or not isinstance(waypoints, Iterable):
        raise TypeError(f"{name} must be a sequence of cells (i, j), got {waypoints!r}")
    return [as_cell(w, name=f"{name}[{k}]") for k, w in enumerate(waypoints)]


def pair_cost(cost: Callable[[Cell, Cell], float], a: Cell, b: Cell) -> float:
    """``cost(a, b)`` as a float; nan is refused (inf means no path)."""
    value = float(cost(a, b))
    if math.isnan(value):
        raise ValueError(f"cost({a}, {b}) returned nan: return inf for no path")
    return value


def cost_matrix(nodes: list[Cell], cost: Cost) -> np.ndarray:
    """``C[a, b]`` = cost from node a to node b (node 0 the start, the last the goal).

    A callable is called only for the pairs a tour can use: never into the start, never out of
    the goal, never from a node to itself (O(n^2) calls); the others are inf.
    """
    cost = check_cost(cost)
    if isinstance(cost, str):
        pts = np.array(nodes, dtype=np.float64).reshape(-1, 2)
        d = pts[:, None, :] - pts[None, :, :]
        if cost == "euclidean":
            return np.hypot(d[..., 0], d[..., 1])
        return np.abs(d[..., 0]) + np.abs(d[..., 1])
    m = len(nodes)
    matrix = np.full((m, m), np.inf)
    for a in range(m - 1):
        for b in range(1, m):
            if a != b:
                matrix[a, b] = pair_cost(cost, nodes[a], nodes[b])
    return matrix


def problem(
    start: object, waypoints: object, goal: object, cost: object
) -> tuple[list[Cell], np.ndarray]:
    """The checked nodes ``[start, *waypoints, goal]`` and their cost matrix."""
    nodes = [as_cell(start, name="start"), *cells(waypoints), as_cell(goal, name="goal")]
    return nodes, cost_matrix(nodes, cost)


def path_cost(matrix: np.ndarray, seq: list[int]) -> float:
    """Cost of the node sequence ``seq``, summed from its first node to its last."""
    total = 0.0  # summed start to goal, the same way every method sums
    for a, b in itertools.pairwise(seq):
        total += float(matrix[a, b])
    return total


def tol(best: float) -> float:
    return TIE_TOL * max(1.0, abs(best))


def improves(cost: float, best: float) -> bool:
    return cost < best if math.isinf(best) else cost < best - tol(best)


def ties(cost: float, best: float) -> bool:
    return cost == best if math.isinf(best) else abs(cost - best) <= tol(best)


def first_within(values: np.ndarray, best: float) -> int:
    """Index of the first value tied with ``best`` (the lexicographically first among ties)."""
    near = values == best if math.isinf(best) else values <= best + tol(best)
    return int(np.argmax(near))


def single(nodes: list[Cell], matrix: np.ndarray) -> OrderResult:
    """The result without intermediate waypoints: straight to the goal."""
    return OrderResult([nodes[-1]], float(matrix[0, -1]), 1)


def result(nodes: list[Cell], matrix: np.ndarray, seq: list[int], examined: int) -> OrderResult:
    """The result of visiting the waypoints ``seq`` (indices 1..n) from the start to the goal."""
    full = [0, *seq, len(nodes) - 1]
    return OrderResult([nodes[i] for i in full[1:]], path_cost(matrix, full), examined)


def tour_cost(start: Cell, order: Iterable[Cell], cost: Cost = "euclidean") -> float:
    """Cost of driving from ``start`` through ``order`` (waypoints, then the goal).

    Parameters
    ----------
    start : Cell
        Where the robot is.
    order : iterable of Cell
        The cells in visiting order, the goal last.
    cost : "euclidean", "manhattan" or callable ``cost(a, b) -> float``
        The cost of one leg; a callable returns inf for no path (never nan).

    Examples
    --------
    >>> mwnav.tour_cost((0, 0), [(3, 4), (3, 0)])
    9.0
    >>> mwnav.tour_cost((0, 0), [(3, 4)], cost="manhattan")
    7.0
    >>> mwnav.tour_cost((0, 0), [(3.0, 4)])
    Traceback (most recent call last):
    ...
    TypeError: order[0] must be a pair of ints (i, j), got (3.0, 4): 3.0 is a float
    """
    path = [as_cell(start, name="start"), *cells(order, "order")]
    cost = check_cost(cost)
    if isinstance(cost, str):
        return path_cost(cost_matrix(path, cost), list(range(len(path))))
    total = 0.0
    for a, b in itertools.pairwise(path):
        total += pair_cost(cost, a, b)
    return total

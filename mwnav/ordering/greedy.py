"""Eq. 1, the greedy order: from where the robot is, always the nearest remaining waypoint.

One order is built, in O(n^2); it is often well above the optimum (10-30 % on the paper's
worlds), and is the starting tour of :mod:`mwnav.ordering.heuristic`.
"""

from __future__ import annotations

from collections.abc import Iterable

from mwnav.interfaces import Cell
from mwnav.ordering.problem import Cost, OrderResult, path_cost, problem, ties

__all__ = ["greedy", "greedy_sequence"]


def greedy_sequence(matrix) -> list[int]:
    """Node indices start, nearest-first waypoints, goal, for the cost matrix ``matrix``."""
    m = len(matrix)
    left, seq, costs = list(range(1, m - 1)), [0], matrix.tolist()
    while left:
        row = [costs[seq[-1]][a] for a in left]
        nearest = min(row)
        seq.append(left.pop(next(k for k, c in enumerate(row) if ties(c, nearest))))
    seq.append(m - 1)
    return seq


def greedy(
    start: Cell, waypoints: Iterable[Cell], goal: Cell, *, cost: Cost = "euclidean"
) -> OrderResult:
    """Eq. 1: from the current point, always the nearest remaining waypoint; the goal last.

    Ties go to the waypoint first in ``waypoints``.

    Examples
    --------
    >>> mwnav.ordering.greedy((0, 0), [(5, 0), (1, 0), (2, 0)], (9, 0)).order
    [(1, 0), (2, 0), (5, 0), (9, 0)]
    """
    nodes, matrix = problem(start, waypoints, goal, cost)
    seq = greedy_sequence(matrix)
    return OrderResult([nodes[i] for i in seq[1:]], path_cost(matrix, seq), 1)

"""Eq. 2, the paper's best-cost planner: the cheapest of all n! orders, streamed.

Prefixes come from ``itertools.permutations`` one at a time; for each, the orders of the
remaining (at most 8) waypoints are costed as one numpy block of 8! = 40320 orders. So memory
stays O(n) instead of the paper's list of n! orders (72.5 GB at 14 waypoints); time is O(n!).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable
from functools import lru_cache

import numpy as np

from mwnav.interfaces import Cell
from mwnav.ordering.problem import Cost, OrderResult, first_within, improves, problem, single

__all__ = ["best_cost"]

_SUFFIX = 8  # the last 8 places as one numpy block: 8! orders, 2.6 MB of indices


@lru_cache(maxsize=_SUFFIX)
def _suffix_table(size: int) -> tuple[np.ndarray, list[np.ndarray]]:
    """All orders of ``range(size)`` in lexicographic order, and flat indices of their steps."""
    table = np.array(list(itertools.permutations(range(size))), dtype=np.intp).reshape(-1, size)
    steps = [table[:, k] * size + table[:, k + 1] for k in range(size - 1)]
    for array in (table, *steps):
        array.flags.writeable = False
    return table, steps


def best_cost(
    start: Cell, waypoints: Iterable[Cell], goal: Cell, *, cost: Cost = "euclidean"
) -> OrderResult:
    """Eq. 2, the paper's best-cost path: the cheapest of all n! orders, streamed.

    Among tied orders the lexicographically first (in the indices of ``waypoints``) wins.

    Examples
    --------
    >>> mwnav.ordering.best_cost((0, 0), [(5, 0), (1, 0), (2, 0)], (9, 0))
    OrderResult(order=[(1, 0), (2, 0), (5, 0), (9, 0)], cost=9.0, examined=6)
    """
    nodes, matrix = problem(start, waypoints, goal, cost)
    n, goal_i = len(nodes) - 2, len(nodes) - 1
    if n == 0:
        return single(nodes, matrix)
    size = min(n, _SUFFIX)
    table, steps = _suffix_table(size)
    acc, tmp = np.empty(len(table)), np.empty(len(table))
    best, best_seq, everyone = math.inf, None, set(range(1, n + 1))
    for prefix in itertools.permutations(range(1, n + 1), n - size):
        head, last = 0.0, 0
        for a in prefix:
            head += float(matrix[last, a])
            last = a
        rest = np.array(sorted(everyone.difference(prefix)))
        sub = matrix[np.ix_(rest, rest)].ravel()
        np.take(matrix[last, rest], table[:, 0], out=acc, mode="clip")
        acc += head
        for step in steps:
            np.take(sub, step, out=tmp, mode="clip")
            acc += tmp
        np.take(matrix[rest, goal_i], table[:, -1], out=tmp, mode="clip")
        acc += tmp
        low = float(acc.min())
        if best_seq is None or improves(low, best):  # later prefixes lose ties: lexicographic
            k = first_within(acc, low)
            best, best_seq = float(acc[k]), [*prefix, *rest[table[k]].tolist()]
    order = [nodes[i] for i in best_seq] + [nodes[goal_i]]
    return OrderResult(order, best, math.factorial(n))

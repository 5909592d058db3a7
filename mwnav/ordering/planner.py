"""Replanning the order as the robot moves, without re-solving Held-Karp from scratch.

The exact solver's table holds ``g[j, S]``: the cheapest way from waypoint j through the set S
to the goal, for *every* subset S, computed backwards from the goal. So when the robot replans
from a new start s with the waypoints R still to visit, the best order begins with the j in R
that minimises ``c(s, j) + g[j, R]``, and so on: O(n^2) work and no new table, as long as the
costs among the waypoints and to the goal are the ones the table was built from. Only the costs
from the new start change, and they are not in the table.

:class:`OrderingPlanner` keeps that table between calls, compares the current costs among the
remaining waypoints and the goal with the ones it was built from (exactly, inf included), and
rebuilds only when one differs, when the goal changes, or when a waypoint that the table does
not hold appears. Methods without a table (greedy, best_cost, probabilistic, heuristic) simply
call :func:`~mwnav.ordering.order_waypoints`.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from mwnav.interfaces import Cell, as_cell
from mwnav.ordering import held_karp
from mwnav.ordering.exact import check_size
from mwnav.ordering.methods import AUTO_EXACT_MAX, check_method, order_waypoints
from mwnav.ordering.problem import TIE_TOL, Cost, cells, check_cost, check_gamma, cost_matrix

__all__ = ["OrderingPlanner"]


class OrderingPlanner:
    """The next order of the remaining waypoints, reusing the exact solver's table.

    Parameters
    ----------
    method : str
        As for :func:`~mwnav.ordering.order_waypoints`. ``"exact"`` always keeps a table;
        ``"auto"`` keeps one while at most :data:`~mwnav.ordering.methods.AUTO_EXACT_MAX`
        waypoints remain, and uses the heuristic beyond.
    gamma, rng
        As for :func:`~mwnav.ordering.order_waypoints` (the probabilistic method's).

    Attributes
    ----------
    builds, reuses : int
        How many calls built a new table, and how many read an existing one.

    Examples
    --------
    >>> from mwnav.ordering.planner import OrderingPlanner
    >>> planner = OrderingPlanner(method="exact")
    >>> wps = [(5, 0), (1, 0), (2, 0), (7, 1)]
    >>> planner.next_order((0, 0), wps, (9, 0), "euclidean")
    [(1, 0), (2, 0), (5, 0), (7, 1), (9, 0)]
    >>> planner.next_order((1, 1), [(5, 0), (2, 0), (7, 1)], (9, 0), "euclidean")
    [(2, 0), (5, 0), (7, 1), (9, 0)]
    >>> planner.builds, planner.reuses
    (1, 1)
    """

    def __init__(
        self,
        *,
        method: str = "auto",
        gamma: float = 2.0,
        rng: np.random.Generator | int | None = None,
    ) -> None:
        self.method = check_method(method)
        self.gamma = check_gamma(gamma)
        self.rng = rng
        self.builds = self.reuses = 0
        self._table: held_karp.Table | None = None
        self._waypoints: list[Cell] = []
        self._goal: Cell | None = None

    def _uses_table(self, n: int) -> bool:
        return self.method == "exact" or (self.method == "auto" and n <= AUTO_EXACT_MAX)

    def next_order(
        self, start: Cell, remaining: Iterable[Cell], goal: Cell, cost: Cost = "euclidean"
    ) -> list[Cell]:
        """The remaining waypoints in visiting order from ``start``, then the goal.

        Parameters
        ----------
        start : Cell
            Where the robot is now.
        remaining : iterable of Cell
            The waypoints still to visit; ties go to the order first in this sequence.
        goal : Cell
            The last cell.
        cost : "euclidean", "manhattan" or callable ``cost(a, b) -> float``
            The cost of one leg, for example the known map's shortest-path length (inf: no
            path). A callable is called for every pair of remaining waypoints and the goal on
            each call (that is how a changed cost is noticed), and from the start to each.

        Returns
        -------
        list of Cell
            The same order as ``order_waypoints(start, remaining, goal, method=..., cost=cost)``.
        """
        start, goal = as_cell(start, name="start"), as_cell(goal, name="goal")
        remaining, cost = cells(remaining, "remaining"), check_cost(cost)
        n = len(remaining)
        if n == 0 or not self._uses_table(n):
            return order_waypoints(
                start,
                remaining,
                goal,
                method=self.method,
                cost=cost,
                gamma=self.gamma,
                rng=self.rng,
            )
        check_size(n)
        matrix = cost_matrix([start, *remaining, goal], cost)
        inner, last = matrix[1:-1, 1:-1], matrix[1:-1, -1]
        index = self._index(remaining, goal)
        table = self._table
        if index is not None and table is not None:
            same = np.array_equal(table.inner[np.ix_(index, index)], inner) and np.array_equal(
                table.last[index], last
            )
            if not same:
                index = None
        if index is None or table is None:
            table = self._table = held_karp.build(inner, last)
            self._waypoints, self._goal, index = remaining, goal, list(range(n))
            self.builds += 1
        else:
            self.reuses += 1
        first = np.full(len(self._waypoints), np.inf)
        first[index] = matrix[0, 1:-1]
        seq = held_karp.walk(table, first, index, tie_tol=TIE_TOL)
        return [self._waypoints[a] for a in seq] + [goal]

    def _index(self, remaining: list[Cell], goal: Cell) -> list[int] | None:
        """The table's indices of ``remaining``, if it holds them in this relative order."""
        if self._table is None or goal != self._goal:
            return None
        where = {c: k for k, c in enumerate(self._waypoints)}
        if len(where) != len(self._waypoints) or any(c not in where for c in remaining):
            return None
        index = [where[c] for c in remaining]
        if len(set(index)) != len(index) or index != sorted(index):
            return None  # another order of the same waypoints decides ties differently
        return index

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
not hold appears.

The heuristic (``"heuristic"``, and ``"auto"`` beyond the exact limit) reuses its previous tour
the same way: while the costs among the remaining waypoints and the goal are unchanged (always
so for Euclidean and Manhattan costs), the previous tour without the waypoints already visited
(its first ones) is still a near-optimal completion, so the planner starts from it and polishes
only the moves at the new start's edge (:func:`~mwnav.ordering.local_search.polish_head`, O(n)
per move, 0.1-0.3 ms at 50 waypoints) instead of a new 15 ms search. It searches afresh when the
costs or the goal changed, when a waypoint is new or one left the middle of the tour (given up
as unreachable, or passed on the way), or when the polished tour is worse than greedy.
Greedy, best_cost and probabilistic simply call :func:`~mwnav.ordering.order_waypoints`.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from mwnav.interfaces import Cell, as_cell
from mwnav.ordering import held_karp
from mwnav.ordering.exact import check_size
from mwnav.ordering.greedy import greedy_sequence
from mwnav.ordering.heuristic import EXACT_BELOW, HeuristicConfig, search
from mwnav.ordering.local_search import polish_head
from mwnav.ordering.methods import check_method, order_waypoints, resolve_method
from mwnav.ordering.problem import (
    TIE_TOL,
    Cost,
    cells,
    check_cost,
    check_gamma,
    cost_matrix,
    path_cost,
)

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
    heuristic : HeuristicConfig, optional
        How long the heuristic's fresh searches look (default ``HeuristicConfig()``).

    Attributes
    ----------
    builds, reuses : int
        How many calls built a new table (or searched a new heuristic tour), and how many read
        an existing one (or polished the previous tour).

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
        heuristic: HeuristicConfig | None = None,
    ) -> None:
        heuristic = HeuristicConfig() if heuristic is None else heuristic
        if not isinstance(heuristic, HeuristicConfig):
            raise TypeError(f"heuristic must be a HeuristicConfig, got {heuristic!r}")
        self.method = check_method(method)
        self.heuristic = heuristic
        self.gamma = check_gamma(gamma)
        self.rng = rng
        self.builds = self.reuses = 0
        self._table: held_karp.Table | None = None
        self._waypoints: list[Cell] = []
        self._goal: Cell | None = None
        self._tour: list[Cell] = []  # the heuristic's last order (waypoints only)
        self._tour_costs: np.ndarray | None = None  # among its waypoints and the goal
        self._tour_goal: Cell | None = None

    def _uses_table(self, n: int) -> bool:
        return resolve_method(self.method, n) == "exact"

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
        # below EXACT_BELOW the heuristic is the exact solver: nothing to reuse
        if resolve_method(self.method, n) == "heuristic" and n >= EXACT_BELOW:
            return self._heuristic(start, remaining, goal, cost)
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

    def _heuristic(self, start: Cell, remaining: list[Cell], goal: Cell, cost: Cost) -> list[Cell]:
        """The heuristic's order: the previous tour polished at its head, or a new search."""
        nodes = [start, *remaining, goal]
        matrix = cost_matrix(nodes, cost)
        seq = self._reused(remaining, goal, matrix)
        if seq is not None:
            seq, _ = polish_head(matrix, seq)
            # the guarantee of a fresh search: never worse than greedy
            if path_cost(matrix, seq) > path_cost(matrix, greedy_sequence(matrix)):
                seq = None
        if seq is None:
            seq, _ = search(matrix, config=self.heuristic, rng=self.rng)
            self.builds += 1
        else:
            self.reuses += 1
        self._tour, self._tour_goal = [nodes[i] for i in seq[1:-1]], goal
        self._tour_costs = matrix[np.ix_(seq[1:], seq[1:])]
        return [nodes[i] for i in seq[1:]]

    def _reused(self, remaining: list[Cell], goal: Cell, matrix: np.ndarray) -> list[int] | None:
        """The previous tour without its first waypoints (those visited) as indices into
        ``matrix``, if it holds ``remaining`` and the costs among those and the goal are the
        ones it was found with."""
        if self._tour_costs is None or goal != self._tour_goal:
            return None
        where = {c: k for k, c in enumerate(self._tour)}
        if len(set(remaining)) != len(remaining) or any(c not in where for c in remaining):
            return None
        kept = sorted(where[c] for c in remaining)  # tour positions, in tour order
        if kept != list(range(len(self._tour) - len(kept), len(self._tour))):
            # Not the tour minus its first waypoints: a gap in the middle, which only a new
            # search mends well (a head polish leaves up to 2.5 % above it, measured).
            return None
        given = {c: k + 1 for k, c in enumerate(remaining)}  # index in matrix
        old = [*kept, len(self._tour)]
        idx = [given[self._tour[k]] for k in kept] + [len(matrix) - 1]
        if not np.array_equal(self._tour_costs[np.ix_(old, old)], matrix[np.ix_(idx, idx)]):
            return None
        return [0, *idx]

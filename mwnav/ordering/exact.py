"""The optimal order by Held-Karp dynamic programming (:mod:`mwnav.ordering.held_karp`).

The same optimum (and tie-break) as ``best_cost`` in O(2^n n^2) time instead of O(n!); its
float32 table (about ``2^n n / 2`` entries) bounds it to :data:`MAX_EXACT` waypoints.
"""

from __future__ import annotations

from collections.abc import Iterable

from mwnav.interfaces import Cell
from mwnav.ordering import held_karp
from mwnav.ordering.problem import TIE_TOL, Cost, OrderResult, problem, result, single

__all__ = ["MAX_EXACT", "exact"]

MAX_EXACT = 22  # at 22: 0.37 GB traced peak, 0.7 s (the first call in a process 1.4 s)


def check_size(n: int) -> None:
    """A ValueError if ``n`` waypoints are too many for the exact solver's table."""
    if n > MAX_EXACT:
        raise ValueError(
            f"exact handles at most {MAX_EXACT} waypoints (its table doubles with each), got {n}"
            ": use method='heuristic' or 'auto'"
        )


def exact(
    start: Cell,
    waypoints: Iterable[Cell],
    goal: Cell,
    *,
    cost: Cost = "euclidean",
    low_bits: int | None = None,
) -> OrderResult:
    """The optimal order by Held-Karp dynamic programming over subsets.

    Ties are decided as in :func:`~mwnav.ordering.best_cost`: the order is read from the start,
    each time taking the first waypoint through which a total within ``TIE_TOL`` of the optimum
    is reachable.

    Parameters
    ----------
    start, waypoints, goal, cost
        As for :func:`~mwnav.ordering.order_waypoints`.
    low_bits : int, optional
        The table's layout (:func:`mwnav.ordering.held_karp.solve`): every value gives the same
        order; the default is the fastest measured.

    Examples
    --------
    >>> mwnav.ordering.exact((0, 0), [(5, 0), (1, 0), (2, 0)], (9, 0))
    OrderResult(order=[(1, 0), (2, 0), (5, 0), (9, 0)], cost=9.0, examined=12)
    """
    nodes, matrix = problem(start, waypoints, goal, cost)
    n = len(nodes) - 2
    if n == 0:
        return single(nodes, matrix)
    check_size(n)
    seq = held_karp.solve(
        matrix[0, 1:-1], matrix[1:-1, 1:-1], matrix[1:-1, -1], tie_tol=TIE_TOL, low_bits=low_bits
    )
    return result(nodes, matrix, [a + 1 for a in seq], n << (n - 1))

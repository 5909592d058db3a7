"""Held-Karp as in the textbook: the cheapest open path through every waypoint, in plain Python.

The problem of :func:`mwnav.ordering.held_karp.solve`, with the same tie-break, written to be
read: sets of waypoints are bitmasks, ``g[S][a]`` is the cheapest way from waypoint ``a``
through every waypoint of ``S`` (``a`` in ``S``) to the goal, and

    g[{a}][a] = last[a],    g[S][a] = min over b in S - {a} of inner[a][b] + g[S - {a}][b].

The order is then read forwards from the start: each time the first waypoint (in input order)
through which the optimum is still reachable. O(2^n n^2) time and O(2^n n) memory in Python
floats, fine to about 15 waypoints; the tuned module computes the same table in numpy layouts,
in float32 where that is safe, up to 22. The tests use this module as the tuned one's oracle.
"""

from __future__ import annotations

import math

__all__ = ["solve"]


def solve(first, inner, last, *, tie_tol: float = 1e-9) -> list[int]:
    """The cheapest order of the waypoints: start -> every waypoint once -> goal.

    Parameters
    ----------
    first, inner, last : array_like
        ``first[a]`` start to waypoint a, ``inner[a][b]`` waypoint a to b, ``last[a]`` a to the
        goal; ``inf`` for no path, never nan.
    tie_tol : float
        Totals within ``tie_tol * max(1, |optimum|)`` of the optimum count as optimal; among
        them the lexicographically first order (in waypoint index) is returned.

    Returns
    -------
    list of int
        Waypoint indices in visiting order.

    Examples
    --------
    >>> from mwnav.ordering.held_karp_textbook import solve
    >>> solve([1.0, 2.0, 9.0], [[0, 1, 5], [1, 0, 1], [5, 1, 0]], [9.0, 2.0, 1.0])
    [0, 1, 2]
    >>> solve([1.0, 1.0], [[0, 1], [1, 0]], [1.0, 1.0])  # both orders cost 3: the first
    [0, 1]
    """
    first, last = [float(c) for c in first], [float(c) for c in last]
    inner = [[float(c) for c in row] for row in inner]
    n = len(last)
    if len(first) != n or len(inner) != n or any(len(row) != n for row in inner):
        raise ValueError(f"give n, (n, n), n costs; got {len(first)}, {len(inner)}, {n}")
    if any(math.isnan(c) for c in [*first, *last, *(c for row in inner for c in row)]):
        raise ValueError("costs contain nan: give inf for no path")
    g = [[math.inf] * n for _ in range(1 << n)]  # g[S][a], inf where a is not in S
    for S in range(1, 1 << n):  # every subset after its subsets: S - {a} < S
        for a in (a for a in range(n) if S >> a & 1):
            rest = S ^ (1 << a)
            if not rest:
                g[S][a] = last[a]
            else:
                g[S][a] = min(inner[a][b] + g[rest][b] for b in range(n) if rest >> b & 1)
    order, left, row, head, opt = [], (1 << n) - 1, first, 0.0, None
    while left:
        through = {a: head + row[a] + g[left][a] for a in range(n) if left >> a & 1}
        opt = min(through.values()) if opt is None else opt
        limit = opt + tie_tol * max(1.0, abs(opt)) if opt < math.inf else math.inf
        a = next((a for a, v in through.items() if v <= limit), min(through, key=through.get))
        order.append(a)
        head, row, left = head + row[a], inner[a], left ^ (1 << a)
    return order

"""``order_waypoints``: one entry point for every ordering method, with its argument checks.

``auto`` is the exact solver while it is fast and the heuristic beyond: up to
:data:`AUTO_EXACT_MAX` = 17 waypoints. Measured by ``mwnav bench ordering`` on the 2-core project
machine, quiet: exact took 5 ms at 16 waypoints, 11 ms at 17 and 24 ms at 18 (its 2^n table
doubles with every waypoint), the heuristic 16-19 ms at 30-100 waypoints, within 0.25 % of the
best known tours; so from 18 waypoints the heuristic is the faster.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable

import numpy as np

from mwnav.interfaces import Cell
from mwnav.ordering.best_cost import best_cost
from mwnav.ordering.exact import exact
from mwnav.ordering.greedy import greedy
from mwnav.ordering.heuristic import heuristic
from mwnav.ordering.probabilistic import probabilistic
from mwnav.ordering.problem import Cost, OrderResult, cells, check_cost, check_gamma

__all__ = [
    "AUTO_EXACT_MAX",
    "METHODS",
    "cost_function",
    "order",
    "order_waypoints",
    "resolve_method",
]

METHODS = ("greedy", "best_cost", "probabilistic", "exact", "heuristic", "auto")
AUTO_EXACT_MAX = 17  # auto: exact up to this many waypoints (see the module docstring)


def check_method(method: object) -> str:
    """``method`` if it is one of :data:`METHODS`, else a ValueError listing them."""
    if not isinstance(method, str) or method not in METHODS:
        known = ", ".join(repr(m) for m in METHODS)
        raise ValueError(f"unknown method {method!r}: choose one of {known}")
    return method


def _euclidean(a: Cell, b: Cell) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])


def _manhattan(a: Cell, b: Cell) -> float:
    return float(abs(a[0] - b[0]) + abs(a[1] - b[1]))


def cost_function(cost: Cost) -> Callable[[Cell, Cell], float]:
    """``cost`` as a function of two cells: a cost name's distance between cells, or ``cost``.

    What a strategy callable (:class:`mwnav.OrderingStrategy`) is handed: always a function,
    whichever cost the ordering uses.

    Examples
    --------
    >>> cost_function("euclidean")((0, 0), (3, 4)), cost_function("manhattan")((0, 0), (3, 4))
    (5.0, 7.0)
    """
    cost = check_cost(cost)
    if callable(cost):
        return cost
    return _euclidean if cost == "euclidean" else _manhattan


def resolve_method(method: str, n: int) -> str:
    """The method that runs for ``n`` waypoints: ``"auto"`` is exact up to :data:`AUTO_EXACT_MAX`
    waypoints, else the heuristic; any other method is itself.

    Examples
    --------
    >>> resolve_method("auto", 17), resolve_method("auto", 18), resolve_method("greedy", 40)
    ('exact', 'heuristic', 'greedy')
    """
    if method != "auto":
        return method
    return "exact" if n <= AUTO_EXACT_MAX else "heuristic"


def order(
    start: Cell,
    waypoints: Iterable[Cell],
    goal: Cell,
    *,
    method: str = "exact",
    cost: Cost = "euclidean",
    gamma: float = 2.0,
    rng: np.random.Generator | int | None = None,
) -> OrderResult:
    """Like :func:`order_waypoints`, but the whole :class:`OrderResult` (order, cost, work).

    Examples
    --------
    >>> mwnav.ordering.order((0, 0), [(2, 2), (1, 1)], (3, 3), method="auto").cost
    4.242640687119286
    """
    check_method(method)
    check_gamma(gamma)
    check_cost(cost)
    waypoints = cells(waypoints)
    method = resolve_method(method, len(waypoints))
    if method == "greedy":
        return greedy(start, waypoints, goal, cost=cost)
    if method == "best_cost":
        return best_cost(start, waypoints, goal, cost=cost)
    if method == "probabilistic":
        return probabilistic(start, waypoints, goal, cost=cost, gamma=gamma, rng=rng)
    if method == "heuristic":
        return heuristic(start, waypoints, goal, cost=cost, rng=rng)
    return exact(start, waypoints, goal, cost=cost)


def order_waypoints(
    start: Cell,
    waypoints: Iterable[Cell],
    goal: Cell,
    *,
    method: str = "exact",
    cost: Cost = "euclidean",
    gamma: float = 2.0,
    rng: np.random.Generator | int | None = None,
) -> list[Cell]:
    """The intermediate waypoints in visiting order, then the goal (the start excluded).

    Parameters
    ----------
    start, goal : Cell
        Fixed first and last cells: pairs of ints (floats, bools and NaN are refused).
    waypoints : iterable of Cell
        Intermediate waypoints, in any order; ties go to the order first in this sequence.
    method : {"exact", "best_cost", "probabilistic", "greedy", "heuristic", "auto"}
        ``exact`` (Held-Karp, up to 22 waypoints), ``best_cost`` (all n!, the paper's BCP),
        ``probabilistic`` (Algorithm 1), ``greedy`` (eq. 1), ``heuristic`` (local search, any
        n), ``auto`` (exact up to :data:`AUTO_EXACT_MAX` waypoints, else heuristic).
    cost : "euclidean", "manhattan" or callable ``cost(a, b) -> float``
        The cost of one leg; a callable returns inf for no path (never nan).
    gamma : float
        Search-space divisor of ``probabilistic`` (finite, >= 1; checked for every method).
    rng : numpy Generator, int seed or None
        Randomness of ``probabilistic`` and of the heuristic's restarts (None: a fixed seed).

    Raises
    ------
    TypeError
        A cell that is not a pair of ints, or a gamma that is not a number.
    ValueError
        An unknown method or cost, gamma < 1 or infinite, a nan cost, too many waypoints for
        the method.

    Examples
    --------
    >>> mwnav.order_waypoints((0, 0), [(2, 2), (1, 1)], (3, 3))
    [(1, 1), (2, 2), (3, 3)]
    >>> mwnav.order_waypoints((0, 0), [], (3, 3), method="greedy")
    [(3, 3)]
    >>> mwnav.order_waypoints((0, 0), [(1, 1)], (3, 3), method="fastest")
    Traceback (most recent call last):
    ...
    ValueError: unknown method 'fastest': choose one of 'greedy', 'best_cost', ...
    """
    return order(start, waypoints, goal, method=method, cost=cost, gamma=gamma, rng=rng).order

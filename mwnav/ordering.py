"""Waypoint ordering: in which order to visit the waypoints (Section IV-B), and what a tour costs.

Four methods, all with the start fixed first and the goal fixed last:

- ``greedy`` (eq. 1): repeatedly the nearest remaining waypoint. One order built; suboptimal.
- ``best_cost`` (eq. 2, the paper's BCP): every one of the n! orders, streamed in lexicographic
  order (``itertools.permutations`` of prefixes, a fixed numpy table for the last 8 places), so
  memory stays O(n) instead of the paper's list of n! orders (72.5 GB at 14 waypoints).
- ``probabilistic`` (Algorithm 1, errata fixed): the best among ``ceil(n!/gamma)`` distinct orders
  drawn at random by :func:`mwnav.permutations.sample_orders` (a seeded Feistel bijection over
  the ranks of the orders, decoded by Lehmer code). So no order is examined twice, memory is O(n)
  for any gamma (the paper's shuffled list of n! orders is what ran out of memory), and every
  order is examined with probability exactly ``ceil(n!/gamma)/n!``.
- ``exact`` (beyond the paper): Held-Karp dynamic programming over subsets, vectorised in numpy
  (:mod:`mwnav.held_karp`); the same optimum as ``best_cost`` in O(2^n n^2) time, not O(n!).

Ties: costs within ``TIE_TOL * max(1, |cost|)`` are equal, and among equal orders the one that
comes first lexicographically in the indices of ``waypoints`` (as given) wins, in every method.
So ``probabilistic`` with ``gamma=1``, ``best_cost`` and ``exact`` return the same order.
Costs of an order are always summed from the start to the goal, so a result's ``cost`` equals
:func:`tour_cost` of its order exactly.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from mwnav import held_karp
from mwnav.permutations import MAX_N, sample_orders, sample_ranks, unrank

__all__ = [
    "METHODS",
    "TIE_TOL",
    "OrderResult",
    "best_cost",
    "exact",
    "greedy",
    "order_waypoints",
    "probabilistic",
    "tour_cost",
]

Cell = tuple[int, int]
Cost = str | Callable[[Cell, Cell], float]
METHODS = ("greedy", "best_cost", "probabilistic", "exact")
COSTS = ("euclidean", "manhattan")
TIE_TOL = 1e-9
_SUFFIX = 8  # best_cost evaluates the last 8 places as one numpy block of 8! = 40320 orders
_MAX_PROBABILISTIC = MAX_N  # the sampler's limit: 20! < 2^62
_MAX_EXACT = 22  # held_karp's float32 tables: 0.37 GB traced peak and about 1 s at 22
# The exact solver's layout (held_karp.solve's low_bits): None leaves it to held_karp. Tests set
# them to push small instances through the blocked layout that larger ones use.
_SMALL: int | None = None  # up to this many waypoints one dense block
_LOW_BITS: int | None = None  # else this many low bits per block


@dataclass(frozen=True)
class OrderResult:
    """An order (waypoints in visiting order, then the goal), its cost and the work it took.

    ``examined`` counts complete orders costed (greedy 1, best_cost n!, probabilistic
    ``ceil(n!/gamma)``); for ``exact`` it counts the dynamic programme's states, ``n * 2^(n-1)``.
    """

    order: list[Cell]
    cost: float
    examined: int


def _as_cell(value: object, name: str) -> Cell:
    ok = isinstance(value, tuple | list | np.ndarray) and len(value) == 2
    if ok and all(isinstance(v, int | np.integer) and not isinstance(v, bool) for v in value):
        return (int(value[0]), int(value[1]))
    raise ValueError(f"{name} {value!r} is not a cell: give a pair of ints (i, j)")


def _cost_matrix(nodes: list[Cell], cost: Cost) -> np.ndarray:
    """``C[a, b]`` = cost from node a to node b (node 0 the start, the last the goal)."""
    if isinstance(cost, str):
        pts = np.array(nodes, dtype=np.float64).reshape(-1, 2)
        d = pts[:, None, :] - pts[None, :, :]
        if cost == "euclidean":
            return np.hypot(d[..., 0], d[..., 1])
        if cost == "manhattan":
            return np.abs(d[..., 0]) + np.abs(d[..., 1])
        raise ValueError(f"unknown cost {cost!r}: choose 'euclidean', 'manhattan' or a callable")
    if not callable(cost):
        raise ValueError(f"cost must be 'euclidean', 'manhattan' or a callable, got {cost!r}")
    m = len(nodes)
    matrix = np.full((m, m), np.inf)
    for a in range(m - 1):  # never into the start nor out of the goal: O(n^2) calls
        for b in range(1, m):
            if a != b:
                value = float(cost(nodes[a], nodes[b]))
                if math.isnan(value):
                    raise ValueError(
                        f"cost({nodes[a]}, {nodes[b]}) returned nan: return inf for no path"
                    )
                matrix[a, b] = value
    return matrix


def _problem(start: Cell, waypoints: Iterable[Cell], goal: Cell, cost: Cost):
    if isinstance(waypoints, str | bytes) or not isinstance(waypoints, Iterable):
        raise ValueError(f"waypoints must be a sequence of cells, got {waypoints!r}")
    wps = [_as_cell(w, f"waypoints[{k}]") for k, w in enumerate(waypoints)]
    nodes = [_as_cell(start, "start"), *wps, _as_cell(goal, "goal")]
    return nodes, _cost_matrix(nodes, cost)


def _path_cost(matrix: np.ndarray, seq: list[int]) -> float:
    total = 0.0  # summed start to goal, the same way every method sums
    for a, b in itertools.pairwise(seq):
        total += float(matrix[a, b])
    return total


def _tol(best: float) -> float:
    return TIE_TOL * max(1.0, abs(best))


def _improves(cost: float, best: float) -> bool:
    return cost < best if math.isinf(best) else cost < best - _tol(best)


def _ties(cost: float, best: float) -> bool:
    return cost == best if math.isinf(best) else abs(cost - best) <= _tol(best)


def _first_within(values: np.ndarray, best: float) -> int:
    """Index of the first value tied with ``best`` (the lexicographically first among ties)."""
    near = values == best if math.isinf(best) else values <= best + _tol(best)
    return int(np.argmax(near))


def _single(nodes: list[Cell], matrix: np.ndarray) -> OrderResult:
    return OrderResult([nodes[-1]], float(matrix[0, -1]), 1)


def tour_cost(start: Cell, order: Iterable[Cell], cost: Cost = "euclidean") -> float:
    """Cost of driving from ``start`` through ``order`` (waypoints, then the goal).

    Examples
    --------
    >>> mwnav.tour_cost((0, 0), [(3, 4), (3, 0)])
    9.0
    >>> mwnav.tour_cost((0, 0), [(3, 4)], cost="manhattan")
    7.0
    """
    cells = [_as_cell(start, "start")] + [_as_cell(c, f"order[{k}]") for k, c in enumerate(order)]
    if isinstance(cost, str):
        matrix = _cost_matrix(cells, cost)
        return _path_cost(matrix, list(range(len(cells))))
    total = 0.0
    for a, b in itertools.pairwise(cells):
        total += float(_cost_matrix([a, b], cost)[0, 1])
    return total


def greedy(start: Cell, waypoints: Iterable[Cell], goal: Cell, *, cost: Cost = "euclidean"):
    """Eq. 1: from the current point, always the nearest remaining waypoint; the goal last.

    Examples
    --------
    >>> mwnav.ordering.greedy((0, 0), [(5, 0), (1, 0), (2, 0)], (9, 0)).order
    [(1, 0), (2, 0), (5, 0), (9, 0)]
    """
    nodes, matrix = _problem(start, waypoints, goal, cost)
    left, seq, costs = list(range(1, len(nodes) - 1)), [0], matrix.tolist()
    while left:
        row = [costs[seq[-1]][a] for a in left]
        nearest = min(row)
        seq.append(left.pop(next(k for k, c in enumerate(row) if _ties(c, nearest))))
    seq.append(len(nodes) - 1)
    return OrderResult([nodes[i] for i in seq[1:]], _path_cost(matrix, seq), 1)


@lru_cache(maxsize=_SUFFIX)
def _suffix_table(size: int) -> tuple[np.ndarray, list[np.ndarray]]:
    """All orders of ``range(size)`` in lexicographic order, and flat indices of their steps."""
    table = np.array(list(itertools.permutations(range(size))), dtype=np.intp).reshape(-1, size)
    steps = [table[:, k] * size + table[:, k + 1] for k in range(size - 1)]
    for array in (table, *steps):
        array.flags.writeable = False
    return table, steps


def best_cost(start: Cell, waypoints: Iterable[Cell], goal: Cell, *, cost: Cost = "euclidean"):
    """Eq. 2, the paper's best-cost path: the cheapest of all n! orders, streamed.

    Prefixes come from ``itertools.permutations`` one at a time; for each, the orders of the
    remaining (at most 8) waypoints are costed as one numpy block. Memory O(n), time O(n!).

    Examples
    --------
    >>> mwnav.ordering.best_cost((0, 0), [(5, 0), (1, 0), (2, 0)], (9, 0))
    OrderResult(order=[(1, 0), (2, 0), (5, 0), (9, 0)], cost=9.0, examined=6)
    """
    nodes, matrix = _problem(start, waypoints, goal, cost)
    n, goal_i = len(nodes) - 2, len(nodes) - 1
    if n == 0:
        return _single(nodes, matrix)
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
        if best_seq is None or _improves(low, best):  # later prefixes lose ties: lexicographic
            k = _first_within(acc, low)
            best, best_seq = float(acc[k]), [*prefix, *rest[table[k]].tolist()]
    order = [nodes[i] for i in best_seq] + [nodes[goal_i]]
    return OrderResult(order, best, math.factorial(n))


def _check_gamma(gamma: float) -> float:
    if isinstance(gamma, bool) or not isinstance(gamma, int | float | np.integer | np.floating):
        raise ValueError(f"gamma must be a number >= 1, got {gamma!r}")
    if not (math.isfinite(gamma) and gamma >= 1):
        raise ValueError(
            f"gamma must be a finite number >= 1 (1 examines every order, 2 half), got {gamma}"
        )
    return float(gamma)


# The sampler's old private names, kept for tests/test_ordering.py (orders place by place).
_sample_ranks = sample_ranks


def _unrank(ranks: np.ndarray, n: int) -> np.ndarray:
    return unrank(ranks, n).T


def probabilistic(
    start: Cell,
    waypoints: Iterable[Cell],
    goal: Cell,
    *,
    cost: Cost = "euclidean",
    gamma: float = 2.0,
    rng: np.random.Generator | int | None = None,
):
    """Algorithm 1 with its errata fixed: the best of a random ``1/gamma`` of all orders.

    ``min_cost`` starts at +inf (the paper's 0 never picks an order), and gamma divides the
    search space (the paper multiplies). ``ceil(n!/gamma)`` distinct orders are examined, each
    order equally likely; ``rng`` (a Generator or an int seed) makes the draw reproducible.

    Examples
    --------
    >>> wps = [(5, 0), (1, 0), (2, 0), (7, 1)]
    >>> result = mwnav.ordering.probabilistic((0, 0), wps, (9, 0), gamma=4, rng=1)
    >>> result.examined, result.cost >= mwnav.ordering.exact((0, 0), wps, (9, 0)).cost
    (6, True)
    """
    gamma = _check_gamma(gamma)
    nodes, matrix = _problem(start, waypoints, goal, cost)
    n = len(nodes) - 2
    if n == 0:
        return _single(nodes, matrix)
    if n > _MAX_PROBABILISTIC:
        raise ValueError(f"probabilistic handles at most {_MAX_PROBABILISTIC} waypoints, got {n}")
    first, inner, last = matrix[0, 1:-1], matrix[1:-1, 1:-1].ravel(), matrix[1:-1, -1]
    best, best_rank, count = math.inf, None, 0
    for ranks, orders in sample_orders(n, gamma, rng):
        perm, count = orders.T, count + len(ranks)  # (n, len) C-contiguous: costed place by place
        steps = perm[:-1] * n
        steps += perm[1:]
        acc = first.take(perm[0])
        for k in range(n - 1):
            acc += inner.take(steps[k])
        acc += last.take(perm[-1])
        low = float(acc.min())
        near = np.flatnonzero(acc == low if math.isinf(low) else acc <= low + _tol(low))
        k = near[np.argmin(ranks[near])]  # among ties, the lexicographically first order
        cand, rank = float(acc[k]), int(ranks[k])
        if best_rank is None or _improves(cand, best) or (_ties(cand, best) and rank < best_rank):
            best, best_rank = cand, rank
    seq = (unrank(np.array([best_rank]), n)[0] + 1).tolist()
    return OrderResult([nodes[i] for i in seq] + [nodes[-1]], best, count)


def exact(start: Cell, waypoints: Iterable[Cell], goal: Cell, *, cost: Cost = "euclidean"):
    """The optimal order by Held-Karp dynamic programming over subsets (:mod:`mwnav.held_karp`).

    Ties are decided as in :func:`best_cost`: the order is read from the start, each time taking
    the first waypoint through which a total within ``TIE_TOL`` of the optimum is reachable.

    Examples
    --------
    >>> mwnav.ordering.exact((0, 0), [(5, 0), (1, 0), (2, 0)], (9, 0))
    OrderResult(order=[(1, 0), (2, 0), (5, 0), (9, 0)], cost=9.0, examined=12)
    """
    nodes, matrix = _problem(start, waypoints, goal, cost)
    n = len(nodes) - 2
    if n == 0:
        return _single(nodes, matrix)
    if n > _MAX_EXACT:
        raise ValueError(
            f"exact handles at most {_MAX_EXACT} waypoints (its table has n*2^n entries), got {n}"
            ": use method='greedy'"
        )
    low_bits = None if _SMALL is None else (n if n <= _SMALL else _LOW_BITS)
    seq = held_karp.solve(
        matrix[0, 1:-1], matrix[1:-1, 1:-1], matrix[1:-1, -1], tie_tol=TIE_TOL, low_bits=low_bits
    )
    full = [0, *(a + 1 for a in seq), n + 1]
    return OrderResult([nodes[i] for i in full[1:]], _path_cost(matrix, full), n << (n - 1))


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
        Fixed first and last cells.
    waypoints : iterable of Cell
        Intermediate waypoints, in any order; ties go to the order first in this sequence.
    method : {"exact", "best_cost", "probabilistic", "greedy"}
    cost : "euclidean", "manhattan" or callable ``cost(a, b) -> float`` (inf: no path)
    gamma : float
        Search-space divisor of ``probabilistic`` (>= 1; checked for every method).
    rng : numpy Generator, int seed or None
        Randomness of ``probabilistic``.

    Examples
    --------
    >>> mwnav.order_waypoints((0, 0), [(2, 2), (1, 1)], (3, 3))
    [(1, 1), (2, 2), (3, 3)]
    >>> mwnav.order_waypoints((0, 0), [], (3, 3), method="greedy")
    [(3, 3)]
    """
    _check_gamma(gamma)
    if method == "greedy":
        result = greedy(start, waypoints, goal, cost=cost)
    elif method == "best_cost":
        result = best_cost(start, waypoints, goal, cost=cost)
    elif method == "probabilistic":
        result = probabilistic(start, waypoints, goal, cost=cost, gamma=gamma, rng=rng)
    elif method == "exact":
        result = exact(start, waypoints, goal, cost=cost)
    else:
        known = ", ".join(repr(m) for m in METHODS)
        raise ValueError(f"unknown method {method!r}: choose one of {known}")
    return result.order

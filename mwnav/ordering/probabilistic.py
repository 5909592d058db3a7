"""Algorithm 1 with its errata fixed: the best of a random ``1/gamma`` of all orders.

``ceil(n!/gamma)`` distinct orders are drawn by :func:`mwnav.ordering.permutations.sample_orders`
(a seeded Feistel bijection over the ranks of the orders, decoded by Lehmer code). So no order is
examined twice, memory is O(n) for any gamma (the paper's shuffled list of n! orders is what ran
out of memory), and every order is examined with probability exactly ``ceil(n!/gamma)/n!``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from mwnav.interfaces import Cell
from mwnav.ordering.permutations import MAX_N, sample_orders, unrank
from mwnav.ordering.problem import (
    Cost,
    OrderResult,
    check_gamma,
    improves,
    problem,
    single,
    ties,
    tol,
)

__all__ = ["MAX_PROBABILISTIC", "probabilistic"]

MAX_PROBABILISTIC = MAX_N  # the sampler's limit: 20! < 2^62


def probabilistic(
    start: Cell,
    waypoints: Iterable[Cell],
    goal: Cell,
    *,
    cost: Cost = "euclidean",
    gamma: float = 2.0,
    rng: np.random.Generator | int | None = None,
) -> OrderResult:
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
    gamma = check_gamma(gamma)
    nodes, matrix = problem(start, waypoints, goal, cost)
    n = len(nodes) - 2
    if n == 0:
        return single(nodes, matrix)
    if n > MAX_PROBABILISTIC:
        raise ValueError(
            f"probabilistic handles at most {MAX_PROBABILISTIC} waypoints, got {n}: "
            "use method='heuristic' or 'auto'"
        )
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
        near = np.flatnonzero(acc == low if math.isinf(low) else acc <= low + tol(low))
        k = near[np.argmin(ranks[near])]  # among ties, the lexicographically first order
        cand, rank = float(acc[k]), int(ranks[k])
        if best_rank is None or improves(cand, best) or (ties(cand, best) and rank < best_rank):
            best, best_rank = cand, rank
    seq = (unrank(np.array([best_rank]), n)[0] + 1).tolist()
    return OrderResult([nodes[i] for i in seq] + [nodes[-1]], best, count)

"""A near-optimal order for many waypoints: fast-tsp's local search, polished in float64.

Past about 20 waypoints the exact solver's 2^n table is out of reach and greedy is 20-33 %
above the best tour. Measured on 30 x 30 worlds with 30, 50 and 100 waypoints (Euclidean costs,
``mwnav bench ordering``), against the best tour a one-second fast-tsp search knows:

- fast-tsp's ``find_tour`` (C++ local search, maintained, on PyPI as wheels) with 15 ms finds
  those best known tours (0 % gap);
- elkai (LKH-3) took 9-280 ms and stayed 0.3-2 % above them in the same encoding;
- our own 2-opt + Or-opt in numpy (:mod:`mwnav.ordering.local_search`) took 60 ms at 30 and
  about 1 s at 100 waypoints for 0-3 % gaps: its O(n^2) numpy step per move is too slow as the
  main engine.

So fast-tsp does the search. It solves *closed* tours over *symmetric 16-bit integer*
distances, so the open path is encoded with a dummy node joined to the start and the goal at
distance 0 and to every other node at the maximum 65535 (a tour that does not pass
start-dummy-goal pays that twice, more than the whole path, scaled to 65534); costs are scaled
by ``65534 / greedy cost`` and rounded, inf clipped to 65534. Its tour is then polished by
:func:`~mwnav.ordering.local_search.improve` on the true float costs (rounding undone, never
worse than greedy). Its search is bounded by wall-clock time (``seconds``), so on a heavily
loaded machine two calls may differ. Asymmetric costs (which fast-tsp cannot take) go to the
numpy local search alone; up to :data:`EXACT_BELOW` waypoints the exact solver answers.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from mwnav import checks
from mwnav.interfaces import Cell
from mwnav.ordering import held_karp
from mwnav.ordering.greedy import greedy_sequence
from mwnav.ordering.local_search import improve
from mwnav.ordering.problem import TIE_TOL, Cost, OrderResult, path_cost, problem, result, single

__all__ = ["EXACT_BELOW", "HeuristicConfig", "heuristic", "search"]

EXACT_BELOW = 13  # up to 12 waypoints Held-Karp takes under 1 ms: the optimum, no search
_FAR = 65535  # fast-tsp's largest distance (uint16)


@dataclass(frozen=True)
class HeuristicConfig:
    """How long the heuristic looks.

    Attributes
    ----------
    seconds : float
        fast-tsp's wall-clock budget per call (it uses all of it). 0.015 s found the best known
        tours at 30-100 waypoints.
    kicks : int
        Double-bridge restarts of the numpy local search when costs are asymmetric.
    max_seconds : float
        Wall-clock cap on those restarts.

    Examples
    --------
    >>> HeuristicConfig(seconds=0.0)
    Traceback (most recent call last):
    ...
    mwnav.checks.InvalidSetting: HeuristicConfig.seconds must be a finite real number > 0 s, got 0.0
    """

    seconds: float = 0.015
    kicks: int = 50
    max_seconds: float = 0.05

    def __post_init__(self) -> None:
        for name in ("seconds", "max_seconds"):
            checks.positive(getattr(self, name), f"HeuristicConfig.{name}", unit="s")
        checks.integer(self.kicks, "HeuristicConfig.kicks", lo=0)


def fast_tsp_matrix(matrix: np.ndarray, scale_to: float) -> list[list[int]]:
    """The open path's costs as fast-tsp's closed tour: a dummy node between goal and start."""
    m = len(matrix)
    scaled = np.rint(np.minimum(matrix * (_FAR - 1) / scale_to, _FAR - 1))
    dist = np.full((m + 1, m + 1), _FAR, dtype=np.int64)
    dist[:m, :m] = scaled
    np.fill_diagonal(dist, 0)
    dist[m, 0] = dist[0, m] = dist[m, m - 1] = dist[m - 1, m] = 0
    return dist.tolist()


def open_path(tour: list[int], m: int) -> list[int] | None:
    """fast-tsp's closed tour as the open node sequence 0 ... m - 1, or None if it is not one."""
    k = tour.index(m)
    path = tour[k + 1 :] + tour[:k]
    if path[0] != 0:
        path.reverse()
    return path if path[0] == 0 and path[-1] == m - 1 else None


def search(
    matrix: np.ndarray,
    *,
    config: HeuristicConfig = HeuristicConfig(),
    rng: np.random.Generator | int | None = None,
) -> tuple[list[int], int]:
    """A near-optimal node sequence 0 ... m - 1 for the cost matrix, and the moves polished.

    Examples
    --------
    >>> from mwnav.ordering.heuristic import search
    >>> pts = np.array([(0, 0), (3, 0), (1, 0), (2, 0), (4, 0)])
    >>> search(np.abs(pts[:, None, 0] - pts[None, :, 0]).astype(float))[0]
    [0, 2, 3, 1, 4]
    """
    matrix = np.asarray(matrix, dtype=np.float64)
    m = len(matrix)
    if m - 2 < EXACT_BELOW:
        seq = held_karp.solve(matrix[0, 1:-1], matrix[1:-1, 1:-1], matrix[1:-1, -1])
        return [0, *(a + 1 for a in seq), m - 1], 0
    start = greedy_sequence(matrix)
    inner = matrix[1:-1, 1:-1]
    symmetric = np.allclose(inner, inner.T, rtol=TIE_TOL, atol=0.0, equal_nan=False) or bool(
        np.array_equal(inner, inner.T)
    )
    if not symmetric:
        return improve(matrix, start, kicks=config.kicks, max_seconds=config.max_seconds, rng=rng)
    import fast_tsp  # a compiled extension: imported only when a large instance needs it

    finite = matrix[np.isfinite(matrix)]
    top = path_cost(np.where(np.isfinite(matrix), matrix, 0.0), start)
    scale_to = max(top, float(finite.max(initial=0.0)) / (_FAR - 1), 1e-300)
    tour = fast_tsp.find_tour(
        fast_tsp_matrix(matrix, scale_to), duration_seconds=config.seconds, max_threads=1
    )
    seq = open_path(list(tour), m) or start
    if path_cost(matrix, seq) > path_cost(matrix, start):
        seq = start
    return improve(matrix, seq)


def heuristic(
    start: Cell,
    waypoints: Iterable[Cell],
    goal: Cell,
    *,
    cost: Cost = "euclidean",
    rng: np.random.Generator | int | None = None,
    config: HeuristicConfig = HeuristicConfig(),
) -> OrderResult:
    """A near-optimal order for many waypoints (see the module docstring for how).

    Never worse than greedy; the optimum up to 12 waypoints; not guaranteed optimal beyond.
    ``examined`` counts the polishing moves applied, plus one.

    Examples
    --------
    >>> wps = [(5, 0), (1, 0), (2, 0), (7, 1)]
    >>> mwnav.ordering.heuristic((0, 0), wps, (9, 0)).order
    [(1, 0), (2, 0), (5, 0), (7, 1), (9, 0)]
    """
    nodes, matrix = problem(start, waypoints, goal, cost)
    if len(nodes) == 2:
        return single(nodes, matrix)
    seq, moves = search(matrix, config=config, rng=rng)
    return result(nodes, matrix, seq[1:-1], moves + 1)

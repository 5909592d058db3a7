"""Waypoint ordering: in which order to visit the waypoints (Section IV-B), and what a tour costs.

Every method fixes the start first and the goal last, and returns an
:class:`~mwnav.ordering.problem.OrderResult`; :func:`order_waypoints` dispatches by name.

- ``greedy`` (eq. 1, :mod:`~mwnav.ordering.greedy`): repeatedly the nearest remaining waypoint.
- ``best_cost`` (eq. 2, the paper's BCP, :mod:`~mwnav.ordering.best_cost`): all n! orders,
  streamed, O(n) memory.
- ``probabilistic`` (Algorithm 1, errata fixed, :mod:`~mwnav.ordering.probabilistic`): the best
  of ``ceil(n!/gamma)`` distinct random orders (:mod:`~mwnav.ordering.permutations`).
- ``exact`` (beyond the paper, :mod:`~mwnav.ordering.exact`): Held-Karp dynamic programming
  (:mod:`~mwnav.ordering.held_karp`), the same optimum as ``best_cost`` in O(2^n n^2); the
  recurrence as written in the textbook, for reading: :mod:`~mwnav.ordering.held_karp_textbook`.
- ``heuristic`` (:mod:`~mwnav.ordering.heuristic`): local search, near-optimal for many waypoints.
- ``auto``: exact while it is fast, the heuristic beyond.

:class:`~mwnav.ordering.planner.OrderingPlanner` replans as the robot moves, reusing the exact
solver's table while the costs among the waypoints and the goal stay the same.
"""

from mwnav.ordering.best_cost import best_cost
from mwnav.ordering.exact import MAX_EXACT, exact
from mwnav.ordering.greedy import greedy
from mwnav.ordering.heuristic import heuristic
from mwnav.ordering.methods import AUTO_EXACT_MAX, METHODS, order, order_waypoints
from mwnav.ordering.planner import OrderingPlanner
from mwnav.ordering.probabilistic import probabilistic
from mwnav.ordering.problem import COSTS, TIE_TOL, Cost, OrderResult, cost_matrix, tour_cost

__all__ = [
    "AUTO_EXACT_MAX",
    "COSTS",
    "MAX_EXACT",
    "METHODS",
    "TIE_TOL",
    "Cost",
    "OrderResult",
    "OrderingPlanner",
    "best_cost",
    "cost_matrix",
    "exact",
    "greedy",
    "heuristic",
    "order",
    "order_waypoints",
    "probabilistic",
    "tour_cost",
]

"""Lesson 02's exercises: the cost of an order, greedy's order, Algorithm 1 with its errata fixed.

- ``02.tour_cost``: eq. 2, straight lines from the start through the order (the goal last);
- ``02.greedy_order``: eq. 1 applied until no waypoint is left, ties to the first listed;
- ``02.probabilistic_order``: Algorithm 1 with ``min_cost`` starting at +inf and gamma a
  divisor, streaming ``ceil(n!/gamma)`` distinct random orders from
  :func:`mwnav.ordering.permutations.sample_ranks` (never a list of all n! orders).

The references are mwnav's :func:`~mwnav.ordering.tour_cost`, :func:`~mwnav.ordering.greedy` and
:func:`~mwnav.ordering.probabilistic` (which examines exactly the orders ``sample_ranks`` draws
for the same seed).
"""

from __future__ import annotations

import itertools
import math
import tracemalloc

import numpy as np

from mwnav import ordering
from mwnav.course.exercise import Exercise, close
from mwnav.ordering.permutations import sample_size

__all__ = ["GREEDY_ORDER", "PROBABILISTIC_ORDER", "TOUR_COST"]


def _random_cells(rng: np.random.Generator, k: int, size: int = 10) -> list[tuple[int, int]]:
    flat = rng.choice(size * size, size=k, replace=False)
    return [(int(f) // size, int(f) % size) for f in flat]


# --- 02.tour_cost ------------------------------------------------------------------------------
def _tour_cost(start, order) -> float:
    return ordering.tour_cost(start, order)


TOUR_COST = Exercise(
    "02.tour_cost",
    "the cost of an order (eq. 2)",
    points=2,
    reference=_tour_cost,
    forbidden=("mwnav.ordering.tour_cost",),
)


def _leg_sums(start, order):
    path = [start, *order]
    legs = list(itertools.pairwise(path))
    return {
        "manhattan": sum(abs(a[0] - b[0]) + abs(a[1] - b[1]) for a, b in legs),
        "squared": sum((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2 for a, b in legs),
        "no start": sum(math.dist(a, b) for a, b in itertools.pairwise(order)),
        "closed": sum(math.dist(a, b) for a, b in legs) + math.dist(path[-1], start),
    }


_TOUR_HINTS = {
    "manhattan": "that is |dx| + |dy| per leg, eq. 2 uses the straight line sqrt(dx^2 + dy^2)",
    "squared": "that sums squared lengths: take the square root of each leg, then add",
    "no start": "the first leg, from the start to the first cell of the order, is missing",
    "closed": "the tour does not return to the start: it ends at the last cell (the goal)",
}


def _compare_tour(tour_cost, start, order) -> str | None:
    got = tour_cost(start, list(order))
    want = _tour_cost(start, order)
    if close(got, want, tol=1e-9):
        return None
    shown = " -> ".join(str(c) for c in [start, *order][:5])
    shown += " -> ..." if len(order) > 4 else ""
    try:
        value = f"{float(got):g}"
    except (TypeError, ValueError):
        value = repr(got)
    legs = f"{len(order)} leg{'' if len(order) == 1 else 's'}"
    sentence = f"the cost of {shown} ({legs}) should be {want:g} m, yours is {value}"
    for name, wrong in _leg_sums(start, list(order)).items():
        if close(got, wrong, tol=1e-9) and not close(wrong, want, tol=1e-9):
            return f"{sentence}: {_TOUR_HINTS[name]}."
    return f"{sentence}: add the straight-line length of every leg, start first (eq. 2)."


@TOUR_COST.case
def one_leg(tour_cost):
    """(1, 2) -> (4, 6)"""
    return _compare_tour(tour_cost, (1, 2), [(4, 6)])


@TOUR_COST.case
def three_legs(tour_cost):
    """(0, 0) -> (2, 1) -> (5, 5) -> (9, 9)"""
    return _compare_tour(tour_cost, (0, 0), [(2, 1), (5, 5), (9, 9)])


@TOUR_COST.case(core=True)
def random_tours(tour_cost):
    """five random tours of 10 x 10 cells"""
    rng = np.random.default_rng(2)
    for k in (2, 4, 6, 8, 11):
        start, *order = _random_cells(rng, k + 1)
        verdict = _compare_tour(tour_cost, start, order)
        if verdict:
            return verdict
    return None


@TOUR_COST.case
def empty_order(tour_cost):
    """an empty order: the robot is where it must be"""
    got = tour_cost((3, 3), [])
    if not close(got, 0.0):
        return f"the cost of an empty order (nothing to visit) should be 0.0 m, yours is {got!r}."
    return None


# --- 02.greedy_order ---------------------------------------------------------------------------
def _greedy_order(start, waypoints, goal) -> list:
    return ordering.greedy(start, waypoints, goal).order


GREEDY_ORDER = Exercise(
    "02.greedy_order",
    "greedy's order (eq. 1)",
    points=2,
    reference=_greedy_order,
    forbidden=("mwnav.ordering.greedy", "mwnav.ordering.order_waypoints"),
)


def _compare_greedy(greedy_order, what, start, waypoints, goal) -> str | None:
    got = greedy_order(start, list(waypoints), goal)
    want = _greedy_order(start, waypoints, goal)
    try:
        got_list = [tuple(int(v) for v in c) for c in got]
    except (TypeError, ValueError):
        return (
            f"{what}: return a list of cells (the waypoints in order, then the goal), got {got!r}."
        )
    if got_list == want:
        return None
    if got_list == want[:-1]:
        return f"{what}: the order must end with the goal {goal}; yours stops at the last waypoint."
    k = next((k for k, (a, b) in enumerate(zip(got_list, want, strict=False)) if a != b), None)
    if k is None:
        return (
            f"{what}: the order should hold {len(want)} cells (each waypoint once, then the goal), "
            f"yours holds {len(got_list)}."
        )
    here = start if k == 0 else want[k - 1]
    left = [w for w in waypoints if w not in want[:k]]
    mine = got_list[k]
    d_want, d_got = math.dist(here, want[k]), math.dist(here, mine)
    manhattan = abs(here[0] - mine[0]) + abs(here[1] - mine[1])
    best_manhattan = min(abs(here[0] - w[0]) + abs(here[1] - w[1]) for w in left) if left else None
    where = (
        f"{what}: pick {k + 1}, from {here}, should be {want[k]} ({d_want:.3f} m away), "
        f"yours is {mine}"
    )
    if mine in left and math.isclose(d_got, d_want):
        hint = "both are as near: a tie goes to the waypoint listed first"
    elif (
        mine in left and manhattan == best_manhattan and k > 0 and math.dist(start, mine) <= d_want
    ):
        hint = "measure from the last waypoint picked, with the straight line (not |dx| + |dy|)"
    elif mine in left and manhattan == best_manhattan:
        hint = "that is the nearest by |dx| + |dy|; eq. 1 uses the straight line"
    elif mine in left and k > 0 and mine == min(left, key=lambda w: math.dist(start, w)):
        hint = "measure from the waypoint picked last, not from the start"
    elif mine in left:
        hint = f"it is {d_got:.3f} m away: take the nearest remaining waypoint"
    elif mine == goal:
        hint = "the goal comes last, after every waypoint"
    else:
        hint = "that cell is not a remaining waypoint: each waypoint is visited once"
    return f"{where}: {hint}."


@GREEDY_ORDER.case
def on_a_line(greedy_order):
    """waypoints on one row, listed out of order"""
    return _compare_greedy(greedy_order, "a row", (0, 0), [(5, 0), (1, 0), (2, 0)], (9, 0))


@GREEDY_ORDER.case
def nearest_from_the_last_pick(greedy_order):
    """a waypoint near the start that greedy reaches last"""
    waypoints = [(6, 0), (0, 3), (8, 1), (9, 3)]
    return _compare_greedy(greedy_order, "from the last pick", (5, 0), waypoints, (9, 9))


@GREEDY_ORDER.case
def straight_line_not_manhattan(greedy_order):
    """(3, 3) is nearer in a straight line, (5, 0) by |dx| + |dy|"""
    return _compare_greedy(greedy_order, "diagonal", (0, 0), [(5, 0), (3, 3)], (9, 9))


@GREEDY_ORDER.case
def ties_to_the_first_listed(greedy_order):
    """two waypoints equally near"""
    # From (2, 2), (5, 4) and (4, 5) are both sqrt(13) m away: the one listed first wins.
    return _compare_greedy(greedy_order, "a tie", (0, 0), [(5, 4), (4, 5), (2, 2)], (9, 9)) or (
        _compare_greedy(greedy_order, "a tie", (0, 0), [(4, 5), (5, 4), (2, 2)], (9, 9))
    )


@GREEDY_ORDER.case(core=True)
def random_worlds(greedy_order):
    """six random sets of 3 to 9 waypoints"""
    rng = np.random.default_rng(12)
    for k in (3, 4, 5, 6, 8, 9):
        start, goal, *waypoints = _random_cells(rng, k + 2)
        verdict = _compare_greedy(greedy_order, f"random, {k} waypoints", start, waypoints, goal)
        if verdict:
            return verdict
    return None


@GREEDY_ORDER.case
def no_waypoints(greedy_order):
    """no waypoint left: straight to the goal"""
    return _compare_greedy(greedy_order, "no waypoints", (2, 2), [], (7, 3))


# --- 02.probabilistic_order --------------------------------------------------------------------
def _probabilistic_order(start, waypoints, goal, gamma, seed):
    r = ordering.probabilistic(start, waypoints, goal, gamma=gamma, rng=seed)
    return r.order, r.cost, r.examined


PROBABILISTIC_ORDER = Exercise(
    "02.probabilistic_order",
    "Algorithm 1 with its errata fixed, streamed",
    points=3,
    reference=_probabilistic_order,
    forbidden=("mwnav.ordering.probabilistic", "mwnav.ordering.order_waypoints"),
)


def _compare_probabilistic(fn, what, start, waypoints, goal, gamma, seed) -> str | None:
    n = len(waypoints)
    k = sample_size(n, gamma)
    try:
        got = fn(start, list(waypoints), goal, gamma, seed)
    except ValueError as err:
        if str(err).startswith("k must be "):  # sample_ranks refused k
            return (
                f"{what}: sample_ranks refused your sample size ({err}): with {n} waypoints "
                f"and gamma = {gamma:g} examine ceil({n}!/gamma) = {k} orders; gamma divides."
            )
        raise
    try:
        order, cost, examined = got
    except (TypeError, ValueError):
        return f"{what}: return a tuple (order, cost, examined), yours returned {got!r}."
    want_order, want_cost, want_examined = _probabilistic_order(start, waypoints, goal, gamma, seed)
    head = f"{what} ({n} waypoints, gamma = {gamma:g}, seed {seed})"
    if examined != k:
        if examined == math.factorial(n) * gamma:
            hint = "gamma divides the n! orders (the paper's erratum multiplies)"
        elif examined == math.floor(math.factorial(n) / gamma):
            hint = "round n!/gamma up (math.ceil), not down: at least one order is examined"
        else:
            hint = "examine ceil(n!/gamma) orders"
        return f"{head}: examined should be {k}, yours is {examined}: {hint}."
    if order is None or (n and len(order) == 0):
        return (
            f"{head}: no order was picked: min_cost must start at +inf (Algorithm 1's 0 is "
            "shorter than every tour, so no order ever beats it)."
        )
    order = [tuple(int(v) for v in c) for c in order]
    if (
        order[-1:] != [tuple(goal)]
        or sorted(order[:-1]) != sorted(waypoints)
        or len(order) != n + 1
    ):
        return (
            f"{head}: the order must list every waypoint once and then the goal {goal}; "
            f"yours is {order}."
        )
    true_cost = ordering.tour_cost(start, order)
    if not close(cost, true_cost, tol=1e-9):
        return (
            f"{head}: the cost you return, {cost}, is not the cost of your order "
            f"({true_cost:.6g} m): return the best order's cost."
        )
    if not close(cost, want_cost, tol=1e-9):
        worse = cost > want_cost
        return (
            f"{head}: the best of the {k} orders sample_ranks draws for this seed costs "
            f"{want_cost:.6g} m, yours {true_cost:.6g} m: "
            + (
                "keep the order whose cost is lower than min_cost (strictly), over every drawn rank"
                if worse
                else "examine exactly the ranks sample_ranks(n!, ceil(n!/gamma), seed) yields"
            )
            + "."
        )
    return None


@PROBABILISTIC_ORDER.case
def gamma_one_is_the_optimum(fn):
    """gamma = 1 on 5 random waypoints: every order, the optimum"""
    rng = np.random.default_rng(21)
    start, goal, *wps = _random_cells(rng, 7)
    verdict = _compare_probabilistic(fn, "gamma = 1", start, wps, goal, 1.0, 3)
    if verdict is None:
        best = ordering.exact(start, wps, goal).cost
        got = fn(start, list(wps), goal, 1.0, 3)[1]
        if not close(got, best, tol=1e-9):
            return f"gamma = 1 examines every order: the cost should be the optimum {best:.6g} m."
    return verdict


@PROBABILISTIC_ORDER.case
def gamma_divides(fn):
    """6 waypoints, gamma = 2 and 4"""
    rng = np.random.default_rng(22)
    start, goal, *wps = _random_cells(rng, 8)
    return _compare_probabilistic(fn, "gamma = 2", start, wps, goal, 2.0, 5) or (
        _compare_probabilistic(fn, "gamma = 4", start, wps, goal, 4.0, 6)
    )


@PROBABILISTIC_ORDER.case
def rounding_up(fn):
    """4 waypoints, gamma = 5 (24/5 = 4.8 orders) and gamma = 1000"""
    rng = np.random.default_rng(23)
    start, goal, *wps = _random_cells(rng, 6)
    return _compare_probabilistic(fn, "gamma = 5", start, wps, goal, 5.0, 1) or (
        _compare_probabilistic(fn, "gamma = 1000", start, wps[:3], goal, 1000.0, 2)
    )


@PROBABILISTIC_ORDER.case
def random_seeds(fn):
    """five seeds, 3 to 7 waypoints, gamma from 1.5 to 7.5"""
    rng = np.random.default_rng(24)
    for seed, (k, gamma) in enumerate(((3, 1.5), (4, 2.5), (5, 3.0), (6, 7.5), (7, 6.0))):
        start, goal, *wps = _random_cells(rng, k + 2)
        verdict = _compare_probabilistic(fn, "random", start, wps, goal, gamma, 100 + seed)
        if verdict:
            return verdict
    return None


@PROBABILISTIC_ORDER.case
def goal_alone(fn):
    """no waypoint left: the goal alone, one order examined"""
    return _compare_probabilistic(fn, "no waypoints", (1, 1), [], (8, 2), 2.0, 0)


@PROBABILISTIC_ORDER.case
def streams_the_orders(fn):
    """9 waypoints (362 880 orders), gamma = 362 880 / 40: memory stays small"""
    rng = np.random.default_rng(25)
    start, goal, *wps = _random_cells(rng, 11)
    gamma = math.factorial(9) / 40
    tracing = tracemalloc.is_tracing()
    if not tracing:
        tracemalloc.start()
    tracemalloc.reset_peak()
    base = tracemalloc.get_traced_memory()[0]
    try:
        verdict = _compare_probabilistic(fn, "9 waypoints", start, wps, goal, gamma, 9)
        peak = tracemalloc.get_traced_memory()[1] - base
    finally:
        if not tracing:
            tracemalloc.stop()
    if verdict:
        return verdict
    if peak > 8e6:
        return (
            f"9 waypoints, 40 orders examined: your function took {peak / 1e6:.0f} MB: do not "
            "list all n! orders; draw ranks with sample_ranks and unrank them block by block."
        )
    return None

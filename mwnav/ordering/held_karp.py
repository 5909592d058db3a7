"""Held-Karp dynamic programming: the cheapest open path through every waypoint.

The path starts at a fixed node, visits each of ``n`` waypoints once and ends at a fixed goal.
``g[a, S]`` is the cheapest way from waypoint ``a`` through every waypoint of the set ``S``
(``a`` in ``S``) to the goal: ``g[a, S] = min over b in S - {a} of w[a, b] + g[b, S - {a}]``.
It is computed backwards from the goal, one popcount layer of ``S`` after another, so that the
order can be read forwards from the start, taking each time the first waypoint (in input order)
through which the optimum is still reachable: among tied orders the lexicographically first, the
one :func:`mwnav.ordering.best_cost` keeps. No parent table is stored; the walk recomputes.
The same recurrence and tie-break in 24 lines of plain Python, to read first and to
test against: :mod:`mwnav.ordering.held_karp_textbook`.

The table is built by :class:`mwnav.ordering.tables.Tables` (its layout is described there) and
kept by :class:`~mwnav.ordering.planner.OrderingPlanner`, which replans from a new start with
:func:`walk` instead of a new table.

Precision. The table is float32 where that is safe (costs >= 0, finite ones in [1e-30, 1e30]):
half the memory traffic. Its values only shortlist each step's candidates: a waypoint alone
within a rigorous rounding bound (``4 (n + 2) 2^-24`` relative) of the best is the answer
whatever the exact values. Several that close (exact ties are common on grids) are compared in
float64, recomputed from the costs along the few states the float32 table cannot rule out, or,
if those are too many, on a float64 table of the remaining waypoints. Integer costs with sums
below 2^24 are exact in float32 and compared directly.

Why numpy, not a compiled kernel. Four numba kernels of this recurrence were measured on the
2-core project machine: two under load (a dense ``2^n x n`` float32 table, rows pushed
forwards or pulled backwards: 30-44 ms at 16 waypoints against numpy's 26-40 and fast-tsp's
13-22), and two on a quiet machine (pulled rows, over every waypoint or only the members:
2.2-2.4 ms at 14 waypoints, 10-12 ms at 16 and 164-172 ms at 20, against fast-tsp's 1.4, 7.2
and 129 ms in the same run). None was faster than fast-tsp, nor, from 16 waypoints, than the
layouts of :mod:`~mwnav.ordering.tables`, where the table's memory traffic sets the time; and
numba would add 0.4-1.2 s of import and a 1-3 s first compile to every process that plans,
more than the whole planning stage of a mission. Below 16 waypoints numpy's per-call overhead
and the layout's gathers are what remain between this module and fast-tsp.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field

import numpy as np

from mwnav.ordering.tables import Tables

__all__ = ["Refine", "SolveStats", "build", "default_low_bits", "solve", "walk"]

_SINGLE_FROM = 10  # float32 from this many waypoints; below, float64 is just as fast
_SMALL = 13  # one dense block up to this many waypoints; above, a few low bits (measured):
_LOW_BITS = {14: 1, 15: 2, 16: 3, 17: 4, 18: 4, 19: 4, 20: 5, 21: 5}  # 6 from 22
_MAX_BITS = 18  # the most bits either part of a layout may have: 2^18 subsets' indices, ~40 MB
_ROUND = 2.0**-24  # float32 unit roundoff


def _single_safe(every: np.ndarray, low: float) -> bool:
    """Whether float32 tables bound their rounding: costs >= 0, finite ones in [1e-30, 1e30]."""
    if low < 0 or every.max(where=np.isfinite(every), initial=0.0) > 1e30:
        return False
    return bool(low >= 1e-30 or every.min(where=every > 0, initial=1.0) >= 1e-30)


def _integral(inner: np.ndarray, last: np.ndarray) -> bool:
    """Whether every sum the table forms is an integer below 2^24: exact in float32."""
    costs = np.concatenate([inner.ravel(), last])
    finite = costs[np.isfinite(costs)]
    top = finite.max(initial=0.0) * (len(last) + 1)
    return bool(top < 2**24 and np.array_equal(finite, np.rint(finite)))


@dataclass
class SolveStats:
    """What a call of :func:`solve` or :func:`walk` did: pass one as ``stats=`` to fill it in.

    Attributes
    ----------
    tables : list of str
        The dtype of each table built, in order (``"float32"`` first, then ``"float64"`` when
        near-ties fell back to a float64 table of the remaining waypoints).
    refined : int
        States ``g[a, S]`` recomputed in float64 to decide near-ties of a float32 table.
    """

    tables: list[str] = field(default_factory=list)
    refined: int = 0


def solve(
    first: np.ndarray,
    inner: np.ndarray,
    last: np.ndarray,
    *,
    tie_tol: float = 1e-9,
    low_bits: int | None = None,
    precision: str = "auto",
    refine_budget: int | None = None,
    stats: SolveStats | None = None,
) -> list[int]:
    """The cheapest order of the waypoints: start -> every waypoint once -> goal.

    Parameters
    ----------
    first : (n,) array
        ``first[a]``: cost from the start to waypoint a.
    inner : (n, n) array
        ``inner[a, b]``: cost from waypoint a to waypoint b (the diagonal is ignored).
    last : (n,) array
        ``last[a]``: cost from waypoint a to the goal. Costs may be inf (no path), not nan.
    tie_tol : float
        Totals within ``tie_tol * max(1, |optimum|)`` of the optimum count as optimal, and the
        lexicographically first such order (in waypoint index) is returned.
    low_bits : int, optional
        Subset bits kept dense inside a block: a layout choice, every value gives the same
        answer. Default: all of them up to 13 waypoints, else 1 to 6 (the fastest measured).
    precision : {"auto", "single", "double"}
        Table dtype. "auto" uses float32 from 10 waypoints when the costs allow it; "single"
        forces float32 where it is safe (ties are still decided in float64); "double" float64.
    refine_budget : int, optional
        The most states a float32 table's near-ties may recompute in float64 before the rest is
        solved on a float64 table (same answer; default: grows with the waypoints left).
    stats : SolveStats, optional
        Filled in with the tables built and the states refined.

    Returns
    -------
    list of int
        Waypoint indices in visiting order.

    Examples
    --------
    >>> from mwnav.ordering.held_karp import solve
    >>> first, last = np.array([1.0, 2.0, 9.0]), np.array([9.0, 2.0, 1.0])
    >>> inner = np.array([[0.0, 1.0, 5.0], [1.0, 0.0, 1.0], [5.0, 1.0, 0.0]])
    >>> solve(first, inner, last)
    [0, 1, 2]
    >>> solve(first, np.ones((3, 3)), np.ones(3))  # 1 + 1 + 1 + 1 from waypoint 0: ties
    [0, 1, 2]
    """
    first, inner, last = (np.asarray(a, dtype=np.float64) for a in (first, inner, last))
    n = len(last)
    if first.shape != (n,) or inner.shape != (n, n):
        raise ValueError(
            f"first {first.shape}, inner {inner.shape}, last {last.shape}: give n, (n, n), n costs"
        )
    every, low = _costs(first, inner, last)
    _check_layout(precision, low_bits)
    if refine_budget is not None and (not _is_int(refine_budget) or refine_budget < 0):
        raise ValueError(f"refine_budget must be an int >= 0 or None, got {refine_budget!r}")
    stats = SolveStats() if stats is None else stats
    if n == 0:
        return []
    table = _build(inner, last, every, low, low_bits, precision, stats)
    return _walk(first, inner, last, table.tables, tie_tol, stats, budget=refine_budget)


def _costs(*arrays: np.ndarray) -> tuple[np.ndarray, float]:
    every = np.concatenate([np.ravel(a) for a in arrays])
    low = every.min(initial=math.inf)  # nan if any is nan
    if math.isnan(low) or low == -math.inf:
        raise ValueError("costs contain nan or -inf: give finite costs, or inf for no path")
    return every, float(low)


@dataclass(frozen=True, eq=False)
class Table:
    """A built table: the costs it holds (float64) and ``g[a, S]`` for every subset S.

    ``inner`` and ``last`` are what :func:`walk` needs besides the start's costs; the table is
    valid for exactly these costs (compare them to decide whether it can be reused).
    """

    inner: np.ndarray
    last: np.ndarray
    tables: Tables
    low_bits: int


def default_low_bits(n: int) -> int:
    """The fastest layout measured for ``n`` waypoints: dense up to 13, then 1 to 6 low bits."""
    return n if n <= _SMALL else _LOW_BITS.get(n, 6)


def _build(inner, last, every, low, low_bits, precision, stats: SolveStats) -> Table:
    n = len(last)
    low_bits = default_low_bits(n) if low_bits is None else int(low_bits)
    t = min(n, low_bits)
    if max(t, n - t) > _MAX_BITS:
        raise ValueError(
            f"low_bits={low_bits} at {n} waypoints needs the subsets of {max(t, n - t)} bits, "
            f"whose index tables take gigabytes: give low_bits from {n - _MAX_BITS} to "
            f"{_MAX_BITS}, or None for the fastest measured"
        )
    single = precision == "single" or (precision == "auto" and n >= _SINGLE_FROM)
    dtype = np.float32 if single and _single_safe(every, low) else np.float64
    inner, last = inner.copy(), last.copy()
    inner.flags.writeable = last.flags.writeable = False
    stats.tables.append(np.dtype(dtype).name)
    return Table(inner, last, Tables(inner, last, range(n), dtype, low_bits), low_bits)


def build(
    inner: np.ndarray,
    last: np.ndarray,
    *,
    low_bits: int | None = None,
    precision: str = "auto",
) -> Table:
    """The table of best completions ``g[a, S]`` (waypoint a, through S, to the goal).

    Built backwards from the goal, it answers every start and every subset of the waypoints:
    :func:`walk` reads an order from it in O(n^2) without a new table. Arguments as for
    :func:`solve`.

    Examples
    --------
    >>> from mwnav.ordering.held_karp import build, walk
    >>> inner = np.array([[0.0, 1.0, 5.0], [1.0, 0.0, 1.0], [5.0, 1.0, 0.0]])
    >>> table = build(inner, np.array([9.0, 2.0, 1.0]))
    >>> walk(table, np.array([1.0, 2.0, 9.0])), walk(table, np.array([9.0, 2.0, 0.5]), [0, 2])
    ([0, 1, 2], [2, 0])
    """
    inner, last = (np.asarray(a, dtype=np.float64) for a in (inner, last))
    n = len(last)
    if last.shape != (n,) or inner.shape != (n, n):
        raise ValueError(f"inner {inner.shape}, last {last.shape}: give (n, n) and n costs")
    _check_layout(precision, low_bits)
    every, low = _costs(inner, last)
    return _build(inner, last, every, low, low_bits, precision, SolveStats())


def walk(
    table: Table,
    first: np.ndarray,
    subset: list[int] | None = None,
    *,
    tie_tol: float = 1e-9,
    stats: SolveStats | None = None,
) -> list[int]:
    """The cheapest order of the waypoints ``subset`` (default all) from a start with costs
    ``first`` (``first[a]``: start to waypoint a; entries outside ``subset`` are ignored).

    The same order as :func:`solve` on those waypoints, ties included, read from the table;
    ``stats`` as for :func:`solve` (a table is built only for negative start costs).
    """
    stats = SolveStats() if stats is None else stats
    n = len(table.last)
    first = np.asarray(first, dtype=np.float64)
    if first.shape != (n,):
        raise ValueError(f"first {first.shape}: give {n} costs, one per waypoint of the table")
    left = list(range(n)) if subset is None else sorted(set(subset))
    if left and not 0 <= left[0] <= left[-1] < n:
        raise ValueError(f"subset {subset}: give waypoint indices in [0, {n})")
    _, low = _costs(first[left])
    tables = table.tables
    if tables.single and low < 0:  # float32's rounding bound needs costs >= 0
        tables = Tables(table.inner, table.last, range(n), np.float64, table.low_bits)
        stats.tables.append("float64")
    return _walk(first, table.inner, table.last, tables, tie_tol, stats, left)


def _check_layout(precision: object, low_bits: object) -> None:
    if precision not in ("auto", "single", "double"):
        raise ValueError(f"precision must be 'auto', 'single' or 'double', got {precision!r}")
    if low_bits is not None and (not _is_int(low_bits) or low_bits < 0):
        raise ValueError(f"low_bits must be an int >= 0 or None, got {low_bits!r}")


def _is_int(value: object) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


class _OverBudget(Exception):
    """The near-optimal states are too many: a float64 table is then cheaper."""


class Refine:
    """Float64 ``g[a, S]`` on demand: the recursion follows only the predecessors whose float32
    value is within the rounding bound of the best (no other can be the minimum), memoised.

    ``refine(a, mask)`` is the float64 value of the state; past ``budget`` new states it
    raises, and the caller solves the rest on a float64 table instead.
    """

    def __init__(self, inner, last, tables: Tables, budget: int) -> None:
        self.w, self.last, self.tables, self.budget = inner.tolist(), last.tolist(), tables, budget
        self.memo: dict[tuple[int, int], float] = {}
        self.computed = 0  # states computed (memo misses)

    def __call__(self, a: int, mask: int) -> float:
        key, rest = (a, mask), mask ^ (1 << a)
        if key not in self.memo:
            self.budget -= 1
            if self.budget < 0:
                raise _OverBudget
            self.computed += 1
            column, row = self.tables.values(rest) if rest else [], self.w[a]
            near = [(row[b] + column[b], b) for b in range(len(row)) if rest >> b & 1]
            low = min(near)[0] if near else 0.0
            bound = low + 4 * (len(row) + 2) * _ROUND * low
            best = [row[b] + self(b, rest) for v, b in near if v <= bound] if low < math.inf else []
            self.memo[key] = min(best) if best else self.last[a] if not rest else math.inf
        return self.memo[key]


def _first_fit(through: list[float], opt: float | None, tie_tol: float) -> tuple[int, float]:
    """The first total tied with the optimum (``None``: this step's minimum), and the optimum."""
    low = min(through)
    opt = low if opt is None else opt
    limit = opt + tie_tol * max(1.0, abs(opt)) if opt < math.inf else math.inf
    k = next((k for k, v in enumerate(through) if v <= limit), None)
    return (through.index(low) if k is None else k), opt  # fallback: float noise


def _walk(first, inner, last, tables, tie_tol, stats, left=None, budget=None) -> list[int]:
    """Read the order forwards: each time the first waypoint that can still be optimal."""
    n = len(last)
    rows, row, head = inner.tolist(), first.tolist(), 0.0
    left = list(range(n)) if left is None else list(left)
    remaining, seq, opt = sum(1 << a for a in left), [], None
    refine = integral = None
    while left:
        column = tables.values(remaining)
        through = [head + row[a] + column[a] for a in left]
        if tables.single:
            low = min(through)
            # float32 values err by at most 2 (n + 2) units of 2^-24 relative on either side
            bound = low + 4 * (n + 2) * _ROUND * low + 2 * tie_tol * max(1.0, low)
            near = [k for k, v in enumerate(through) if v <= bound] if low < math.inf else [0]
            if len(near) == 1:  # every optimal order continues here: no exact value needed
                k = near[0]
            else:
                integral = _integral(inner, last) if integral is None else integral
                try:  # unless integral (then exact in float32): the tie decided in float64
                    if not integral:
                        # a state costs about 2 m us, a float64 table m^2 2^m ns; grid ties
                        # need about 30 states (measured)
                        m = len(left)
                        budget = max(64, m << m >> 11) if budget is None else budget
                        refine = refine or Refine(inner, last, tables, budget)
                        before = refine.computed
                        try:
                            exact = {k: refine(left[k], remaining) for k in near}
                        finally:
                            stats.refined += refine.computed - before
                        through = [
                            head + row[a] + exact.get(k, math.inf) for k, a in enumerate(left)
                        ]
                except _OverBudget:  # many near-ties: the rest on a float64 table
                    tables = Tables(inner, last, left, np.float64, default_low_bits(len(left)))
                    stats.tables.append("float64")
                    column = tables.values(remaining)
                    through = [head + row[a] + column[a] for a in left]
                k, opt = _first_fit(through, opt, tie_tol)
        else:
            k, opt = _first_fit(through, opt, tie_tol)
        a = left.pop(k)
        head += row[a]
        row, remaining = rows[a], remaining ^ (1 << a)
        seq.append(a)
    return seq

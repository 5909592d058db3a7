"""Held-Karp dynamic programming: the cheapest open path through every waypoint.

The path starts at a fixed node, visits each of ``n`` waypoints once and ends at a fixed goal.
``g[a, S]`` is the cheapest way from waypoint ``a`` through every waypoint of the set ``S``
(``a`` in ``S``) to the goal: ``g[a, S] = min over b in S - {a} of w[a, b] + g[b, S - {a}]``.
It is computed backwards from the goal, one popcount layer of ``S`` after another, so that the
order can be read forwards from the start, taking each time the first waypoint (in input order)
through which the optimum is still reachable: among tied orders the lexicographically first, the
one :func:`mwnav.ordering.best_cost` keeps. No parent table is stored; the walk recomputes.

Layout. The bits of ``S`` are split into ``t`` low and ``r = n - t`` high bits. A layer is kept
per *group* (the popcount ``p`` of the high part) as an array ``(blocks, rows, columns)``: one
block per high part, one column per low part (numeric order, plus an inf padding column), one
row per possible predecessor: every low bit (inf where absent), then only the ``p`` high members.
A transition is a broadcast add and a ``minimum.reduce`` over a chunk of blocks (targets: every
low bit and the high non-members), so no gather sits in the inner loop; two gathers then place
the results under their new sets: whole rows for a new high bit, a fixed index within a block
for a new low bit (the padding column supplies the inf of impossible entries). With ``t = n``
this is the plain dense formulation, which is fastest for small ``n``.

Precision. The table is float32 where that is safe (costs >= 0, finite ones in [1e-30, 1e30]):
half the memory traffic. Its values only shortlist each step's candidates: a waypoint alone
within a rigorous rounding bound (``4 (n + 2) 2^-24`` relative) of the best is the answer
whatever the exact values. Several that close (exact ties are common on grids) are compared in
float64, recomputed from the costs along the few states the float32 table cannot rule out, or,
if those are too many, on a float64 table of the remaining waypoints. Integer costs with sums
below 2^24 are exact in float32 and compared directly.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

__all__ = ["solve"]

_BUDGET = 1 << 20  # entries of the min-plus temporary per numpy call: few calls (measured)
_BUFSIZE, _LONG_ROW = 128, 150  # a ufunc buffer shorter than long rows: unbuffered, 2x faster
_SINGLE_FROM = 10  # float32 from this many waypoints; below, float64 is just as fast
_SMALL, _LOW = 16, 14  # one dense block up to _SMALL waypoints, else _LOW low bits (measured)
_ROUND = 2.0**-24  # float32 unit roundoff


@lru_cache(maxsize=16)
def _cube(bits: int):
    """Subsets of ``range(bits)`` by popcount: masks (numeric order), ranks, members, others."""
    masks = np.arange(1 << bits)
    bit = (masks[:, None] >> np.arange(bits)) & 1
    count = bit.sum(axis=1)
    layers = [masks[count == s] for s in range(bits + 1)]
    rank = np.empty(1 << bits, dtype=np.intp)
    for layer in layers:
        rank[layer] = np.arange(len(layer))
    rank.flags.writeable = False
    members = [np.nonzero(bit[layer])[1].reshape(len(layer), s) for s, layer in enumerate(layers)]
    others = [np.nonzero(1 - bit[layer])[1].reshape(len(layer), -1) for layer in layers]
    return rank, layers, members, others


@lru_cache(maxsize=16)
def _ranks(bits: int) -> list[int]:
    """Rank of each mask among the masks of its popcount (a list: fast scalar lookups)."""
    return _cube(bits)[0].tolist()


@lru_cache(maxsize=16)
def _low_index(t: int) -> list[np.ndarray | None]:
    """Per low popcount s: the flat source, in a block's plane, of each (low target, column)."""
    rank, layers, _, _ = _cube(t)
    index: list[np.ndarray | None] = [None]
    for s in range(1, t + 1):
        width = math.comb(t, s - 1) + 1  # the source plane's columns, padding last
        j, masks = np.arange(t)[:, None], layers[s][None, :]
        src = np.where(masks >> j & 1, rank[masks ^ (1 << j)], width - 1)
        src = np.concatenate([src, np.full((t, 1), width - 1)], axis=1)  # padding stays inf
        index.append((j * width + src).ravel())
    return index


@lru_cache(maxsize=16)
def _high_index(r: int, t: int) -> list[np.ndarray | None]:
    """Per high popcount p: the source row (block, target row) of each (block, high member)."""
    rank, layers, members, _ = _cube(r)
    index: list[np.ndarray | None] = [None]
    for p in range(1, r + 1):
        q = members[p]  # (blocks, p)
        prev = layers[p][:, None] ^ (1 << q)
        below = np.cumsum((prev[..., None] >> np.arange(r)) & 1, axis=-1)
        rank_q = q - np.take_along_axis(below, q[..., None], -1)[..., 0]  # among non-members
        index.append(rank[prev] * (t + r - p + 1) + t + rank_q)
    return index


class _Tables:
    """Every layer of ``g`` for the waypoints ``nodes`` (global indices), in one dtype."""

    def __init__(self, inner, last, nodes, dtype, low_bits):
        n = len(nodes)
        self.nodes, self.identity = list(nodes), list(nodes) == list(range(n))
        self.t, self.single = (t := min(n, low_bits)), dtype == np.float32
        self.r, self.bufsize = n - t, None
        self.rank_lo, self.rank_hi = _ranks(t), _ranks(self.r)
        if not self.identity:
            inner, last = inner[np.ix_(nodes, nodes)], last[nodes]
        w, to_goal = inner.astype(dtype), last.astype(dtype)
        with np.errstate():  # restores numpy's ufunc buffer size on exit (see _rows)
            self.layers = self._dense(w, to_goal) if t == n else self._blocked(w, to_goal)

    def _rows(self, length: int) -> None:
        """Suit numpy's ufunc buffer to broadcasts over rows of ``length`` entries. Measured:
        numpy gathers rows shorter than its buffer into it, which pays for short rows but
        halves the speed on long ones."""
        size = _BUFSIZE if length >= _LONG_ROW else 8192
        if size != self.bufsize:  # setting it costs microseconds
            np.setbufsize(size)
            self.bufsize = size

    def _dense(self, w, to_goal):
        n, low = len(w), _low_index(len(w))
        weights = np.ascontiguousarray(w.T)[:, :, None]  # [pred, target]
        widths = [math.comb(n, k) + 1 for k in range(n + 1)]
        ends = np.cumsum([0, *widths[1:]]).tolist()
        store = np.empty(n * ends[-1], w.dtype)  # one allocation: huge pages, few faults
        g = store[: n * ends[1]].reshape(n, -1)
        g.fill(np.inf)
        g[np.arange(n), np.arange(n)] = to_goal
        layers, step = [None, g], max(1, _BUDGET // (n * n))
        buffer = np.empty(n * n * min(step, max(widths)), w.dtype)
        h = np.empty(n * max(widths), w.dtype)
        for k in range(1, n):
            cols = widths[k]
            out = h[: n * cols].reshape(n, cols)
            for a in range(0, cols, step):  # usually one chunk
                b = min(cols, a + step)
                tmp = buffer[: n * n * (b - a)].reshape(n, n, b - a)
                self._rows(b - a)
                np.add(weights, g[:, None, a:b], out=tmp)
                np.minimum.reduce(tmp, axis=0, out=out[:, a:b] if b - a < cols else out)
            flat = store[n * ends[k] : n * ends[k + 1]]
            np.take(out.ravel(), low[k + 1], out=flat, mode="clip")
            layers.append(g := flat.reshape(n, -1))
        return layers

    def _blocked(self, w, to_goal):
        t, r, dtype = self.t, self.r, w.dtype
        _, highs, members, others = _cube(r)
        weights = []  # per group p: w[target, pred row] of every block, (P, blocks, T, 1)
        for p in range(r + 1):
            tile = np.tile(np.arange(t), (len(highs[p]), 1))
            pred = np.concatenate([tile, t + members[p]], axis=1)
            targ = np.concatenate([tile, t + others[p]], axis=1)
            weights.append(w[targ[None, :, :], pred.T[:, :, None]][..., None])
        shapes = [  # (k, p) -> (blocks, rows, columns)
            {
                p: (math.comb(r, p), t + p, math.comb(t, k - p) + 1)
                for p in range(max(0, k - t), min(r, k) + 1)
            }
            for k in range(t + r + 1)
        ]
        store = np.empty(sum(math.prod(v) for d in shapes for v in d.values()), dtype)
        used, layers = 0, []  # one allocation for every layer: huge pages, few page faults
        for d in shapes:
            layers.append({})
            for p, shape in d.items():
                layers[-1][p] = store[used : used + math.prod(shape)].reshape(shape)
                used += math.prod(shape)
        for g in layers[1].values():
            g.fill(np.inf)
        layers[1][1][:, t, 0] = to_goal[t:]
        if t:
            layers[1][0][0, np.arange(t), np.arange(t)] = to_goal[:t]
        low, high = _low_index(t), _high_index(r, t)
        size = max(  # the largest layer of results
            (sum(v[0] * (t + r - p) * v[2] for p, v in d.items()) for d in shapes[1:-1]), default=0
        )
        work, buffer = np.empty(size, dtype), np.empty(_BUDGET, dtype)
        for k in range(1, t + r):
            h, used = {}, 0  # this layer's results, carved out of one reused workspace
            for p, g in layers[k].items():
                shape = (len(g), t + r - p, g.shape[2])
                h[p] = work[used : used + math.prod(shape)].reshape(shape)
                used += math.prod(shape)
                self._minplus(g, weights[p], 0 if k - p else t, buffer, h[p])
            for p, g in layers[k + 1].items():
                s = k + 1 - p
                if s:  # a new low bit: a fixed gather inside each block's plane
                    out = g[:, :t].reshape(len(g), -1)
                    np.take(h[p].reshape(len(g), -1), low[s], axis=1, out=out, mode="clip")
                else:
                    g[:, :t] = np.inf
                if p:  # a new high bit: whole rows of the block without it
                    src = h[p - 1].reshape(-1, g.shape[2])
                    np.take(src, high[p], axis=0, out=g[:, t:], mode="clip")
        return layers

    def values(self, mask: int) -> list[float]:
        """``g[a, mask]`` for every global waypoint a (inf where a is not in mask)."""
        if self.identity:
            local = mask
        else:
            local = sum(1 << i for i, a in enumerate(self.nodes) if mask >> a & 1)
        t, layer = self.t, self.layers[local.bit_count()]
        lo, hi = self.rank_lo[local & ((1 << t) - 1)], local >> t
        if not self.r:  # dense: one (waypoints, columns) array per layer
            column = layer[:, lo].tolist()
            if self.identity:
                return column
        else:
            column = layer[hi.bit_count()][self.rank_hi[hi], :, lo].tolist()
        out = [math.inf] * (max(self.nodes) + 1)
        for i in range(t):
            out[self.nodes[i]] = column[i]
        for value, q in zip(column[t:], (q for q in range(self.r) if hi >> q & 1), strict=True):
            out[self.nodes[t + q]] = value
        return out

    def _minplus(self, g, weights, skip, buffer, h) -> None:
        """``h[block, target, col] = min over rows of w[target, row] + g[block, row, col]``.

        ``skip`` leading rows are left out (the low rows when the sets have no low member).
        """
        w, src = weights[skip:], g.transpose(1, 0, 2)[skip:, :, None, :]
        rows, blocks, targets, cols = len(w), len(g), h.shape[1], h.shape[2]
        step = max(1, _BUDGET // (rows * targets * cols))
        width = cols if step > 1 else max(1, _BUDGET // (rows * targets))  # or split columns
        for a in range(0, blocks, step):
            b = min(blocks, a + step)
            for c in range(0, cols, width):
                d = min(cols, c + width)
                tmp = buffer[: rows * (b - a) * targets * (d - c)]
                tmp = tmp.reshape(rows, b - a, targets, d - c)
                self._rows(d - c)
                np.add(w[:, a:b], src[:, a:b, :, c:d], out=tmp)
                np.minimum.reduce(tmp, axis=0, out=h[a:b, :, c:d])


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


def solve(
    first: np.ndarray,
    inner: np.ndarray,
    last: np.ndarray,
    *,
    tie_tol: float = 1e-9,
    low_bits: int | None = None,
    precision: str = "auto",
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
        answer. Default: all of them up to 16 waypoints, else 14.
    precision : {"auto", "single", "double"}
        Table dtype. "auto" uses float32 from 10 waypoints when the costs allow it; "single"
        forces float32 where it is safe (ties are still decided in float64); "double" float64.

    Returns
    -------
    list of int
        Waypoint indices in visiting order.

    Examples
    --------
    >>> from mwnav.held_karp import solve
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
    every = np.concatenate([first, inner.ravel(), last])
    low = every.min(initial=math.inf)  # nan if any is nan
    if math.isnan(low) or low == -math.inf:
        raise ValueError("costs contain nan or -inf: give finite costs, or inf for no path")
    if precision not in ("auto", "single", "double"):
        raise ValueError(f"precision must be 'auto', 'single' or 'double', got {precision!r}")
    if low_bits is not None and (type(low_bits) is not int or low_bits < 0):
        raise ValueError(f"low_bits must be an int >= 0 or None, got {low_bits!r}")
    if n == 0:
        return []
    if low_bits is None:
        low_bits = n if n <= _SMALL else _LOW
    single = precision == "single" or (precision == "auto" and n >= _SINGLE_FROM)
    dtype = np.float32 if single and _single_safe(every, low) else np.float64
    tables = _Tables(inner, last, range(n), dtype, low_bits)
    return _walk(first, inner, last, tables, tie_tol, low_bits)


class _OverBudget(Exception):
    """The near-optimal states are too many: a float64 table is then cheaper."""


class _Refine:
    """Float64 ``g[a, S]`` on demand: the recursion follows only the predecessors whose float32
    value is within the rounding bound of the best (no other can be the minimum), memoised."""

    def __init__(self, inner, last, tables, budget):
        self.w, self.last, self.tables, self.budget = inner.tolist(), last.tolist(), tables, budget
        self.memo: dict[tuple[int, int], float] = {}

    def __call__(self, a: int, mask: int) -> float:
        key, rest = (a, mask), mask ^ (1 << a)
        if key not in self.memo:
            self.budget -= 1
            if self.budget < 0:
                raise _OverBudget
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


def _walk(first, inner, last, tables, tie_tol, low_bits) -> list[int]:
    """Read the order forwards: each time the first waypoint that can still be optimal."""
    n = len(last)
    rows, row, head = inner.tolist(), first.tolist(), 0.0
    remaining, left, seq, opt = (1 << n) - 1, list(range(n)), [], None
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
                        refine = refine or _Refine(inner, last, tables, max(64, m << m >> 11))
                        exact = {k: refine(left[k], remaining) for k in near}
                        through = [
                            head + row[a] + exact.get(k, math.inf) for k, a in enumerate(left)
                        ]
                except _OverBudget:  # many near-ties: the rest on a float64 table
                    tables = _Tables(inner, last, left, np.float64, low_bits)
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

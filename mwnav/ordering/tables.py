"""Held-Karp's table ``g[a, S]`` for every waypoint a and subset S, laid out for numpy.

A transition is a min-plus product: ``g[b, S + b] = min over a in S of w[b, a] + g[a, S]``. numpy
does it as a broadcast add into a temporary and a ``minimum.reduce`` over the predecessors, then
a gather places each result under its new set. What the layout decides is how much of that work
is wasted on absent predecessors (``a`` not in ``S``) and present targets (``b`` in ``S``), and
how many numpy calls it takes.

Dense (``t = n`` low bits): a layer is one array ``(waypoints, sets + 1)``, a row per waypoint
(inf where absent) and an inf padding column. The weights are one scalar per (target,
predecessor), broadcast along rows thousands of sets long, and a layer takes three calls; but
about three quarters of the work is wasted (``n^2`` entries per set against ``k (n - k)``).
Fastest up to 13 waypoints.

Blocked (``t < n``): the bits of ``S`` are split into ``t`` low and ``r = n - t`` high bits, and
a layer is kept per *group*, the popcount ``p`` of the high part, as an array ``(rows, columns,
blocks)``: a row per possible predecessor, every low bit (inf where absent) then only the ``p``
high members, in ascending order; a column per low part; a block per high part, innermost, so
that numpy's loops run along thousands of blocks. The targets are every low bit and the high
non-members, so only the low bits waste work. Here the weights differ per block; they are
gathered once per group, ``(rows, targets, blocks)``, and serve all ``2^t`` low parts. A new low
bit moves whole block rows of the result, a new high bit single entries (from the blocks without
it); the result plane's extra inf row supplies the entries of absent low bits. Few low bits
waste little but gather many weights, many low bits the reverse: 1, 2, 3 low bits at 14, 15,
16 waypoints, 4 at 17-19, 5 at 20-21 and 6 from 22 were fastest (measured;
:func:`mwnav.ordering.held_karp.default_low_bits`).

Speed. The blocked layout cuts the min-plus temporary into pieces of at most
:data:`mwnav.ordering.blocked.BUDGET` entries, which stay in the L2 cache. numpy gathers
broadcast rows shorter than its ufunc buffer into that buffer, which pays for short rows but
halves the speed on long ones (measured: 20-45 % of a whole solve at 12-16 waypoints), so the
build sets the buffer size per transition, inside :func:`buffer_size`, which restores the
caller's size on exit, also on an error.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager
from functools import lru_cache

import numpy as np

from mwnav.ordering import blocked
from mwnav.ordering.subsets import cube, ranks

__all__ = ["Tables", "buffer_size"]

_BUDGET = 1 << 20  # entries of the dense min-plus temporary: one call per layer up to 13 waypoints


@contextmanager
def buffer_size() -> Iterator[None]:
    """Restore numpy's ufunc buffer size (:func:`numpy.getbufsize`) when the block exits.

    Examples
    --------
    >>> from mwnav.ordering.tables import buffer_size
    >>> before = np.getbufsize()
    >>> with buffer_size():
    ...     _ = np.setbufsize(128)
    >>> np.getbufsize() == before
    True
    """
    saved = np.getbufsize()
    try:
        yield
    finally:
        np.setbufsize(saved)


@lru_cache(maxsize=16)
def _low_index(t: int) -> list[np.ndarray | None]:
    """Per low popcount s: the flat source, in a block's plane, of each (low target, column)."""
    rank, layers, _, _ = cube(t)
    index: list[np.ndarray | None] = [None]
    for s in range(1, t + 1):
        width = math.comb(t, s - 1) + 1  # the source plane's columns, padding last
        j, masks = np.arange(t)[:, None], layers[s][None, :]
        src = np.where(masks >> j & 1, rank[masks ^ (1 << j)], width - 1)
        src = np.concatenate([src, np.full((t, 1), width - 1)], axis=1)  # padding stays inf
        index.append((j * width + src).ravel())
    return index


class Tables:
    """Every layer of ``g`` for the waypoints ``nodes`` (global indices), in one dtype."""

    def __init__(self, inner, last, nodes, dtype, low_bits):
        n = len(nodes)
        self.nodes, self.identity = list(nodes), list(nodes) == list(range(len(last)))
        self.t, self.single = (t := min(n, low_bits)), dtype == np.float32
        self.r, self.bufsize = n - t, None
        self.rank_lo, self.rank_hi = ranks(t), ranks(self.r)
        if not self.identity:
            inner, last = inner[np.ix_(nodes, nodes)], last[nodes]
        w, to_goal = inner.astype(dtype), last.astype(dtype)
        with buffer_size():  # _rows changes it: restored on exit, also on an error
            if t == n:
                self.layers = self._dense(w, to_goal)
            else:
                self.layers = blocked.build(w, to_goal, t, self._bufsize)

    def _rows(self, length: int) -> None:
        """Suit numpy's ufunc buffer to broadcasts over rows of ``length`` entries."""
        self._bufsize(blocked.ufunc_buffer(length))

    def _bufsize(self, size: int) -> None:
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
            column = layer[hi.bit_count()][:, lo, self.rank_hi[hi]].tolist()
        out = [math.inf] * (max(self.nodes) + 1)
        for i in range(t):
            out[self.nodes[i]] = column[i]
        for value in column[t:]:  # the high members, ascending: each set bit, lowest first
            out[self.nodes[t + (hi & -hi).bit_length() - 1]] = value
            hi &= hi - 1
        return out

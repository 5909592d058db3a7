"""Held-Karp's table ``g[a, S]`` for every waypoint a and subset S, laid out for numpy.

Layout. The bits of ``S`` are split into ``t`` low and ``r = n - t`` high bits. A layer is kept
per *group* (the popcount ``p`` of the high part) as an array ``(blocks, rows, columns)``: one
block per high part, one column per low part (numeric order, plus an inf padding column), one
row per possible predecessor: every low bit (inf where absent), then only the ``p`` high members.
A transition is a broadcast add and a ``minimum.reduce`` over a chunk of blocks (targets: every
low bit and the high non-members), so no gather sits in the inner loop; two gathers then place
the results under their new sets: whole rows for a new high bit, a fixed index within a block
for a new low bit (the padding column supplies the inf of impossible entries). With ``t = n``
this is the plain dense formulation, which is fastest for small ``n``.

Speed. numpy gathers broadcast rows shorter than its ufunc buffer into that buffer, which pays
for short rows but halves the speed on long ones (measured: 20-45 % of a whole solve at 12-16
waypoints), so the build sets the buffer size per transition, inside :func:`buffer_size`, which
restores the caller's size on exit, also on an error.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager
from functools import lru_cache

import numpy as np

__all__ = ["Tables", "buffer_size"]

_BUDGET = 1 << 20  # entries of the min-plus temporary per numpy call: few calls (measured)
_BUFSIZE, _LONG_ROW = 128, 150  # a ufunc buffer shorter than long rows: unbuffered, 2x faster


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


class Tables:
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
        with buffer_size():  # _rows changes it: restored on exit, also on an error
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

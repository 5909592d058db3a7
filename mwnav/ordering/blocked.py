"""The blocked layout of the Held-Karp table (:mod:`mwnav.ordering.tables` describes it).

A layer ``k`` is kept per group ``p`` (the popcount of the high ``r`` bits) as an array
``(rows, columns, blocks)``: rows are the predecessors (the ``t`` low bits, inf where absent,
then the ``p`` high members, ascending), columns the low parts, blocks the high parts. A
transition writes a result plane ``(columns * targets + 1, blocks)`` per group, column-major
(the targets of a column are the ``t`` low bits, then the high non-members), whose last row is
inf; two gathers then place it under the new sets: block rows for a new low bit, single entries
for a new high bit, taken column by column with one index for every column.

Everything but the costs depends only on ``(t, r)``: :func:`plan` works it out once (shapes,
offsets, chunks, buffer sizes) and the index arrays are kept in a byte-bounded cache, so a
build is a short loop of numpy calls.
"""

from __future__ import annotations

import math
import threading
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache, partial

import numpy as np

from mwnav.ordering.subsets import cube

__all__ = ["INDICES", "IndexCache", "build", "plan", "ufunc_buffer"]

BUDGET = 1 << 18  # entries of a min-plus temporary per numpy call: 1 MB, in L2 (measured)
_LONG_ROW = 150  # rows at least this long run faster with a short ufunc buffer (measured)


def ufunc_buffer(length: int) -> int:
    """numpy's ufunc buffer size for broadcasts along rows of ``length`` entries. Measured:
    numpy gathers rows shorter than its buffer into it, which pays for short rows but halves
    the speed on long ones."""
    return 128 if length >= _LONG_ROW else 8192


class IndexCache:
    """Gather indices by key, kept while their bytes stay under ``limit`` (least recent out).

    They depend only on the layout, so the sizes a process solves again and again (a mission's
    replans) reuse them. :func:`build` uses the cache only for layouts whose indices all fit
    (up to 20 waypoints): a larger one would push out its own indices in every build.
    """

    def __init__(self, limit: int):
        self.limit, self.used, self.items = limit, 0, OrderedDict()
        self.lock = threading.Lock()  # builds in several threads share it

    def get(self, key: tuple, make: Callable[[], np.ndarray]) -> np.ndarray:
        with self.lock:
            if key in self.items:
                self.items.move_to_end(key)
                return self.items[key]
        value = np.ascontiguousarray(make())  # numpy's take is twice as fast on these
        value.flags.writeable = False
        with self.lock:
            if key not in self.items and value.nbytes <= self.limit:
                self.items[key] = value
                self.used += value.nbytes
                while self.used > self.limit:
                    self.used -= self.items.popitem(last=False)[1].nbytes
        return value


class _NoCache:
    """The same interface, keeping nothing: for layouts whose indices outgrow the cache."""

    @staticmethod
    def get(key: tuple, make: Callable[[], np.ndarray]) -> np.ndarray:
        return np.ascontiguousarray(make())


INDICES = IndexCache(48 << 20)  # the process-wide cache of the layouts' gather indices


@lru_cache(maxsize=64)
def _slots(t: int, r: int, p: int) -> tuple[np.ndarray, np.ndarray]:
    """Group p's rows and targets as waypoints, ``(rows, blocks)`` and ``(targets, blocks)``."""
    _, _, members, others = cube(r)
    blocks, low = math.comb(r, p), np.arange(t)[:, None]
    pred = np.concatenate([np.broadcast_to(low, (t, blocks)), t + members[p].T])
    targ = np.concatenate([np.broadcast_to(low, (t, blocks)), t + others[p].T])
    return np.ascontiguousarray(pred), np.ascontiguousarray(targ)


def _weight_index(t: int, r: int, p: int) -> np.ndarray:
    """Flat index into ``w`` of ``w[target, row]`` for every (row, target, block) of group p."""
    pred, targ = _slots(t, r, p)
    return targ[None, :, :] * (t + r) + pred[:, None, :]


def _low_index(t: int, s: int, targets: int) -> np.ndarray:
    """Rows of a result plane (``targets`` targets) that a new low bit moves into the low rows
    ``(t * new columns, blocks)``; the plane's inf row where the new set lacks the row's bit."""
    rank, layers, _, _ = cube(t)
    j, masks = np.arange(t)[:, None], layers[s][None, :]
    columns = math.comb(t, s - 1)  # of the source plane
    source = rank[masks ^ (1 << j)] * targets + j
    return np.where(masks >> j & 1, source, targets * columns).ravel()


@lru_cache(maxsize=64)
def _high_source(t: int, r: int, p: int) -> tuple[np.ndarray, np.ndarray]:
    """For each (member m, block) of group p, ``(p, blocks)``: the target it is in the result of
    group p - 1 (``t + q - m``: ``m`` members lie below it) and the block without it."""
    rank, layers, members, _ = cube(r)
    q = members[p].T  # ascending
    target = t + q - np.arange(p)[:, None]
    block = rank[layers[p][None, :] ^ (1 << q)]
    return np.ascontiguousarray(target), np.ascontiguousarray(block)


def _high_index(t: int, r: int, p: int, low: int) -> np.ndarray:
    """Index into one column of the result plane of group p - 1, ``(targets * blocks)``, of each
    (member, block) of group p: the same for every column. ``low``: the low targets the source
    plane holds (none when its sets hold every low bit)."""
    target, block = _high_source(t, r, p)
    return (target - (t - low)) * math.comb(r, p - 1) + block


@dataclass(frozen=True)
class Group:
    """One group's transition: where its layer and its result live, and the pieces of work."""

    p: int
    blocks: int
    plane: tuple[int, int]  # offset in the workspace, rows (columns * targets + 1)
    skip: int  # leading rows left out: the low rows when the sets have no low member
    low: int  # low targets kept: none when the sets hold every low bit (all would be wasted)
    chunks: tuple[tuple[int, int, int, int, int], ...]  # columns a:b, blocks c:d, bufsize


@dataclass(frozen=True)
class Place:
    """Where one group of the next layer takes its entries from."""

    low: tuple | None  # (source group, cache key, maker) for a new low bit
    high: tuple | None  # the same for a new high bit


@dataclass(frozen=True)
class Plan:
    """Everything of a build that depends only on the layout ``(t, r)``."""

    layers: tuple[dict[int, tuple[int, tuple[int, int, int]]], ...]
    size: int  # the store's entries
    work: int  # the workspace's entries (the largest layer of results)
    steps: tuple[tuple[tuple[Group, ...], tuple[Place, ...]], ...]  # per layer k = 1 .. n - 1
    weights: tuple[tuple[tuple, Callable[[], np.ndarray]], ...]  # per p: cache key, maker
    index_bytes: int  # of every gather index the build uses (at most)


def _chunks(rows: int, targets: int, columns: int, blocks: int) -> tuple:
    per_column = rows * targets * blocks
    step = max(1, BUDGET // per_column)
    width = blocks if step > 1 else max(1, BUDGET // (rows * targets))  # or split blocks
    return tuple(
        (a, min(columns, a + step), c, min(blocks, c + width), ufunc_buffer(width))
        for a in range(0, columns, step)
        for c in range(0, blocks, width)
    )


@lru_cache(maxsize=8)
def plan(t: int, r: int) -> Plan:
    """The build of a table with ``t`` low and ``r`` high bits, worked out once."""
    n, used, layers = t + r, 0, []
    for k in range(n + 1):
        layers.append({})
        for p in range(max(0, k - t), min(r, k) + 1):
            shape = (t + p, math.comb(t, k - p), math.comb(r, p))
            layers[-1][p] = (used, shape)
            used += math.prod(shape)
    steps, work = [], 0
    for k in range(1, n):
        groups, at = [], 0
        for p, (_, (rows, columns, blocks)) in layers[k].items():
            skip, low = 0 if k - p else t, 0 if k - p == t else t
            targets = low + r - p
            chunks = _chunks(rows - skip, targets, columns, blocks)
            plane = (at, targets * columns + 1)
            groups.append(Group(p, blocks, plane, skip, low, chunks))
            at += (targets * columns + 1) * blocks
        work = max(work, at)
        places = []
        for p in layers[k + 1]:
            s = k + 1 - p
            low = high = None
            if s:
                key = ("low", t, s, t + r - p)
                low = (p, key, partial(_low_index, t, s, t + r - p))
            if p:
                low_kept = 0 if s == t else t  # in the source group (p - 1, s)
                key = ("high", t, r, p, low_kept)
                high = (p - 1, key, partial(_high_index, t, r, p, low_kept))
            places.append(Place(low, high))
        steps.append((tuple(groups), tuple(places)))
    weights = tuple((("w", t, r, p), partial(_weight_index, t, r, p)) for p in range(r + 1))
    entries = sum((t + p) * (t + r - p) * math.comb(r, p) for p in range(r + 1))  # weights
    entries += 2 * sum(p * math.comb(r, p) for p in range(r + 1))  # a new high bit, per entry
    entries += (r + 1) << t  # a new low bit: block rows, at most t C(t, s) per group
    return Plan(tuple(layers), used, work, tuple(steps), weights, 8 * entries)


def build(w: np.ndarray, to_goal: np.ndarray, t: int, bufsize: Callable[[int], None]) -> list:
    """Every layer ``[k][p]`` of the table for costs ``w`` and ``to_goal`` with ``t`` low bits.

    ``bufsize(size)`` sets numpy's ufunc buffer size (the caller restores it).
    """
    n, dtype = len(w), w.dtype
    r, flat_w = n - t, w.ravel()
    lay = plan(t, r)
    store = np.empty(lay.size, dtype)  # one allocation for every layer: few page faults
    layers = [
        {p: store[o : o + math.prod(shape)].reshape(shape) for p, (o, shape) in d.items()}
        for d in lay.layers
    ]
    for g in layers[1].values():
        g.fill(np.inf)
    if r:
        layers[1][1][t, 0] = to_goal[t:]
    if t:
        layers[1][0][np.arange(t), np.arange(t), 0] = to_goal[:t]
    work, buffer = np.empty(lay.work, dtype), np.empty(BUDGET, dtype)
    cache = INDICES if lay.index_bytes <= INDICES.limit else _NoCache
    # Symmetric costs: group r - p's weights are group p's, transposed, blocks reversed
    # (complements reverse the order of subsets), a copy instead of a gather.
    symmetric, weights = bool(np.array_equal(w, w.T)), {}
    for k, (groups, places) in enumerate(lay.steps, start=1):
        planes = {}
        for group in groups:
            p = group.p
            if p not in weights:  # used by the t + 1 layers that have p high members
                _weights(weights, p, t, r, symmetric, flat_w, lay, cache)
            offset, rows = group.plane
            plane = work[offset : offset + rows * group.blocks].reshape(rows, group.blocks)
            plane[-1] = np.inf  # the source of absent low rows
            g = layers[k][p][group.skip :]
            w = weights[p][group.skip :, t - group.low :]
            _minplus(g, w, group.chunks, buffer, plane[:-1], bufsize)
            planes[p] = plane
        for place, g in zip(places, layers[k + 1].values(), strict=True):
            blocks = g.shape[2]
            if place.low:
                source, key, make = place.low
                out = g[:t].reshape(-1, blocks)
                np.take(planes[source], cache.get(key, make), axis=0, out=out, mode="clip")
            elif t:
                g[:t] = np.inf
            if place.high:  # column by column: (columns, members, blocks)
                source, key, make = place.high
                plane = planes[source][:-1].reshape(g.shape[1], -1)
                out = g[t:].transpose(1, 0, 2)
                np.take(plane, cache.get(key, make), axis=1, out=out, mode="clip")
    return layers


def _weights(weights: dict, p: int, t: int, r: int, symmetric: bool, flat_w, lay, cache) -> None:
    """Make group p's weights; drop those that no later layer uses."""
    mirror = r - p
    if symmetric and mirror < p:
        weights[p] = np.ascontiguousarray(weights[mirror].transpose(1, 0, 2)[:, :, ::-1])
        if mirror + t < p:  # its own layers are done too
            del weights[mirror]
    else:
        weights[p] = np.take(flat_w, cache.get(*lay.weights[p]), mode="clip")
    done = p - t - 1  # no layer from this one on has that few high members
    if done in weights and not (symmetric and r - done > p):  # kept while its mirror is due
        del weights[done]


def _minplus(g, weights, chunks, buffer, h, bufsize) -> None:
    """``h[col * targets + target, block] = min over rows of w[target, row] + g[row, col,
    block]``, in the planned pieces (each temporary stays in cache)."""
    rows, columns, blocks = g.shape
    targets = weights.shape[1]
    h = h.reshape(columns, targets, blocks).transpose(1, 0, 2)  # column-major in memory
    w, src = weights[:, :, None, :], g[:, None, :, :]
    for a, b, c, d, size in chunks:
        tmp = buffer[: rows * targets * (b - a) * (d - c)].reshape(rows, targets, b - a, d - c)
        bufsize(size)
        np.add(w[..., c:d], src[:, :, a:b, c:d], out=tmp)
        np.minimum.reduce(tmp, axis=0, out=h[:, a:b, c:d])

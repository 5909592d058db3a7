"""Iterated 2-opt and Or-opt local search on an open path, in numpy, for any float costs.

The path runs start -> waypoints -> goal with both ends fixed. *2-opt* reverses a stretch of the
path; *Or-opt* moves a stretch of 1-3 waypoints elsewhere, forwards or reversed. Every move's
change in cost is computed at once as a few ``(n, n)`` numpy arrays (prefix sums give a reversed
stretch's cost, so asymmetric costs are exact), and the best improving move is applied until
none is left. Then, optionally, seeded "double bridge" kicks (two neighbouring stretches
swapped, which no single 2-opt or Or-opt move undoes) each followed by a new descent, keeping
the best path.

Each descent step costs O(n^2) numpy work (about 1 ms at 100 waypoints), so this is the
heuristic's polish (a few steps from a near-optimal tour) and its fallback for asymmetric costs,
not its main engine (see :mod:`mwnav.ordering.heuristic`).

:func:`polish_head` is the replan's polish: when only the start has moved, only the moves that
touch the start's edge can newly pay (a sub-path of a near-optimal path stays near-optimal for
its own ends), and those are O(n) per step: reverse a prefix, bring a stretch of 1-3 waypoints
to the front, or move the first 1-3 elsewhere.
"""

from __future__ import annotations

import math
import time

import numpy as np

__all__ = ["apply_move", "best_head_move", "improve", "polish_head"]


def _finite(matrix: np.ndarray) -> np.ndarray:
    """The costs with inf replaced by a value larger than any path of finite legs."""
    finite = np.isfinite(matrix)
    top = float(np.abs(matrix[finite]).max(initial=0.0))
    big = (top + 1.0) * (len(matrix) + 1)
    return np.where(finite, matrix, big)


def _best_move(w: np.ndarray, p: np.ndarray, segment: int) -> tuple[float, tuple]:
    """The most improving 2-opt or Or-opt move on the path ``p``, and its change in cost."""
    m = len(p)
    n = m - 2
    q = w[np.ix_(p, p)]  # q[a, b]: cost from the a-th node of the path to the b-th
    fwd, bwd = np.diagonal(q, 1), np.diagonal(q, -1)
    rev = np.concatenate([[0.0], np.cumsum(bwd - fwd)])  # reversed minus forward, prefix
    best, move = 0.0, ()
    if n >= 2:  # 2-opt: reverse positions i..j
        d = q[:-2, 1:-1] + q[1:-1, 2:]
        d -= fwd[:n, None]
        d -= fwd[None, 1 : n + 1]
        d += rev[None, 1 : n + 1] - rev[1 : n + 1, None]
        d[np.tril_indices(n)] = np.inf
        k = int(np.argmin(d))
        if d.flat[k] < best:
            best, move = float(d.flat[k]), ("2opt", k // n + 1, k % n + 1)
    ks = np.arange(n + 1)
    for length in range(1, min(segment, n - 1) + 1):  # Or-opt: move positions i..i+L-1
        i = np.arange(1, n - length + 2)
        e = i + length - 1
        gain = fwd[i - 1] + fwd[e] - q[i - 1, e + 1]
        valid = (ks[None, :] <= i[:, None] - 2) | (ks[None, :] >= e[:, None] + 1)
        base = -fwd[None, : n + 1] - gain[:, None]
        for flip in (False, True) if length > 1 else (False,):
            head, tail = (e, i) if flip else (i, e)
            d = q[ks[None, :], head[:, None]] + q[tail[:, None], ks[None, :] + 1] + base
            if flip:
                d += (rev[e] - rev[i])[:, None]
            d[~valid] = np.inf
            k = int(np.argmin(d))
            if d.flat[k] < best:
                r, c = divmod(k, n + 1)
                best, move = float(d.flat[k]), ("or", int(i[r]), length, c, flip)
    return best, move


def best_head_move(w: np.ndarray, p: np.ndarray, segment: int) -> tuple[float, tuple]:
    """The most improving move that changes the start's edge, and its change in cost."""
    n = len(p) - 2
    q0, q1 = w[p[0], p], w[p[1], p]  # rows of the start and the first waypoint, path order
    fwd, bwd = w[p[:-1], p[1:]], w[p[1:], p[:-1]]
    rev = np.concatenate([[0.0], np.cumsum(bwd - fwd)])  # reversed minus forward, prefix
    best, move = 0.0, ()
    if n >= 2:  # reverse positions 1..j: start -> p[j] ... p[1] -> p[j + 1]
        j = np.arange(2, n + 1)
        d = q0[j] + q1[j + 1] - q0[1] - fwd[j] + rev[j] - rev[1]
        k = int(np.argmin(d))
        if d[k] < best:
            best, move = float(d[k]), ("2opt", 1, int(j[k]))
    for length in range(1, min(segment, n - 1) + 1):
        # a stretch i..e (i >= 2) to the front, between the start and p[1]
        i = np.arange(2, n - length + 2)
        e = i + length - 1
        gain = fwd[i - 1] + fwd[e] - w[p[i - 1], p[e + 1]]
        for flip in (False, True) if length > 1 else (False,):
            head, tail = (e, i) if flip else (i, e)
            d = q0[head] + w[p[tail], p[1]] - q0[1] - gain + (rev[e] - rev[i] if flip else 0.0)
            k = int(np.argmin(d))
            if d[k] < best:
                best, move = float(d[k]), ("or", int(i[k]), length, 0, flip)
        # the first stretch 1..e elsewhere, between p[k] and p[k + 1] (k > e)
        e = length
        ks = np.arange(e + 1, n + 1)
        gain = fwd[0] + fwd[e] - q0[e + 1]
        for flip in (False, True) if length > 1 else (False,):
            head, tail = (e, 1) if flip else (1, e)
            d = w[p[ks], p[head]] + w[p[tail], p[ks + 1]] - fwd[ks] - gain
            if flip:
                d += rev[e] - rev[1]
            k = int(np.argmin(d))
            if d[k] < best:
                best, move = float(d[k]), ("or", 1, length, int(ks[k]), flip)
    return best, move


def polish_head(
    matrix: np.ndarray, seq: list[int], *, segment: int = 3, max_moves: int | None = None
) -> tuple[list[int], int]:
    """Improve ``seq`` (0 first, ``len(matrix) - 1`` last) by moves at the start's edge only.

    Returns the sequence and the moves applied (at most ``max_moves``, default the waypoint
    count). Each step is O(n) numpy work, against :func:`improve`'s O(n^2).

    Examples
    --------
    >>> from mwnav.ordering.local_search import polish_head
    >>> pts = np.array([0, 3, 1, 2, 4])  # start 0, waypoints at 3, 1, 2, goal 4
    >>> polish_head(np.abs(pts[:, None] - pts[None, :]).astype(float), [0, 1, 2, 3, 4])
    ([0, 2, 3, 1, 4], 1)
    """
    w = _finite(np.asarray(matrix, dtype=np.float64))
    tol = 1e-12 * max(1.0, float(np.abs(w).max(initial=0.0))) * len(w)
    p, moves = np.asarray(seq, dtype=np.intp), 0
    limit = len(p) - 2 if max_moves is None else max_moves
    while moves < limit:
        delta, move = best_head_move(w, p, segment)
        if not move or delta > -tol:
            break
        p, moves = apply_move(p, move), moves + 1
    return p.tolist(), moves


def apply_move(p: np.ndarray, move: tuple) -> np.ndarray:
    """The path ``p`` after ``move``: ``("2opt", i, j)`` reverses positions i..j, ``("or", i,
    length, k, flip)`` moves the stretch at i (reversed if ``flip``) to just after position k."""
    if move[0] == "2opt":
        _, i, j = move
        p = p.copy()
        p[i : j + 1] = p[i : j + 1][::-1]
        return p
    _, i, length, k, flip = move
    seg = p[i : i + length][::-1] if flip else p[i : i + length]
    if k < i:
        return np.concatenate([p[: k + 1], seg, p[k + 1 : i], p[i + length :]])
    return np.concatenate([p[:i], p[i + length : k + 1], seg, p[k + 1 :]])


def _descend(w: np.ndarray, p: np.ndarray, segment: int, tol: float) -> tuple[np.ndarray, int]:
    moves = 0
    while True:
        delta, move = _best_move(w, p, segment)
        if not move or delta > -tol:
            return p, moves
        p, moves = apply_move(p, move), moves + 1


def _cost(w: np.ndarray, p: np.ndarray) -> float:
    return float(w[p[:-1], p[1:]].sum())


def improve(
    matrix: np.ndarray,
    seq: list[int],
    *,
    kicks: int = 0,
    max_seconds: float = math.inf,
    segment: int = 3,
    rng: np.random.Generator | int | None = None,
) -> tuple[list[int], int]:
    """Local search from the node sequence ``seq`` (0 first, ``len(matrix) - 1`` last).

    Returns the improved sequence and the number of moves applied. The first descent always
    finishes; the seeded restarts stop at ``max_seconds``.

    Examples
    --------
    >>> from mwnav.ordering.local_search import improve
    >>> pts = np.array([(0, 0), (3, 0), (1, 0), (2, 0), (4, 0)])
    >>> matrix = np.abs(pts[:, None, 0] - pts[None, :, 0]).astype(float)
    >>> improve(matrix, [0, 1, 2, 3, 4])[0]
    [0, 2, 3, 1, 4]
    """
    t0 = time.perf_counter()
    w = _finite(np.asarray(matrix, dtype=np.float64))
    tol = 1e-12 * max(1.0, float(np.abs(w).max(initial=0.0))) * len(w)
    p, moves = _descend(w, np.asarray(seq, dtype=np.intp), segment, tol)
    best, best_cost, n = p, _cost(w, p), len(p) - 2
    if n < 8:
        return best.tolist(), moves
    gen = np.random.default_rng(0 if rng is None else rng)
    for _ in range(kicks):
        if time.perf_counter() - t0 > max_seconds:
            break
        a = int(gen.integers(1, n - 2))  # swap p[a:b] and p[b:c]: a local double bridge
        b = int(gen.integers(a + 1, min(n, a + 30)))
        c = int(gen.integers(b + 1, min(n + 1, b + 30) + 1))
        kicked = np.concatenate([best[:a], best[b:c], best[a:b], best[c:]])
        p, count = _descend(w, kicked, segment, tol)
        moves += count
        cost = _cost(w, p)
        if cost < best_cost - tol:
            best, best_cost = p, cost
    return best.tolist(), moves

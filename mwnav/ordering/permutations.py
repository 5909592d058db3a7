"""Random subsets of the n! orders without materialising them (the probabilistic method's sampler).

An order of ``range(n)`` is named by its lexicographic rank in ``[0, n!)``. To draw ``k``
distinct ranks from O(1) state, a keyed bijection of ``[0, 4^h)`` (a balanced Feistel network,
``4^h < 4 n!``) is applied to ``0, 1, 2, ...`` and the images below ``n!`` are kept in that
order ("cycle walking"): distinct because it is a bijection, and all of ``[0, n!)`` once every
input is used. A uniformly random rotation modulo ``n!`` then makes every rank exactly equally
likely to be among the first ``k`` (the Feistel keys scatter the sample; the rotation makes the
marginals uniform). Each rank is decoded to its order by its Lehmer code.

So no order is drawn twice and memory is O(n) for any sample size: the paper's shuffled list of
n! orders is what ran out of memory, and even a shuffled array of the n! ranks would need 3.8 GB
at 12 waypoints. :func:`mwnav.ordering.probabilistic` examines exactly the blocks that
:func:`sample_orders` yields for the same ``n``, ``gamma`` and ``rng``.

- :func:`sample_ranks`: ``k`` distinct ranks in ``[0, n_orders)``, in blocks.
- :func:`unrank`: ranks to orders, ``(len(ranks), n)``.
- :func:`sample_size`: ``ceil(n!/gamma)``, how many orders a sample holds.
- :func:`sample_orders`: blocks of ``(ranks, orders)``, as ``probabilistic`` examines them.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from fractions import Fraction

import numpy as np

from mwnav import checks

__all__ = ["MAX_N", "check_gamma", "sample_orders", "sample_ranks", "sample_size", "unrank"]

MAX_N = 20  # 20! < 2^62: ranks plus a rotation fit uint64
_MAX_ORDERS = 1 << 62  # the Feistel domain 4^h must fit uint64 with ranks + offset below it
_BLOCK = 1 << 14  # ranks drawn (and orders decoded) per numpy block
_ROUNDS = 4  # Feistel rounds (Luby-Rackoff: four make a pseudo-random permutation)


def _count(value: object, name: str, low: int, high: int) -> int:
    return checks.integer(value, name, lo=low, hi=high)


def check_gamma(gamma: object) -> float:
    """``gamma`` as a float if it is a finite real number >= 1, else :class:`~mwnav.checks.
    InvalidSetting` (a ``ValueError`` and a ``TypeError``): 1 examines every order, 2 half.

    Examples
    --------
    >>> check_gamma(np.float32(2))
    2.0
    >>> check_gamma(True)
    Traceback (most recent call last):
    ...
    mwnav.checks.InvalidSetting: gamma must be a finite real number >= 1, got True
    """
    return checks.real(gamma, "gamma", lo=1)


def _feistel(x: np.ndarray, keys: np.ndarray, half: int) -> np.ndarray:
    """A keyed bijection of ``[0, 4^half)``: a balanced Feistel network on unsigned ints.

    The round function is a multiplicative hash (the top ``half`` bits of an odd-constant
    product, wrapping in the dtype of ``x``), cheap in numpy; four rounds make a pseudo-random
    permutation (Luby-Rackoff).
    """
    bits = 8 * x.dtype.itemsize
    golden = x.dtype.type(0x9E3779B97F4A7C15 >> (64 - bits))  # odd: a bijective multiplier
    left, right = x >> half, x & ((1 << half) - 1)
    for key in keys:
        left, right = right, left ^ (((right ^ key) * golden) >> (bits - half))
    return (left << half) | right


def sample_ranks(
    n_orders: int, k: int, rng: np.random.Generator | int | None = None
) -> Iterator[np.ndarray]:
    """``k`` distinct ranks drawn uniformly from ``[0, n_orders)``, yielded in blocks.

    Not every subset of size ``k`` is equally likely, but every rank is: each is in the sample
    with probability exactly ``k / n_orders``. The draw takes five numbers from ``rng`` (four
    Feistel keys and a rotation), so a seed reproduces it. Blocks are unsigned ints (uint32 when
    ``n_orders <= 2^32``), at most 16384 long, and never empty.

    Parameters
    ----------
    n_orders : int
        Size of the space, 1 to 2^62 (e.g. ``math.factorial(n)`` for the orders of ``range(n)``).
    k : int
        How many distinct ranks, 0 to ``n_orders``.
    rng : numpy Generator, int seed or None
        The randomness; a Generator is used (and advanced) in place.

    Examples
    --------
    >>> from mwnav.ordering.permutations import sample_ranks
    >>> ranks = np.concatenate(list(sample_ranks(24, 6, rng=0)))
    >>> len(ranks), len(set(ranks.tolist())), bool(ranks.max() < 24)
    (6, 6, True)
    >>> sorted(np.concatenate(list(sample_ranks(5, 5, rng=3))).tolist())  # k = n_orders: all
    [0, 1, 2, 3, 4]
    """
    total = _count(n_orders, "n_orders", 1, _MAX_ORDERS)
    return _ranks(total, _count(k, "k", 0, total), rng)  # checked now, drawn when iterated


def _ranks(total: int, left: int, rng: np.random.Generator | int | None) -> Iterator[np.ndarray]:
    rng = np.random.default_rng(rng)
    half = (max(2, (total - 1).bit_length()) + 1) // 2
    word = np.uint32 if half <= 16 else np.uint64  # 32-bit arithmetic is twice as fast
    keys = rng.integers(0, 1 << 64, size=_ROUNDS, dtype=np.uint64).astype(word)
    offset = word(rng.integers(total))
    start = 0
    while left:
        inputs = np.arange(start, min(start + _BLOCK, 1 << 2 * half), dtype=word)
        images = _feistel(inputs, keys, half)
        ranks = images[images < total][:left]
        start, left = start + _BLOCK, left - len(ranks)
        ranks += offset  # < 2 * total: no overflow, since 4^half < 2^bits
        np.subtract(ranks, word(total), out=ranks, where=ranks >= total)
        if len(ranks):
            yield ranks


def _places(ranks: np.ndarray, n: int) -> np.ndarray:
    """Orders of ``range(n)`` with the given ranks, place by place: ``(n, len(ranks))`` int8."""
    perm = np.empty((n, len(ranks)), dtype=np.int8)
    rest = ranks.astype(np.uint32 if n <= 12 else np.uint64)  # 12! < 2^32: faster division
    quotient, digit = np.empty_like(rest), np.empty_like(rest)
    for place in range(n - 1, -1, -1):  # Lehmer digits, least significant (radix 1) first
        radix = rest.dtype.type(n - place)
        np.floor_divide(rest, radix, out=quotient)
        np.multiply(quotient, radix, out=digit)
        np.subtract(rest, digit, out=digit)
        perm[place] = digit
        rest, quotient = quotient, rest
    for place in range(n - 2, -1, -1):  # digit k = rank of the element among those left
        later = perm[place + 1 :]
        np.add(later, np.greater_equal(later, perm[place]).view(np.int8), out=later)
    return perm


def _orders(ranks: np.ndarray, n: int) -> np.ndarray:
    # Decoded place by place, returned transposed: a (len, n) view whose .T is C-contiguous,
    # the layout in which probabilistic costs a block one place at a time.
    return _places(ranks, n).astype(np.intp).T


def unrank(ranks: np.ndarray, n: int) -> np.ndarray:
    """The orders of ``range(n)`` with the given lexicographic ranks, one per row.

    Parameters
    ----------
    ranks : array of int
        Ranks in ``[0, n!)``; rank 0 is ``0, 1, ..., n-1`` and rank ``n! - 1`` its reverse.
    n : int
        Length of the orders, 0 to :data:`MAX_N`.

    Returns
    -------
    numpy.ndarray
        ``(len(ranks), n)`` intp: row ``r`` is the order of rank ``ranks[r]``.

    Examples
    --------
    >>> mwnav.ordering.permutations.unrank(np.arange(6), 3)
    array([[0, 1, 2],
           [0, 2, 1],
           [1, 0, 2],
           [1, 2, 0],
           [2, 0, 1],
           [2, 1, 0]])
    """
    n = _count(n, "n", 0, MAX_N)
    ranks = np.asarray(ranks).reshape(-1)
    if len(ranks) and ranks.dtype.kind not in "iu":
        raise ValueError(f"ranks must be integers, got dtype {ranks.dtype}")
    if len(ranks) and (int(ranks.min()) < 0 or int(ranks.max()) >= math.factorial(n)):
        raise ValueError(f"ranks must lie in [0, {n}!) = [0, {math.factorial(n)}) for n = {n}")
    return _orders(ranks, n)


def sample_size(n: int, gamma: float) -> int:
    """How many orders of ``range(n)`` a sample holds: ``ceil(n!/gamma)``, at least 1.

    Exact in rational arithmetic, so ``n!/gamma`` never rounds up past an integer.

    Examples
    --------
    >>> from mwnav.ordering.permutations import sample_size
    >>> sample_size(4, 4), sample_size(5, 7.5), sample_size(4, 1000), sample_size(3, 1)
    (6, 16, 1, 6)
    """
    n = _count(n, "n", 0, MAX_N)
    gamma = check_gamma(gamma)
    return max(1, math.ceil(Fraction(math.factorial(n)) / Fraction(gamma)))


def sample_orders(
    n: int, gamma: float, rng: np.random.Generator | int | None = None
) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """A random ``1/gamma`` of the orders of ``range(n)``, as ``probabilistic`` examines them.

    Yields ``(ranks, orders)`` blocks: ``orders`` is ``(len(ranks), n)`` intp, row ``r`` the
    order of lexicographic rank ``ranks[r]``. Over all blocks, :func:`sample_size` distinct
    orders, each order in the sample with probability ``sample_size(n, gamma) / n!``. The same
    ``rng`` (seed or Generator state) given to :func:`mwnav.ordering.probabilistic` makes it
    examine these orders, in this sequence.

    Parameters
    ----------
    n : int
        Length of the orders (the number of intermediate waypoints), 0 to :data:`MAX_N`.
    gamma : float
        Search-space divisor, >= 1 (1: every order).
    rng : numpy Generator, int seed or None
        The randomness; a Generator is used (and advanced) in place.

    Examples
    --------
    >>> from mwnav.ordering.permutations import sample_orders, unrank
    >>> blocks = list(sample_orders(4, gamma=4, rng=1))
    >>> ranks, orders = blocks[0]
    >>> len(blocks), orders.shape, bool((unrank(ranks, 4) == orders).all())
    (1, (6, 4), True)
    >>> sorted(map(tuple, orders)) == sorted(set(map(tuple, orders)))  # distinct orders
    True
    """
    count = sample_size(n, gamma)  # checked now, drawn when iterated
    return ((ranks, _orders(ranks, n)) for ranks in sample_ranks(math.factorial(n), count, rng))

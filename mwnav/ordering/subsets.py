"""Subsets of a few bits by popcount: the index arithmetic of the Held-Karp tables.

Within one popcount the subsets are numbered in numeric order of their masks (colexicographic
order), so removing or adding a fixed element keeps their order, and taking complements
reverses it.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

__all__ = ["cube", "ranks"]


@lru_cache(maxsize=16)
def cube(bits: int):
    """Subsets of ``range(bits)`` by popcount: ranks, masks (numeric order), members, others.

    Returns ``(rank, layers, members, others)``: ``rank[mask]`` is the mask's number among the
    masks of its popcount; ``layers[s]`` the masks of popcount ``s``; ``members[s]`` and
    ``others[s]`` their elements and non-elements, ascending, one row per mask.

    Examples
    --------
    >>> from mwnav.ordering.subsets import cube
    >>> rank, layers, members, others = cube(3)
    >>> layers[2].tolist(), members[2].tolist(), others[2].tolist()
    ([3, 5, 6], [[0, 1], [0, 2], [1, 2]], [[2], [1], [0]])
    >>> int(rank[5])
    1
    """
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
def ranks(bits: int) -> list[int]:
    """Rank of each mask among the masks of its popcount (a list: fast scalar lookups)."""
    return cube(bits)[0].tolist()

"""Random worlds as in the paper's experiments: the layout drawn, every target reachable.

:meth:`mwnav.GridWorld.random` is the public entry; this module draws the layout and checks the
arguments first, so that a bad seed or an impossible request is refused with a named error
instead of numpy's.

Examples
--------
>>> start, goal, waypoints, obstacles = draw_layout(7, size=10, n_waypoints=10, n_obstacles=None)
>>> start, goal, len(waypoints), 25 <= len(obstacles) <= 35
((0, 0), (9, 9), 10, True)
"""

from __future__ import annotations

import numpy as np

from mwnav.checks import is_integer
from mwnav.interfaces import Cell
from mwnav.world.json_io import short

__all__ = ["MAX_SIZE", "check_seed", "draw_layout", "reachable_cells"]

MAX_SIZE = 200  #: cells per side; why, in :class:`mwnav.GridWorld`


def check_seed(seed: object) -> None:
    """Refuse a seed numpy would reject deep inside: an int >= 0, a Generator, or None.

    Examples
    --------
    >>> check_seed(-1)
    Traceback (most recent call last):
    ...
    ValueError: seed must be an int >= 0, a numpy Generator or None, got -1
    """
    if seed is None or isinstance(seed, np.random.Generator):
        return
    if not (is_integer(seed) and seed >= 0):
        raise ValueError(f"seed must be an int >= 0, a numpy Generator or None, got {short(seed)}")


def reachable_cells(size: int, blocked: frozenset[Cell], start: Cell) -> frozenset[Cell]:
    """The free cells 4-connected to ``start`` (empty when ``start`` itself is blocked)."""
    import networkx as nx  # here: reading MAX_SIZE (``mwnav run --size`` checks) needs no networkx

    if start in blocked:
        return frozenset()
    grid = nx.grid_2d_graph(size, size)
    grid.remove_nodes_from(blocked)
    return frozenset(nx.node_connected_component(grid, start))


def draw_layout(
    seed: int | np.random.Generator | None,
    *,
    size: int,
    n_waypoints: int,
    n_obstacles: int | tuple[int, int] | None,
) -> tuple[Cell, Cell, list[Cell], frozenset[Cell]]:
    """Start, goal, waypoints and obstacles of a random world (see :meth:`GridWorld.random`)."""
    check_seed(seed)
    if not (is_integer(size) and 2 <= size <= MAX_SIZE):
        raise ValueError(f"size must be an int from 2 to {MAX_SIZE}, got {short(size)}")
    if n_obstacles is None:  # the paper's density, 25-35 obstacles per 100 cells
        n_obstacles = (round(0.25 * size * size), round(0.35 * size * size))
    if not (is_integer(n_waypoints) and n_waypoints >= 0):
        raise ValueError(f"n_waypoints must be an int >= 0, got {short(n_waypoints)}")
    try:
        lo, hi = (n_obstacles, n_obstacles) if is_integer(n_obstacles) else tuple(n_obstacles)
    except (TypeError, ValueError):
        lo = hi = None
    if not (is_integer(lo) and is_integer(hi) and 0 <= lo <= hi):
        raise ValueError(
            f"n_obstacles must be an int or a range (lo, hi), 0 <= lo <= hi, "
            f"got {short(n_obstacles)}"
        )
    if lo + n_waypoints + 2 > size * size:
        raise ValueError(
            f"a {size}x{size} grid has no room for {lo} obstacles, {n_waypoints} waypoints, "
            "start and goal: use fewer obstacles or waypoints or a larger size"
        )
    rng = np.random.default_rng(seed)
    start, goal = (0, 0), (size - 1, size - 1)
    cells = [(i, j) for i in range(size) for j in range(size) if (i, j) not in (start, goal)]
    # Fewer draws above 63 x 63, so that an impossible request fails in seconds, not minutes.
    draws = max(100, min(1000, 4_000_000 // (size * size)))
    for _ in range(draws):
        count = int(rng.integers(lo, hi + 1))
        picks = rng.choice(len(cells), size=min(count, len(cells)), replace=False)
        obstacles = frozenset(cells[k] for k in picks)
        seen = reachable_cells(size, obstacles, start)
        free = [c for c in cells if c in seen]  # grid order keeps it reproducible
        if goal in seen and len(free) >= n_waypoints:
            chosen = rng.choice(len(free), size=n_waypoints, replace=False)
            return start, goal, [free[k] for k in chosen], obstacles
    raise ValueError(
        f"no {size}x{size} world with {lo}-{hi} obstacles left {n_waypoints} waypoints and the "
        f"goal reachable in {draws} draws: use fewer obstacles"
    )

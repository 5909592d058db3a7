"""Is a target really walled in? A claim to check on the known map before giving it up.

A cell blocked by a few misplaced LiDAR hits can cut a waypoint off on the known map while the
real world leaves a way through. Before the navigator gives a target up it asks: on the grid where
*confirmed* blocked cells are walls and unconfirmed ones are merely expensive, what is the
cheapest way to the target? If there is none, the confirmed cells wall it in and the target is
unreachable. Otherwise the way crosses unconfirmed cells: the first of them is a *suspect*, and
the free cell before it on that way is where the robot goes to look.

Examples
--------
>>> from mwnav.mapping.known_map import KnownMap
>>> m = KnownMap(3, protected=[(0, 0), (2, 0)])
>>> _ = m.block([(1, 0), (1, 1), (1, 2)])  # a wall, seen from afar: not confirmed
>>> check_reachability(m, (0, 0), (2, 0))
Reachability(reachable=False, confirmed=False, suspect=(1, 0), look_from=(0, 0))
"""

from __future__ import annotations

from typing import NamedTuple

import networkx as nx

from mwnav.interfaces import Cell, as_cell

__all__ = ["Reachability", "check_reachability"]

# Crossing one unconfirmed cell costs more than any detour through free cells on grids up to
# this many cells, so the cheapest way crosses as few suspects as it can.
_SUSPECT_COST = 1e6


class Reachability(NamedTuple):
    """The verdict on one target.

    Attributes
    ----------
    reachable : bool
        A path joins source and target on the known map.
    confirmed : bool
        ``reachable``, or no way exists even through unconfirmed blocked cells: the verdict is
        settled either way.
    suspect : Cell or None
        The first unconfirmed blocked cell on the cheapest way, when the verdict is not settled.
    look_from : Cell or None
        The free, reachable cell before ``suspect`` on that way: where to look from.
    """

    reachable: bool
    confirmed: bool
    suspect: Cell | None = None
    look_from: Cell | None = None


def check_reachability(known_map, source: Cell, target: Cell) -> Reachability:
    """Whether ``target`` can be reached from ``source``, and if not, whether that is confirmed.

    Parameters
    ----------
    known_map : KnownMap
        The robot's map; its :meth:`~mwnav.mapping.KnownMap.is_confirmed` decides which blocked
        cells count as walls.
    source, target : Cell
        The robot's cell and the target's.

    Returns
    -------
    Reachability
    """
    source, target = as_cell(source, name="source"), as_cell(target, name="target")
    if known_map.is_reachable(source, target):
        return Reachability(True, True)
    size = known_map.size
    grid = nx.grid_2d_graph(size, size)
    grid.remove_nodes_from([c for c in known_map.blocked if known_map.is_confirmed(c)])
    if source not in grid or target not in grid:
        return Reachability(False, True)
    blocked = known_map.blocked

    def cost(_u: Cell, v: Cell, _data: dict) -> float:
        return _SUSPECT_COST if v in blocked else 1.0

    try:
        way = nx.dijkstra_path(grid, source, target, weight=cost)
    except nx.NetworkXNoPath:
        return Reachability(False, True)
    k = next(k for k, cell in enumerate(way) if cell in blocked)
    return Reachability(False, False, way[k], way[k - 1])

"""The known map: what the robot believes about the grid, built from its LiDAR (Section IV-A).

The robot starts believing every cell is free: a networkx 4-connected grid graph. Each LiDAR scan
updates the occupancy evidence of the cells (log-odds, :mod:`mwnav.mapping.occupancy`): hit points
raise
it, rays passing through lower it. A cell whose evidence reaches ``MapConfig.block_at`` is blocked
and its vertex leaves the graph, so shortest paths (A*) avoid it; a blocked cell whose evidence
falls back to ``clear_at`` (the robot saw through it) is freed and its vertex returns. The
navigator replans on the :class:`MapUpdate` that :meth:`KnownMap.update` returns.

This module never sees the true obstacles: it only gets hit points.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from typing import TYPE_CHECKING, NamedTuple

import networkx as nx
import numpy as np
from numpy.typing import ArrayLike

from mwnav.interfaces import Cell, as_cell
from mwnav.mapping.grid_search import NoPath, free_adjacency, free_components, hop_distances
from mwnav.mapping.occupancy import MapConfig, OccupancyGrid

if TYPE_CHECKING:
    from mwnav.mapping.scan_votes import ScanVoteRule

__all__ = ["KnownMap", "MapConfig", "MapUpdate", "NoPath"]


class MapUpdate(NamedTuple):
    """What one scan changed: the cells newly blocked and the cells freed again."""

    blocked: set[Cell]
    freed: set[Cell]


class KnownMap:
    """The robot's belief of the grid: a 4-connected graph that loses the cells found blocked.

    Parameters
    ----------
    size : int
        Cells per side of the square grid.
    cell_size : float
        Side of a cell in metres.
    config : MapConfig
        Vote threshold and hit push.
    protected : iterable of cells
        Cells never blocked (start, goal and waypoints: the task says they are free).
    scan_votes, guarded : ScanVoteRule, iterable of cells, optional
        The authors' rule (:class:`mwnav.mapping.scan_votes.ScanVoteRule`); it keeps ``guarded``
        free.

    Attributes
    ----------
    graph : networkx.Graph
        Nodes are the free cells ``(i, j)``; edges join 4-neighbours.
    path_searches : int
        Breadth-first searches :meth:`path_cost` has run (one per source cell and map version).
    size, cell_size, config
        As given.

    Examples
    --------
    >>> m = KnownMap(4)
    >>> m.shortest_path((0, 0), (0, 3))
    [(0, 0), (0, 1), (0, 2), (0, 3)]

    Ten LiDAR hits on the face x = 1 m of cell (1, 1), seen from (0.5, 1.5):

    >>> ys = np.linspace(1.05, 1.95, 10)
    >>> m.add_scan((0.5, 1.5), np.ones(10), ys, robot_cell=(0, 1))
    {(1, 1)}
    >>> m.blocked, m.version
    (frozenset({(1, 1)}), 1)
    >>> m.path_length((0, 0), (2, 2))
    4.0
    """

    def __init__(
        self,
        size: int,
        *,
        cell_size: float = 1.0,
        config: MapConfig | None = None,
        protected: Iterable[Cell] = (),
        scan_votes: ScanVoteRule | None = None,
        guarded: Iterable[Cell] = (),
    ) -> None:
        if isinstance(size, bool) or not isinstance(size, int | np.integer) or size < 1:
            raise ValueError(f"KnownMap size must be a positive int, got {size!r}")
        if not (math.isfinite(cell_size) and cell_size > 0):
            raise ValueError(f"KnownMap cell_size must be > 0 metres, got {cell_size!r}")
        self.size = int(size)
        self.cell_size = float(cell_size)
        self.config = MapConfig() if config is None else config
        if self.config.hit_push >= 0.5 * self.cell_size:
            raise ValueError(
                f"MapConfig.hit_push={self.config.hit_push} m is not below half a cell "
                f"({0.5 * self.cell_size} m): pushed hits would skip past thin obstacles"
            )
        self.graph: nx.Graph = nx.grid_2d_graph(self.size, self.size)
        self.evidence = OccupancyGrid(self.size, self.cell_size, self.config)
        self._blocked = np.zeros((self.size, self.size), dtype=bool)
        self._never = np.zeros((self.size, self.size), dtype=bool)  # protected or visited
        self._blocked_set: frozenset[Cell] = frozenset()
        self.version = 0
        self.path_searches = 0
        self._dist_cache: dict = {}  # see _searches
        self._cache_version = -1
        self.protect(protected)
        self.scan_votes, self._guarded = scan_votes, [as_cell(c) for c in guarded]

    # --- state -----------------------------------------------------------------------------
    @property
    def blocked(self) -> frozenset[Cell]:
        """Cells found blocked so far."""
        return self._blocked_set

    @property
    def votes(self) -> np.ndarray:
        """Hit points counted per cell so far, ``votes[i, j]`` (read-only view)."""
        return _read_only(self.evidence.hits)

    @property
    def log_odds(self) -> np.ndarray:
        """Occupancy evidence per cell, ``log_odds[i, j]`` (read-only view)."""
        return _read_only(self.evidence.log_odds)

    @property
    def dropped(self) -> int:
        """Hit points dropped because they were not finite (rays with no return)."""
        return self.evidence.dropped

    def is_confirmed(self, cell: Cell) -> bool:
        """Whether ``cell`` is blocked and was seen so from close, by several scans and poses.

        Cells off the grid count as confirmed (the walls are known).
        """
        i, j = as_cell(cell)
        if not self.in_bounds((i, j)):
            return True
        return bool(self._blocked[i, j] and self.evidence.views[i, j] >= self.config.confirm_views)

    def in_bounds(self, cell: Cell) -> bool:
        """Whether ``cell`` lies on the grid."""
        i, j = cell
        return 0 <= i < self.size and 0 <= j < self.size

    def is_blocked(self, cell: Cell) -> bool:
        """Whether ``cell`` is known to be blocked (cells off the grid count as blocked)."""
        return not self.in_bounds(cell) or bool(self._blocked[cell[0], cell[1]])

    def confirm(self, cell: Cell) -> None:
        """Take a blocked cell as confirmed (the navigator does after looking at it enough)."""
        i, j = as_cell(cell)
        if not (self.in_bounds((i, j)) and self._blocked[i, j]):
            raise ValueError(f"only a blocked cell can be confirmed, {(i, j)} is not")
        self.evidence.views[i, j] = max(self.evidence.views[i, j], self.config.confirm_views)

    def protect(self, cells: Iterable[Cell]) -> None:
        """Never block these cells (raises ``ValueError`` for a cell off the grid or blocked)."""
        for cell in (as_cell(c) for c in cells):
            if not self.in_bounds(cell):
                raise ValueError(
                    f"protected cell {cell} is outside the {self.size}x{self.size} grid"
                )
            if self._blocked[cell]:
                raise ValueError(f"cannot protect cell {cell}: it is already blocked")
            self._never[cell] = True
        self.evidence.forget(self._never)

    # --- mapping ---------------------------------------------------------------------------
    def add_scan(
        self,
        origin_xy: ArrayLike,
        hit_x: ArrayLike,
        hit_y: ArrayLike,
        *,
        robot_cell: Cell,
        pose_std: tuple[float, float] = (0.0, 0.0),
    ) -> set[Cell]:
        """Add one scan and return the cells it newly blocked (see :meth:`update`)."""
        return self.update(origin_xy, hit_x, hit_y, robot_cell=robot_cell, pose_std=pose_std)[0]

    def update(
        self,
        origin_xy: ArrayLike,
        hit_x: ArrayLike,
        hit_y: ArrayLike,
        *,
        robot_cell: Cell,
        pose_std: tuple[float, float] = (0.0, 0.0),
    ) -> MapUpdate:
        """Add one LiDAR scan's hit points (world frame): block and free cells on the evidence.

        Non-finite points (no return) are dropped and counted in :attr:`dropped`; points off the
        grid (the walls) are ignored. See :class:`MapConfig` for the rule.

        Parameters
        ----------
        origin_xy : (2,) array_like
            Where the rays start (the sensor's estimated position), metres.
        hit_x, hit_y : array_like
            Hit points, metres, same shape.
        robot_cell : tuple of int
            The robot's cell: never blocked (and remembered as free, see ``MapConfig``).
        pose_std : (float, float)
            The pose estimate's position (m) and yaw (rad) standard deviations: uncertain scans
            count less (``MapConfig.full_weight_error``).

        Returns
        -------
        MapUpdate
            ``(blocked, freed)``: the cells this scan blocked and the cells it freed.
        """
        robot_cell = as_cell(robot_cell, name="robot_cell")
        robot_in = self.in_bounds(robot_cell)
        if robot_in and self.config.remember_visited:
            self._never[robot_cell] = True
        rule = self.scan_votes
        hits_before = None if rule is None else self.evidence.hits.copy()
        self.evidence.integrate(origin_xy, hit_x, hit_y, pose_std=pose_std)
        # The cells kept free this scan: the protected and visited ones, the robot's, and with
        # the authors' rule the guarded ones near the robot. Read only: no copy unless it grows.
        keep_free = self._never
        if robot_in and not keep_free[robot_cell]:
            keep_free = keep_free.copy()
            keep_free[robot_cell] = True
        if rule is not None:
            keep_free = keep_free | rule.near(
                self._guarded, origin_xy, self.cell_size, keep_free.shape
            )
        self.evidence.forget(keep_free)
        odds, blocked = self.evidence.log_odds, self._blocked
        # Booleans compare as 0 < 1, so a > b is "a and not b": to block are the cells with
        # enough evidence that are neither blocked yet nor kept free.
        to_block = (odds >= self.config.block_at) > (blocked | keep_free)
        if rule is not None:  # this scan's hit points per cell: the authors' votes
            to_block |= rule.blocks(self.evidence.hits - hits_before) > (blocked | keep_free)
        to_free = blocked & ((odds <= self.config.clear_at) | keep_free)
        # Most scans change nothing: one reduction each says so before any cell is listed.
        freed, newly = set(), set()
        if to_free.any():
            freed = self._free_cells(zip(*to_free.nonzero(), strict=True))
        if to_block.any():
            newly = self._block(zip(*to_block.nonzero(), strict=True))
        return MapUpdate(newly, freed)

    def block(self, cells: Iterable[Cell]) -> set[Cell]:
        """Mark cells blocked by hand (tests, lessons); returns the newly blocked ones.

        Raises ``ValueError`` for a cell off the grid or protected.
        """
        cells = [as_cell(c) for c in cells]
        for cell in cells:
            if not self.in_bounds(cell):
                raise ValueError(f"cell {cell} is outside the {self.size}x{self.size} grid")
            if self._never[cell]:
                raise ValueError(f"cell {cell} is protected (or visited) and cannot be blocked")
        return self._block(c for c in cells if not self._blocked[c])

    def _free_cells(self, cells: Iterable[tuple]) -> set[Cell]:
        freed = {(int(i), int(j)) for i, j in cells}
        if not freed:
            return freed
        for i, j in freed:
            self._blocked[i, j] = False
            self.evidence.reset_views(i, j)
            self.graph.add_node((i, j))
            for n in ((i - 1, j), (i + 1, j), (i, j - 1), (i, j + 1)):
                if self.in_bounds(n) and not self._blocked[n]:
                    self.graph.add_edge((i, j), n)
        self._blocked_set = self._blocked_set - freed
        self.version += 1
        return freed

    def _block(self, cells: Iterable[tuple]) -> set[Cell]:
        new = {(int(i), int(j)) for i, j in cells}
        if not new:
            return new
        for cell in new:
            self._blocked[cell] = True
            # At least at the threshold, or the next scan would free a cell blocked by hand.
            odds = self.evidence.log_odds
            odds[cell] = max(odds[cell], self.config.block_at)
        self.graph.remove_nodes_from(new)
        self._blocked_set = self._blocked_set | new
        self.version += 1
        return new

    # --- queries ---------------------------------------------------------------------------
    def _check_ends(self, source: Cell, target: Cell) -> None:
        for name, cell in (("source", source), ("target", target)):
            if not self.in_bounds(cell):
                raise NoPath(
                    source, target, f"the {name} {cell} is outside the {self.size}x{self.size} grid"
                )
            if self._blocked[cell]:
                raise NoPath(source, target, f"the {name} {cell} is blocked on the known map")

    def shortest_path(self, source: Cell, target: Cell) -> list[Cell]:
        """A* on the known graph, Euclidean heuristic; both ends included.

        Raises
        ------
        NoPath
            When no path exists on the known map, or an end is blocked or off the grid.

        Examples
        --------
        >>> m = KnownMap(3, protected=[(0, 0)])
        >>> m.block([(1, 0), (0, 1)])
        {...}
        >>> m.shortest_path((2, 2), (0, 0))
        Traceback (most recent call last):
        ...
        mwnav.mapping.grid_search.NoPath: no path from cell (2, 2) to cell (0, 0): the target (0,
        0) is ...
        """
        source, target = as_cell(source), as_cell(target)
        self._check_ends(source, target)

        def euclid(a: Cell, b: Cell) -> float:
            return math.hypot(a[0] - b[0], a[1] - b[1])  # in cells, as the edge weights

        try:
            return nx.astar_path(self.graph, source, target, heuristic=euclid)
        except nx.NetworkXNoPath:
            raise NoPath(source, target) from None

    def path_length(self, source: Cell, target: Cell) -> float:
        """Length in metres of the shortest path on the known map (raises :class:`NoPath`)."""
        source, target = as_cell(source), as_cell(target)
        self._check_ends(source, target)
        d = self._cost(source, target)
        if math.isinf(d):
            raise NoPath(source, target)
        return d

    def is_reachable(self, source: Cell, target: Cell) -> bool:
        """Whether a path joins the two cells on the known map."""
        a, b = as_cell(source), as_cell(target)
        if not (self.in_bounds(a) and self.in_bounds(b)) or self._blocked[a] or self._blocked[b]:
            return a == b  # a cell reaches itself, blocked or not, as its cost 0 says
        labels = self._searches()["labels"]  # connected components: no search per question
        return bool(labels[a] == labels[b])

    def path_cost(self) -> Callable[[Cell, Cell], float]:
        """A cost function for ``order_waypoints(cost=...)``: shortest-path metres on the known map.

        The returned callable follows the map as it changes. Distances come from one
        breadth-first search per source cell (in compiled code, :mod:`mwnav.mapping.grid_search`),
        memoised until :attr:`version` changes, so calling it for every pair of waypoints costs
        one search per waypoint, not one per call. It returns ``inf`` for cells with no path
        (blocked, walled in or off the grid).

        Examples
        --------
        >>> m = KnownMap(5)
        >>> cost = m.path_cost()
        >>> cost((0, 0), (4, 4))
        8.0
        >>> m.block([(0, 1), (1, 0)])
        {...}
        >>> cost((0, 0), (4, 4))
        inf
        """
        return self._cost

    def _cost(self, a: Cell, b: Cell) -> float:
        a, b = as_cell(a), as_cell(b)
        if a == b:
            return 0.0
        if not (self.in_bounds(a) and self.in_bounds(b)) or self._blocked[a] or self._blocked[b]:
            return math.inf
        searches = self._searches()
        if b in searches and a not in searches:
            a, b = b, a  # the graph is undirected: reuse the search already made
        hops = searches.get(a)
        if hops is None:
            if "adjacency" not in searches:
                searches["adjacency"] = free_adjacency(self._blocked)
            hops = hop_distances(searches["adjacency"], [a[0] * self.size + a[1]])
            self.path_searches += 1
            searches[a] = hops = hops.reshape(self.size, self.size)
        return float(hops[b]) * self.cell_size  # inf stays inf

    def _searches(self) -> dict:
        # This version's whole-map searches (labels, adjacency, per cell its grid steps).
        if self._cache_version != self.version:
            self._dist_cache = {}
            self._cache_version = self.version
        if "labels" not in self._dist_cache:
            self._dist_cache["labels"] = free_components(self._blocked)
        return self._dist_cache

    def __repr__(self) -> str:
        return (
            f"KnownMap(size={self.size}, cell_size={self.cell_size}, "
            f"blocked={len(self._blocked_set)}, version={self.version})"
        )


def _read_only(array: np.ndarray) -> np.ndarray:
    view = array.view()
    view.flags.writeable = False
    return view

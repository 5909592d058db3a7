"""The known map: what the robot believes about the grid, built from its LiDAR (Section IV-A).

The robot starts believing every cell is free: a networkx 4-connected grid graph. Each LiDAR hit
point votes for the cell it falls in; a cell with enough votes is blocked and its vertex is removed
from the graph, so shortest paths (A*) avoid it from then on. The navigator replans when
:meth:`KnownMap.add_scan` returns newly blocked cells.

This module never sees the true obstacles: it only gets hit points.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import networkx as nx
import numpy as np
from numpy.typing import ArrayLike

__all__ = ["KnownMap", "MapConfig", "NoPath"]

Cell = tuple[int, int]


@dataclass(frozen=True)
class MapConfig:
    """Settings of the known map.

    Parameters
    ----------
    vote_threshold : int
        Hit points a cell needs before it is blocked. 3 rejects the odd stray point (a ray that
        clips an obstacle's corner; a noisy range)
        while a real obstacle face in range collects tens of points in a single scan (667 rays
        over 190 degrees are 5 mm apart per metre of range), so it is still blocked at first sight.
    hit_push : float
        Metres each hit point is moved across the grid line nearest to it, away from the sensor.
        A ray that stops on an obstacle's face gives a point exactly on the cell boundary, which
        floor division may put in the free cell in front; pushed a little, it lands inside the
        obstacle cell. Keep it a few times the range noise and well below half a cell.
    corner_margin : float
        Metres. A hit closer than this to two grid lines at once lies where two faces meet: the
        ray may have stopped on either, so the cell behind it is ambiguous and the point is not
        counted. Without it, noisy hits along a wall or a face, near the grid lines that cross
        it, vote for the free cells beside the obstacle.
    max_range : float or None
        Metres. Hits farther than this from the sensor are not counted: an error of the heading
        estimate moves a hit by range x error, so distant hits misplace cells first. None counts
        every hit.
    free_weight : float
        Free-space evidence, beyond the paper's pure vote count: every ray also counts the cells
        it passed through before its hit, and a cell is blocked only while its hits exceed
        ``free_weight`` times its pass-throughs. A free cell beside a wall is crossed by many
        rays, so the odd misplaced hit (a noisy pose estimate shifts every hit) cannot block it;
        a real obstacle is never crossed. 0 is the paper's rule.
    accumulate : bool
        True (the paper's incremental map): votes add up over scans. False: each scan votes on its
        own, so only a cell hit ``vote_threshold`` times in one scan is blocked; more robust to
        range noise, which otherwise slowly piles votes into the cells in front of faces.
    remember_visited : bool
        Remember every cell the robot has been in as free for good (its votes are cleared and it
        is never blocked). The robot's body fits inside a free cell only, so this is safe unless
        the position error exceeds the robot's radius.

    Examples
    --------
    >>> MapConfig(vote_threshold=5).vote_threshold
    5
    >>> MapConfig(hit_push=-1.0)
    Traceback (most recent call last):
    ...
    ValueError: MapConfig.hit_push must be >= 0 (metres along the ray), got -1.0
    """

    vote_threshold: int = 3
    hit_push: float = 0.05
    corner_margin: float = 0.03
    max_range: float | None = 4.0
    free_weight: float = 1.0
    accumulate: bool = True
    remember_visited: bool = True

    def __post_init__(self) -> None:
        if isinstance(self.vote_threshold, bool) or not isinstance(self.vote_threshold, int):
            raise ValueError(
                f"MapConfig.vote_threshold must be an int, got {self.vote_threshold!r}"
            )
        if self.vote_threshold < 1:
            raise ValueError(f"MapConfig.vote_threshold must be >= 1, got {self.vote_threshold}")
        if not (math.isfinite(self.hit_push) and self.hit_push >= 0):
            raise ValueError(
                f"MapConfig.hit_push must be >= 0 (metres along the ray), got {self.hit_push}"
            )
        if not (math.isfinite(self.corner_margin) and self.corner_margin >= 0):
            raise ValueError(f"MapConfig.corner_margin must be >= 0 m, got {self.corner_margin}")
        if not (math.isfinite(self.free_weight) and self.free_weight >= 0):
            raise ValueError(f"MapConfig.free_weight must be >= 0, got {self.free_weight}")
        if self.max_range is not None and not self.max_range > 0:
            raise ValueError(f"MapConfig.max_range must be positive or None, got {self.max_range}")


class NoPath(nx.NetworkXNoPath):
    """No path between two cells on the known map.

    Attributes
    ----------
    source, target : tuple of int
        The two cells.
    """

    def __init__(self, source: Cell, target: Cell, reason: str | None = None) -> None:
        self.source = source
        self.target = target
        if reason is None:
            reason = (
                f"the target {target} is walled in on the known map (blocked cells cut it off "
                f"from {source})"
            )
        super().__init__(f"no path from cell {source} to cell {target}: {reason}")


def _as_cell(cell: Iterable[int]) -> Cell:
    i, j = cell
    return (int(i), int(j))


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

    Attributes
    ----------
    graph : networkx.Graph
        Nodes are the free cells ``(i, j)``; edges join 4-neighbours.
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
        self._votes = np.zeros((self.size, self.size), dtype=np.int64)
        self._free = np.zeros((self.size, self.size), dtype=np.int64)
        self._blocked = np.zeros((self.size, self.size), dtype=bool)
        self._never = np.zeros((self.size, self.size), dtype=bool)  # protected or visited
        self._blocked_set: frozenset[Cell] = frozenset()
        self.version = 0
        self.dropped = 0
        self._dist_cache: dict[Cell, dict[Cell, int]] = {}
        self._cache_version = -1
        self.protect(protected)

    # --- state -----------------------------------------------------------------------------
    @property
    def blocked(self) -> frozenset[Cell]:
        """Cells found blocked so far."""
        return self._blocked_set

    @property
    def votes(self) -> np.ndarray:
        """Hit points per cell, ``votes[i, j]`` (read-only view)."""
        view = self._votes.view()
        view.flags.writeable = False
        return view

    def in_bounds(self, cell: Cell) -> bool:
        """Whether ``cell`` lies on the grid."""
        i, j = cell
        return 0 <= i < self.size and 0 <= j < self.size

    def is_blocked(self, cell: Cell) -> bool:
        """Whether ``cell`` is known to be blocked (cells off the grid count as blocked)."""
        return not self.in_bounds(cell) or bool(self._blocked[cell[0], cell[1]])

    def protect(self, cells: Iterable[Cell]) -> None:
        """Never block these cells (raises ``ValueError`` for a cell off the grid or blocked)."""
        for cell in map(_as_cell, cells):
            if not self.in_bounds(cell):
                raise ValueError(
                    f"protected cell {cell} is outside the {self.size}x{self.size} grid"
                )
            if self._blocked[cell]:
                raise ValueError(f"cannot protect cell {cell}: it is already blocked")
            self._never[cell] = True
            self._votes[cell] = 0

    # --- mapping ---------------------------------------------------------------------------
    def add_scan(
        self, origin_xy: ArrayLike, hit_x: ArrayLike, hit_y: ArrayLike, *, robot_cell: Cell
    ) -> set[Cell]:
        """Add one LiDAR scan's hit points (world frame) and block the cells with enough votes.

        Non-finite points (no return) are dropped and counted in :attr:`dropped`; points off the
        grid (the walls) are ignored. Each point is pushed ``config.hit_push`` metres across the
        grid line nearest to it, away from ``origin_xy``, so that it votes for the cell whose face
        it hit.

        Parameters
        ----------
        origin_xy : (2,) array_like
            Where the rays start (the sensor's position), metres.
        hit_x, hit_y : array_like
            Hit points, metres, same shape.
        robot_cell : tuple of int
            The robot's cell: never blocked (and remembered as free, see ``MapConfig``).

        Returns
        -------
        set of cells
            The cells blocked by this scan (empty when the map did not change).
        """
        ox, oy = (float(v) for v in np.asarray(origin_xy, dtype=float).reshape(2))
        hx = np.asarray(hit_x, dtype=float).ravel()
        hy = np.asarray(hit_y, dtype=float).ravel()
        if hx.shape != hy.shape:
            raise ValueError(f"hit_x and hit_y differ in length: {hx.size} vs {hy.size}")
        finite = np.isfinite(hx) & np.isfinite(hy)
        n_bad = hx.size - int(np.count_nonzero(finite))
        if n_bad:
            self.dropped += n_bad
            hx, hy = hx[finite], hy[finite]

        robot_cell = _as_cell(robot_cell)
        robot_in = self.in_bounds(robot_cell)
        if robot_in and self.config.remember_visited:
            self._never[robot_cell] = True

        if hx.size:
            # Obstacles fill whole cells, so a true hit lies on a grid line: push the point across
            # the nearest grid line, in the ray's direction along that axis. Pushing along the ray
            # itself would carry hits near a face's end into the free neighbour cell.
            inv = 1.0 / self.cell_size
            u, v = hx * inv, hy * inv
            du, dv = np.abs(u - np.round(u)), np.abs(v - np.round(v))
            on_vertical = du <= dv
            push = self.config.hit_push * inv
            i = np.floor(u + np.where(on_vertical, np.sign(hx - ox) * push, 0.0))
            j = np.floor(v + np.where(on_vertical, 0.0, np.sign(hy - oy) * push))
            margin = self.config.corner_margin * inv
            usable = (du > margin) | (dv > margin)
            if self.config.max_range is not None:
                usable &= np.hypot(hx - ox, hy - oy) <= self.config.max_range
            inside = usable & (i >= 0) & (i < self.size) & (j >= 0) & (j < self.size)
            flat = i[inside].astype(np.intp) * self.size + j[inside].astype(np.intp)
            # bincount is np.add.at's result (a count per cell), several times faster.
            scan = np.bincount(flat, minlength=self.size * self.size).reshape(self._votes.shape)
            free = self._pass_throughs(ox, oy, hx[usable], hy[usable])
        else:
            scan = np.zeros_like(self._votes)
            free = np.zeros_like(self._free)
        if self.config.accumulate:
            self._votes += scan
            self._free += free
        else:
            self._votes[...] = scan
            self._free[...] = free
        self._votes[self._never] = 0
        if robot_in:
            self._votes[robot_cell] = 0

        candidates = (self._votes >= self.config.vote_threshold) & ~self._blocked
        if self.config.free_weight > 0:
            candidates &= self._votes > self.config.free_weight * self._free
        if not candidates.any():
            return set()
        return self._block(zip(*np.nonzero(candidates), strict=True))

    def _pass_throughs(self, ox: float, oy: float, hx: np.ndarray, hy: np.ndarray) -> np.ndarray:
        """Per cell, the samples (every third of a cell) of rays that crossed it before a hit."""
        if self.config.free_weight == 0 or hx.size == 0:
            return np.zeros_like(self._free)
        dx, dy = hx - ox, hy - oy
        r = np.hypot(dx, dy)
        step = self.cell_size / 3
        # Stop well short of the hit so that the face's own cell is not counted as crossed.
        reach = r - 2 * self.config.hit_push
        t = np.arange(1, int(np.ceil(r.max() / step)) + 1) * step
        along = t[None, :] < reach[:, None]
        scale = np.divide(1.0, r, out=np.zeros_like(r), where=r > 0)[:, None] * t[None, :]
        i = np.floor((ox + dx[:, None] * scale)[along] / self.cell_size).astype(np.intp)
        j = np.floor((oy + dy[:, None] * scale)[along] / self.cell_size).astype(np.intp)
        ok = (i >= 0) & (i < self.size) & (j >= 0) & (j < self.size)
        flat = i[ok] * self.size + j[ok]
        return np.bincount(flat, minlength=self.size * self.size).reshape(self._free.shape)

    def block(self, cells: Iterable[Cell]) -> set[Cell]:
        """Mark cells blocked by hand (tests, lessons); returns the newly blocked ones.

        Raises ``ValueError`` for a cell off the grid or protected.
        """
        cells = [_as_cell(c) for c in cells]
        for cell in cells:
            if not self.in_bounds(cell):
                raise ValueError(f"cell {cell} is outside the {self.size}x{self.size} grid")
            if self._never[cell]:
                raise ValueError(f"cell {cell} is protected (or visited) and cannot be blocked")
        return self._block(c for c in cells if not self._blocked[c])

    def _block(self, cells: Iterable[tuple]) -> set[Cell]:
        new = {(int(i), int(j)) for i, j in cells}
        if not new:
            return new
        for cell in new:
            self._blocked[cell] = True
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
        mwnav.mapping.NoPath: no path from cell (2, 2) to cell (0, 0): the target (0, 0) is wal...
        """
        source, target = _as_cell(source), _as_cell(target)
        self._check_ends(source, target)

        def euclid(a: Cell, b: Cell) -> float:
            return math.hypot(a[0] - b[0], a[1] - b[1])  # in cells, as the edge weights

        try:
            return nx.astar_path(self.graph, source, target, heuristic=euclid)
        except nx.NetworkXNoPath:
            raise NoPath(source, target) from None

    def path_length(self, source: Cell, target: Cell) -> float:
        """Length in metres of the shortest path on the known map (raises :class:`NoPath`)."""
        source, target = _as_cell(source), _as_cell(target)
        self._check_ends(source, target)
        d = self._cost(source, target)
        if math.isinf(d):
            raise NoPath(source, target)
        return d

    def is_reachable(self, source: Cell, target: Cell) -> bool:
        """Whether a path joins the two cells on the known map."""
        return not math.isinf(self._cost(_as_cell(source), _as_cell(target)))

    def path_cost(self) -> Callable[[Cell, Cell], float]:
        """A cost function for ``order_waypoints(cost=...)``: shortest-path metres on the known map.

        The returned callable follows the map as it changes. Distances come from one
        breadth-first search per source cell, memoised until :attr:`version` changes, so calling
        it for every pair of waypoints costs one search per waypoint, not one per call. It
        returns ``inf`` for cells with no path (blocked, walled in or off the grid).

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
        a, b = _as_cell(a), _as_cell(b)
        if a == b:
            return 0.0
        if self._cache_version != self.version:
            self._dist_cache.clear()
            self._cache_version = self.version
        if b in self._dist_cache and a not in self._dist_cache:
            a, b = b, a  # the graph is undirected: reuse the search already made
        dist = self._dist_cache.get(a)
        if dist is None:
            if a not in self.graph:
                return math.inf
            dist = nx.single_source_shortest_path_length(self.graph, a)
            self._dist_cache[a] = dist
        hops = dist.get(b)
        return math.inf if hops is None else hops * self.cell_size

    def __repr__(self) -> str:
        return (
            f"KnownMap(size={self.size}, cell_size={self.cell_size}, "
            f"blocked={len(self._blocked_set)}, version={self.version})"
        )

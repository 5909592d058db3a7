"""Which target next, and the path to it: the planning half of the navigator's tick.

:class:`TargetPlanner` keeps the mission's bookkeeping (waypoints remaining, reached, given up),
chooses the next waypoint with :class:`~mwnav.ordering.OrderingPlanner`, plans the A* path on the
known map and turns it into a reference path. A waypoint (or the goal) that the known map walls
in is given up only when :func:`~mwnav.mapping.reachability.check_reachability` says the walls are
confirmed; otherwise the robot drives to a look-out cell beside the suspect cell and turns to
face it, and the next scans confirm the blockage or free the cell. A suspect that stays
unconfirmed after ``NavigatorConfig.max_inspections`` looks is taken as confirmed, so every
mission ends.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from mwnav.contracts import OrderingStrategy
from mwnav.events import EventKind
from mwnav.interfaces import Cell
from mwnav.mapping.known_map import KnownMap, MapUpdate
from mwnav.mapping.reachability import Reachability, check_reachability
from mwnav.navigation.config import NavigatorConfig
from mwnav.ordering import COSTS, OrderingPlanner
from mwnav.ordering.methods import cost_function
from mwnav.reference.paths import ReferencePath, build_reference_path
from mwnav.reference.yaw import wrap_to_pi
from mwnav.world.grid import Task

__all__ = ["TargetPlanner"]

# Ordering costs of targets the known map cannot reach yet (a suspect goal): large, not inf,
# so that the ordering still ranks the reachable waypoints by their own costs.
_FAR = 1e9
_EVERY_TICK = "every tick"  # the replan reason of NavigatorConfig(replan="every_tick")


class TargetPlanner:
    """The mission's targets and the reference path to the current one.

    Parameters
    ----------
    task : Task
        Start, waypoints, goal, grid.
    known_map : KnownMap
        The robot's map (shared with the navigator, which feeds it scans).
    config : NavigatorConfig
        Ordering cost, reach tolerance, inspection limits, path settings.
    method : str or OrderingStrategy
        The ordering method: a name of :func:`mwnav.order_waypoints`, or a strategy callable
        ``strategy(start, waypoints, goal, cost)``, handed ``cost`` as a function of two cells
        whatever ``config.ordering_cost`` is.
    gamma, seed : float, int, optional
        The named methods' options (default 2 and 0). A strategy callable takes none: passing
        either with one is a TypeError, not an option silently ignored.
    log : callable
        ``log(kind, cell, detail)``: where events go.
    """

    def __init__(
        self,
        task: Task,
        known_map: KnownMap,
        config: NavigatorConfig,
        *,
        method: str | OrderingStrategy = "auto",
        gamma: float | None = None,
        seed: int | None = None,
        log: Callable[[EventKind, Cell | None, str], None],
    ) -> None:
        self.task, self.known_map, self.config, self._log = task, known_map, config, log
        self.method = method
        self.ordering = None
        if callable(method):
            for name, value in (("gamma", gamma), ("seed", seed)):
                if value is not None:
                    raise TypeError(
                        f"{name}={value!r} is an option of the named ordering methods; the "
                        f"strategy {getattr(method, '__name__', type(method).__name__)} takes "
                        f"only (start, waypoints, goal, cost): drop {name}="
                    )
        else:
            self.ordering = OrderingPlanner(
                method=method,
                gamma=2.0 if gamma is None else gamma,
                rng=np.random.default_rng(0 if seed is None else seed),
            )
        self.remaining: list[Cell] = list(task.waypoints)
        self.reached: list[Cell] = []
        self.unreachable: list[Cell] = []
        self.target: Cell | None = None
        self.path: ReferencePath | None = None
        self.paths: list[np.ndarray] = []
        self.done = False
        self.adaptive_resolution = True
        self._inspecting: Cell | None = None  # the suspect cell being looked at
        self._looks: dict[Cell, int] = {}
        self._look_until: float | None = None
        self._replan_next = False
        self._last_xy: tuple[float, float] | None = None  # for NavigatorConfig.reach_stopped
        self._still = 0  # ticks in a row the robot has not moved
        self.may_claim = True  # False while the pose is too uncertain to claim a target

    # --- the tick's planning step ---------------------------------------------------------
    def update(self, robot_cell: Cell, pose: np.ndarray, t: float, change: MapUpdate) -> bool:
        """Mark reached targets and replan when needed; True when a new path was planned."""
        reached = self.check_reached(pose)
        if self.done:
            return False
        why = None
        if reached:
            why = "waypoint reached"
        elif self.path is None or self._replan_next:
            why = "map" if self.path is None else "looked"
        elif change.freed or self._path_cut(change.blocked):
            why = "map"
        elif self._inspecting is not None and self._inspection_over(pose, t):
            why = "looked"
        if why is None:
            if self.config.replan != "every_tick" or self._inspecting is not None:
                return False
            before = self.path  # the authors' code plans again on every tick
            self.replan(robot_cell, pose, t, reason=_EVERY_TICK)
            return self.path is not before
        self._replan_next = False
        self.replan(robot_cell, pose, t, reason=why)
        return True

    def look_turn(self, pose: np.ndarray, t: float) -> float | None:
        """The turn rate that faces the suspect cell while looking at it, None when not looking."""
        if self._look_until is None or self._inspecting is None:
            return None
        cx, cy = self.task.center(self._inspecting)
        error = float(wrap_to_pi(math.atan2(cy - pose[1], cx - pose[0]) - pose[2]))
        if abs(error) < 0.15 or t >= self._look_until:
            self._looks[self._inspecting] = self._looks.get(self._inspecting, 0) + 1
            self._look_until = None
            self._replan_next = True
            return 0.0
        return float(np.clip(2.0 * error, -0.8, 0.8))

    def abort(self, reason: str) -> None:
        """End the mission now, saying why."""
        self._log(EventKind.MISSION_ABORTED, self.target, reason)
        self.done, self.path, self._look_until = True, None, None

    # --- pieces -------------------------------------------------------------------------
    def check_reached(self, pose: np.ndarray) -> bool:
        """Mark every remaining waypoint (the goal only when it is the last) within tolerance."""
        reached = False
        tol = self.config.reach_tolerance
        if not self.may_claim:  # the pose is too uncertain to claim any target
            return False
        if self.config.reach_rule == "norm":  # the authors': |(dx, dy, dyaw)| < tol
            yaw_error, stopped = self._yaw_error(pose), self.config.reach_stopped
            if stopped is not None and self._stopped(pose, stopped):  # their stuck branch
                tol = stopped.tolerance if yaw_error < stopped.yaw_tolerance else tol
            if yaw_error >= tol:
                return False
            tol = math.sqrt(tol * tol - yaw_error * yaw_error)
        elif not self._yaw_reached(pose):
            return False
        # Every tick, every remaining waypoint: math.dist on plain floats takes 0.2 us, on a
        # numpy slice 1.6 us (measured), ~50 us per tick at 30 waypoints.
        here = (float(pose[0]), float(pose[1]))
        for cell in [c for c in self.remaining if math.dist(here, self.task.center(c)) < tol]:
            self.remaining.remove(cell)
            self.reached.append(cell)
            self._log(EventKind.WAYPOINT_REACHED, cell, f"{len(self.reached)} reached")
            reached = True
        goal = self.task.goal
        if not self.remaining and math.dist(pose[:2], self.task.center(goal)) < tol:
            self.reached.append(goal)
            self._log(EventKind.WAYPOINT_REACHED, goal, "goal reached")
            self.done, self.path = True, None
            reached = True
        return reached

    def _yaw_reached(self, pose: np.ndarray) -> bool:
        """The reached rule's yaw part (``reach_yaw_tolerance``): facing the path's way there."""
        tol = self.config.reach_yaw_tolerance
        if tol is None or self.path is None:
            return True
        return self._yaw_error(pose) < tol

    def _stopped(self, pose: np.ndarray, rule) -> bool:
        """Whether the robot moved less than ``rule.still_distance`` on each of ``rule.ticks``."""
        here, before = (float(pose[0]), float(pose[1])), self._last_xy
        still = before is not None and math.dist(here, before) < rule.still_distance
        self._last_xy, self._still = here, (self._still + 1) * still
        return self._still >= rule.ticks

    def _yaw_error(self, pose: np.ndarray) -> float:
        """|yaw - the path's yaw at the nearest path point| (0 without a path)."""
        if self.path is None:
            return 0.0
        k = int(self.path.tree.query(pose[:2])[1])
        return abs(float(wrap_to_pi(pose[2] - self.path.yaw[k])))

    def _path_cut(self, blocked: set[Cell]) -> bool:
        # With straight-line ordering costs we keep the target until it is reached or a new
        # obstacle cuts its path (re-choosing from wherever the robot happens to be would only
        # make it switch targets mid-way); map-based costs change with every map change.
        if not blocked:
            return False
        if self.config.ordering_cost in ("path", "hops"):
            return True
        return self.path is not None and any(cell in blocked for cell in self.path.cells)

    def _inspection_over(self, pose: np.ndarray, t: float) -> bool:
        suspect = self._inspecting
        if not self.known_map.is_blocked(suspect) or self.known_map.is_confirmed(suspect):
            return True
        if self._look_until is None and math.dist(pose[:2], self.task.center(self.target)) < (
            self.config.reach_tolerance
        ):
            self._look_until = t + self.config.look_turn_time  # arrived: turn to face it
        return False

    def _verdict(self, robot_cell: Cell, cell: Cell) -> Reachability:
        verdict = check_reachability(self.known_map, robot_cell, cell)
        # A suspect already looked at often enough is taken as confirmed; re-check, since the
        # cheapest way may now cross another suspect. Each pass confirms one more cell.
        while (
            not verdict.confirmed
            and self._looks.get(verdict.suspect, 0) >= self.config.max_inspections
        ):
            self.known_map.confirm(verdict.suspect)
            self._log(
                EventKind.INSPECTING, verdict.suspect, "still blocked after looking: confirmed"
            )
            verdict = check_reachability(self.known_map, robot_cell, cell)
        return verdict

    def replan(self, robot_cell: Cell, pose: np.ndarray, t: float, *, reason: str) -> None:
        """Choose the next target (or a look-out cell) and plan the reference path to it."""
        self._inspecting, self._look_until = None, None
        reachable, suspects = [], []
        for cell in list(self.remaining):
            verdict = self._verdict(robot_cell, cell)
            if verdict.reachable:
                reachable.append(cell)
            elif verdict.confirmed:
                self.remaining.remove(cell)
                self.unreachable.append(cell)
                self._log(EventKind.WAYPOINT_UNREACHABLE, cell, "walled in by confirmed cells")
            else:
                suspects.append(verdict)
        goal = self.task.goal
        if reachable:
            target = self._order(robot_cell, reachable, goal)
        else:
            if not suspects:
                verdict = self._verdict(robot_cell, goal)
                if verdict.reachable:
                    target = goal
                elif verdict.confirmed:
                    self.unreachable.append(goal)
                    self._log(EventKind.WAYPOINT_UNREACHABLE, goal, "the goal is walled in by "
                              "confirmed cells: mission ends")  # fmt: skip
                    self.done, self.path = True, None
                    return
                else:
                    suspects.append(verdict)
            if suspects:
                verdict = min(suspects, key=lambda v: self._hop_distance(robot_cell, v.look_from))
                self._inspecting, target = verdict.suspect, verdict.look_from
                self._log(EventKind.INSPECTING, verdict.suspect, f"look from {verdict.look_from}: "
                          "is it really blocked?")  # fmt: skip
                if target == robot_cell:
                    self._look_until = t + self.config.look_turn_time
        self._plan_path(robot_cell, target, pose, reason)

    def _order(self, robot_cell: Cell, waypoints: list[Cell], goal: Cell) -> Cell:
        cost = self._cost()
        if self.ordering is not None:
            return self.ordering.next_order(robot_cell, waypoints, goal, cost)[0]
        order = self.method(robot_cell, list(waypoints), goal, cost_function(cost))
        return _checked_order(self.method, order, waypoints, goal)[0]

    def _cost(self):
        """The ordering cost: a name the ordering methods compute themselves, or a function."""
        kind = self.config.ordering_cost
        if kind in COSTS:  # the ordering computes its own costs
            return kind
        metres = self.known_map.path_cost()
        scale = 1.0 if kind == "path" else 1.0 / self.known_map.cell_size
        return lambda a, b: min(metres(a, b) * scale, _FAR)

    def _on_route(self, target: Cell, cells: list[Cell]) -> bool:
        if self.path is None or target != self.target:
            return False
        cells = [tuple(c) for c in cells]
        return list(self.path.cells[len(self.path.cells) - len(cells) :]) == cells

    def _hop_distance(self, a: Cell, b: Cell) -> float:
        return self.known_map.path_cost()(a, b)

    def _plan_path(self, robot_cell: Cell, target: Cell, pose: np.ndarray, reason: str) -> None:
        cells = self.known_map.shortest_path(robot_cell, target)
        if reason == _EVERY_TICK and self._on_route(target, cells):
            return  # the new plan is the route the robot is on: keep tracking its path
        self.target = target
        self.path = build_reference_path(
            cells,
            cell_size=self.task.cell_size,
            config=self.config.path,
            adaptive=self.adaptive_resolution,
            start_yaw=float(pose[2]),
        )
        self.paths.append(self.path.points)
        self._log(EventKind.REPLANNED, target, f"{reason}: {len(cells)} cells to target")


def _as_cell_or_none(value: object) -> Cell | None:
    try:
        i, j = (int(v) for v in value)  # type: ignore[attr-defined]
    except (TypeError, ValueError):
        return None
    return (i, j) if (i, j) == tuple(value) else None  # type: ignore[arg-type]


def _checked_order(strategy, order: object, waypoints: list[Cell], goal: Cell) -> list[Cell]:
    """A user strategy's ``order`` as the task's cells, if it is what the contract says: every
    waypoint left exactly once, in visiting order, then the goal; else a one-line ValueError."""
    try:
        cells = [_as_cell_or_none(c) for c in order]  # type: ignore[attr-defined]
    except TypeError:
        cells = [None]
    if None in cells or cells[-1:] != [goal] or sorted(cells[:-1]) != sorted(waypoints):
        name = getattr(strategy, "__name__", type(strategy).__name__)
        shown = repr(order) if len(repr(order)) <= 200 else repr(order)[:200] + "..."
        raise ValueError(
            f"the strategy {name} must return the waypoints {list(waypoints)} in visiting order, "
            f"each once, then the goal {goal}; it returned {shown}"
        )
    return cells  # the task's own cells: plain ints, whatever the strategy returned


def rejoin_point(
    pose: np.ndarray, here: np.ndarray, heading: float, known_map: KnownMap, *, radius: float
) -> tuple[float, float, float] | None:
    """A lead-in reference from the robot back to the path, when driving on off it would touch.

    A path is planned from the centre of the robot's cell, but the robot may replan mid-cell,
    moving, near the cell's edge (a new obstacle seen while it drives on towards another
    neighbour, or a waypoint reached a quarter of a cell off its centre). Asked to join the new
    path further along, the MPC, which knows no obstacles, cuts across to it; when the robot is
    more than half a cell less its radius off the centre line, its disc carried along the path
    for one cell (``heading``, the path's direction at ``here``, the robot's projection onto
    it) sweeps over a known blocked cell beside the path. Then the lead-in, the robot's own
    position facing ``here``, makes the references run back to the centre line first, inside
    the robot's own cell, and only then along the path. None when no lead-in is needed.

    Examples
    --------
    >>> from mwnav.mapping.known_map import KnownMap
    >>> known = KnownMap(4)
    >>> pose, here = np.array([1.87, 0.5, 0.0]), np.array([1.5, 0.5])  # heading north from here
    >>> rejoin_point(pose, here, math.pi / 2, known, radius=0.27) is None  # nothing beside it
    True
    >>> _ = known.block([(2, 1)])  # the cell north-east of the robot's
    >>> rejoin_point(pose, here, math.pi / 2, known, radius=0.27)
    (1.87, 0.5, 3.141592653589793)
    >>> facing_west = np.array([1.87, 0.5, -3.1])  # its yaw near -pi: the lead-in's too
    >>> round(rejoin_point(facing_west, here, math.pi / 2, known, radius=0.27)[2], 4)
    -3.1416
    """
    x, y = float(pose[0]), float(pose[1])
    dx, dy = float(here[0]) - x, float(here[1]) - y
    cell, n, blocked = known_map.cell_size, known_map.size, known_map.blocked
    if math.hypot(dx, dy) <= cell / 2 - radius:
        return None
    c, s = math.cos(heading), math.sin(heading)
    for k in range(11):  # the disc carried one cell along the path, in tenths
        px, py = x + 0.1 * k * cell * c, y + 0.1 * k * cell * s
        i0, j0 = int((px - radius) // cell), int((py - radius) // cell)
        i1, j1 = int((px + radius) // cell), int((py + radius) // cell)
        for i in range(i0, i1 + 1):
            for j in range(j0, j1 + 1):
                if (i, j) in blocked or not (0 <= i < n and 0 <= j < n):  # or the outer wall
                    qx = min(max(px, i * cell), (i + 1) * cell)  # nearest point of the cell
                    qy = min(max(py, j * cell), (j + 1) * cell)
                    if math.hypot(px - qx, py - qy) < radius:
                        # Unwrapped near the robot's yaw, as the window's yaws are: 2 pi off
                        # would ask the MPC for a full turn on the spot.
                        yaw = float(pose[2])
                        return (x, y, yaw + float(wrap_to_pi(math.atan2(dy, dx) - yaw)))
    return None

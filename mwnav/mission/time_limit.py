"""The default time limit of a mission: it scales with the task, not one number for every world."""

from __future__ import annotations

__all__ = ["default_max_time"]

# A floor, then seconds per metre of the tour at cruise speed (slack for detours around obstacles
# the task does not show, slowing in corners and waits) and per target.
_MIN_TIME, _DETOUR, _PER_TARGET = 600.0, 3.0, 15.0


def default_max_time(world, *, cruise_speed: float = 0.7) -> float:
    """The default time limit (s) of a mission in ``world``: it scales with the task.

    The length ``L`` (m) of a nearest-neighbour tour over the task's cells (start, waypoints,
    then the goal; grid steps between cell centres, obstacles unknown as to the robot) gives
    ``max(600, 3 L / cruise_speed + 15 s per target)`` (``cruise_speed``: the navigator's, 0.7 m/s
    by default): 600 s for the paper's worlds, more for
    big ones.

    Examples
    --------
    >>> default_max_time(mwnav.GridWorld.random(0))
    600.0
    >>> big = mwnav.GridWorld.random(0, size=40, n_waypoints=30, n_obstacles=400)
    >>> default_max_time(big) > 1000
    True
    """
    task = world.task() if hasattr(world, "task") else world
    here, left, length = task.start, list(task.waypoints), 0.0
    while left:
        nxt = min(left, key=lambda c: abs(c[0] - here[0]) + abs(c[1] - here[1]))
        length += abs(nxt[0] - here[0]) + abs(nxt[1] - here[1])
        left.remove(nxt)
        here = nxt
    length += abs(task.goal[0] - here[0]) + abs(task.goal[1] - here[1])
    length *= task.cell_size
    targets = len(task.waypoints) + 1
    return max(_MIN_TIME, _DETOUR * length / cruise_speed + _PER_TARGET * targets)

"""The swap points' contracts: what a controller, a strategy, an estimator and a recorder must have.

Each contract is a :class:`typing.Protocol` marked ``runtime_checkable``: a class that merely has
the members qualifies, no inheritance needed, and ``isinstance(obj, mwnav.Controller)`` says
whether it does. :func:`mwnav.simulate` takes one argument per swap point::

    simulate(world, controller=..., method=..., estimator=..., recorder=...)

- :class:`Controller` turns the reference window into controls (the built-in:
  :class:`mwnav.mpc.MPC`);
- :class:`OrderingStrategy` chooses the visiting order (the built-in: the named methods of
  :func:`mwnav.order_waypoints`);
- :class:`Estimator` turns sensor readings into a pose and its covariance (the built-ins:
  :class:`mwnav.estimation.FilterEstimator` and :class:`mwnav.estimation.PassThrough`);
- :class:`MissionRecorder` turns the ticks into the :class:`~mwnav.mission.MissionResult` (the
  built-in: :class:`mwnav.mission.result.TickRecorder`).

:func:`check_contract` is the one check the seams share: a one-line ``TypeError`` that names
the missing members.

Examples
--------
>>> class Wrapped:  # no inheritance: having the members is enough
...     horizon, dt = 10, 0.075
...     def reset(self): ...
...     def solve(self, x0, x_ref, u_ref, weights=None): ...
>>> isinstance(Wrapped(), mwnav.Controller)
True
>>> class NoPeriod:
...     horizon = 10
...     def reset(self): ...
...     def solve(self, x0, x_ref, u_ref, weights=None): ...
>>> check_contract(NoPeriod(), mwnav.Controller, "controller")
Traceback (most recent call last):
...
TypeError: controller NoPeriod is not a Controller: it lacks dt (a Controller has horizon, dt, ...)
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any, Protocol, TypeVar, runtime_checkable

from mwnav.events import Event
from mwnav.interfaces import Cell, Observation, Tick

if TYPE_CHECKING:
    import numpy as np

    from mwnav.mission.result import MissionResult
    from mwnav.world.grid import GridWorld

__all__ = [
    "Controller",
    "Estimator",
    "MissionRecorder",
    "OrderingStrategy",
    "Solution",
    "check_contract",
    "check_controller",
]


@runtime_checkable
class Solution(Protocol):
    """What :meth:`Controller.solve` returns (:class:`mwnav.MPCSolution` is one).

    Attributes
    ----------
    u : array_like, shape (N, 2)
        The planned controls ``(v, w)``; the first row is sent to the robot.
    x : array_like, shape (N + 1, 3)
        The predicted states (may be a placeholder for a controller that predicts nothing).
    success : bool
        False makes the navigator fall back to the previous plan, then stop.
    status : str
        The solver's word on it, logged with every fallback.
    """

    u: Any
    x: Any
    success: bool
    status: str


@runtime_checkable
class Controller(Protocol):
    """A controller the navigator can drive the robot with.

    Attributes
    ----------
    horizon : int
        How many reference points (states x1..xN) :meth:`solve` wants in ``x_ref``.
    dt : float
        Its control period, s: the mission's tick when ``MissionConfig.control_period`` is None,
        and the spacing of the resampled reference window.
    """

    horizon: int
    dt: float

    def reset(self) -> None:
        """Forget any warm start (after a recovery or a contact)."""

    def solve(self, x0: Any, x_ref: Any, u_ref: Any, weights: Any = None) -> Solution:
        """Controls from state ``x0`` for the references ``x_ref`` (N, 3) and ``u_ref`` (N, 2);
        ``weights`` ``(qx, qy, qyaw, rv, rw)`` or None for the controller's own."""


@runtime_checkable
class OrderingStrategy(Protocol):
    """A waypoint-ordering strategy: ``strategy(start, waypoints, goal, cost) -> order``.

    ``cost`` is always a function of two cells (the navigator turns its
    ``NavigatorConfig.ordering_cost`` name into one); the order is the remaining waypoints in
    visiting order, then the goal. The navigator calls it on every replan and drives to the
    first element. A plain function qualifies.
    """

    def __call__(
        self,
        start: Cell,
        waypoints: list[Cell],
        goal: Cell,
        cost: Callable[[Cell, Cell], float],
    ) -> Sequence[Cell]: ...


@runtime_checkable
class Estimator(Protocol):
    """A pose estimator: each tick, the sensor readings in, the pose and its covariance out.

    The navigator calls :meth:`step` first thing every tick. An estimator that also has a
    method ``commanded(command)`` is told every command the navigator sends to the wheels
    (the built-in ones predict with the last one when the odometry reading is missing); the
    contract does not require it.
    """

    def step(self, observation: Observation, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """``(pose, cov)``: ``[x, y, yaw]`` and its 3x3 covariance after ``observation``.

        ``dt`` is the time since the previous observation. Readings may be missing (None, NaN
        or inf): a dropout, never an error.
        """


@runtime_checkable
class MissionRecorder(Protocol):
    """Turns a mission's ticks into its :class:`~mwnav.mission.MissionResult`.

    :func:`mwnav.simulate` calls :meth:`record` after every tick and :meth:`result` once, at
    the end.
    """

    def record(self, tick: Tick, truth: Sequence[float], laps: Sequence[float]) -> None:
        """One tick: the navigator's ``tick``, the simulator's ``truth`` after it
        ``(t, x, y, yaw, v, w)``, and the clock's ``laps`` (start, after the sensors, after the
        navigator, after the physics; ``time.perf_counter`` seconds)."""

    def result(
        self,
        world: GridWorld,
        *,
        dt: float,
        wall: float,
        collisions: Sequence[Event],
        timeout: Event | None = None,
    ) -> MissionResult:
        """The mission's result: ``world`` (the truth, to judge success), the control period
        ``dt``, the ``wall`` seconds the loop took, the simulator's contacts, and the timeout
        event when the mission ran out of time."""


_P = TypeVar("_P")


def _members(protocol: type) -> list[str]:
    """The protocol's members as ``name`` (attribute) or ``name(args)`` (method), in order."""
    members = [name for name in getattr(protocol, "__annotations__", {})]
    for name, value in vars(protocol).items():
        if callable(value) and (not name.startswith("_") or name == "__call__"):
            args = list(inspect.signature(value).parameters.values())[1:]
            shown = [a.name if a.default is a.empty else f"{a.name}={a.default!r}" for a in args]
            members.append(f"{name}({', '.join(a for a in shown if not a.startswith('*'))})")
    return members


def check_contract(obj: object, protocol: type[_P], name: str) -> _P:
    """``obj`` if it has every member of ``protocol``, else a one-line TypeError naming them.

    Parameters
    ----------
    obj : object
        What was passed (a duck-typed class qualifies).
    protocol : Protocol class
        One of :class:`Controller`, :class:`OrderingStrategy`, :class:`Estimator`,
        :class:`MissionRecorder`.
    name : str
        The argument's name, for the message.
    """
    members = _members(protocol)
    has = ", ".join(m.replace("__call__", "called as ") for m in members)
    what = f"a{'n' if protocol.__name__[0] in 'AEIOU' else ''} {protocol.__name__}"
    if isinstance(obj, type) and protocol is not OrderingStrategy:
        # A class has its methods too (unbound): it would pass the member test, then fail.
        raise TypeError(
            f"{name} is the class {obj.__name__}, not an instance of it: pass "
            f"{name}={obj.__name__}(...) ({what} has {has})"
        )
    if isinstance(obj, protocol):
        return obj  # type: ignore[return-value]

    def lacking(member: str) -> bool:
        # A method set to None (or to anything not callable) is as good as absent.
        attr = member.split("(")[0]
        if not hasattr(obj, attr):
            return True
        return "(" in member and not callable(getattr(obj, attr))

    lacks = [m for m in members if lacking(m)]
    missing = ", ".join(m.split("(")[0].replace("__call__", "a call") for m in lacks)
    raise TypeError(
        f"{name} {type(obj).__name__} is not {what}: it lacks {missing} ({what} has {has})"
    )


def check_controller(controller: object) -> Controller:
    """``controller`` if it is a :class:`Controller` whose ``horizon`` is an int >= 1 and whose
    ``dt`` is a finite number of seconds > 0, else a one-line TypeError or ValueError.

    Examples
    --------
    >>> class Zero:
    ...     horizon, dt = 10, 0.0
    ...     def reset(self): ...
    ...     def solve(self, x0, x_ref, u_ref, weights=None): ...
    >>> check_controller(Zero())
    Traceback (most recent call last):
    ...
    ValueError: controller.dt must be a finite number of seconds > 0, got 0.0
    """
    check_contract(controller, Controller, "controller")
    horizon, dt = controller.horizon, controller.dt  # type: ignore[attr-defined]
    if isinstance(horizon, bool) or not hasattr(horizon, "__index__") or horizon < 1:
        raise ValueError(f"controller.horizon must be an int >= 1, got {horizon!r}")
    if isinstance(dt, bool) or not isinstance(dt, int | float) or not 0 < dt < math.inf:
        raise ValueError(f"controller.dt must be a finite number of seconds > 0, got {dt!r}")
    return controller  # type: ignore[return-value]

"""The navigator's guard against sensor faults: localisation integrity and contact safety.

Each tick, before mapping and control, :meth:`FaultGuard.check` decides whether the tick's
command is overridden:

1. a pressed bumper stops the robot at once and moves it away from the contact
   (:func:`mwnav.navigation.contact.escape`); after ``max_contacts`` on the way to one target the
   mission
   ends with the reason;
2. a blind LiDAR or a lost pose (:class:`mwnav.navigation.localization.LocalizationMonitor`) makes
the robot
   stand still; once either lasts ``lost_wait`` s the mission ends with the reason;
3. a degraded pose only slows it (:meth:`FaultGuard.limit_speed`).

It also tells the planner whether the pose is certain enough to claim a target reached.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from mwnav.events import EventKind
from mwnav.interfaces import Command, Observation
from mwnav.navigation.contact import ContactGuard, escape
from mwnav.navigation.localization import LocalizationMonitor

__all__ = ["FaultGuard", "Verdict"]


class Verdict(NamedTuple):
    """What the guard decided: the command (None: drive normally), and ``reset``, the time from
    which to measure progress again (after a contact's way out, or a wait), or None."""

    command: Command | None
    reset: float | None = None


class FaultGuard:
    """Localisation integrity and contact safety of one navigator.

    Parameters
    ----------
    task : Task
        The task (the known start).
    config : NavigatorConfig
        ``localization`` and ``contact`` settings (None turns either off) and ``estimation``.
    robot : DiffDrive
        The robot (its radius, for the way out of a contact).
    log : callable
        ``log(kind, cell, detail)``, the navigator's event log.
    reset : callable, optional
        Resets the controller's warm start after a contact's way out; an exception from it is
        logged, never raised (a controller's bug: its next solves show whether it recovers).
    """

    def __init__(
        self, task, config, robot, *, log: Callable, reset: Callable | None = None
    ) -> None:
        loc, contact = config.localization, config.contact
        start = task.center(task.start)
        self.integrity = None if loc is None else LocalizationMonitor(loc, start=start)
        self.contacts = None if contact is None else ContactGuard(contact)
        self.halted = False  # standing still for the localisation or the LiDAR
        self._move: tuple[float, Command] | None = None  # (until, command): away from a contact
        self._filtered = config.estimation == "ekf"  # "raw" readings have no uncertainty
        self._radius = robot.diameter / 2
        self._log, self._reset = log, reset

    def check(
        self, t: float, observation: Observation, pose: np.ndarray, position_std: float, *,
        target, planner, known_map,
    ) -> Verdict:  # fmt: skip
        """This tick's verdict."""
        moving = self._move is not None and t < self._move[0]
        if self.contacts is not None and observation.bumper and not moving:
            return self._on_contact(t, observation, pose, target, planner, known_map)
        if moving:
            return Verdict(self._move[1])
        monitor = self.integrity
        if monitor is None:
            return Verdict(None)
        blind = monitor.lidar_blind(t, int(np.isfinite(observation.lidar.ranges).sum()))
        state = monitor.assess(t, position_std) if self._filtered else "ok"
        planner.may_claim = monitor.may_claim(position_std) or not self._filtered
        for kind, detail in monitor.take_events():
            self._log(kind, None, detail)
        if blind is None and state != "lost":
            resumed, self.halted = self.halted, False
            return Verdict(None, reset=t if resumed else None)
        self.halted = True
        waited = max(blind or 0.0, monitor.lost_for(t))
        if waited >= monitor.config.lost_wait:
            what = (
                "the LiDAR returns nothing"
                if blind is not None
                else f"localisation lost (position std {position_std:.2f} m)"
            )
            planner.abort(f"{what} for {waited:.0f} s: cannot go on safely")
        return Verdict(Command(0.0, 0.0))

    def limit_speed(self, command: Command) -> Command:
        """Slow down while degraded: at most ``degraded_speed``, the turn rate scaled alike."""
        if self.integrity is None or self.integrity.state != "degraded":
            return command
        top = self.integrity.config.degraded_speed
        if abs(command.v) <= top:
            return command
        k = top / abs(command.v)
        return Command(command.v * k, command.w * k)

    def _on_contact(self, t, observation, pose, target, planner, known_map) -> Verdict:
        cfg = self.contacts.config
        count = self.contacts.press(target)
        if self.contacts.exhausted(target):
            self._log(EventKind.CONTACT, target, f"contact {count} on the way to {target}")
            planner.abort(
                f"{count} contacts on the way to {target} (at most {cfg.max_contacts}): giving up"
            )
            return Verdict(Command(0.0, 0.0))
        xs, ys = observation.lidar.points(pose)
        move, detail = escape(known_map, pose, xs, ys, self._radius, cfg)
        self._log(
            EventKind.CONTACT, target, f"bumper: contact {count} on the way to {target}, {detail}"
        )
        self._move = (t + cfg.backoff_time, move)
        try:
            if self._reset is not None:
                self._reset()
        except Exception as err:  # noqa: BLE001 - see the class's notes
            self._log(EventKind.SOLVER_FALLBACK, None, f"reset raised {type(err).__name__}: {err}")
        return Verdict(Command(0.0, 0.0), reset=t + cfg.backoff_time)

"""Contact safety: on a bumper contact stop at once, back off into known free space, count.

A real base's bumper is the last line of defence; Nav2's collision monitor stops the robot and a
recovery backs it off. Here a pressed bumper stops the robot in the very tick it is reported. The
touched obstacle is the nearest LiDAR return: the robot moves away from it, backwards or
forwards as its heading allows, when the known map and the last scan say that way is free
(:func:`mwnav.navigation.recovery.backoff_is_free`); touched at its side, it turns away in place (a
round
base turning on the spot sweeps no new area) and lets the controller drive on. After
``max_contacts`` contacts on the way to one target the navigator ends the mission with the
reason, instead of grinding against the obstacle.

Examples
--------
>>> guard = ContactGuard(ContactConfig(max_contacts=2))
>>> guard.press((3, 4)), guard.press((3, 4)), guard.press((3, 4))
(1, 2, 3)
>>> guard.exhausted((3, 4)), guard.exhausted((5, 5))
(True, False)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from mwnav import checks
from mwnav.interfaces import Command
from mwnav.navigation.recovery import backoff_is_free

__all__ = ["ContactConfig", "ContactGuard", "escape"]


@dataclass(frozen=True)
class ContactConfig:
    """Settings of the contact reaction.

    Attributes
    ----------
    max_contacts : int
        Contacts allowed on the way to one target; one more ends the mission.
    backoff_time : float
        Seconds of backing off (or turning in place) after a contact.
    backoff_speed : float
        Backing-off speed, m/s (negative).
    """

    max_contacts: int = 3
    backoff_time: float = 1.0
    backoff_speed: float = -0.15

    def __post_init__(self) -> None:
        checks.integer(self.max_contacts, "ContactConfig.max_contacts", lo=0)
        checks.positive(self.backoff_time, "ContactConfig.backoff_time", unit="s")
        checks.real(
            self.backoff_speed, "ContactConfig.backoff_speed", hi=0, hi_open=True, unit="m/s"
        )


class ContactGuard:
    """Counts bumper contacts per target."""

    def __init__(self, config: ContactConfig) -> None:
        self.config = config
        self._counts: dict[object, int] = {}
        self.total = 0

    def press(self, target: object) -> int:
        """Record a new contact on the way to ``target``; returns that target's count."""
        self.total += 1
        self._counts[target] = self._counts.get(target, 0) + 1
        return self._counts[target]

    def exhausted(self, target: object) -> bool:
        """Whether the contacts on the way to ``target`` exceed ``max_contacts``."""
        return self._counts.get(target, 0) > self.config.max_contacts


def escape(
    known_map, pose: np.ndarray, scan_x: np.ndarray, scan_y: np.ndarray, radius: float,
    config: ContactConfig,
) -> tuple[Command, str]:  # fmt: skip
    """The move away from a contact and a word on it.

    Straight away from the nearest return (backwards or forwards along the heading) when the
    sweep is free of every return and blocked cell ahead of the move (those behind it only get
    farther); a side contact: straight back, else forwards (either takes the disc away from the
    touched point), else turn in place away from it; no return at all: back off straight if
    free, else stand still.

    Examples
    --------
    >>> from mwnav.mapping.known_map import KnownMap
    >>> pose = np.array([1.5, 0.5, 0.0])  # facing +x, the touched box just ahead
    >>> escape(KnownMap(4), pose, np.array([1.78]), np.array([0.5]), 0.27, ContactConfig())
    (Command(v=-0.15, w=0.0), 'back off, away from the contact')
    >>> escape(KnownMap(4), pose, np.array([1.5]), np.array([0.78]), 0.27, ContactConfig())[1]
    'back off, away from the contact at the side'
    """
    x, y, yaw = (float(p) for p in pose)
    hx, hy = np.asarray(scan_x, dtype=float), np.asarray(scan_y, dtype=float)
    finite = np.isfinite(hx) & np.isfinite(hy)
    hx, hy = hx[finite], hy[finite]
    length = -config.backoff_speed * config.backoff_time
    speed = -config.backoff_speed
    if not hx.size:
        if backoff_is_free(known_map, pose, length, radius, hx, hy):
            return Command(config.backoff_speed, 0.0), "back off"
        return Command(0.0, 0.0), "stand still (blocked behind)"
    k = int(np.argmin((hx - x) ** 2 + (hy - y) ** 2))
    ax, ay = x - hx[k], y - hy[k]
    norm = math.hypot(ax, ay) or 1.0
    ax, ay = ax / norm, ay / norm  # from the contact towards the robot's centre
    c, s = math.cos(yaw), math.sin(yaw)
    along = c * ax + s * ay
    cell = known_map.cell_size
    touched = (hx - hx[k]) ** 2 + (hy - hy[k]) ** 2 < 0.05**2  # the feature the bumper is on
    if abs(along) < 0.3:
        # Touched at the side (a corner): driving straight either way takes the disc away
        # from that point; the way it came first.
        signs, word = (-1.0, 1.0), "away from the contact at the side"
    else:
        signs, word = ((1.0,) if along > 0 else (-1.0,)), "away from the contact"
    for sign in signs:
        mx, my = sign * c, sign * s
        ahead = ((hx - x) * mx + (hy - y) * my > 0) & ~touched
        blocked = [
            b for b in known_map.blocked
            if ((b[0] + 0.5) * cell - x) * mx + ((b[1] + 0.5) * cell - y) * my > 0.5 * cell
        ]  # fmt: skip
        ahead_map = SimpleNamespace(blocked=blocked, size=known_map.size, cell_size=cell)
        if backoff_is_free(ahead_map, pose, -sign * length, radius, hx[ahead], hy[ahead]):
            verb = "drive forwards" if sign > 0 else "back off"
            return Command(sign * speed, 0.0), f"{verb}, {word}"
    if abs(along) < 0.3:
        w = math.copysign(0.6, c * ay - s * ax)  # turn the heading towards "away"
        return Command(0.0, w), "turn in place, away from the contact at the side"
    return Command(0.0, 0.0), "stand still (no free way out)"

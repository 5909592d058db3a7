"""Localisation integrity: know where you are, or say that you don't.

The pose filter (:mod:`mwnav.estimation`) reports an uncertainty; this module decides what the
navigator may do with it, as a robot_localization / AMCL user would:

- **ok** (position std at most ``degraded_std``): drive normally;
- **degraded** (up to ``lost_std``): drive at most ``degraded_speed``;
- **lost** (above ``lost_std``): stop and wait for fixes; after ``lost_wait`` seconds without
  recovering, the mission ends with a reason.

A target may be claimed reached only while the position std is at most ``reach_max_std`` and
the GPS is not still being checked against the known start: the robot never claims what it
cannot know. Each change of state is logged with the uncertainty.

Two more checks need no filter. *The known start*: the robot is placed at its start cell's centre,
so the GPS readings of the first seconds must agree with the pose dead reckoned from it; a constant
offset between them is a bias (a wrong datum, multipath), measured and subtracted from then on.
The dead-reckoned pose is itself uncertain (mis-scaled wheels make it run ahead by a fraction of
the distance driven), so an offset counts as a bias only when it stands out of both the readings'
spread and that uncertainty, the filter's position covariance at each reading. *The LiDAR*: a scan
without a single return in a walled world means a blind sensor; the robot does not drive blind.

Examples
--------
>>> monitor = LocalizationMonitor(LocalizationConfig(), start=(0.5, 0.5))
>>> monitor.assess(0.0, 0.02), monitor.assess(1.0, 0.05), monitor.assess(2.0, 0.2)
('ok', 'degraded', 'lost')
>>> [e[0].value for e in monitor.take_events()]
['localization_degraded', 'localization_lost']
>>> monitor.may_claim(0.2)
False
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from scipy.stats import chi2

from mwnav import checks
from mwnav.events import EventKind

__all__ = ["LocalizationConfig", "LocalizationMonitor"]


@dataclass(frozen=True)
class LocalizationConfig:
    """Thresholds of the localisation integrity check (all std in m, times in s).

    Attributes
    ----------
    start_std : float
        Std of the known start position (the robot is placed at its start cell's centre).
    degraded_std, lost_std : float
        Position std above which localisation is degraded (slow down) or lost (stop, wait).
    reach_max_std : float
        A target is claimed reached only while the position std is at most this: with the reach
        tolerance of 0.25 m, 0.06 m keeps a claimed target within 0.35 m at 1.7 std or more.
    degraded_speed : float
        Top linear speed (m/s) while degraded; the turn rate is scaled with it.
    lost_wait : float
        Seconds to stand still while lost (or blind) before the mission ends; long enough for a
        GPS outage of half a minute to pass.
    calibration_readings : int
        GPS readings compared with the known start before the first fix is trusted; 0 turns the
        bias check off.
    bias_threshold : float
        A mean offset from the known start larger than this (m) is taken as a GPS bias, if it
        is also significant (see ``bias_probability``).
    bias_probability : float
        The mean offset is a bias only outside this probability's ellipse (chi-square, 2 dof)
        of what the offset may be without one: the readings' spread over ``sqrt(n)`` and the
        dead-reckoned pose's own covariance; in (0, 1).
    blind_ticks : int
        Consecutive scans without any return after which the LiDAR counts as blind.
    """

    start_std: float = 0.02
    degraded_std: float = 0.04
    lost_std: float = 0.06
    reach_max_std: float = 0.06
    degraded_speed: float = 0.35
    lost_wait: float = 40.0
    calibration_readings: int = 10
    bias_threshold: float = 0.15
    bias_probability: float = 0.999
    blind_ticks: int = 1

    def __post_init__(self) -> None:
        for f in fields(self):
            name = f"LocalizationConfig.{f.name}"
            if f.name in ("calibration_readings", "blind_ticks"):
                checks.integer(getattr(self, f.name), name, lo=0)
            elif f.name == "bias_probability":
                checks.probability(self.bias_probability, name, open_=True)
            else:
                checks.positive(getattr(self, f.name), name)
        if not self.degraded_std <= self.lost_std:
            raise checks.InvalidSetting(
                f"LocalizationConfig.degraded_std ({self.degraded_std}) must be <= lost_std "
                f"({self.lost_std})"
            )


class LocalizationMonitor:
    """The localisation state, the GPS bias check at the known start, and the LiDAR check.

    Parameters
    ----------
    config : LocalizationConfig
        Thresholds.
    start : (x, y)
        The known start position (the start cell's centre).
    """

    def __init__(self, config: LocalizationConfig, *, start: tuple[float, float]) -> None:
        self.config = config
        self.start = (float(start[0]), float(start[1]))
        self.state = "ok"
        self.gps_offset = (0.0, 0.0)
        self.bias_std = 0.0  # std (m) of the subtracted offset's own error
        self._offsets: list[tuple[float, float]] = []
        self._drift = [0.0, 0.0, 0.0]  # the sum of the predictions' xy covariances
        self._calibrated = config.calibration_readings == 0
        self._lost_since: float | None = None
        self._blind = 0
        self._blind_since: float | None = None
        self._events: list[tuple[EventKind, str]] = []

    # --- the GPS against the known start ------------------------------------------------------
    def correct_gps(
        self,
        gps: tuple[float, float] | None,
        predicted: tuple[float, float],
        cov: tuple[float, float, float] = (0.0, 0.0, 0.0),
    ) -> tuple[tuple[float, float] | None, str | None]:
        """The reading for the filter (bias removed) and why it was withheld, if it was.

        ``predicted`` is the filter's position before this reading and ``cov`` its covariance
        ``(var x, cov xy, var y)`` (m^2). The first ``calibration_readings`` readings are
        compared with it while it is still mostly dead reckoned from the known start: a reading
        farther from it than ``bias_threshold`` is withheld from the filter, and a mean offset
        beyond ``bias_threshold`` that also stands out of the readings' spread and the
        predictions' covariance is the GPS's own bias, subtracted from every later reading.

        Examples
        --------
        Wheels reading 10 % too much motion: over 1.5 m the dead-reckoned pose runs 0.15 m
        ahead of GPS readings of the truth, which the prediction's covariance covers:

        >>> monitor = LocalizationMonitor(LocalizationConfig(), start=(0.5, 0.5))
        >>> for i in range(10):
        ...     d = 0.15 * (i + 1)  # the distance driven along x
        ...     gps = (0.5 + d + 0.05 * (-1) ** i, 0.5)
        ...     _ = monitor.correct_gps(gps, (0.5 + 1.1 * d, 0.5), ((0.1 * d) ** 2, 0.0, 4e-4))
        >>> monitor.gps_offset
        (0.0, 0.0)
        """
        if gps is None:
            return None, None
        if not self._calibrated:
            dx, dy = gps[0] - predicted[0], gps[1] - predicted[1]
            self._offsets.append((dx, dy))
            drift = self._drift
            drift[0], drift[1], drift[2] = drift[0] + cov[0], drift[1] + cov[1], drift[2] + cov[2]
            if len(self._offsets) >= self.config.calibration_readings:
                self._calibrate()
            # Withheld by distance alone: a prediction unsure of itself would let a biased
            # reading in, and one reading in would drag the pose (and the scale) toward it.
            if math.hypot(dx, dy) > self.config.bias_threshold:
                return (
                    None,
                    f"{math.hypot(dx, dy):.2f} m from the pose dead reckoned from the start",
                )
            return gps, None
        bx, by = self.gps_offset
        return ((gps[0] - bx, gps[1] - by) if (bx or by) else gps), None

    def _calibrate(self) -> None:
        self._calibrated = True
        n = len(self._offsets)
        bx = sum(o[0] for o in self._offsets) / n
        by = sum(o[1] for o in self._offsets) / n
        # What the mean offset may be without a bias: the readings' spread over sqrt(n) (their
        # noise, independent) plus the predictions' mean covariance (the dead-reckoned pose's
        # error, the same at every reading at worst, so no 1/n).
        vx = sum((o[0] - bx) ** 2 for o in self._offsets) / max(n - 1, 1)
        vy = sum((o[1] - by) ** 2 for o in self._offsets) / max(n - 1, 1)
        cxx, cxy, cyy = (
            vx / n + self._drift[0] / n,
            self._drift[1] / n,
            vy / n + self._drift[2] / n,
        )
        det = cxx * cyy - cxy * cxy
        d2 = (bx * bx * cyy - 2 * bx * by * cxy + by * by * cxx) / det if det > 0 else math.inf
        significant = d2 > chi2.ppf(self.config.bias_probability, 2)
        if math.hypot(bx, by) > self.config.bias_threshold and significant:
            self.gps_offset = (bx, by)
            # The measured offset is a mean of n readings: its own error (the spread over
            # sqrt(n)) stays in every corrected reading.
            self.bias_std = math.sqrt(max(vx, vy) / n)
            self._events.append(
                (
                    EventKind.LOCALIZATION_DEGRADED,
                    f"GPS biased by ({bx:.2f}, {by:.2f}) m against the known start: subtracting it",
                )
            )

    # --- the state ----------------------------------------------------------------------------
    def assess(self, t: float, position_std: float) -> str:
        """The state for this position std: ``"ok"``, ``"degraded"`` or ``"lost"``."""
        cfg = self.config
        if position_std > cfg.lost_std:
            state = "lost"
        elif position_std > cfg.degraded_std:
            state = "degraded"
        else:
            state = "ok"
        if state != self.state:
            detail = f"position std {position_std:.3f} m"
            if state == "lost":
                self._lost_since = t
                self._events.append(
                    (EventKind.LOCALIZATION_LOST, f"{detail} > {cfg.lost_std:g} m: stop and wait")
                )
            elif state == "degraded" and self.state == "ok":
                self._events.append(
                    (EventKind.LOCALIZATION_DEGRADED, f"{detail} > {cfg.degraded_std:g} m: slow")
                )
            else:
                self._events.append((EventKind.LOCALIZATION_RECOVERED, f"{detail}: {state}"))
            if state != "lost":
                self._lost_since = None
            self.state = state
        return state

    def may_claim(self, position_std: float) -> bool:
        """Whether the estimate is certain enough to claim a target reached.

        The position std must be at most ``reach_max_std``, and a GPS, once one has been read,
        must have been checked against the known start: until then the readings are withheld
        whenever they disagree with the dead-reckoned pose, so the few the filter has seen are
        the ones that agree with it, a drifting pose and a confident filter alike.
        """
        checking = bool(self._offsets) and not self._calibrated
        return position_std <= self.config.reach_max_std and not checking

    def lost_for(self, t: float) -> float:
        """Seconds lost so far (0 when not lost)."""
        return 0.0 if self._lost_since is None else t - self._lost_since

    # --- the LiDAR ----------------------------------------------------------------------------
    def lidar_blind(self, t: float, returns: int) -> float | None:
        """Seconds the LiDAR has been blind (no return in a scan), None while it sees."""
        if returns > 0:
            if self._blind_since is not None:
                self._events.append((EventKind.SENSOR_FAILED, "LiDAR returns again"))
            self._blind, self._blind_since = 0, None
            return None
        self._blind += 1
        if self._blind < max(self.config.blind_ticks, 1):
            return None
        if self._blind_since is None:
            self._blind_since = t
            self._events.append(
                (EventKind.SENSOR_FAILED, "LiDAR scan without any return: blind, stop and wait")
            )
        return t - self._blind_since

    def take_events(self) -> list[tuple[EventKind, str]]:
        """The events noticed since the last call, as ``(kind, detail)``."""
        events, self._events = self._events, []
        return events

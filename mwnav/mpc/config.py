"""The MPC's settings, :class:`MPCConfig` (validated on construction), and :class:`MPCSolution`.

The solver defaults live here too, so a configuration can say which options it will pass without
building anything.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mwnav import checks
from mwnav.robot import INTEGRATORS

__all__ = [
    "MPCConfig",
    "MPCSolution",
    "NU",
    "NW",
    "NX",
    "RTI_DEFAULTS",
    "SHOOTINGS",
    "SOLVERS",
    "merge_options",
]

SHOOTINGS, SOLVERS = ("multiple", "single"), ("ipopt", "fatrop", "rti")
NX, NU, NW = 3, 2, 5
#: Options of the ``"rti"`` solver; ``MPCConfig.solver_options`` is merged over these.
RTI_DEFAULTS: dict[str, Any] = {
    "max_iter": 1,  # SQP steps per warm-started tick: 1 is the real-time iteration
    # Closed-loop robustness, off by default so that "rti" is the plain real-time iteration:
    # {"line_search": True, "max_iter_jump": 3} cut mission collisions on worlds 0-29 from 9 to 1
    # (README), at ~0.44 ms instead of ~0.36 ms per solve at N = 20 and a larger first-control
    # difference to IPOPT on the benchmark's tracking sequence (~1e-1 instead of ~3e-4).
    "max_iter_jump": 1,  # steps at most when a step was large (the problem jumped)
    "jump_step": 0.2,  # "large": the first control's step above this (m/s, rad/s)
    "max_iter_cold": 30,  # steps when there is no previous plan (first tick, after reset)
    "tol": 1e-8,  # stop early when max |step| falls below this
    "line_search": False,  # backtrack on an l1 merit function (why: see _merit_step)
    "backtracks": 4,  # halvings of a step at most: the shortest step is 1/16 of the QP's
    "armijo": 1e-4,  # sufficient-decrease fraction of the merit's directional derivative
    "inf": 1e4,  # HPIPM bounds every variable; 1e4 stands for "unbounded" (metres, radians)
    "hpipm": {"mode": "speed_abs", "iter_max": 50},  # absolute tolerances: the fastest mode
}

# Quiet, and capped at 100 iterations: a tick never waits for a runaway solve. (fatrop's mu_init
# 1e-4 saves 1 iteration in 5 warm but stalls it on active bounds: left at its default.)
_FATROP = {"print_time": False, "structure_detection": "auto"}  # OCP structure from the layout
_DEFAULTS: dict[str, dict[str, Any]] = {
    "ipopt": {"print_time": False, "ipopt": {"print_level": 0, "sb": "yes", "max_iter": 100}},
    "fatrop": {**_FATROP, "fatrop": {"print_level": 0, "max_iter": 100}},
    "rti": RTI_DEFAULTS,
}
JIT_KEYS = {"jit": False, "jit_cache": None, "jit_flags": ("-O1",)}  # mwnav's, not CasADi's


def _numbers(value: Any, name: str, size: int) -> tuple[float, ...]:
    if name.endswith("bounds"):
        return checks.interval(value, f"MPCConfig.{name}")
    return checks.reals(value, f"MPCConfig.{name}", size=size, lo=0)


@dataclass(frozen=True)
class MPCConfig:
    """Settings of the MPC, validated on construction (``ValueError`` naming the field).

    Parameters
    ----------
    horizon : int
        Prediction horizon N (stages).
    dt : float
        Sampling time of the prediction (s).
    shooting : {"multiple", "single"}
        Transcription (eq. 8-9 or eq. 6-7).
    integrator : {"rk4", "euler"}
        Discretisation of eq. 11 (classical RK4, not eq. 14 as printed).
    Q, R : tuple
        Default weights ``(qx, qy, qyaw)`` and ``(rv, rw)`` of eq. 13, non-negative.
    v_bounds, w_bounds : tuple
        ``(lo, hi)`` of the linear (m/s) and angular (rad/s) speed; clipped to the robot's limits.
    solver : {"ipopt", "fatrop", "rti"}
        NLP solver; fatrop and rti need multiple shooting. fatrop 1.1.8 stalls (max_iter) when a
        speed bound and a wheel limit are active at once; ``wheel_limits=False`` avoids that.
    solver_options : dict
        Merged over mwnav's defaults for the solver (quiet output); nested dicts or dotted keys
        (``{"ipopt.max_iter": 5}``). ``"jit": True`` compiles the NLP (ipopt, fatrop).
    warm_start : bool
        Start each solve from the previous plan shifted by one step.
    wheel_limits : bool
        Also bound each wheel's rim speed, ``|v -+ w L / 2| <= r * max_wheel_speed``.
    model_scale : (float, float)
        Factors on ``(v, w)`` inside the prediction model only: ``(1, 1)`` is the true model.
        The authors' model takes its controls in wheel units (``wheel_rad = rob_diam = 1`` in
        ``participant_controller.py``, thisisjaskaran/multi-waypoint-indoor-navigation), so it
        predicts ``1 / r`` times the real speed and ``L / (2 r)`` times the real turn rate:
        :func:`mwnav.navigation.authors.authors_mpc` sets those factors to predict as their MPC
        does.
    stage_weights : bool
        Give every stage's cost its own factor, N more parameters passed to
        :meth:`~mwnav.mpc.MPC.solve` (default all ones): an adaptive horizon zeroes the stages
        beyond the references, as the authors' ``participant_controller.py``
        (thisisjaskaran/multi-waypoint-indoor-navigation) does. Off, the NLP is the one without.

    Examples
    --------
    >>> mwnav.MPCConfig(horizon=10).weights
    (10.0, 10.0, 1.0, 1.0, 0.1)
    >>> mwnav.MPCConfig(v_bounds=(1.0, 0.0))
    Traceback (most recent call last):
    ...
    mwnav.checks.InvalidSetting: MPCConfig.v_bounds must be (lo, hi) ... lo < hi, got (1.0, 0.0)
    """

    horizon: int = 20
    dt: float = 0.15
    shooting: str = "multiple"
    integrator: str = "rk4"
    Q: tuple[float, float, float] = (10.0, 10.0, 1.0)
    R: tuple[float, float] = (1.0, 0.1)
    v_bounds: tuple[float, float] = (-0.2, 0.8)
    w_bounds: tuple[float, float] = (-2.0, 2.0)
    solver: str = "ipopt"
    solver_options: dict[str, Any] = field(default_factory=dict)
    warm_start: bool = True
    wheel_limits: bool = True
    model_scale: tuple[float, float] = (1.0, 1.0)
    stage_weights: bool = False

    def __post_init__(self) -> None:
        checks.integer(self.horizon, "MPCConfig.horizon", lo=1)
        checks.positive(self.dt, "MPCConfig.dt", unit="s")
        choices = {"shooting": SHOOTINGS, "integrator": INTEGRATORS, "solver": SOLVERS}
        for name, allowed in choices.items():
            checks.one_of(getattr(self, name), f"MPCConfig.{name}", allowed)
        for name, size in (
            ("Q", 3),
            ("R", 2),
            ("v_bounds", 2),
            ("w_bounds", 2),
            ("model_scale", 2),
        ):
            object.__setattr__(self, name, _numbers(getattr(self, name), name, size))
        if self.solver in ("fatrop", "rti") and self.shooting != "multiple":
            raise ValueError(
                f"MPCConfig.solver={self.solver!r} exploits the stage structure of multiple "
                "shooting; use shooting='multiple' (or solver='ipopt' for single shooting)"
            )
        if not isinstance(self.solver_options, Mapping):
            raise ValueError(
                f"MPCConfig.solver_options must be a dict, got {type(self.solver_options).__name__}"
            )
        object.__setattr__(self, "solver_options", dict(self.solver_options))
        for name in ("warm_start", "wheel_limits", "stage_weights"):
            checks.boolean(getattr(self, name), f"MPCConfig.{name}")

    def __hash__(self) -> int:  # solver_options is a dict: hash its repr, so configs can be keys
        return hash(repr(self))

    @property
    def weights(self) -> tuple[float, float, float, float, float]:
        """The default weights ``(qx, qy, qyaw, rv, rw)``."""
        return (*self.Q, *self.R)

    def options(self) -> dict[str, Any]:
        """The solver options: mwnav's defaults for ``solver`` with ``solver_options`` merged in."""
        return merge_options(_DEFAULTS[self.solver], self.solver_options)


@dataclass(frozen=True)
class MPCSolution:
    """One solve: the plan and how it was found.

    ``u`` (N, 2) controls ``(v, w)``; ``x`` (N+1, 3) predicted states from the initial state;
    ``success``; the solver's ``status``; ``iterations``; ``solve_time`` (s, the solver's call).
    When ``success`` is False the plan is the previous one shifted by one step with a stop
    appended (all zeros when there was none): a safe command, never an exception.
    """

    u: np.ndarray
    x: np.ndarray
    success: bool
    status: str
    iterations: int
    solve_time: float

    @property
    def command(self) -> tuple[float, float]:
        """The first control ``(v, w)``: what to send to the robot now."""
        return float(self.u[0, 0]), float(self.u[0, 1])


def merge_options(base: Mapping[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    """Nested merge of CasADi options ``over`` into ``base``; ``"a.b": v`` is ``{"a": {"b": v}}``.

    Examples
    --------
    >>> mwnav.mpc.config.merge_options({"ipopt": {"sb": "yes"}}, {"ipopt.max_iter": 5})
    {'ipopt': {'sb': 'yes', 'max_iter': 5}}
    """
    out = {k: dict(v) if isinstance(v, Mapping) else v for k, v in base.items()}
    for key, value in over.items():
        head, dot, tail = key.partition(".")
        if dot:
            key, value = head, {tail: value}
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            value = merge_options(out[key], value)
        out[key] = value
    return out

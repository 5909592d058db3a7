"""Model predictive control of a differential-drive robot on CasADi (paper Section IV-D).

One builder, :meth:`MPC._transcribe`, writes the NLP for both transcriptions; read it beside
CasADi's ``direct_single_shooting.py`` and ``direct_multiple_shooting.py``: the same integrator
(:func:`mwnav.robot.step`), and only the lines under ``if multiple:`` differ.

- single shooting (eq. 6-7): the controls are the only unknowns; the states are nested functions
  of them, so the NLP grows more nonlinear with the horizon and can only be warm-started with the
  controls;
- multiple shooting (eq. 8-9): states are unknowns too and gap-closing constraints tie them to the
  model, so the warm start shifts both and the Jacobians stay sparse and banded.

The initial state, the N reference states and controls, and the five weights are parameters
``P = [x0 (3), x_ref (N*3), u_ref (N*2), weights (5)]``: the NLP is built once, and weights change
online without a rebuild (Section IV-E1). ``MPC.builds`` counts NLP builds.

Solvers: ``"ipopt"`` (the paper's), ``"fatrop"`` (structure-exploiting interior point; its OCP
structure is detected from the stage-wise layout of variables and constraints) and ``"rti"`` (a
real-time iteration, :mod:`mwnav.rti`). ``solver_options={"jit": True}`` compiles the NLP's
functions to C once and caches the library by the hash of its source (``~/.cache/mwnav/jit``).
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from mwnav.casadi_tools import Buffered, compile_cached, merge_options
from mwnav.robot import INTEGRATORS, DiffDrive, step
from mwnav.rti import RTI_DEFAULTS, RealTimeIteration

__all__ = ["MPC", "MPCConfig", "MPCSolution"]

SHOOTINGS = ("multiple", "single")
SOLVERS = ("ipopt", "fatrop", "rti")
NX, NU, NW = 3, 2, 5
_DEFAULTS: dict[str, dict[str, Any]] = {
    "ipopt": {"print_time": False, "ipopt": {"print_level": 0, "sb": "yes"}},
    "fatrop": {"print_time": False, "structure_detection": "auto", "fatrop": {"print_level": 0}},
    "rti": RTI_DEFAULTS,
}
_JIT_KEYS = {"jit": False, "jit_cache": None, "jit_flags": ("-O1",)}  # handled here, not by CasADi


def _pair(value: Any, name: str, *, ordered: bool) -> tuple[float, ...]:
    try:
        out = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"MPCConfig.{name} must be a sequence of numbers, got {value!r}") from None
    if not all(np.isfinite(out)):
        raise ValueError(f"MPCConfig.{name} must be finite, got {value!r}")
    if ordered and (len(out) != 2 or out[0] >= out[1]):
        raise ValueError(f"MPCConfig.{name} must be (lo, hi) with lo < hi, got {value!r}")
    return out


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
        NLP solver; fatrop and rti need multiple shooting.
    solver_options : dict
        Merged over mwnav's defaults for the solver (quiet output); nested dicts or dotted keys
        (``{"ipopt.max_iter": 5}``). ``"jit": True`` compiles the NLP (ipopt, fatrop).
    warm_start : bool
        Start each solve from the previous plan shifted by one step.
    wheel_limits : bool
        Also bound each wheel's rim speed, ``|v -+ w L / 2| <= r * max_wheel_speed``.

    Examples
    --------
    >>> mwnav.MPCConfig(horizon=10).weights
    (10.0, 10.0, 1.0, 1.0, 0.1)
    >>> mwnav.MPCConfig(v_bounds=(1.0, 0.0))
    Traceback (most recent call last):
    ...
    ValueError: MPCConfig.v_bounds must be (lo, hi) with lo < hi, got (1.0, 0.0)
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

    def __post_init__(self) -> None:
        if isinstance(self.horizon, bool) or not isinstance(self.horizon, int | np.integer):
            raise ValueError(f"MPCConfig.horizon must be an int, got {self.horizon!r}")
        if self.horizon < 1:
            raise ValueError(f"MPCConfig.horizon must be >= 1, got {self.horizon}")
        if not (isinstance(self.dt, int | float) and np.isfinite(self.dt) and self.dt > 0):
            raise ValueError(f"MPCConfig.dt must be a positive finite number, got {self.dt!r}")
        for name, allowed in (
            ("shooting", SHOOTINGS),
            ("integrator", INTEGRATORS),
            ("solver", SOLVERS),
        ):
            if getattr(self, name) not in allowed:
                value = getattr(self, name)
                raise ValueError(f"MPCConfig.{name} must be one of {allowed}, got {value!r}")
        for name, size in (("Q", 3), ("R", 2)):
            value = _pair(getattr(self, name), name, ordered=False)
            if len(value) != size or min(value) < 0:
                raise ValueError(
                    f"MPCConfig.{name} must be {size} non-negative numbers, "
                    f"got {getattr(self, name)!r}"
                )
            object.__setattr__(self, name, value)
        for name in ("v_bounds", "w_bounds"):
            object.__setattr__(self, name, _pair(getattr(self, name), name, ordered=True))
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
        for name in ("warm_start", "wheel_limits"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"MPCConfig.{name} must be a bool, got {getattr(self, name)!r}")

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
    ``success``; the solver's ``status``; ``iterations``; ``solve_time`` (s, wall clock).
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


class MPC:
    """The MPC of eq. 13, built once; :meth:`solve` once per control tick.

    Parameters
    ----------
    config : MPCConfig, optional
    robot : DiffDrive, optional
        Its speed limits clip the bounds of ``config``.

    Examples
    --------
    Track a straight reference at 0.5 m/s:

    >>> mpc = mwnav.MPC(mwnav.MPCConfig(horizon=10))
    >>> N = mpc.horizon
    >>> x_ref = np.column_stack([0.075 * np.arange(1, N + 1), np.zeros(N), np.zeros(N)])
    >>> sol = mpc.solve(np.zeros(3), x_ref, np.tile([0.5, 0.0], (N, 1)))
    >>> sol.success, sol.u.shape, sol.x.shape
    (True, (10, 2), (11, 3))
    >>> round(sol.command[0], 2)
    0.5
    """

    builds: int = 0  #: NLPs built by every MPC of this process (the weights never need one)

    def __init__(self, config: MPCConfig | None = None, robot: DiffDrive | None = None) -> None:
        self.config = MPCConfig() if config is None else config
        self.robot = DiffDrive() if robot is None else robot
        self.horizon = self.config.horizon
        lo_v, hi_v = self.config.v_bounds
        lo_w, hi_w = self.config.w_bounds
        vmax, wmax = self.robot.max_speed, self.robot.max_turn_rate
        self.v_bounds = (max(lo_v, -vmax), min(hi_v, vmax))
        self.w_bounds = (max(lo_w, -wmax), min(hi_w, wmax))
        if self.v_bounds[0] >= self.v_bounds[1] or self.w_bounds[0] >= self.w_bounds[1]:
            raise ValueError("MPCConfig.v_bounds/w_bounds leave no speed within the robot's limits")
        self.n_builds = 0
        self._build()
        self.reset()

    # -- the transcription ------------------------------------------------------------------
    def _transcribe(self) -> tuple[dict, np.ndarray, np.ndarray, np.ndarray, np.ndarray, list]:
        """The NLP of eq. 13 for ``config.shooting``; returns ``(nlp, lbw, ubw, lbg, ubg, eq)``."""
        cfg, N = self.config, self.horizon
        multiple = cfg.shooting == "multiple"
        P = ca.SX.sym("P", NX + N * (NX + NU) + NW)
        x0_bar = P[:NX]
        x_ref = ca.reshape(P[NX : NX + N * NX], NX, N)
        u_ref = ca.reshape(P[NX + N * NX : -NW], NU, N)
        q, r = P[-NW:-NU], P[-NU:]
        xs, us = ca.SX.sym("x", NX), ca.SX.sym("u", NU)
        F = ca.Function("F", [xs, us], [step(xs, us, cfg.dt, cfg.integrator)])
        rim = self.robot.max_speed  # a wheel's rim speed limit (m/s)
        half = self.robot.wheel_separation / 2
        w, lbw, ubw, g, lbg, ubg, eq = [], [], [], [], [], [], []

        def constrain(expr: ca.SX, lo: float, hi: float) -> None:
            g.append(expr)
            lbg.extend([lo] * expr.numel())
            ubg.extend([hi] * expr.numel())
            eq.extend([lo == hi] * expr.numel())

        J = 0
        if multiple:
            Xk = ca.SX.sym("X0", NX)
            w.append(Xk), lbw.extend([-np.inf] * NX), ubw.extend([np.inf] * NX)
            constrain(Xk - x0_bar, 0.0, 0.0)  # eq. 9: first row of g2
        else:
            Xk = x0_bar
        for k in range(N):
            Uk = ca.SX.sym(f"U{k}", NU)
            w.append(Uk)
            lbw.extend([self.v_bounds[0], self.w_bounds[0]])
            ubw.extend([self.v_bounds[1], self.w_bounds[1]])
            X_end = F(Xk, Uk)
            if multiple:
                Xk = ca.SX.sym(f"X{k + 1}", NX)
                w.append(Xk), lbw.extend([-np.inf] * NX), ubw.extend([np.inf] * NX)
                constrain(Xk - X_end, 0.0, 0.0)  # eq. 9: close the gap
            else:
                Xk = X_end  # eq. 6: the state is a function of the controls
            if cfg.wheel_limits:
                constrain(ca.vertcat(Uk[0] - half * Uk[1], Uk[0] + half * Uk[1]), -rim, rim)
            # eq. 13, state term on x(k+1); the window's yaws come unwrapped near the robot's.
            J += ca.dot(q, (Xk - x_ref[:, k]) ** 2) + ca.dot(r, (Uk - u_ref[:, k]) ** 2)
        nlp = {"x": ca.vertcat(*w), "f": J, "g": ca.vertcat(*g), "p": P}
        return nlp, np.array(lbw), np.array(ubw), np.array(lbg), np.array(ubg), eq

    def _build(self) -> None:
        start = time.perf_counter()
        cfg = self.config
        nlp, lbw, ubw, lbg, ubg, equality = self._transcribe()
        if cfg.solver == "rti":
            self._solver = RealTimeIteration(
                nlp, lbw, ubw, lbg, ubg, horizon=self.horizon, nx=NX, nu=NU, options=cfg.options()
            )
        else:
            opts = cfg.options()
            jit = {key: opts.pop(key, default) for key, default in _JIT_KEYS.items()}
            if cfg.solver == "fatrop":
                opts["equality"] = equality
            self._solver = ca.nlpsol("mpc", cfg.solver, nlp, opts)
            if jit["jit"]:
                name = f"mwnav_mpc_{cfg.solver}_{cfg.shooting}_{self.horizon}"
                library = compile_cached(name, self._solver, jit["jit_flags"], jit["jit_cache"])
                self._solver = ca.nlpsol("mpc", cfg.solver, library, opts)
            # Evaluated in place on numpy buffers; the bounds are set once.
            self._solver = Buffered(self._solver)
            for name, value in (("lbx", lbw), ("ubx", ubw), ("lbg", lbg), ("ubg", ubg)):
                self._solver.inputs[self._solver.function.index_in(name)][:] = value
        x0, U = ca.SX.sym("x0", NX), ca.SX.sym("U", NU, self.horizon)
        X = [x0]
        for k in range(self.horizon):
            X.append(step(X[-1], U[:, k], cfg.dt, cfg.integrator))
        self._rollout = Buffered(ca.Function("rollout", [x0, U], [ca.horzcat(*X)]))
        MPC.builds += 1
        self.n_builds += 1
        self.build_time = time.perf_counter() - start

    # -- solving -----------------------------------------------------------------------------
    def reset(self) -> None:
        """Forget the previous plan: the next solve starts cold."""
        self._plan: tuple[np.ndarray, np.ndarray] | None = None

    def _check(self, x0: Any, x_ref: Any, u_ref: Any, weights: Any) -> tuple:
        N = self.horizon
        x0 = np.asarray(x0, dtype=float)
        x_ref, u_ref = np.asarray(x_ref, dtype=float), np.asarray(u_ref, dtype=float)
        if x_ref.shape in ((NX,), (1, NX)):  # point tracking: one reference for every stage
            x_ref = np.broadcast_to(x_ref.reshape(1, NX), (N, NX))
        if u_ref.shape in ((NU,), (1, NU)):
            u_ref = np.broadcast_to(u_ref.reshape(1, NU), (N, NU))
        weights = np.asarray(self.config.weights if weights is None else weights, dtype=float)
        checks = (("x0", x0, (NX,)), ("x_ref", x_ref, (N, NX)), ("u_ref", u_ref, (N, NU)))
        for name, value, shape in (*checks, ("weights", weights, (NW,))):
            if value.shape != shape:
                raise ValueError(f"{name} must have shape {shape}, got {value.shape}")
            if not np.all(np.isfinite(value)):
                raise ValueError(f"{name} contains NaN or infinite values: {value.tolist()}")
        if np.any(weights < 0):
            raise ValueError(f"weights must be non-negative, got {weights.tolist()}")
        return x0, x_ref, u_ref, weights

    def _guess(self, x0: np.ndarray) -> tuple[np.ndarray, bool]:
        """Decision-vector guess: the shifted previous plan, or rest at x0 (cold)."""
        N = self.horizon
        cold = self._plan is None or not self.config.warm_start
        if cold:
            u, x = np.zeros((N, NU)), np.tile(x0, (N + 1, 1))
        else:
            u, x = self._plan
            u = np.vstack([u[1:], u[-1:]])
            x = np.vstack([x[1:], x[-1:]])
            # The pose's yaw may have wrapped by 2*pi since the last plan: follow it.
            x[:, 2] += 2 * np.pi * np.round((x0[2] - x[0, 2]) / (2 * np.pi))
            x[0] = x0
        if self.config.shooting == "single":
            return u.ravel(), cold
        return np.concatenate([np.hstack([x[:N], u]).ravel(), x[N]]), cold

    def _call(self, guess: np.ndarray, p: np.ndarray, cold: bool) -> tuple:
        if self.config.solver == "rti":
            return self._solver.solve(guess, p, cold=cold)
        solver = self._solver
        solver.inputs[0][:], solver.inputs[1][:] = guess, p  # inputs "x0" and "p"
        code = solver()
        stats = solver.stats()
        z = solver.outputs[0].copy()
        success = code == 0 and bool(stats["success"]) and bool(np.all(np.isfinite(z)))
        return z, success, str(stats["return_status"]), int(stats.get("iter_count", -1))

    def solve(self, x0: Any, x_ref: Any, u_ref: Any, weights: Any | None = None) -> MPCSolution:
        """Solve eq. 13 from state ``x0`` for the reference window; never raises on solver failure.

        Parameters
        ----------
        x0 : array_like, shape (3,)
            Current state ``(x, y, yaw)``.
        x_ref : array_like, shape (N, 3)
            References for the predicted states x1..xN (one row of shape (3,) is repeated: point
            tracking). Yaws must be unwrapped near ``x0[2]`` (``reference_window`` does that).
        u_ref : array_like, shape (N, 2)
            Reference controls (a row of shape (2,) is repeated).
        weights : array_like of 5 floats, optional
            ``(qx, qy, qyaw, rv, rw)``; default the config's. Changing them needs no rebuild.

        Raises
        ------
        ValueError
            A wrong shape, NaN/inf or a negative weight, before the solver is called.
        """
        x0, x_ref, u_ref, weights = self._check(x0, x_ref, u_ref, weights)
        p = np.concatenate([x0, x_ref.ravel(), u_ref.ravel(), weights])
        guess, cold = self._guess(x0)
        start = time.perf_counter()
        try:
            z, success, status, iterations = self._call(guess, p, cold)
        except RuntimeError as err:  # e.g. an evaluation error inside the solver
            z, success, status, iterations = None, False, f"error: {err}".splitlines()[0], 0
        solve_time = time.perf_counter() - start
        N = self.horizon
        if success and self.config.shooting == "multiple":
            u = z[:-NX].reshape(N, NX + NU)[:, NX:].copy()
            x = np.vstack([z[:-NX].reshape(N, NX + NU)[:, :NX], z[-NX:]])
        elif success:
            u = z.reshape(N, NU).copy()
            self._rollout.inputs[0][:], self._rollout.inputs[1][:] = x0, z  # U is column-major
            self._rollout()
            x = self._rollout.outputs[0].reshape(N + 1, NX).copy()
        elif self._plan is not None:  # the previous plan, one step on, then a stop
            u = np.vstack([self._plan[0][1:], np.zeros((1, NU))])
            x = np.vstack([x0, self._plan[1][2:], self._plan[1][-1:]])
        else:
            u, x = np.zeros((N, NU)), np.tile(x0, (N + 1, 1))
        self._plan = (u, x)
        return MPCSolution(u, x, bool(success), status, int(iterations), solve_time)

"""Model predictive control of a differential-drive robot on CasADi (paper Section IV-D).

One builder, :meth:`MPC._transcribe`, writes the NLP for both transcriptions; read it beside
CasADi's ``direct_single_shooting.py`` and ``direct_multiple_shooting.py``: the same integrator
(:func:`mwnav.robot.step`), and only the lines under ``if multiple:`` differ.

- single shooting (eq. 6-7): the controls are the only unknowns; the states are nested functions
  of them (more nonlinear as N grows), and only the controls can be warm-started;
- multiple shooting (eq. 8-9): states are unknowns too, tied to the model by gap-closing
  constraints; the warm start shifts both, and the Jacobians stay sparse and banded.

The initial state, the N reference states and controls, and the five weights are parameters
``P = [x0 (3), x_ref (N*3), u_ref (N*2), weights (5)]``: the NLP is built once, and weights change
online without a rebuild (Section IV-E1). ``MPCConfig(stage_weights=True)`` appends N factors,
one per stage's cost (the authors' adaptive horizon zeroes the stages past the references).
``MPC.builds`` counts NLP builds.

Solvers: ``"ipopt"`` (the paper's), ``"fatrop"`` (an interior point method on the OCP structure,
detected from the stage-wise order of variables and constraints) and ``"rti"``
(:mod:`mwnav.mpc.rti`).
``solver_options={"jit": True}`` compiles the NLP to C once, cached (``~/.cache/mwnav/jit``).
"""

from __future__ import annotations

import math
import time
from typing import Any

import casadi as ca
import numpy as np

from mwnav.mpc.casadi_tools import Buffered, compile_cached
from mwnav.mpc.config import JIT_KEYS, NU, NW, NX, MPCConfig, MPCSolution
from mwnav.mpc.rti import RealTimeIteration
from mwnav.robot import DiffDrive, step

__all__ = ["MPC"]


class MPC:
    """The MPC of eq. 13, built once; :meth:`solve` once per control tick.

    It is the navigator's built-in :class:`mwnav.Controller`: ``horizon`` and ``dt`` are its
    config's, :meth:`reset` drops the warm start.

    Parameters
    ----------
    config : MPCConfig, optional
    robot : DiffDrive, optional
        Its speed limits clip the bounds of ``config``.

    Examples
    --------
    Track a straight reference at 0.5 m/s:

    >>> mpc, N = mwnav.MPC(mwnav.MPCConfig(horizon=10)), 10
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
        self.horizon = self.config.horizon  # the Controller contract (mwnav.Controller)
        self.dt = self.config.dt
        (lo_v, hi_v), (lo_w, hi_w) = self.config.v_bounds, self.config.w_bounds
        vmax, wmax = self.robot.max_speed, self.robot.max_turn_rate
        self.v_bounds = (max(lo_v, -vmax), min(hi_v, vmax))
        self.w_bounds = (max(lo_w, -wmax), min(hi_w, wmax))
        if self.v_bounds[0] >= self.v_bounds[1] or self.w_bounds[0] >= self.w_bounds[1]:
            raise ValueError("MPCConfig.v_bounds/w_bounds leave no speed within the robot's limits")
        self.n_builds = 0
        self._default_weights = np.array(self.config.weights, dtype=float)
        self._build()
        self.reset()

    # -- the transcription ------------------------------------------------------------------
    def _transcribe(self) -> tuple[dict, np.ndarray, np.ndarray, np.ndarray, np.ndarray, list]:
        """The NLP of eq. 13 for ``config.shooting``; returns ``(nlp, lbw, ubw, lbg, ubg, eq)``."""
        cfg, N = self.config, self.horizon
        multiple = cfg.shooting == "multiple"
        at = NX + N * (NX + NU)  # where the weights start; the stage factors follow them
        P = ca.SX.sym("P", at + NW + (N if cfg.stage_weights else 0))
        x0_bar = P[:NX]
        x_ref = ca.reshape(P[NX : NX + N * NX], NX, N)
        u_ref = ca.reshape(P[NX + N * NX : at], NU, N)
        q, r = P[at : at + NX], P[at + NX : at + NW]
        stage = P[at + NW :] if cfg.stage_weights else None
        xs, us = ca.SX.sym("x", NX), ca.SX.sym("u", NU)
        F = ca.Function("F", [xs, us], [step(xs, self._model_controls(us), cfg.dt, cfg.integrator)])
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
            cost = ca.dot(q, (Xk - x_ref[:, k]) ** 2) + ca.dot(r, (Uk - u_ref[:, k]) ** 2)
            J += cost if stage is None else stage[k] * cost
        nlp = {"x": ca.vertcat(*w), "f": J, "g": ca.vertcat(*g), "p": P}
        return nlp, np.array(lbw), np.array(ubw), np.array(lbg), np.array(ubg), eq

    def _model_controls(self, us: ca.SX) -> ca.SX:
        """The controls as the prediction model sees them (``MPCConfig.model_scale``)."""
        if self.config.model_scale == (1.0, 1.0):
            return us
        return ca.vertcat(self.config.model_scale[0] * us[0], self.config.model_scale[1] * us[1])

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
            jit = {key: opts.pop(key, default) for key, default in JIT_KEYS.items()}
            if cfg.solver == "fatrop":
                opts["equality"] = equality
            self._solver = ca.nlpsol("mpc", cfg.solver, nlp, opts)
            if jit["jit"]:
                name = f"mwnav_mpc_{cfg.solver}_{cfg.shooting}_{self.horizon}"
                name += "_staged" if cfg.stage_weights else ""
                library = compile_cached(name, self._solver, jit["jit_flags"], jit["jit_cache"])
                self._solver = ca.nlpsol("mpc", cfg.solver, library, opts)
            # Evaluated in place on numpy buffers; the bounds are set once.
            self._solver = Buffered(self._solver)
            for name, value in (("lbx", lbw), ("ubx", ubw), ("lbg", lbg), ("ubg", ubg)):
                self._solver.inputs[self._solver.function.index_in(name)][:] = value
        xs, us = ca.SX.sym("x", NX), ca.SX.sym("u", NU)
        F = ca.Function("F", [xs, us], [step(xs, self._model_controls(us), cfg.dt, cfg.integrator)])
        self._rollout = Buffered(F.mapaccum("rollout", self.horizon))  # x1..xN from x0, controls
        MPC.builds += 1
        self.n_builds += 1
        self.build_time = time.perf_counter() - start

    def reset(self) -> None:
        """Forget the previous plan: the next solve starts cold."""
        self._plan: tuple[np.ndarray, np.ndarray] | None = None
        self._z: np.ndarray | None = None  # the decision vector of the last plan

    def _staged(self, p: np.ndarray, stage_weights: Any) -> np.ndarray:
        """``p`` with the stage factors appended (``MPCConfig.stage_weights``), checked."""
        if not self.config.stage_weights:
            if stage_weights is not None:
                raise ValueError("stage_weights needs MPCConfig(stage_weights=True)")
            return p
        N = self.horizon
        if stage_weights is None:
            return np.concatenate((p, np.ones(N)))
        try:
            s = np.asarray(stage_weights, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"stage_weights must be {N} numbers, got {stage_weights!r}") from None
        if s.shape != (N,) or not np.isfinite(s).all() or (s < 0).any():
            raise ValueError(f"stage_weights must be {N} finite numbers >= 0, got {s.tolist()}")
        return np.concatenate((p, s))

    def _parameters(self, x0: Any, x_ref: Any, u_ref: Any, weights: Any) -> np.ndarray:
        """``P = [x0, x_ref, u_ref, weights]`` after checking shapes, finiteness and signs.

        This runs every tick, so the common case (arrays of the right shapes, finite, default
        or non-negative weights) takes one concatenation and one sum; anything else goes through
        :meth:`_checked_parameters`, which broadcasts single rows and names what is wrong.
        """
        N = self.horizon
        try:
            a, b, c = np.asarray(x0, dtype=float), np.asarray(x_ref), np.asarray(u_ref)
            d = self._default_weights if weights is None else np.asarray(weights, dtype=float)
        except (TypeError, ValueError):  # not numbers: the slow path names the argument
            return self._checked_parameters(x0, x_ref, u_ref, weights)
        if (
            a.shape == (NX,)
            and b.shape == (N, NX)
            and c.shape == (N, NU)
            and d.shape == (NW,)
            and b.dtype.kind in "fi"
            and c.dtype.kind in "fi"
        ):
            p = np.concatenate((a, b.ravel(), c.ravel(), d))
            # A finite sum means every entry is finite (NaN and inf propagate); a sum that
            # overflows takes the slow path, which checks entry by entry. (np.add.reduce and a
            # plain min over five floats: the same answers without numpy's method wrappers.)
            if math.isfinite(np.add.reduce(p)) and (weights is None or min(d.tolist()) >= 0):
                return p
        return self._checked_parameters(x0, x_ref, u_ref, weights)

    def _checked_parameters(self, x0: Any, x_ref: Any, u_ref: Any, weights: Any) -> np.ndarray:
        N, names = self.horizon, ("x0", "x_ref", "u_ref", "weights")
        weights = self.config.weights if weights is None else weights
        shapes = ((NX,), (N, NX), (N, NU), (NW,))
        try:
            parts = [np.asarray(v, dtype=float) for v in (x0, x_ref, u_ref, weights)]
        except (TypeError, ValueError):  # text, None, ragged lists: name the argument (rarely run)
            for name, v, shape in zip(names, (x0, x_ref, u_ref, weights), shapes, strict=True):
                try:
                    np.asarray(v, dtype=float)
                except (TypeError, ValueError):
                    kind = type(v).__name__
                    raise ValueError(
                        f"{name} must be an array of numbers of shape {shape}, got a {kind}"
                    ) from None
            raise
        for i, shape in enumerate(shapes):
            if len(shape) == 2 and parts[i].shape in ((shape[1],), (1, shape[1])):
                parts[i] = np.broadcast_to(parts[i].reshape(1, -1), shape)  # one row per stage
            if parts[i].shape != shape:
                raise ValueError(f"{names[i]} must have shape {shape}, got {parts[i].shape}")
        p = np.concatenate([a.ravel() for a in parts])
        if not np.isfinite(p).all():  # one check; find the culprit only when it fails
            bad = next(n for n, a in zip(names, parts, strict=True) if not np.isfinite(a).all())
            raise ValueError(f"{bad} contains NaN or infinite values: give finite numbers")
        if (p[-NW:] < 0).any():
            raise ValueError(f"weights must be non-negative, got {p[-NW:].tolist()}")
        return p

    def pack(self, u: np.ndarray, x: np.ndarray) -> np.ndarray:
        """The solver's decision vector of a plan: controls ``u`` (N, 2) and states ``x``
        (N + 1, 3), interleaved per stage (multiple shooting) or the controls alone (single)."""
        if self.config.shooting == "single":
            return u.ravel()
        return np.concatenate([np.hstack([x[:-1], u]).ravel(), x[-1]])

    def warm_guess(self, x0: np.ndarray) -> tuple[np.ndarray, bool]:
        """The decision vector the next solve from ``x0`` starts at, and whether it is cold:
        the last plan shifted by one stage (:meth:`pack`), or rest at ``x0``."""
        N, z = self.horizon, self._z
        if z is None or not self.config.warm_start:
            return self.pack(np.zeros((N, NU)), np.tile(x0, (N + 1, 1))), True
        if self.config.shooting == "single":
            return np.concatenate([z[NU:], z[-NU:]]), False
        stage = NX + NU  # z = [x0, u0, x1, u1, ..., xN]: drop a stage, repeat the last
        guess = np.concatenate([z[stage:], z[-stage:]])
        # The pose's yaw may have wrapped by 2*pi since the last plan: follow it. Python's
        # round is np.rint (half to even) on a finite float, and cheaper on one number.
        turns = (float(x0[2]) - float(guess[2])) / (2 * np.pi)
        guess[2::stage] += 2 * np.pi * (round(turns) if math.isfinite(turns) else turns)
        guess[:NX] = x0
        return guess, False

    def _call(self, guess: np.ndarray, p: np.ndarray, cold: bool) -> tuple:
        if self.config.solver == "rti":
            return self._solver.solve(guess, p, cold=cold)
        solver = self._solver
        solver.inputs[0][:], solver.inputs[1][:] = guess, p  # inputs "x0" and "p"
        code = solver()
        stats = solver.stats()
        z = solver.outputs[0].copy()
        status, flag = stats["return_status"], stats.get("fatrop", {}).get("return_flag")
        # fatrop's flag 2, "stopped at an acceptable point", is a failure to CasADi but IPOPT's
        # Solved_To_Acceptable_Level a success: treat both alike. fatrop's status is a number.
        if not isinstance(status, str):
            status = f"{'acceptable' if flag == 2 else stats['unified_return_status']} ({status})"
        success = code == 0 and (stats["success"] or flag == 2) and np.isfinite(z).all()
        return z, bool(success), status, int(stats.get("iter_count", -1))

    def solve(
        self,
        x0: Any,
        x_ref: Any,
        u_ref: Any,
        weights: Any | None = None,
        stage_weights: Any | None = None,
    ) -> MPCSolution:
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
        stage_weights : array_like of N floats, optional
            A factor on each stage's cost (``MPCConfig(stage_weights=True)`` only; default ones).

        Raises
        ------
        ValueError
            A wrong shape, NaN/inf or a negative weight, before the solver is called.
        """
        p = self._parameters(x0, x_ref, u_ref, weights)
        if self.config.stage_weights or stage_weights is not None:
            p = self._staged(p, stage_weights)
        x0 = p[:NX]
        guess, cold = self.warm_guess(x0)
        start = time.perf_counter()
        try:
            z, success, status, iterations = self._call(guess, p, cold)
        except RuntimeError as err:  # e.g. an evaluation error inside the solver
            z, success, status, iterations = None, False, f"error: {err}".splitlines()[0], 0
        solve_time = time.perf_counter() - start
        N = self.horizon
        if success and self.config.shooting == "multiple":
            stages = z[:-NX].reshape(N, NX + NU)
            u, x = stages[:, NX:].copy(), np.empty((N + 1, NX))
            x[:N], x[N] = stages[:, :NX], z[-NX:]
        elif success:
            u = z.reshape(N, NU).copy()
            self._rollout.inputs[0][:], self._rollout.inputs[1][:] = x0, z  # U is column-major
            self._rollout()
            x = np.vstack([x0, self._rollout.outputs[0].reshape(N, NX)])
        elif self._plan is not None:  # the previous plan, one step on, then a stop
            u = np.vstack([self._plan[0][1:], np.zeros((1, NU))])
            x = np.vstack([x0, self._plan[1][2:], self._plan[1][-1:]])
        else:
            u, x = np.zeros((N, NU)), np.tile(x0, (N + 1, 1))
        self._plan = (u, x)
        self._z = z if success else self.pack(u, x)
        return MPCSolution(u, x, bool(success), status, int(iterations), solve_time)

"""A hand-made real-time iteration (RTI): one Gauss-Newton SQP step per control tick, QP by HPIPM.

The RTI of Diehl et al. does not solve the MPC's NLP to convergence at every tick. It linearises the
NLP once around the previous plan shifted by one step and solves the resulting QP; the solution it
tracks moves little between ticks, so one Newton-type step per tick follows it closely. Everything
is derived from the *same* multiple-shooting NLP that IPOPT and fatrop solve
(:mod:`mwnav.mpc.controller` builds it), so the three share one transcription:

- Hessian: the Gauss-Newton one, the Hessian of the cost alone. With multiple shooting the cost
  of eq. 13 is quadratic in the decision variables, so this is exact for the cost and only drops
  the constraints' curvature (small here: multipliers times the curvature of sin/cos over one step);
- constraints: the dynamics rows linearised, ``x_{k+1} + dx_{k+1} = F + A dx_k + B du_k``, and the
  wheel-speed rows, laid out stage by stage as HPIPM's Riccati recursion needs; the initial state
  is a bound on ``dx_0`` (HPIPM's way), not a constraint row;
- linearisation: one precomputed CasADi Function, built once, evaluated once per iteration.

Iterating the step to convergence (``max_iter`` > 1) gives a Gauss-Newton SQP whose fixed point is
the same KKT point IPOPT finds; the tests use this to check the linearisation.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import casadi as ca
import numpy as np

from mwnav.mpc.casadi_tools import Buffered
from mwnav.mpc.config import RTI_DEFAULTS

__all__ = ["RealTimeIteration"]

_HPIPM_STATUS = {0: "success", 1: "max_iter", 2: "min_step", 3: "nan"}
_QP_FAILED = "conic process failed"  # CasADi's error when the QP is not solved (error_on_fail)


class RealTimeIteration:
    """Gauss-Newton SQP steps on a multiple-shooting NLP, each QP solved by HPIPM.

    Parameters
    ----------
    nlp : dict
        ``{"x": w, "f": J, "g": g, "p": P}`` (CasADi SX) with ``w = [x0, u0, x1, u1, ..., xN]``,
        ``g = [x0 - P[:nx], gap_0, path_0, gap_1, path_1, ...]`` and ``P[:nx]`` the initial state.
    lbw, ubw, lbg, ubg : array_like
        Bounds of the decision variables and of the constraints.
    horizon, nx, nu : int
        Number of stages and the sizes of a state and a control.
    options : mapping
        Merged over :data:`RTI_DEFAULTS`.
    """

    def __init__(
        self,
        nlp: Mapping[str, Any],
        lbw: np.ndarray,
        ubw: np.ndarray,
        lbg: np.ndarray,
        ubg: np.ndarray,
        *,
        horizon: int,
        nx: int,
        nu: int,
        options: Mapping[str, Any] | None = None,
    ) -> None:
        opts = {**RTI_DEFAULTS, **dict(options or {})}
        unknown = sorted(set(opts) - set(RTI_DEFAULTS))
        if unknown:
            raise ValueError(
                f"MPCConfig.solver_options: unknown option(s) {unknown} for solver 'rti'; "
                f"known: {sorted(RTI_DEFAULTS)}"
            )
        self.max_iter = int(opts["max_iter"])
        self.max_iter_cold = int(opts["max_iter_cold"])
        self.max_iter_jump = int(opts["max_iter_jump"])
        self.jump_step = float(opts["jump_step"])
        self._u0 = slice(nx, nx + nu)

        self.tol = float(opts["tol"])
        self.line_search = bool(opts["line_search"])
        self.backtracks = int(opts["backtracks"])
        self.armijo = float(opts["armijo"])
        if self.max_iter < 1 or self.max_iter_cold < 1:
            raise ValueError(
                "MPCConfig.solver_options: 'max_iter' and 'max_iter_cold' must be >= 1"
            )
        w, p, f, g = nlp["x"], nlp["p"], nlp["f"], nlp["g"]
        n_path = (g.numel() - nx - horizon * nx) // horizon  # path rows per stage (wheel limits)
        dyn = g[nx:]  # the initial-state rows become bounds on dx_0
        lbg_dyn, ubg_dyn = np.asarray(lbg, float)[nx:], np.asarray(ubg, float)[nx:]
        hess, grad = ca.hessian(f, w)[0], ca.gradient(f, w)
        jac = ca.jacobian(dyn, w)
        lbw, ubw = np.asarray(lbw, float), np.asarray(ubw, float)
        dx0 = p[:nx] - w[:nx]
        lbdw = ca.vertcat(dx0, ca.DM(lbw[nx:]) - w[nx:])
        ubdw = ca.vertcat(dx0, ca.DM(ubw[nx:]) - w[nx:])
        self._lin = ca.Function(
            "rti_linearisation",
            [w, p],
            [hess, grad, jac, ca.DM(lbg_dyn) - dyn, ca.DM(ubg_dyn) - dyn, lbdw, ubdw],
        )
        qp_opts = {
            "N": horizon,
            "nx": [nx] * (horizon + 1),
            "nu": [nu] * horizon + [0],
            "ng": [n_path] * horizon + [0],
            "inf": float(opts["inf"]),
            "hpipm": dict(opts["hpipm"]),
            # A failed QP raises: cheaper on every solved one than reading the stats' dict.
            "error_on_fail": True,
        }
        qp = ca.conic("rti_qp", "hpipm", {"h": hess.sparsity(), "a": jac.sparsity()}, qp_opts)
        # The linearisation writes straight into the QP's inputs; the QP's remaining inputs
        # (initial guesses) stay zero.
        self._lin, self._qp = Buffered(self._lin), Buffered(qp, rebind_outputs=True)
        for i, array in enumerate(self._lin.outputs):
            self._qp.bind_input(i, array)
        self._w, self._p = self._lin.inputs
        # The l1 merit's two parts: the cost and the constraint violation.
        lbg_dyn_dm, ubg_dyn_dm = ca.DM(lbg_dyn), ca.DM(ubg_dyn)
        violation = ca.sum1(ca.fabs(w[:nx] - p[:nx])) + ca.sum1(
            ca.fmax(0, lbg_dyn_dm - dyn) + ca.fmax(0, dyn - ubg_dyn_dm)
        )
        self._merit = Buffered(ca.Function("rti_merit", [w, p], [f, violation]))
        self._merit.bind_input(1, self._p)
        self._grad = self._lin.outputs[1]

    def solve(self, guess: np.ndarray, p: np.ndarray, *, cold: bool) -> tuple:
        """Run SQP steps from ``guess`` for parameters ``p``.

        Returns
        -------
        tuple
            ``(w, success, status, iterations)``: the new decision vector (numpy), whether every
            QP was solved, a status string (``"converged"``, ``"rti_step"`` when the step budget
            ended first, or the QP's failure) and the number of SQP steps taken.
        """
        w, dw = self._w, self._qp.outputs[0]
        w[:], self._p[:] = guess, p
        budget = self.max_iter_cold if cold else max(self.max_iter, self.max_iter_jump)
        status = "rti_step"
        for iteration in range(1, budget + 1):
            self._lin()
            try:
                self._qp()
            except RuntimeError as err:
                if _QP_FAILED not in str(err):
                    raise
                return self._failed(w, iteration)
            # A finite sum means every entry is finite; only an overflowing sum checks each one.
            if not (math.isfinite(np.add.reduce(dw)) or np.isfinite(dw).all()):
                return self._failed(w, iteration)
            if self.line_search:
                alpha = self._merit_step(w, dw)
                w += alpha * dw
            else:  # a full step (alpha = 1 exactly: the same sums without the product)
                alpha = 1.0
                w += dw
            size = alpha * float(np.maximum.reduce(np.abs(dw)))  # .max() less its wrapper
            if size <= self.tol:
                status = "converged"
                break
            if not cold and iteration >= self.max_iter:
                if iteration >= self.max_iter_jump:
                    break
                # The first control's step: the command sent now (the tail of a shifted guess
                # always moves when a corner enters the window, so the whole step would not do).
                if alpha * float(np.abs(dw[self._u0]).max()) <= self.jump_step:
                    break
        return w.copy(), True, status, iteration

    def _failed(self, w: np.ndarray, iteration: int) -> tuple:
        """What :meth:`solve` returns when the QP was not solved (or its step is not finite)."""
        code = int(self._qp.stats().get("return_status", -1))
        name = _HPIPM_STATUS.get(code, "unknown")
        return w.copy(), False, f"qp_failed: hpipm {name} ({code})", iteration

    def _merit_step(self, w: np.ndarray, dw: np.ndarray) -> float:
        """The step length along ``dw``: 1, or halved until the l1 merit decreases enough.

        Why: the Gauss-Newton Hessian drops the constraints' curvature, which is large when the
        reference runs far ahead of what the robot can reach (the navigator's sparse straight
        windows ask for ~3 m/s) and the multipliers are big. Full steps then overshoot the yaw
        and, iterated, flip the turn rate between its limits; a merit function
        ``J + mu * |c|_1`` with ``mu`` above the QP's multipliers rejects such steps.
        """
        if np.max(np.abs(dw)) <= 1e-2:  # near the solution: full steps converge, and merit
            return 1.0  # differences there are round-off, which would reject good steps
        merit = self._merit
        merit.inputs[0][:] = w
        merit()
        cost, violation = float(merit.outputs[0][0]), float(merit.outputs[1][0])
        mu = 2.0 * float(np.max(np.abs(self._qp.outputs[2]), initial=0.0)) + 1.0
        phi = cost + mu * violation
        slope = float(self._grad @ dw) - mu * violation  # directional derivative along dw
        alpha = 1.0
        for _ in range(self.backtracks):
            merit.inputs[0][:] = w + alpha * dw
            merit()
            trial = float(merit.outputs[0][0]) + mu * float(merit.outputs[1][0])
            if trial <= phi + self.armijo * alpha * min(slope, 0.0):
                break
            alpha *= 0.5
        return alpha

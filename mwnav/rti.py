"""A hand-made real-time iteration (RTI): one Gauss-Newton SQP step per control tick, QP by HPIPM.

The RTI of Diehl et al. does not solve the MPC's NLP to convergence at every tick. It linearises the
NLP once around the previous plan shifted by one step and solves the resulting QP; the solution it
tracks moves little between ticks, so one Newton-type step per tick follows it closely. Everything
is derived from the *same* multiple-shooting NLP that IPOPT and fatrop solve (``mwnav.mpc`` builds
it), so the three share one transcription:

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

from collections.abc import Mapping
from typing import Any

import casadi as ca
import numpy as np

from mwnav.casadi_tools import Buffered

__all__ = ["RealTimeIteration", "RTI_DEFAULTS"]

#: Options of the ``"rti"`` solver; ``MPCConfig.solver_options`` is merged over these.
RTI_DEFAULTS: dict[str, Any] = {
    "max_iter": 1,  # SQP steps per warm-started tick: 1 is the real-time iteration
    "max_iter_cold": 30,  # steps when there is no previous plan (first tick, after reset)
    "tol": 1e-8,  # stop early when max |step| falls below this
    "inf": 1e4,  # HPIPM bounds every variable; 1e4 stands for "unbounded" (metres, radians)
    "hpipm": {"mode": "speed_abs", "iter_max": 50},  # absolute tolerances: the fastest mode
}

_HPIPM_STATUS = {0: "success", 1: "max_iter", 2: "min_step", 3: "nan"}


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
        self.tol = float(opts["tol"])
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
            "error_on_fail": False,
        }
        qp = ca.conic("rti_qp", "hpipm", {"h": hess.sparsity(), "a": jac.sparsity()}, qp_opts)
        # The linearisation writes straight into the QP's inputs; the QP's remaining inputs
        # (initial guesses) stay zero.
        self._lin, self._qp = Buffered(self._lin), Buffered(qp, rebind_outputs=True)
        for i, array in enumerate(self._lin.outputs):
            self._qp.bind_input(i, array)
        self._w, self._p = self._lin.inputs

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
        budget = self.max_iter_cold if cold else self.max_iter
        status = "rti_step"
        for iteration in range(1, budget + 1):
            self._lin()
            self._qp()
            stats = self._qp.stats()
            if not stats["success"] or not np.all(np.isfinite(dw)):
                code = int(stats.get("return_status", -1))
                name = _HPIPM_STATUS.get(code, "unknown")
                return w.copy(), False, f"qp_failed: hpipm {name} ({code})", iteration
            w += dw
            if np.max(np.abs(dw)) <= self.tol:
                status = "converged"
                break
        return w.copy(), True, status, iteration

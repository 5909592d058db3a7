"""The real-time iteration when its QP fails: the status names HPIPM's code, and the next solve
is as good as a fresh solver's (a failed QP raises inside CasADi, ``error_on_fail``)."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from mwnav.mpc import MPC, MPCConfig
from mwnav.mpc.rti import RealTimeIteration

N = 4


def integrator_rti(**options) -> RealTimeIteration:
    """x_{k+1} = x_k + u_k, |u| <= 1, tracking P[1:] from x_0 = P[0]: the smallest OCP."""
    P = ca.SX.sym("P", 1 + N)
    xs = [ca.SX.sym(f"X{k}") for k in range(N + 1)]
    us = [ca.SX.sym(f"U{k}") for k in range(N)]
    w = [xs[0]]
    g = [xs[0] - P[0]]
    f = 0
    for k in range(N):
        w += [us[k], xs[k + 1]]
        g.append(xs[k + 1] - (xs[k] + us[k]))
        f += (xs[k + 1] - P[k + 1]) ** 2 + 0.1 * us[k] ** 2
    nlp = {"x": ca.vertcat(*w), "f": f, "g": ca.vertcat(*g), "p": P}
    inf = np.inf
    lbw = np.array([-inf] + [-1.0, -inf] * N)
    ubw = np.array([inf] + [1.0, inf] * N)
    zeros = np.zeros(N + 1)
    return RealTimeIteration(nlp, lbw, ubw, zeros, zeros, horizon=N, nx=1, nu=1, options=options)


def test_a_failed_qp_names_hpipms_code():
    mpc = MPC(MPCConfig(horizon=N, solver="rti", solver_options={"hpipm": {"iter_max": 1}}))
    x_ref = np.column_stack([0.1 * np.arange(1, N + 1), np.zeros(N), np.zeros(N)])
    sol = mpc.solve(np.zeros(3), x_ref, np.tile([0.5, 0.0], (N, 1)))
    assert not sol.success
    assert sol.status == "qp_failed: hpipm max_iter (1)"


def test_the_solve_after_a_failed_qp_is_a_fresh_solvers():
    used, fresh = integrator_rti(), integrator_rti()
    guess = np.zeros(2 * N + 1)
    good = np.array([0.0, 0.5, 1.0, 1.5, 2.0])
    bad = good.copy()
    bad[2] = np.nan
    _, success, status, iterations = used.solve(guess, bad, cold=False)
    assert not success and status.startswith("qp_failed: hpipm") and iterations == 1
    w, success, status, _ = used.solve(guess, good, cold=True)
    w_fresh, success_fresh, status_fresh, _ = fresh.solve(guess, good, cold=True)
    assert success and success_fresh and status == status_fresh == "converged"
    assert w.tobytes() == w_fresh.tobytes()
    np.testing.assert_allclose(w[2::2], [0.5, 1.0, 1.5, 2.0], atol=0.1)  # it tracks


@pytest.mark.parametrize("line_search", [False, True])
def test_full_and_searched_steps_converge_alike(line_search):
    rti = integrator_rti(line_search=line_search, max_iter=20)
    w, success, status, _ = rti.solve(np.zeros(2 * N + 1), np.array([0.0, 0.5, 1.0, 1.5, 2.0]),
                                      cold=True)  # fmt: skip
    assert success and status == "converged"
    assert np.abs(np.diff(w[::2]) - w[1::2]).max() < 1e-9  # the dynamics hold

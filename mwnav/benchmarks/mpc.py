"""``mwnav bench mpc``: time per solve of each transcription and solver on a tracking sequence.

For each horizon N a robot follows an L-shaped reference (3 m east, 3 m north, points one
prediction step apart at 0.5 m/s), simulated forward with :func:`mwnav.robot.step` under IPOPT
at a tight tolerance. Every configuration then replays that same sequence of problems, warm
starting from its own previous plan (or cold, for the cold rows), ``--repeats`` times; the table
gives the median and 95th percentile wall time of ``MPC.solve`` over all those calls, the mean
iterations, the build time, and the largest difference of the first control to IPOPT's on the
same problem from the 5th tick on (the RTI needs a few ticks to catch up after a cold start).
"""

from __future__ import annotations

import os
import shutil
import time
from dataclasses import replace

import numpy as np

import mwnav.mpc
from mwnav.arguments import command_parser, int_range
from mwnav.mpc import MPCConfig  # the settings only: mwnav.mpc.MPC loads CasADi when first built
from mwnav.robot import step

V_REF, DT, SETTLE = 0.5, 0.15, 5


def l_path(spacing: float = V_REF * DT) -> np.ndarray:
    east = [(s, 0.0, 0.0) for s in np.arange(0.0, 3.0, spacing)]
    north = [(3.0, s, np.pi / 2) for s in np.arange(spacing, 3.0, spacing)]
    return np.array(east + north)


def tracking_problems(horizon: int, ticks: int) -> tuple[list, np.ndarray]:
    """The closed-loop sequence of (x0, x_ref, u_ref) under IPOPT, and IPOPT's first controls."""
    path, index = l_path(), 0
    mpc = mwnav.mpc.MPC(MPCConfig(horizon=horizon, dt=DT, solver_options={"ipopt.tol": 1e-10}))
    pose, problems, controls = np.array([0.0, 0.05, 0.0]), [], []
    u_ref = np.tile([V_REF, 0.0], (horizon, 1))
    for _ in range(ticks):
        d = np.hypot(*(path[index : index + 20, :2] - pose[:2]).T)
        index += int(np.argmin(d))
        win = path[index + 1 : index + 1 + horizon]
        win = np.vstack([win, np.repeat(path[-1:], horizon - len(win), axis=0)])
        sol = mpc.solve(pose, win, u_ref)
        problems.append((pose.copy(), win, u_ref))
        controls.append(sol.u[0])
        pose = step(pose, sol.u[0], DT)
    return problems, np.array(controls)


def configurations(jit: bool) -> list[tuple[str, MPCConfig]]:
    base = MPCConfig(dt=DT)
    rows = [
        ("single / ipopt / cold", replace(base, shooting="single", warm_start=False)),
        ("single / ipopt / warm", replace(base, shooting="single")),
        ("multiple / ipopt / cold", replace(base, warm_start=False)),
        ("multiple / ipopt / warm", base),
        ("multiple / fatrop / warm", replace(base, solver="fatrop")),
    ]
    if jit:
        compiled = replace(base, solver="fatrop", solver_options={"jit": True})
        rows.append(("multiple / fatrop+jit / warm", compiled))
    rows.append(("multiple / rti (1 SQP step) / warm", replace(base, solver="rti")))
    robust = {"line_search": True, "max_iter_jump": 3}
    rows.append(
        ("multiple / rti + line search / warm", replace(base, solver="rti", solver_options=robust))
    )
    converged = replace(base, solver="rti", solver_options={"max_iter": 20})
    rows.append(("multiple / GN-SQP to 1e-8 (rti, max_iter=20) / warm", converged))
    return rows


def measure(config: MPCConfig, problems: list, reference: np.ndarray, repeats: int) -> dict:
    start = time.perf_counter()
    mpc = mwnav.mpc.MPC(config)
    build = time.perf_counter() - start
    times, iterations, error, failures = [], [], 0.0, 0
    for _ in range(repeats):
        mpc.reset()
        for k, (x0, x_ref, u_ref) in enumerate(problems):
            tic = time.perf_counter()
            sol = mpc.solve(x0, x_ref, u_ref)
            times.append(time.perf_counter() - tic)
            iterations.append(sol.iterations)
            failures += not sol.success
            if k >= SETTLE:
                error = max(error, float(np.abs(sol.u[0] - reference[k]).max()))
    ms = 1e3 * np.array(times)
    return {
        "median": float(np.median(ms)),
        "p95": float(np.percentile(ms, 95)),
        "iterations": float(np.mean(iterations)),
        "build": build,
        "error": error,
        "failures": failures,
    }


def main(argv: list[str] | None = None) -> int:
    parser = command_parser("bench mpc", __doc__)
    parser.add_argument(
        "--horizons", type=int_range(1, 200), nargs="+", default=[10, 20, 40], help="N, 1-200"
    )
    parser.add_argument(
        "--ticks", type=int_range(1, 100_000), default=80, help="control ticks per sequence"
    )
    parser.add_argument(
        "--repeats", type=int_range(1, 1000), default=3, help="replays of each sequence"
    )
    parser.add_argument("--no-jit", action="store_true", help="skip the compiled fatrop row")
    args = parser.parse_args(argv)
    jit = not args.no_jit and bool(shutil.which("gcc") or shutil.which("cc"))
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    print(f"# MPC solve times: L-shaped tracking, dt = {DT} s, {args.ticks} ticks x {args.repeats}")
    print(f"# {os.cpu_count()} cores, load average {load} (other jobs share the machine)\n")
    print(
        "| N | transcription / solver / start | median ms | p95 ms | iterations | build s "
        "| max abs du0 vs IPOPT | x faster than IPOPT warm |"
    )
    print("|---|---|---|---|---|---|---|---|")
    medians: dict[tuple[int, str], float] = {}
    for horizon in args.horizons:
        problems, reference = tracking_problems(horizon, args.ticks)
        rows = [(name, replace(cfg, horizon=horizon)) for name, cfg in configurations(jit)]
        results = {name: measure(cfg, problems, reference, args.repeats) for name, cfg in rows}
        baseline = results["multiple / ipopt / warm"]["median"]
        for name, r in results.items():
            medians[(horizon, name)] = r["median"]
            failed = f" ({r['failures']} failed)" if r["failures"] else ""
            print(
                f"| {horizon} | {name}{failed} | {r['median']:.3f} | {r['p95']:.3f} "
                f"| {r['iterations']:.1f} | {r['build']:.2f} | {r['error']:.1e} "
                f"| {baseline / r['median']:.1f} |",
                flush=True,
            )
    lo, hi = min(args.horizons), max(args.horizons)
    if lo != hi:
        growth = {
            s: medians[(hi, f"{s} / ipopt / warm")] / medians[(lo, f"{s} / ipopt / warm")]
            for s in ("single", "multiple")
        }
        verdict = (
            "scales better" if growth["multiple"] < growth["single"] else "does not scale better"
        )
        print(
            f"\nIPOPT warm, N = {lo} -> {hi}: single shooting x{growth['single']:.1f}, "
            f"multiple shooting x{growth['multiple']:.1f} in time per solve: multiple shooting "
            f"{verdict} (the paper's claim, Section IV-D4)."
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

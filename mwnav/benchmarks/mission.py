"""``mwnav bench mission``: the closed loop's speed, with the time per tick split by stage.

Runs whole missions on random paper worlds (10 waypoints, all features on) and prints, per solver,
the median real-time factor (simulated s per wall s), control frequency, and the wall time per tick
spent in sensing + mapping, planning, the MPC and the physics. Medians over the worlds.
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np

__all__ = ["main"]


def _machine() -> str:
    import os

    cpu = platform.processor() or platform.machine()
    return f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="mwnav bench mission", description=__doc__)
    p.add_argument("--worlds", type=int, default=5, help="random worlds per solver (default 5)")
    p.add_argument("--seed", type=int, default=0, help="first world seed")
    p.add_argument("--solvers", nargs="+", default=["ipopt", "fatrop", "rti"])
    args = p.parse_args(argv)

    from mwnav.mission import simulate
    from mwnav.mpc import MPCConfig
    from mwnav.world import GridWorld

    print(f"# mwnav bench mission: {args.worlds} random paper worlds per solver; {_machine()}")
    header = (
        "| solver | success | real-time factor | control Hz | mapping ms/tick | planning ms/tick "
        "| MPC ms/tick | physics ms/tick | sensors+other ms/tick | traversal s |"
    )
    print(header)
    print("|---" * (header.count("|") - 1) + "|")
    for solver in args.solvers:
        rows = []
        for k in range(args.worlds):
            world = GridWorld.random(args.seed + k)
            tic = time.perf_counter()
            r = simulate(world, mpc=MPCConfig(solver=solver), seed=args.seed + k)
            wall = time.perf_counter() - tic
            ticks = max(r.times["ticks"], 1.0)
            staged = sum(r.times[k] for k in ("mapping", "planning", "mpc", "physics"))
            other = wall - staged
            rows.append(
                (
                    r.metrics.success,
                    r.metrics.realtime_factor,
                    r.metrics.control_hz,
                    1e3 * r.times["mapping"] / ticks,
                    1e3 * r.times["planning"] / ticks,
                    1e3 * r.times["mpc"] / ticks,
                    1e3 * r.times["physics"] / ticks,
                    1e3 * other / ticks,
                    r.metrics.traversal_time,
                )
            )
        a = np.array(rows, dtype=float)
        med = np.median(a[:, 1:], axis=0)
        print(
            f"| {solver} | {int(a[:, 0].sum())}/{len(a)} | {med[0]:.1f}x | {med[1]:.0f} | "
            + " | ".join(f"{m:.2f}" for m in med[2:7])
            + f" | {med[7]:.1f} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""``mwnav bench mission``: whole missions, how well and how fast, with time per tick by stage.

Runs missions on random paper worlds (``GridWorld.random``: 10 waypoints, 25-35 obstacles, all
features on), one after another so that timings are not disturbed by parallel runs, and prints
for each MPC solver:

- the tally: missions that reached every reachable waypoint and the goal with no collision,
  collisions, RMS cross-track error (mean and worst world), traversal time;
- the speed: real-time factor (simulated s per wall s), control frequency, and the wall time per
  tick spent in sensing + mapping, planning, the MPC and the physics (medians over the worlds).
"""

from __future__ import annotations

import os
import platform

import numpy as np

from mwnav.cli_checks import Parser, int_range
from mwnav.mpc.config import SOLVERS

__all__ = ["main", "machine"]


def machine() -> str:
    """A one-line description of this machine, for benchmark headers."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}"


def main(argv: list[str] | None = None) -> int:
    p = Parser(prog="mwnav bench mission", description=__doc__)
    p.add_argument(
        "--worlds",
        type=int_range(1, 10_000),
        default=5,
        help="random worlds per solver (default 5)",
    )
    p.add_argument(
        "--seed", type=int_range(0, 2**32 - 1), default=0, help="first world seed (default 0)"
    )
    p.add_argument(
        "--solvers", nargs="+", choices=SOLVERS, default=["ipopt", "rti"], help="MPC solvers"
    )
    args = p.parse_args(argv)

    from mwnav.mission import simulate
    from mwnav.mpc import MPCConfig
    from mwnav.world import GridWorld

    seeds = range(args.seed, args.seed + args.worlds)
    print(f"# mwnav bench mission: worlds {seeds.start}-{seeds.stop - 1}; {machine()}")
    tally, speed = [], []
    for solver in args.solvers:
        rows = []
        for seed in seeds:
            r = simulate(GridWorld.random(seed), mpc=MPCConfig(solver=solver), seed=seed)
            m, t = r.metrics, r.times
            ticks = max(t["ticks"], 1.0)
            sensing = t["wall"] - sum(t[k] for k in ("mapping", "planning", "mpc", "physics"))
            rows.append(
                [m.success, m.collisions, m.cte_rms, m.traversal_time, m.realtime_factor]
                + [m.control_hz]
                + [1e3 * x / ticks for x in (t["mapping"] + sensing, t["planning"], t["mpc"])]
                + [1e3 * t["physics"] / ticks]
            )
        a = np.array(rows, dtype=float)
        tally.append(
            f"| {solver} | {int(a[:, 0].sum())}/{len(a)} | {int(a[:, 1].sum())} | "
            f"{a[:, 2].mean():.3f} | {a[:, 2].max():.3f} | {a[:, 3].mean():.1f} |"
        )
        med = np.median(a[:, 4:], axis=0)
        speed.append(
            f"| {solver} | {med[0]:.1f}x | {med[1]:.0f} | "
            + " | ".join(f"{x:.2f}" for x in med[2:])
            + " |"
        )
    print(
        "\n| solver | success | collisions | CTE RMS mean (m) | CTE RMS worst (m) | traversal s |"
    )
    print("|---|---|---|---|---|---|")
    print("\n".join(tally))
    print(
        "\n| solver | real-time factor | control Hz | sensing+mapping ms/tick "
        "| planning ms/tick | MPC ms/tick | physics ms/tick |"
    )
    print("|---|---|---|---|---|---|---|")
    print("\n".join(speed))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""``mwnav bench mission``: whole missions, how well and how fast, with time per tick by stage.

Runs missions on random worlds (``GridWorld.random``; by default the paper's: 10 x 10 cells, 10
waypoints, 25-35 obstacles; ``--size``, ``--waypoints``, ``--obstacles`` for larger ones, whose
obstacle count defaults to the same 25-35 % of the cells), all features on, sensors noise-free
unless ``--noise`` names a preset of :func:`mwnav.sim.noise_preset`, one after another so that
timings are not disturbed by parallel runs, and prints for each MPC solver:

- the tally: missions that reached every reachable waypoint and the goal with no collision,
  collisions, RMS cross-track error (mean and worst world), traversal time;
- the speed: real-time factor (simulated s per wall s), control frequency, and the wall time per
  tick spent in sensing + mapping, planning, the MPC and the physics (medians over the worlds);
- the shares: each stage's part of the mission's wall time (median over the worlds), planning
  being ``result.times["planning"] / result.times["wall"]``: choosing the next waypoint, the A*
  path and the reference path, and the reachability checks.

``--stages`` adds, per solver, every stage of the tick from ``MissionResult.stage_log``: the
navigator's pose filter, known-map update, planning and MPC, the simulator's LiDAR (with the other
sensors) and physics, and the loop's own time, as the mean, median and 95th percentile of the ms
per tick over all ticks of all worlds, and each stage's share of the wall time.

To compare two checkouts under the same load, see :mod:`mwnav.benchmarks.compare`.
"""

from __future__ import annotations

import os
import platform

import numpy as np

from mwnav.arguments import (
    NOISE_NAMES,
    Parser,
    command_parser,
    int_range,
    parse_obstacles,
    world_seed,
)
from mwnav.experiments.command import cpu_model
from mwnav.mpc.config import SOLVERS

__all__ = ["machine", "main", "mission_row", "stage_table"]

# Stages of MissionResult.times; sensing is what the wall time holds besides them.
_STAGES = ("mapping", "planning", "mpc", "physics")

# MissionResult.stage_log's keys, in the order of a tick, and what the table calls them.
STAGE_NAMES = {
    "estimation": "pose filter",
    "mapping": "known-map update",
    "planning": "planning",
    "control": "MPC",
    "lidar": "LiDAR + sensors (sim)",
    "physics": "physics (sim)",
    "loop": "loop and recording",
}


def machine() -> str:
    """A one-line description of this machine, for benchmark headers."""
    return f"{cpu_model()}, {os.cpu_count()} cores, Python {platform.python_version()}"


def mission_row(result) -> list[float]:
    """One mission's numbers: tally, speed per tick (ms) and shares of the wall time (%).

    Columns: success, collisions, CTE RMS, traversal s, real-time factor, control Hz, then
    sensing+mapping, planning, MPC, physics in ms per tick, then the same four in % of wall.
    """
    m, t = result.metrics, result.times
    ticks, wall = max(t["ticks"], 1.0), max(t["wall"], 1e-12)
    sensing = t["wall"] - sum(t[k] for k in _STAGES)
    stages = [t["mapping"] + sensing, t["planning"], t["mpc"], t["physics"]]
    return (
        [m.success, m.collisions, m.cte_rms, m.traversal_time, m.realtime_factor, m.control_hz]
        + [1e3 * x / ticks for x in stages]
        + [100 * x / wall for x in stages]
    )


def stage_table(results: list, solver: str) -> list[str]:
    """Markdown rows: per stage, mean, median and p95 ms per tick over every tick, % of wall.

    The median and p95 pool the ticks of all ``results`` (a tick is a tick, whichever world it
    came from); the mean is the stage's total over the ticks, so the means add up to the wall
    time per tick, which the last row shows.
    """
    rows = []
    wall = sum(r.times["wall"] for r in results)
    ticks = sum(len(r.trajectory.t) for r in results)
    per_tick = np.zeros(ticks)
    for key, name in STAGE_NAMES.items():
        ms = 1e3 * np.concatenate([r.stage_log[key] for r in results])
        per_tick += ms
        rows.append(
            f"| {solver} | {name} | {ms.mean():.3f} | {np.median(ms):.3f} | "
            f"{np.percentile(ms, 95):.3f} | {100 * ms.sum() / 1e3 / wall:.1f} |"
        )
    rows.append(
        f"| {solver} | whole tick | {per_tick.mean():.3f} | {np.median(per_tick):.3f} | "
        f"{np.percentile(per_tick, 95):.3f} | 100.0 |"
    )
    return rows


def add_world_options(p: Parser) -> None:
    """The mission benchmarks' world options: size, waypoints, obstacles, sensor noise."""
    p.add_argument("--size", type=int_range(2, 200), default=10, help="cells per side (default 10)")
    p.add_argument("--waypoints", type=int_range(0, 200), default=10, help="waypoints (default 10)")
    p.add_argument(
        "--obstacles",
        type=parse_obstacles,
        default=None,
        help="N or LO-HI obstacles (default 25-35 %% of the cells: 25-35 at size 10)",
    )
    p.add_argument(
        "--noise",
        choices=NOISE_NAMES,
        default="none",
        metavar="NAME",
        help="sensor noise preset: %(choices)s (default none)",
    )


def _parser() -> Parser:
    p = command_parser("bench mission", __doc__)
    p.add_argument(
        "--worlds",
        type=int_range(1, 10_000),
        default=5,
        help="random worlds per solver (default 5)",
    )
    p.add_argument("--seed", type=world_seed, default=0, help="first world seed (default 0)")
    p.add_argument(
        "--solvers", nargs="+", choices=SOLVERS, default=["ipopt", "rti"], help="MPC solvers"
    )
    add_world_options(p)
    p.add_argument(
        "--stages",
        action="store_true",
        help="also every stage of the tick: mean, median and p95 ms per tick",
    )
    return p


def main(argv: list[str] | None = None) -> int:
    p = _parser()
    args = p.parse_args(argv)
    size, obstacles = args.size, args.obstacles
    if obstacles is None:  # the paper's density, scaled to the area
        obstacles = (round(0.25 * size * size), round(0.35 * size * size))

    from mwnav.mission import MissionConfig, simulate
    from mwnav.mpc import MPCConfig
    from mwnav.world import GridWorld

    seeds = range(args.seed, args.seed + args.worlds)
    try:
        worlds = [
            GridWorld.random(seed, size=size, n_waypoints=args.waypoints, n_obstacles=obstacles)
            for seed in seeds
        ]
    except ValueError as err:
        p.error(f"--size {size} --waypoints {args.waypoints} --obstacles {obstacles}: {err}")
    config = MissionConfig()
    if args.noise != "none":
        from mwnav.sim import noise_preset

        config = MissionConfig(sim=noise_preset(args.noise))
    print(
        f"# mwnav bench mission: worlds {seeds.start}-{seeds.stop - 1}, {size}x{size} cells, "
        f"{args.waypoints} waypoints, {obstacles} obstacles, noise {args.noise}; {machine()}"
    )
    tally, speed, shares, stages = [], [], [], []
    for solver in args.solvers:
        results = [
            simulate(world, mpc=MPCConfig(solver=solver), seed=seed, config=config)
            for seed, world in zip(seeds, worlds, strict=True)
        ]
        if args.stages:
            stages += stage_table(results, solver)
        a = np.array([mission_row(r) for r in results], dtype=float)
        tally.append(
            f"| {solver} | {int(a[:, 0].sum())}/{len(a)} | {int(a[:, 1].sum())} | "
            f"{a[:, 2].mean():.3f} | {a[:, 2].max():.3f} | {a[:, 3].mean():.1f} |"
        )
        med = np.median(a[:, 4:], axis=0)
        speed.append(
            f"| {solver} | {med[0]:.1f}x | {med[1]:.0f} | "
            + " | ".join(f"{x:.2f}" for x in med[2:6])
            + " |"
        )
        shares.append(
            f"| {solver} | "
            + " | ".join(f"{x:.1f}" for x in med[6:10])
            + f" | {a[:, 11].max():.1f} |"  # column 11: planning % of wall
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
    print(
        "\n| solver | sensing+mapping % of wall | planning % of wall | MPC % of wall "
        "| physics % of wall | planning % worst world |"
    )
    print("|---|---|---|---|---|---|")
    print("\n".join(shares))
    if args.stages:
        print("\n| solver | stage | mean ms/tick | median ms/tick | p95 ms/tick | % of wall |")
        print("|---|---|---|---|---|---|")
        print("\n".join(stages))
    print(f"\nload average {os.getloadavg()[0]:.1f} at the end")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""``mwnav run``: one mission in an unknown world, its metrics as a table, and its pictures.

Examples
--------
::

    mwnav run --seed 3 --png mission.png --html mission.html
    mwnav run --world my_world.json --no-adaptive-weights --method greedy --json out.json
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mwnav.ordering import METHODS
from mwnav.world import GridWorld, InvalidWorld

__all__ = ["main", "build_parser"]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``mwnav run``."""
    p = argparse.ArgumentParser(
        prog="mwnav run",
        description="Drive the robot through an unknown grid world and report the paper's metrics.",
    )
    source = p.add_mutually_exclusive_group()
    source.add_argument("--seed", type=int, default=0, help="random paper world (default 0)")
    source.add_argument("--world", type=Path, help="a world JSON file (see GridWorld.to_json)")
    p.add_argument("--no-adaptive-resolution", action="store_true")
    p.add_argument("--no-turn-correction", action="store_true")
    p.add_argument("--no-adaptive-weights", action="store_true")
    p.add_argument("--method", choices=METHODS, default="exact", help="next-waypoint method")
    p.add_argument("--gamma", type=float, default=2.0, help="probabilistic method's gamma (>= 1)")
    p.add_argument("--solver", default="ipopt", help="MPC solver: ipopt, fatrop or rti")
    p.add_argument("--max-time", type=float, default=600.0, help="simulated seconds at most")
    p.add_argument("--png", type=Path, help="write a picture of the mission")
    p.add_argument("--html", type=Path, help="write the offline 3-D animation (meshcat)")
    p.add_argument("--json", type=Path, help="write the metrics and events as JSON")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    return p


def main(argv: list[str] | None = None) -> int:
    """Run ``mwnav run`` and return its exit code (2 for bad input)."""
    args = build_parser().parse_args(argv)
    try:
        world = GridWorld.from_json(args.world) if args.world else GridWorld.random(args.seed)
    except InvalidWorld as err:
        print(f"mwnav run: invalid world {args.world}: {err}", file=sys.stderr)
        return 2
    if args.gamma < 1:
        print(f"mwnav run: --gamma must be >= 1, got {args.gamma}", file=sys.stderr)
        return 2

    # Imported here so that a bad --world answers at once, before CasADi and pymunk load.
    from tqdm.auto import tqdm

    from mwnav.adaptive import Features
    from mwnav.mission import simulate
    from mwnav.mpc import MPCConfig

    try:
        mpc = MPCConfig(solver=args.solver)
    except ValueError as err:
        print(f"mwnav run: {err}", file=sys.stderr)
        return 2
    features = Features(
        adaptive_resolution=not args.no_adaptive_resolution,
        turn_correction=not args.no_turn_correction,
        adaptive_weights=not args.no_adaptive_weights,
    )
    total = len(world.waypoints) + 1
    with tqdm(total=total, unit="wp", disable=args.quiet or None, desc="mission") as bar:

        def progress(t: float, reached: int, _total: int) -> None:
            if reached != bar.n:
                bar.set_postfix_str(f"t={t:.0f} s", refresh=False)
                bar.update(reached - bar.n)

        result = simulate(
            world, features=features, method=args.method, gamma=args.gamma, mpc=mpc,
            seed=args.seed, max_time=args.max_time, progress=progress,
        )  # fmt: skip
    print(result.metrics.table())
    for kind in ("waypoint_unreachable", "solver_fallback", "stuck", "collision"):
        n = sum(e.kind.value == kind for e in result.events)
        if n:
            print(f"events: {n} x {kind}")
    if args.json:
        args.json.write_text(result.to_json())
        print(f"wrote {args.json}")
    if args.png:
        from mwnav.viz import plot_mission, save_figure

        save_figure(plot_mission(result).figure, args.png)
        print(f"wrote {args.png}")
    if args.html:
        from mwnav.viz import write_mission_html

        write_mission_html(result, args.html)
        print(f"wrote {args.html}")
    return 0 if result.metrics.success else 1


if __name__ == "__main__":
    raise SystemExit(main())

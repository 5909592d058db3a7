"""``mwnav run``: one mission in an unknown world, its metrics as a table, and its pictures.

Every flag is checked before the mission starts (exit code 2, one line naming the flag): numbers
by their ``type=`` (:mod:`mwnav.arguments`), the world and flag combinations right after parsing,
and the output paths (folders created, written to once) before the simulator is built.

Examples
--------
::

    mwnav run --seed 3 --png mission.png --html mission.html
    mwnav run --world my_world.json --no-adaptive-weights --method greedy --json out.json
    mwnav run --size 14 --waypoints 12 --obstacles 40-60 --noise realistic
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from mwnav.arguments import (
    EXIT_CODES,
    FAULT_NAMES,
    FIGURE_SUFFIXES,
    MAX_MISSION_TIME,
    METHOD_NAMES,
    NOISE_NAMES,
    SOLVER_NAMES,
    OwnedValue,
    UsageError,
    command_parser,
    float_range,
    int_range,
    namespace_outputs,
    output_file,
    parse_obstacles,
    prepare_outputs,
    world_seed,
    written_whole,
)

if TYPE_CHECKING:
    from mwnav.world import GridWorld

__all__ = ["FAULT_NAMES", "NOISE_NAMES", "build_parser", "main"]

MAX_WAYPOINTS = 20  # the exact solver's table at 20: 0.18 s and 92 MB (README)
# best_cost and probabilistic walk the n! orders: 0.9 s and 2 s at 11 waypoints, x12 per extra one.
MAX_WAYPOINTS_ENUMERATED = 11
MAX_TIME = MAX_MISSION_TIME
OUTPUTS = ("--png", "--json", "--html")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``mwnav run``."""
    p = command_parser(
        "run",
        "Drive the robot through an unknown grid world and report the paper's metrics.",
        epilog=EXIT_CODES + ". Output folders are created; paths are checked before the mission.",
    )
    source = p.add_mutually_exclusive_group()
    source.add_argument("--seed", type=world_seed, default=0, help="random paper world (default 0)")
    source.add_argument("--world", type=Path, help="a world JSON file (see GridWorld.to_json)")
    world = p.add_argument_group("random world (GridWorld.random; not with --world)")
    world.add_argument(
        "--size",
        type=int_range(2, OwnedValue("mwnav.world.generate", "MAX_SIZE")),
        help="cells per side, 2 to mwnav.world.MAX_SIZE (default 10)",
    )
    world.add_argument(
        "--waypoints",
        type=int_range(0, MAX_WAYPOINTS),
        help=f"intermediate waypoints, 0-{MAX_WAYPOINTS} (default 10)",
    )
    world.add_argument(
        "--obstacles",
        type=parse_obstacles,
        help="obstacle count N or range LO-HI (default 25-35 per 100 cells)",
    )
    p.add_argument("--no-adaptive-resolution", action="store_true")
    p.add_argument("--no-turn-correction", action="store_true")
    p.add_argument("--no-adaptive-weights", action="store_true")
    p.add_argument(
        "--method",
        choices=METHOD_NAMES,
        metavar="NAME",
        help="next-waypoint method: %(choices)s (default auto; probabilistic with --paper)",
    )
    p.add_argument(
        "--gamma", type=float_range(1.0), help="probabilistic method's gamma, >= 1 (default 2)"
    )
    p.add_argument(
        "--solver",
        choices=SOLVER_NAMES,
        metavar="NAME",
        help="MPC solver: %(choices)s (default rti, real-time iteration; with --paper ipopt, "
        "as the paper)",
    )
    p.add_argument(
        "--max-time",
        type=float_range(0.0, MAX_TIME, open_lo=True),
        default=None,
        help=f"simulated seconds at most, > 0 and <= {MAX_TIME:g} (default: from the task's "
        "path lengths, mwnav.mission.default_max_time)",
    )
    p.add_argument(
        "--noise",
        choices=NOISE_NAMES,
        default="none",
        metavar="NAME",
        help="sensor noise preset: %(choices)s (default none)",
    )
    p.add_argument(
        "--fault",
        choices=FAULT_NAMES,
        default="none",
        metavar="NAME",
        help="a sensor fault on top of the noise (default none), e.g. gps-gone, lidar-blind",
    )
    p.add_argument(
        "--paper",
        action="store_true",
        help="the paper's navigator (MissionConfig.paper()), method (probabilistic, gamma 2) "
        "and solver (ipopt)",
    )
    figure = " or ".join(FIGURE_SUFFIXES)
    p.add_argument("--png", type=output_file(*FIGURE_SUFFIXES), help=f"a picture ({figure})")
    p.add_argument(
        "--html", type=output_file(".html"), help="the offline 3-D animation (meshcat), .html"
    )
    p.add_argument("--json", type=output_file(".json"), help="the metrics and events, .json")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    return p


def _world(args: argparse.Namespace) -> GridWorld:
    """The world of ``args``; :class:`UsageError` for a bad file or impossible random world."""
    from mwnav.world import GridWorld, InvalidWorld

    given = [f"--{k}" for k in ("size", "waypoints", "obstacles") if getattr(args, k) is not None]
    if args.world is not None:
        if given:
            raise UsageError(f"{given[0]} is for random worlds: not with --world")
        try:
            return GridWorld.from_json(args.world)
        except InvalidWorld as err:
            raise UsageError(f"--world {str(args.world)!r}: {err}") from None
    size = 10 if args.size is None else args.size
    waypoints = 10 if args.waypoints is None else args.waypoints
    obstacles = args.obstacles
    if obstacles is None:  # the paper's density: 25-35 obstacles in a 10 x 10 world
        obstacles = (round(0.25 * size * size), round(0.35 * size * size))
    lo = obstacles if isinstance(obstacles, int) else obstacles[0]
    if lo + waypoints + 2 > size * size:
        raise UsageError(
            f"--size {size} has {size * size} cells: no room for {lo} obstacles, {waypoints} "
            "waypoints, start and goal; use fewer --obstacles or --waypoints or a larger --size"
        )
    try:
        return GridWorld.random(args.seed, size=size, n_waypoints=waypoints, n_obstacles=obstacles)
    except ValueError as err:  # e.g. obstacles so dense that the goal is never reachable
        raise UsageError(f"--obstacles {args.obstacles or obstacles}: {err}") from None


def _setup(args: argparse.Namespace) -> tuple[GridWorld, dict]:
    """Everything ``simulate`` needs, checked: any problem is a :class:`UsageError`."""
    world = _world(args)
    method = args.method or ("probabilistic" if args.paper else "auto")
    gamma = 2.0 if args.gamma is None else args.gamma
    limit = MAX_WAYPOINTS_ENUMERATED if method in ("best_cost", "probabilistic") else MAX_WAYPOINTS
    if len(world.waypoints) > limit:
        raise UsageError(
            f"--method {method} handles at most {limit} waypoints, the world has "
            f"{len(world.waypoints)}: use --method exact or fewer --waypoints"
        )
    # Imported here so that bad input answers before CasADi and pymunk load.
    from dataclasses import replace

    from mwnav.mission import MissionConfig
    from mwnav.mpc import MPCConfig
    from mwnav.navigation.adaptive import Features
    from mwnav.robot import DiffDrive
    from mwnav.world import InvalidWorld, check_fits

    try:
        mpc = MPCConfig(solver=args.solver or ("ipopt" if args.paper else "rti"))
    except ValueError as err:
        raise UsageError(f"--solver: {err}") from None
    overrides = {}
    if args.noise != "none" or args.fault != "none":
        from mwnav.sim import fault_preset, noise_preset

        overrides["sim"] = fault_preset(args.fault, base=noise_preset(args.noise))
    config = MissionConfig.paper(**overrides) if args.paper else MissionConfig(**overrides)
    if args.paper:  # the authors' controller is part of the profile: keep it, with the solver
        mpc = replace(config.mpc, solver=mpc.solver)
    try:
        check_fits(world, getattr(config, "robot", None) or DiffDrive())
    except InvalidWorld as err:
        raise UsageError(f"--world {str(args.world)!r}: {err}") from None
    features = Features(
        adaptive_resolution=not args.no_adaptive_resolution,
        turn_correction=not args.no_turn_correction,
        adaptive_weights=not args.no_adaptive_weights,
    )
    prepare_outputs(namespace_outputs(args, OUTPUTS))
    options = dict(features=features, method=method, gamma=gamma, mpc=mpc, config=config)
    return world, dict(options, seed=args.seed, max_time=args.max_time)


def main(argv: list[str] | None = None) -> int:
    """Run ``mwnav run``: 0 when the mission succeeded, 1 when not, 2 for bad input."""
    args = build_parser().parse_args(argv)
    world, options = _setup(args)

    from tqdm.auto import tqdm

    from mwnav.mission import simulate

    total = len(world.waypoints) + 1
    with tqdm(total=total, unit="wp", disable=args.quiet or None, desc="mission") as bar:

        def progress(t: float, reached: int, _total: int) -> None:
            if reached != bar.n:
                bar.set_postfix_str(f"t={t:.0f} s", refresh=False)
                bar.update(reached - bar.n)

        result = simulate(world, progress=progress, **options)
    print(result.metrics.table())
    for kind in ("waypoint_unreachable", "solver_fallback", "stuck", "collision",
                 "localization_lost", "reading_rejected"):  # fmt: skip
        n = sum(e.kind.value == kind for e in result.events)
        if n:
            print(f"events: {n} x {kind}")
    for e in result.events:  # a mission that stops early says why (the rest is in --json)
        if e.kind.value in ("mission_aborted", "mission_timeout"):
            print(f"ended at {e.t:.1f} s: {e.detail}")
    # Each output is written under a temporary name and renamed: Ctrl-C leaves none half written.
    if args.json:
        with written_whole(args.json) as tmp:
            tmp.write_text(result.to_json())
        print(f"wrote {args.json}")
    if args.png:
        from mwnav.viz import plot_mission, save_figure

        with written_whole(args.png) as tmp:
            save_figure(plot_mission(result).figure, tmp)
        print(f"wrote {args.png}")
    if args.html:
        from mwnav.viz import write_mission_html

        with written_whole(args.html) as tmp:
            write_mission_html(result, tmp)
        print(f"wrote {args.html}")
    sys.stdout.flush()
    return 0 if result.metrics.success else 1


if __name__ == "__main__":  # through mwnav's dispatcher, which keeps the exit-code contract
    from mwnav.cli.main import main as mwnav_main

    raise SystemExit(mwnav_main(["run", *sys.argv[1:]]))

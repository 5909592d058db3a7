"""``mwnav bench narrow``: one-cell corridors at shrinking cell sizes, where does contact begin?

The world is a serpentine of one-cell corridors (7 x 7 cells: rows 1, 3 and 5 blocked but for
one gap at alternating ends), start (0, 0), goal (6, 6), a waypoint at every corridor's end.
Each cell size runs on several sensor seeds under the given noise, driven even where
:func:`mwnav.simulate` would refuse it (that is how the line was found); the table counts contacts
and goals reached, and says whether :func:`mwnav.world.check_fits` refuses the cell size.

Example: ``mwnav bench narrow --cells 0.55 0.6 0.65 0.7 0.8 1.0 --seeds 3 --noise realistic``
"""

from __future__ import annotations

import time

from mwnav.arguments import NOISE_NAMES, Parser, command_parser, float_range, int_range

__all__ = ["build_parser", "main", "serpentine"]


def serpentine(cell_size: float):
    """The 7 x 7 serpentine of one-cell corridors at ``cell_size`` (m).

    Examples
    --------
    >>> w = serpentine(1.0)
    >>> len(w.obstacles), w.waypoints
    (18, ((6, 0), (0, 2), (6, 4)))
    """
    from mwnav.world import GridWorld

    blocked = (
        [(i, 1) for i in range(6)] + [(i, 3) for i in range(1, 7)] + [(i, 5) for i in range(6)]
    )
    return GridWorld(7, (0, 0), (6, 6), [(6, 0), (0, 2), (6, 4)], blocked, cell_size=cell_size)


def drive(world, *, config, seed: int, max_time: float = 300.0) -> tuple[int, bool]:
    """The loop of :func:`mwnav.simulate` without its size check: (contacts, goal reached)."""
    from mwnav.mission import with_sensor_specs
    from mwnav.navigation.navigator import Navigator, navigation_mpc
    from mwnav.sim import Simulator

    mpc = navigation_mpc()
    sim = Simulator(world, robot=config.robot, config=config.sim, seed=seed)
    nav = Navigator(
        world.task(), mpc=mpc, config=with_sensor_specs(config.navigator, config.sim),
        robot=config.robot, seed=seed,
    )  # fmt: skip
    while sim.t < max_time and not nav.done:
        tick = nav.step(sim.observe(), mpc.dt)
        sim.step(*tick.command, mpc.dt)
    return len(sim.collisions), bool(nav.reached) and nav.reached[-1] == world.goal


def build_parser() -> Parser:
    """The argument parser of ``mwnav bench narrow``."""

    p = command_parser("bench narrow", __doc__)
    p.add_argument(
        "--cells", type=float_range(0, open_lo=True), nargs="+",
        default=[0.55, 0.6, 0.65, 0.7, 0.8, 1.0],
        help="cell sizes (m) to try (default 0.55 0.6 0.65 0.7 0.8 1.0)",
    )  # fmt: skip
    p.add_argument(
        "--seeds", type=int_range(1, 10_000), default=3,
        help="sensor seeds per cell size (default 3)",
    )  # fmt: skip
    p.add_argument(
        "--noise", choices=NOISE_NAMES, default="realistic", metavar="NAME",
        help="%(choices)s (default realistic)",
    )  # fmt: skip
    return p


def main(argv: list[str] | None = None) -> int:
    """Run ``mwnav bench narrow`` and print the table."""
    p = build_parser()
    args = p.parse_args(argv)

    from mwnav.experiments.report import markdown_table
    from mwnav.mission import MissionConfig
    from mwnav.sim import noise_preset
    from mwnav.world import InvalidWorld, check_fits

    tic = time.perf_counter()
    config = MissionConfig(sim=noise_preset(args.noise))
    rows = []
    for cell in args.cells:
        world = serpentine(cell)
        try:
            check_fits(world, config.robot)
            verdict = "driven"
        except InvalidWorld:
            verdict = "refused"
        outcomes = [drive(world, config=config, seed=seed) for seed in range(args.seeds)]
        contacts = [c for c, _ in outcomes]
        rows.append(
            [f"{cell:g}", verdict, f"{sum(g for _, g in outcomes)}/{len(outcomes)}",
             sum(contacts), max(contacts)]
        )  # fmt: skip
    print(f"# mwnav bench narrow: noise {args.noise}, {args.seeds} seeds per cell size\n")
    header = ["cell size (m)", "check_fits", "goal reached", "contacts", "most in one"]
    print(markdown_table(header, rows))
    print(f"\nwall time {time.perf_counter() - tic:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

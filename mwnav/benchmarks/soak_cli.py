"""The options of ``mwnav bench soak``, apart from the soak so that bad ones answer at once.

This module imports only :mod:`mwnav.arguments`: ``mwnav bench soak --jobs x`` is refused
(exit code 2, one line) before the simulator, CasADi or the experiment runner load. The names
(noise presets, faults, solvers) come from their owners when a value is checked against them.

Examples
--------
>>> args = build_parser().parse_args(["--worlds", "2", "--jobs", "1"])
>>> args.worlds, args.jobs, args.first_seed == FIRST_SEED
(2, 1, True)
"""

from __future__ import annotations

from pathlib import Path

from mwnav.arguments import (
    MAX_JOBS,
    OwnedNames,
    Parser,
    command_parser,
    float_range,
    int_range,
    job_count,
    output_dir,
    scheduler_address,
    world_seed,
)

__all__ = ["FIRST_SEED", "build_parser"]

FIRST_SEED = 7_000_000
"""First world seed of a soak: far from the seeds tests (small) and tuning (1000-1999) use."""


def build_parser() -> Parser:
    """The argument parser of ``mwnav bench soak``."""
    p = command_parser(
        "bench soak",
        "Many unseen random worlds under sensor noise, and what went wrong where.",
        epilog=f"World seeds start at {FIRST_SEED:_} by default, away from the seeds tests and "
        "tuning use. Outputs: OUT/tasks.sqlite (one record per mission, resumable), its export "
        "OUT/tasks.csv, OUT/soak.csv, OUT/soak.md, OUT/runs.jsonl. Exit code 0 when every "
        "mission is a clean success, 1 otherwise, 2 for bad options, 3 for an internal error, "
        "130 when interrupted.",
    )
    p.add_argument(
        "--worlds", type=int_range(1, 100_000), default=20,
        help="worlds per noise level (default 20)",
    )  # fmt: skip
    p.add_argument(
        "--noise",
        nargs="+",
        choices=OwnedNames("mwnav.sim.noise", "NOISE_PRESETS"),
        default=None,
        metavar="NAME",
        help="noise presets: %(choices)s (default: all)",
    )
    p.add_argument(
        "--faults",
        nargs="+",
        choices=OwnedNames("mwnav.sim.faults", "FAULT_PRESETS"),
        default=[],
        metavar="NAME",
        help="sensor faults on top of each noise level (%(choices)s); adds the false-reached "
        "and ending columns",
    )
    p.add_argument(
        "--solver",
        choices=OwnedNames("mwnav.mpc.config", "SOLVERS"),
        default="rti",
        metavar="NAME",  # a metavar: argparse would list (and import) the choices at once
        help="MPC solver: %(choices)s (default rti)",
    )
    p.add_argument(
        "--jobs",
        type=job_count,
        default=1,
        help=f"local worker processes (default 1, at most {MAX_JOBS}: 4 per core)",
    )
    p.add_argument(
        "--scheduler",
        type=scheduler_address,
        help="run on a Dask cluster at this address (tcp://host:port)",
    )
    p.add_argument(
        "--first-seed",
        type=world_seed,
        default=FIRST_SEED,
        help=f"first world seed; worlds are S, S+1, ... (default {FIRST_SEED})",
    )
    p.add_argument(
        "--timeout",
        type=float_range(0, open_lo=True),
        default=600.0,
        help="wall-clock seconds per mission before it counts as a timeout (default 600)",
    )
    p.add_argument(
        "--out",
        type=output_dir,
        default=Path("results/soak"),
        help="output folder (default results/soak)",
    )
    return p

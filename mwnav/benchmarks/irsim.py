"""``mwnav bench irsim``: mwnav's simulator beside ir-sim's on the same worlds, same LiDAR.

ir-sim (``pip install ir-sim``, in the ``bench`` extra) is a Python simulator for mobile robots
that a user might pick instead. This benchmark builds the same random world in both (obstacle
cells as 1 m squares inside the grid's extent; ir-sim's world from a YAML file it writes), the
same LiDAR (TIAGo's: 667 rays over 190 degrees, 5.6 m), and times on the same random free poses:

- a LiDAR scan: mwnav's :meth:`~mwnav.sim.Simulator.cast` (slab method over the boxes in range)
  against ir-sim's ``Lidar2D.step`` (shapely intersections), and how far their ranges differ
  on rays both see hit (ir-sim reads ``range_max`` for no return, mwnav ``inf``);
- a physics step of one control period (0.15 s): mwnav's :meth:`~mwnav.sim.Simulator.step`
  (pymunk, 15 substeps with contacts) against ir-sim's ``EnvBase.step`` (one kinematic update
  with a collision check) in a world without sensors. The two do not model the same thing:
  pymunk resolves contacts, ir-sim stops the robot on a collision.

Times are CPU seconds of this process (``time.process_time``), medians over the poses.
"""

from __future__ import annotations

import math
import tempfile
import time
from pathlib import Path

import numpy as np

from mwnav.arguments import Parser, UsageError, command_parser, int_range, world_seed
from mwnav.benchmarks.mission import machine
from mwnav.sim.lidar import cell_boxes, wall_boxes

__all__ = ["irsim_world", "main"]


def irsim_world(world, *, lidar: bool, radius: float, n_rays: int, fov: float, reach: float):
    """ir-sim's YAML description of ``world`` (a dict): the robot, its LiDAR, the obstacles."""
    c = world.cell_size
    robot = {
        "kinematics": {"name": "diff"},
        "shape": {"name": "circle", "radius": radius},
        "state": [*world.center(world.start), 0.0],
        "goal": [*world.center(world.goal), 0.0],
        "vel_max": [1.0, 1.0],
    }
    if lidar:
        robot["sensors"] = [
            {
                "name": "lidar2d",
                "range_min": 0.0,
                "range_max": reach,
                "angle_range": fov,
                "number": n_rays,
            }  # fmt: skip
        ]
    extent = world.extent
    # The obstacle cells and mwnav's four walls (one cell thick, just outside the grid).
    boxes = np.vstack([cell_boxes(world.obstacles, c), wall_boxes(extent, c)])
    obstacles = [
        {"shape": {"name": "rectangle", "length": float(x1 - x0), "width": float(y1 - y0)},
         "state": [float(x0 + x1) / 2, float(y0 + y1) / 2, 0.0], "kinematics": {"name": "static"}}
        for x0, y0, x1, y1 in boxes
    ]  # fmt: skip
    return {
        "world": {"height": extent, "width": extent, "step_time": 0.15, "sample_time": 0.15,
                  "collision_mode": "stop"},
        "robot": [robot],
        "obstacle": obstacles,
    }  # fmt: skip


def _make_env(description: dict, folder: Path, name: str):
    import irsim
    import yaml

    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(description))
    return irsim.make(str(path), display=False, log_level="ERROR")


def _cpu_ms(f, repeat: int = 3) -> float:
    best = math.inf
    for _ in range(repeat):
        tic = time.process_time()
        f()
        best = min(best, time.process_time() - tic)
    return 1e3 * best


def _parser() -> Parser:
    p = command_parser("bench irsim", __doc__)
    p.add_argument("--worlds", type=int_range(1, 1000), default=3, help="worlds (default 3)")
    p.add_argument("--seed", type=world_seed, default=0, help="first world seed")
    p.add_argument("--size", type=int_range(2, 60), default=10, help="cells per side (default 10)")
    p.add_argument("--poses", type=int_range(1, 1000), default=20, help="poses per world")
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        import irsim  # noqa: F401
    except ImportError:
        raise UsageError(
            "ir-sim is not installed: pip install 'mwnav[bench]' (or ir-sim)"
        ) from None
    from mwnav.robot import DiffDrive
    from mwnav.sim import Simulator
    from mwnav.world import GridWorld

    size, n = args.size, args.size * args.size
    lidar_ms, irsim_lidar_ms, step_ms, irsim_step_ms, diffs = [], [], [], [], []
    mismatched = compared = 0
    rng = np.random.default_rng(args.seed)
    with tempfile.TemporaryDirectory() as tmp:
        for seed in range(args.seed, args.seed + args.worlds):
            world = GridWorld.random(seed, size=size, n_obstacles=(n // 4, round(0.35 * n)))
            sim = Simulator(world)
            cfg = sim.config.lidar
            shape = {"radius": DiffDrive().diameter / 2, "n_rays": cfg.n_rays, "fov": cfg.fov,
                     "reach": cfg.max_range}  # fmt: skip
            env = _make_env(irsim_world(world, lidar=True, **shape), Path(tmp), f"l{seed}")
            bare = _make_env(irsim_world(world, lidar=False, **shape), Path(tmp), f"p{seed}")
            scanner = env.robot.sensors[0]
            free = [
                (i, j) for i in range(size) for j in range(size) if (i, j) not in world.obstacles
            ]
            for k in rng.integers(len(free), size=args.poses):
                x, y = world.center(free[k])
                yaw = float(rng.uniform(-math.pi, math.pi))
                ours = sim.cast((x, y), yaw)
                state = np.array([[x], [y], [yaw]])
                lidar_ms.append(_cpu_ms(lambda: sim.cast((x, y), yaw)))  # noqa: B023
                irsim_lidar_ms.append(_cpu_ms(lambda: scanner.step(state)))  # noqa: B023
                theirs = np.asarray(scanner.range_data, dtype=float)
                # ir-sim reads range_max for no return; a hit exactly at range_max is rare.
                both = np.isfinite(ours) & (theirs < cfg.max_range - 1e-9)
                mismatched += int(
                    np.count_nonzero(np.isfinite(ours) != (theirs < cfg.max_range - 1e-9))
                )
                compared += ours.size
                if both.any():
                    diffs.append(float(np.max(np.abs(ours[both] - theirs[both]))))
            action = np.array([[0.3], [0.1]])
            step_ms.append(_cpu_ms(lambda: sim.step(0.3, 0.1, 0.15), repeat=args.poses))  # noqa: B023
            irsim_step_ms.append(_cpu_ms(lambda: bare.step(action), repeat=args.poses))  # noqa: B023
            env.end(0)
            bare.end(0)
    print(
        f"# mwnav bench irsim: worlds {args.seed}-{args.seed + args.worlds - 1}, {size}x{size} "
        f"cells, {args.poses} poses each, {cfg.n_rays} rays; {machine()}"
    )
    print("\n| simulator | LiDAR scan ms (median) | physics step 0.15 s ms (median) |")
    print("|---|---|---|")
    print(f"| mwnav (slab method, pymunk) | {np.median(lidar_ms):.3f} | {np.median(step_ms):.3f} |")
    print(
        f"| ir-sim {_version()} (shapely, kinematic) | {np.median(irsim_lidar_ms):.3f} | "
        f"{np.median(irsim_step_ms):.3f} |"
    )
    print(
        f"\nranges: {compared - mismatched}/{compared} rays agree on hit or no hit; where both "
        f"hit, the largest difference is {max(diffs, default=0.0):.2e} m"
    )
    return 0


def _version() -> str:
    from importlib.metadata import version

    return version("ir-sim")


if __name__ == "__main__":
    raise SystemExit(main())

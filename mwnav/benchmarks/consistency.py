"""``mwnav bench consistency``: is the pose filter's uncertainty honest? NEES and NIS over missions.

A filter is *consistent* when its covariance describes its actual error. Two classical checks
(Bar-Shalom), measured here against the simulator's truth (a benchmark may read it; the
navigator never does):

- **NEES**, the normalised estimation error squared ``e^T P^-1 e`` of the pose ``(x, y, yaw)``
  (3 degrees of freedom) and of the position alone (2): its mean should be about the degrees of
  freedom; much larger means over-confident (the failure that matters: claiming what it cannot
  know), smaller means cautious. The fraction of ticks inside the chi-square 95 % bound should
  be at least 0.95.
- **NIS**, the normalised innovation squared of each accepted GPS (2 dof) and IMU (1 dof)
  reading: again its mean should be the degrees of freedom.

Each mission is the closed loop of :func:`mwnav.simulate` on ``GridWorld.random(seed)`` with the
noise level and fault given; missions end like the navigator's (reached, aborted) or at
``--max-time``.

Example: ``mwnav bench consistency --worlds 10 --noise realistic --faults none gps-outage gps-gone``
"""

from __future__ import annotations

import math
import time

import numpy as np

from mwnav.arguments import (
    FAULT_NAMES,
    NOISE_NAMES,
    Parser,
    command_parser,
    float_range,
    int_range,
    world_seed,
)

__all__ = ["build_parser", "consistency", "main"]

FIRST_SEED = 7_400_000
"""First world seed: away from the seeds tests, tuning and the soak's default use."""


def consistency(world, *, sim_config, seed: int = 0, max_time: float = 240.0) -> dict[str, list]:
    """Run one mission and collect per-tick NEES and per-reading NIS.

    Returns
    -------
    dict
        ``nees`` (3 dof), ``nees_xy`` (2 dof), ``nis_gps`` (2 dof), ``nis_imu`` (1 dof):
        lists of floats; ``error``, ``std``: per-tick position error (m) and std (m).
    """
    from mwnav.mission import MissionConfig, with_sensor_specs
    from mwnav.navigation.navigator import Navigator, navigation_mpc
    from mwnav.reference.yaw import wrap_to_pi
    from mwnav.sim import Simulator

    config = MissionConfig(sim=sim_config)
    mpc = navigation_mpc()
    sim = Simulator(world, robot=config.robot, config=config.sim, seed=seed)
    nav = Navigator(
        world.task(), mpc=mpc, config=with_sensor_specs(config.navigator, config.sim),
        robot=config.robot, seed=seed,
    )  # fmt: skip
    out: dict[str, list] = {
        k: [] for k in ("nees", "nees_xy", "nis_gps", "nis_imu", "error", "std")
    }
    dt = mpc.dt
    while sim.t < max_time:
        truth = sim.true_pose
        tick = nav.step(sim.observe(), dt)
        est = nav.estimator
        if est is not None:
            e = np.array([*(tick.pose[:2] - truth[:2]), float(wrap_to_pi(tick.pose[2] - truth[2]))])
            cov = est.cov
            out["nees"].append(float(e @ np.linalg.solve(cov, e)))
            out["nees_xy"].append(float(e[:2] @ np.linalg.solve(cov[:2, :2], e[:2])))
            out["error"].append(float(math.hypot(e[0], e[1])))
            out["std"].append(float(tick.pose_std[0]))
            for sensor in ("gps", "imu"):
                status = est.gps_status if sensor == "gps" else est.imu_status
                if status == "accepted" and est.last_nis[sensor] is not None:
                    out[f"nis_{sensor}"].append(float(est.last_nis[sensor]))
                est.last_nis[sensor] = None
        sim.step(*tick.command, dt)
        if tick.done:
            break
    return out


def summarize(name: str, runs: list[dict[str, list]]) -> dict[str, object]:
    """One table row: means and 95 %-bound fractions over all ticks of ``runs``."""
    from scipy.stats import chi2

    def cat(key: str) -> np.ndarray:
        return (
            np.concatenate([np.asarray(r[key], dtype=float) for r in runs]) if runs else np.r_[()]
        )

    nees, nees_xy, gps, imu = cat("nees"), cat("nees_xy"), cat("nis_gps"), cat("nis_imu")
    err, std = cat("error"), cat("std")

    def mean(a: np.ndarray) -> float:
        return round(float(a.mean()), 2) if a.size else math.nan

    def inside(a: np.ndarray, dof: int) -> float:
        return round(float((a <= chi2.ppf(0.95, dof)).mean()), 3) if a.size else math.nan

    return {
        "fault": name,
        "missions": len(runs),
        "ticks": int(nees.size),
        "NEES mean (3 dof)": mean(nees),
        "NEES in 95 %": inside(nees, 3),
        "NEES xy mean (2 dof)": mean(nees_xy),
        "NEES xy in 95 %": inside(nees_xy, 2),
        "NIS GPS mean (2 dof)": mean(gps),
        "NIS IMU mean (1 dof)": mean(imu),
        "error p95 (m)": round(float(np.percentile(err, 95)), 3) if err.size else math.nan,
        "std p95 (m)": round(float(np.percentile(std, 95)), 3) if std.size else math.nan,
    }


def build_parser() -> Parser:
    """The argument parser of ``mwnav bench consistency``."""
    p = command_parser("bench consistency", __doc__)
    p.add_argument(
        "--worlds", type=int_range(1, 100_000), default=10, help="worlds per fault (default 10)"
    )
    p.add_argument(
        "--noise", choices=NOISE_NAMES, default="realistic", metavar="NAME",
        help="%(choices)s (default realistic)",
    )  # fmt: skip
    p.add_argument(
        "--faults", nargs="+", choices=FAULT_NAMES, default=["none"], metavar="NAME",
        help="sensor faults, one row each (%(choices)s; default none)",
    )  # fmt: skip
    p.add_argument(
        "--first-seed", type=world_seed, default=FIRST_SEED,
        help=f"(default {FIRST_SEED})",
    )  # fmt: skip
    p.add_argument(
        "--max-time", type=float_range(0, open_lo=True), default=240.0,
        help="simulated s (default 240)",
    )  # fmt: skip
    return p


def main(argv: list[str] | None = None) -> int:
    """Run ``mwnav bench consistency`` and print the table."""
    p = build_parser()
    args = p.parse_args(argv)

    import mwnav
    from mwnav.experiments.report import markdown_table
    from mwnav.sim import fault_preset, noise_preset

    tic = time.perf_counter()
    small = dict(size=5, n_waypoints=2, n_obstacles=(2, 4)) if mwnav.under_test() else {}
    rows = []
    for fault in dict.fromkeys(args.faults):
        sim_config = fault_preset(fault, base=noise_preset(args.noise))
        runs = [
            consistency(
                mwnav.GridWorld.random(s, **small),
                sim_config=sim_config,
                seed=s,
                max_time=args.max_time,
            )  # fmt: skip
            for s in range(args.first_seed, args.first_seed + args.worlds)
        ]
        rows.append(summarize(fault, runs))
    seeds = f"{args.first_seed}-{args.first_seed + args.worlds - 1}"
    print(f"# mwnav bench consistency: noise {args.noise}, seeds {seeds}\n")
    print(markdown_table(list(rows[0]), [list(r.values()) for r in rows]))
    print(f"\nwall time {time.perf_counter() - tic:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

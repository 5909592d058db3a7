"""``mwnav bench compare``: the same missions in two checkouts of mwnav, side by side, in one run.

Timings on a shared machine drift with its load, so two benchmarks run one after the other do not
compare. This one starts a worker process per checkout (``python -c``, with ``PYTHONPATH`` set to
the checkout) and sends them the same worlds in turn: world 0 to A, world 0 to B, world 1 to A...
Both see the same load, and each reports per mission the real-time factor (simulated s per wall s,
timed inside ``simulate``, so the process start does not count), success, contacts, RMS
cross-track error and a hash of the true trajectory. Equal hashes mean the two checkouts drove the
same trajectory to the last bit.

The worker only uses what every version of mwnav has (``GridWorld.random``, ``simulate``,
``MissionConfig``, ``mwnav.sim.noise_preset``), so an older checkout needs no changes::

    git -C REPO archive REV | tar -x -C /tmp/mwnav-base     # or: git worktree add ...
    mwnav bench compare /tmp/mwnav-base . --worlds 30
    mwnav bench compare /tmp/mwnav-base . --worlds 10 --size 40 --waypoints 30
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from mwnav.arguments import Parser, UsageError, command_parser, int_range, world_seed
from mwnav.benchmarks.mission import add_world_options, machine

__all__ = ["WORKER", "main"]

# One mission per line of JSON on stdin, one line of JSON back. Plain Python: it must run against
# any checkout, old ones included.
WORKER = r"""
import hashlib, json, sys, time
import numpy as np
import mwnav
from mwnav.mission import MissionConfig, simulate
from mwnav.world import GridWorld
# A short mission first: imports, CasADi's first calls and caches warm up outside the timings.
simulate(GridWorld.random(0, size=4, n_waypoints=1, n_obstacles=0), max_time=3.0)
print(json.dumps({"ready": mwnav.__file__}), flush=True)
for line in sys.stdin:
    job = json.loads(line)
    world = GridWorld.random(job["seed"], size=job["size"], n_waypoints=job["waypoints"],
                             n_obstacles=tuple(job["obstacles"]))
    config = MissionConfig()
    if job["noise"] != "none":
        from mwnav.sim import noise_preset
        config = MissionConfig(sim=noise_preset(job["noise"]))
    cpu = time.process_time()
    r = simulate(world, seed=job["seed"], config=config)
    cpu = time.process_time() - cpu
    m, tr = r.metrics, r.trajectory
    digest = hashlib.sha256()
    for k in ("t", "x", "y", "yaw", "v", "w"):
        digest.update(np.ascontiguousarray(getattr(tr, k), dtype=float).tobytes())
    print(json.dumps({"rtf": m.realtime_factor, "success": bool(m.success),
                      "collisions": int(m.collisions), "cte": float(m.cte_rms),
                      "ticks": len(tr.t), "wall": r.times["wall"], "cpu": cpu,
                      "cpu_rtf": float(tr.t[-1]) / cpu if cpu > 0 else float("nan"),
                      "trajectory": digest.hexdigest()[:16],
                      # Seconds per tick by stage, where the checkout records them.
                      "stages": {k: v.tolist() for k, v in getattr(r, "stage_log", {}).items()}}),
          flush=True)
"""


class _Worker:
    """A Python process that runs missions with one checkout's mwnav."""

    def __init__(self, checkout: Path) -> None:
        env = {**os.environ, "PYTHONPATH": str(checkout), "MPLBACKEND": "Agg"}
        env.pop("MWNAV_TEST_MODE", None)  # whole missions, as a user runs them
        self.process = subprocess.Popen(
            [sys.executable, "-c", WORKER],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
            env=env,
            cwd=checkout,
        )
        self.module = self._read()["ready"]
        if not Path(self.module).resolve().is_relative_to(checkout.resolve()):
            self.close()
            raise UsageError(f"{checkout}: Python imported mwnav from {self.module} instead")

    def _read(self) -> dict:
        line = self.process.stdout.readline()
        if not line:
            code = self.process.wait()
            raise RuntimeError(f"the worker for {self.module!r} exited with code {code}")
        return json.loads(line)

    def run(self, job: dict) -> dict:
        self.process.stdin.write(json.dumps(job) + "\n")
        self.process.stdin.flush()
        return self._read()

    def close(self) -> None:
        self.process.stdin.close()
        self.process.wait()


def _print_stages(runs: list[list[dict]]) -> None:
    """Both checkouts' stage tables side by side, for the checkouts that record stages."""
    from mwnav.benchmarks.mission import STAGE_NAMES

    pooled = []
    for rows in runs:
        stages = [r.get("stages") or {} for r in rows]
        if not all(set(STAGE_NAMES) <= set(st) for st in stages):
            pooled.append(None)
            continue
        pooled.append({k: 1e3 * np.concatenate([st[k] for st in stages]) for k in STAGE_NAMES})
    if not any(pooled):
        return
    print("\nms per tick over every tick of every world (mean, median, p95):")
    print("\n| stage | A mean | A median | A p95 | B mean | B median | B p95 | A / B (mean) |")
    print("|---|---|---|---|---|---|---|---|")
    for key, name in STAGE_NAMES.items():
        cells, means = [], []
        for ms in pooled:
            if ms is None:
                cells += ["-"] * 3
                continue
            x = ms[key]
            cells += [f"{x.mean():.3f}", f"{np.median(x):.3f}", f"{np.percentile(x, 95):.3f}"]
            means.append(x.mean())
        ratio = f"{means[0] / means[1]:.2f}x" if len(means) == 2 and means[1] > 0 else "-"
        print(f"| {name} | " + " | ".join(cells) + f" | {ratio} |")
    cells, means = [], []
    for ms in pooled:  # the stages add up to the tick's wall time
        if ms is None:
            cells += ["-"] * 3
            continue
        x = sum(ms.values())
        cells += [f"{x.mean():.3f}", f"{np.median(x):.3f}", f"{np.percentile(x, 95):.3f}"]
        means.append(x.mean())
    ratio = f"{means[0] / means[1]:.2f}x" if len(means) == 2 else "-"
    print("| whole tick | " + " | ".join(cells) + f" | {ratio} |")


def _checkout(text: str) -> Path:
    path = Path(text)
    if not (path / "mwnav" / "__init__.py").is_file():
        raise UsageError(f"{text}: not a checkout of mwnav (no mwnav/__init__.py in it)")
    return path


def _parser() -> Parser:
    p = command_parser("bench compare", __doc__)
    p.add_argument("baseline", help="checkout A (a directory holding mwnav/)")
    p.add_argument("candidate", help="checkout B, compared with A")
    p.add_argument("--worlds", type=int_range(1, 10_000), default=10, help="worlds (default 10)")
    p.add_argument("--seed", type=world_seed, default=0, help="first world seed (default 0)")
    add_world_options(p)
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    checkouts = [_checkout(args.baseline), _checkout(args.candidate)]
    size, obstacles = args.size, args.obstacles
    if obstacles is None:
        obstacles = (round(0.25 * size * size), round(0.35 * size * size))
    if isinstance(obstacles, int):
        obstacles = (obstacles, obstacles)
    workers = [_Worker(c) for c in checkouts]
    seeds = range(args.seed, args.seed + args.worlds)
    print(
        f"# mwnav bench compare: worlds {seeds.start}-{seeds.stop - 1}, {size}x{size} cells, "
        f"{args.waypoints} waypoints, {obstacles} obstacles, noise {args.noise}; {machine()}"
    )
    for name, worker in zip("AB", workers, strict=True):
        print(f"# {name}: {Path(worker.module).parent.parent}")
    runs: list[list[dict]] = [[], []]
    try:
        for seed in seeds:
            job = {"seed": seed, "size": size, "waypoints": args.waypoints,
                   "obstacles": list(obstacles), "noise": args.noise}  # fmt: skip
            for k, worker in enumerate(workers):  # the same world to both, back to back
                runs[k].append(worker.run(job))
    finally:
        for worker in workers:
            worker.close()
    print(
        "\n| checkout | success | collisions | CTE RMS mean (m) | RTF median | RTF mean "
        "| CPU-time RTF median |"
    )
    print("|---|---|---|---|---|---|---|")
    for name, rows in zip("AB", runs, strict=True):
        rtf = np.array([r["rtf"] for r in rows])
        print(
            f"| {name} | {sum(r['success'] for r in rows)}/{len(rows)} | "
            f"{sum(r['collisions'] for r in rows)} | {np.mean([r['cte'] for r in rows]):.4f} | "
            f"{np.median(rtf):.1f}x | {rtf.mean():.1f}x | "
            f"{np.median([r['cpu_rtf'] for r in rows]):.1f}x |"
        )
    same = sum(a["trajectory"] == b["trajectory"] for a, b in zip(*runs, strict=True))
    # Wall time shows what a user waits; CPU time (this process's) is what a loaded machine
    # does not disturb as much, as the other processes' share of the cores is not in it.
    for label, key, total in (
        ("real-time factor", "rtf", "wall"),
        ("CPU-time RTF", "cpu_rtf", "cpu"),
    ):
        ratio = np.array([b[key] / a[key] for a, b in zip(*runs, strict=True)])
        sums = [sum(r[total] for r in rows) for rows in runs]
        print(
            f"\nB's {label} over A's: median {np.median(ratio):.2f}x per world "
            f"(min {ratio.min():.2f}x, max {ratio.max():.2f}x); total {total} A {sums[0]:.1f} s, "
            f"B {sums[1]:.1f} s ({sums[0] / sums[1]:.2f}x)"
        )
    print(f"identical trajectories (to the last bit): {same}/{len(ratio)} worlds")
    _print_stages(runs)
    print(f"load average {os.getloadavg()[0]:.1f} at the end")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

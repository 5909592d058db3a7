"""``mwnav bench soak``: many unseen random worlds under sensor noise, and what went wrong where.

Each mission is ``mwnav.simulate(GridWorld.random(seed), seed=seed, config=MissionConfig(
sim=noise_preset(noise)))`` with otherwise default settings, on world seeds that neither the tests
nor any tuning use: by default ``7_000_000, 7_000_001, ...``. A mission that runs past
``--timeout`` wall-clock seconds is stopped and counted as a timeout; one that raises is recorded
as a crash (exception type and message) and the soak goes on.

Missions run and resume like the experiments (:func:`mwnav.experiments.runner.run_tasks`: local
processes or a Dask cluster; each row lands in the store ``OUT/tasks.sqlite`` as it finishes, a
rerun skips the missions already there, and ``OUT/tasks.csv`` is exported from it).
``OUT/soak.csv`` and ``OUT/soak.md`` hold, per noise level: missions, clean successes (every
reachable target and the goal, no contact), missions with a contact, reachable targets missed,
reachable targets the navigator declared unreachable, crashes, timeouts, RMS cross-track error
(mean and 95th percentile over the missions), the median real-time factor and the worst worlds,
each with the command that replays it.

``--faults NAME ...`` breaks a sensor on top of each noise level (:func:`mwnav.sim.fault_preset`:
``gps-gone``, ``lidar-blind``, ...): one row of the table per noise level and fault. Faults add the
columns that judge honesty against the simulator's truth (the navigator never reads it): "false
reached" (a target claimed reached while the robot was truly more than 0.35 m from its centre)
and how the missions ended (done, aborted with a reason, out of time).

Exit code: 0 when every mission is a clean success, 1 otherwise, 2 for bad options (answered
before the simulator loads: the options live in :mod:`mwnav.benchmarks.soak_cli`).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence

from mwnav.arguments import prepare_outputs
from mwnav.benchmarks.judge import ending, false_reaches
from mwnav.benchmarks.soak_cli import FIRST_SEED, build_parser
from mwnav.benchmarks.soak_report import is_clean, markdown, replay_command, summarize
from mwnav.experiments.command import record_run, runs_log
from mwnav.experiments.report import write_csv, write_text
from mwnav.experiments.runner import RunTask, Scalar, run_tasks
from mwnav.experiments.tasks_csv import refuse_directory
from mwnav.sim.noise import NOISE_PRESETS

__all__ = [
    "FIRST_SEED",
    "build_parser",
    "main",
    "run_mission",
    "replay_command",
    "soak_tasks",
    "summarize",
]


# World shapes a task can ask for: the paper's, and a small one that keeps test runs short.
_WORLDS: dict[str, dict[str, object]] = {
    "paper": {},
    "small": {"size": 5, "n_waypoints": 2, "n_obstacles": (2, 4)},
}


class _Timeout(Exception):
    """Raised from simulate's progress callback once the mission's wall-clock budget is spent."""


def soak_tasks(
    seeds: Sequence[int],
    noises: Sequence[str],
    *,
    solver: str,
    timeout: float,
    world: str,
    faults: Sequence[str] = (),
) -> list[RunTask]:
    """One task per (noise level, fault, world seed), noise levels outermost.

    Without ``faults`` the tasks carry no fault parameter (their keys stay those of a plain
    soak, so earlier results resume).

    Examples
    --------
    >>> from mwnav.benchmarks.soak import soak_tasks
    >>> tasks = soak_tasks([7, 8], ["none"], solver="ipopt", timeout=60.0, world="paper")
    >>> tasks[0].key
    'soak|world=7|repeat=0|noise=none|solver=ipopt|timeout_s=60.0|world_kind=paper'
    """
    if world not in _WORLDS:
        raise ValueError(f"world must be one of {sorted(_WORLDS)}, got {world!r}")
    common = dict(solver=solver, timeout_s=float(timeout), world_kind=world)
    if not faults:
        return [
            RunTask.make("soak", seed, noise=noise, **common) for noise in noises for seed in seeds
        ]
    return [
        RunTask.make("soak", seed, noise=noise, fault=fault, **common)
        for noise in noises
        for fault in faults
        for seed in seeds
    ]


def _one_line(text: str, limit: int = 300) -> str:
    # A message on one line reads well in tasks.csv and in the report's table.
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def run_mission(task: RunTask) -> dict[str, Scalar]:
    """Run one soak mission and return its row; never raises for a crash or a timeout.

    Columns: ``success``, ``collisions``, ``targets`` (waypoints and goal the ground truth can
    reach), ``missed`` (of those, not reached), ``false_unreachable`` (declared unreachable by
    the navigator, reachable in truth), ``crash`` and ``crash_message`` (empty when none),
    ``timed_out``, ``sim_time`` (simulated s), ``cte_rms`` (m), ``realtime_factor``, ``wall_s``,
    and ``events_KIND`` for each :class:`~mwnav.EventKind`. Metrics a stopped mission never
    produced (CTE, real-time factor, collisions, events, false unreachable) are NaN.
    """
    import mwnav  # simulate is looked up at call time so that tests can replace it
    from mwnav.sim.faults import fault_preset
    from mwnav.sim.noise import noise_preset

    seed, noise = task.world_seed, str(task.param("noise"))
    fault = str(dict(task.params).get("fault", "none"))
    budget = float(task.param("timeout_s"))
    nan = float("nan")
    row: dict[str, Scalar] = {
        "success": False,
        "collisions": nan,
        "targets": nan,
        "missed": nan,
        "false_unreachable": nan,
        "crash": "",
        "crash_message": "",
        "timed_out": False,
        "sim_time": nan,
        "cte_rms": nan,
        "realtime_factor": nan,
        "wall_s": nan,
        "false_reached": nan,
        "ending": "",
    }
    row.update({f"events_{kind.value}": nan for kind in mwnav.EventKind})
    seen = {"t": 0.0, "reached": 0}
    tic = time.perf_counter()
    deadline = tic + budget

    def progress(t: float, reached: int, total: int) -> None:
        seen.update(t=t, reached=reached)
        if time.perf_counter() > deadline:
            raise _Timeout

    try:
        world = mwnav.GridWorld.random(seed, **_WORLDS[str(task.param("world_kind"))])
        unreachable = set(world.unreachable())
        reachable = [c for c in (*world.waypoints, world.goal) if c not in unreachable]
        row["targets"] = len(reachable)
        result = mwnav.simulate(
            world,
            seed=seed,
            mpc=mwnav.MPCConfig(solver=str(task.param("solver"))),
            config=mwnav.MissionConfig(sim=fault_preset(fault, base=noise_preset(noise))),
            progress=progress,
        )
    except _Timeout:
        row.update(timed_out=True, sim_time=seen["t"], missed=row["targets"] - seen["reached"])
    except Exception as err:  # noqa: BLE001 - a soak records every crash and carries on
        row.update(crash=type(err).__name__, crash_message=_one_line(err) or "(no message)")
        row.update(sim_time=seen["t"])
        if isinstance(row["targets"], int):
            row["missed"] = row["targets"] - seen["reached"]
    else:
        m = result.metrics
        reached = set(map(tuple, m.reached))
        row.update(
            success=bool(m.success),
            collisions=int(m.collisions),
            missed=sum(1 for c in reachable if c not in reached),
            false_unreachable=sum(1 for c in map(tuple, m.unreachable) if c not in unreachable),
            sim_time=float(m.traversal_time),
            cte_rms=float(m.cte_rms),
            realtime_factor=float(m.realtime_factor),
            false_reached=false_reaches(result),
            ending=ending(result),
        )
        for kind in mwnav.EventKind:
            row[f"events_{kind.value}"] = len(result.events_of(kind))
    row["wall_s"] = time.perf_counter() - tic
    return row


def main(argv: list[str] | None = None) -> int:
    """Run ``mwnav bench soak``; exit code 0 if every mission was a clean success, else 1."""
    p = build_parser()
    args = p.parse_args(argv)
    prepare_outputs({"--out": args.out}, folders=["--out"])
    runs_log(args.out)  # every file the soak writes is checked before any mission runs
    refuse_directory(args.out / "soak.csv", "the soak's table")
    refuse_directory(args.out / "soak.md", "the soak's report")

    import mwnav

    tic = time.perf_counter()
    seeds = range(args.first_seed, args.first_seed + args.worlds)
    # repeated names would be duplicate tasks
    noises = list(dict.fromkeys(args.noise or NOISE_PRESETS))
    world = "small" if mwnav.under_test() else "paper"
    faults = list(dict.fromkeys(args.faults))
    tasks = soak_tasks(
        seeds, noises, solver=args.solver, timeout=args.timeout, world=world, faults=faults
    )
    report = run_tasks(
        tasks, run_mission, args.out / "tasks.csv", jobs=args.jobs, scheduler=args.scheduler,
        desc="soak", settings={"world": _WORLDS[world]},  # the shape a world_kind names
    )  # fmt: skip
    table = summarize(report.rows)
    write_csv(args.out / "soak.csv", table)
    text = markdown(report.rows, table)
    write_text(args.out / "soak.md", text)
    print(f"# mwnav bench soak: seeds {seeds.start}-{seeds.stop - 1}, solver {args.solver}\n")
    print(text)
    wall = time.perf_counter() - tic
    command = "mwnav bench soak " + " ".join(sys.argv[1:] if argv is None else argv)
    record_run(args.out, command, report, wall)
    print(
        f"{report.computed} missions run, {report.skipped} resumed from {report.resumed_from}; "
        f"wall time {wall:.1f} s"
    )
    return 0 if all(map(is_clean, report.rows)) else 1


if __name__ == "__main__":
    raise SystemExit(main())

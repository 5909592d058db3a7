"""Table I: the eight combinations of adaptive resolution, turn correction and adaptive weights.

``mwnav table1`` drives the closed loop (:func:`mwnav.mission.simulate`) through the same random
paper worlds (``GridWorld.random(seed)``: 10 waypoints, 25-35 obstacles, start (0, 0), goal
(9, 9)) once per combination of :class:`mwnav.navigation.adaptive.Features`, and reports Table I's
columns
(RMS cross-track error, linear and angular jerk by eq. 15-16 as printed, traversal time) beside
the paper's, plus what the paper leaves out: the jerks in true units (m/s^3, rad/s^3),
collisions, the success rate and the control frequency of the whole stack.

``--profile paper`` runs the authors' controller instead of mwnav's navigator
(:meth:`mwnav.MissionConfig.paper`: every setting of their ``participant_controller.py`` listed
in :mod:`mwnav.experiments.profiles`, with their MPC), and every row also carries the metrics as
the paper most likely computed them: the distance to the nearest reference point and eq. 15-16
on the commanded velocities (:mod:`mwnav.mission.metrics`). :mod:`mwnav.experiments.table1_claims`
checks Section VI's claims on two runs side by side.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Sequence
from functools import partial
from pathlib import Path

import numpy as np

from mwnav.arguments import (
    MAX_MISSION_TIME,
    METHOD_NAMES,
    SOLVER_NAMES,
    Parser,
    command_parser,
    float_range,
)
from mwnav.experiments import paper
from mwnav.experiments.command import add_run_arguments, parse_args, run_experiment, world_seeds
from mwnav.experiments.profiles import PROFILES, mission_setup
from mwnav.experiments.report import markdown_report, saved_figure
from mwnav.experiments.runner import RunTask

__all__ = ["main", "build_parser", "make_tasks", "run_task", "aggregate", "COMBINATIONS", "check"]

EXPERIMENT = "table1"
# (adaptive_resolution, turn_correction, adaptive_weights) in the paper's row order.
COMBINATIONS: tuple[tuple[bool, bool, bool], ...] = tuple(paper.TABLE1)
assert sorted(COMBINATIONS) == sorted(itertools.product((False, True), repeat=3))
_MEANS = (
    "cte_rms",
    "jerk_linear",
    "jerk_angular",
    "jerk_linear_true",
    "jerk_angular_true",
    "traversal_time",
    "control_hz",
    "realtime_factor",
    "cte_rms_points",
    "jerk_linear_cmd",
    "jerk_angular_cmd",
)


def _combo(row: dict) -> tuple[bool, bool, bool]:
    """A row's feature combination, the key of :data:`COMBINATIONS` and ``paper.TABLE1``."""
    return row["adaptive_resolution"], row["turn_correction"], row["adaptive_weights"]


def _features(task: RunTask):
    from mwnav.navigation.adaptive import Features

    return Features(
        adaptive_resolution=bool(task.param("adaptive_resolution")),
        turn_correction=bool(task.param("turn_correction")),
        adaptive_weights=bool(task.param("adaptive_weights")),
    )


def run_task(task: RunTask) -> dict:
    """One mission: a world, a feature combination; the metrics as a flat row."""
    from mwnav.mission import simulate
    from mwnav.world import GridWorld

    world = GridWorld.random(task.world_seed)
    config, mpc, _ = mission_setup(str(task.param("profile")), solver=str(task.param("solver")))
    tic = time.perf_counter()
    result = simulate(
        world,
        features=_features(task),
        method=str(task.param("method")),
        mpc=mpc,
        config=config,
        seed=task.world_seed,
        max_time=float(task.param("max_time")),
    )
    m = result.metrics
    row = {k: float(getattr(m, k)) for k in _MEANS}
    return {
        **row,
        "collisions": int(m.collisions),
        "reached": len(m.reached),
        "unreachable": len(m.unreachable),
        "targets": len(world.waypoints) + 1,
        "success": bool(m.success),
        "wall_s": time.perf_counter() - tic,
    }


def make_tasks(
    seeds: Sequence[int],
    *,
    method: str | None = None,
    max_time: float = 600.0,
    solver: str = "ipopt",
    profile: str = "default",
) -> list[RunTask]:
    """The 8 combinations on each world (the mission's seed is the world's, so every combination
    meets the same world and the same sensor noise). ``method`` None: the profile's."""
    if profile not in PROFILES:
        raise ValueError(f"unknown profile {profile!r}: choose one of {PROFILES}")
    method = method or {"default": "auto", "paper": "greedy"}[profile]
    return [
        RunTask.make(
            EXPERIMENT,
            seed,
            adaptive_resolution=ar,
            turn_correction=tc,
            solver=solver,
            adaptive_weights=aw,
            method=method,
            max_time=float(max_time),
            profile=profile,
        )
        for ar, tc, aw in COMBINATIONS
        for seed in seeds
    ]


def aggregate(rows: Sequence[dict]) -> list[dict]:
    """Per combination: mean metrics over the worlds, collisions, success rate (%)."""
    out = []
    for combo in COMBINATIONS:
        mine = [r for r in rows if _combo(r) == combo]
        if not mine:
            continue
        ar, tc, aw = combo
        entry = {"adaptive_resolution": ar, "turn_correction": tc, "adaptive_weights": aw}
        entry.update({k: float(np.mean([r[k] for r in mine])) for k in _MEANS})
        entry["collisions"] = int(sum(r["collisions"] for r in mine))
        entry["missions_with_collision"] = int(sum(r["collisions"] > 0 for r in mine))
        entry["success_pct"] = 100.0 * float(np.mean([r["success"] for r in mine]))
        entry["worlds"] = len(mine)
        out.append(entry)
    return out


def check(table: Sequence[dict]) -> tuple[bool, str]:
    """Is the full-feature row no worse than the no-feature row in CTE and angular jerk?"""
    by = {_combo(r): r for r in table}
    full, none = by.get((True, True, True)), by.get((False, False, False))
    if not (full and none):
        return False, "check: needs both the all-features and the no-features rows"
    cte = full["cte_rms"] <= none["cte_rms"]
    jerk = full["jerk_angular"] <= none["jerk_angular"]
    verdict = "PASS" if cte and jerk else "FAIL"
    word = {True: "no worse", False: "WORSE"}
    return cte and jerk, (
        f"check ({verdict}): all features vs none: CTE {full['cte_rms']:.3f} vs "
        f"{none['cte_rms']:.3f} m ({word[cte]}), angular jerk (eq. 15-16) "
        f"{full['jerk_angular']:.4f} vs {none['jerk_angular']:.4f} ({word[jerk]})"
    )


def markdown(table: Sequence[dict], *, note: str = "", profile: str = "default") -> str:
    """Table I with the paper's values beside ours, the extra columns, and the check line."""
    mark = {True: "✓", False: "×"}
    header = [
        "Adaptive res.",
        "Turn corr.",
        "Adaptive w.",
        "CTE m (ours)",
        "(paper)",
        "J_lin eq.15 (ours)",
        "(paper)",
        "J_ang eq.15 (ours)",
        "(paper)",
        "time s (ours)",
        "(paper)",
        "J_lin m/s³",
        "J_ang rad/s³",
        "CTE to points m",
        "J_lin cmd",
        "J_ang cmd",
        "collisions (missions)",
        "success %",
        "control Hz",
    ]
    body = []
    for r in table:
        combo = _combo(r)
        p = paper.TABLE1[combo]
        body.append(
            [
                *(mark[c] for c in combo),
                f"{r['cte_rms']:.3f}",
                f"{p.cte:g}",
                f"{r['jerk_linear']:.4f}",
                f"{p.jerk_linear:g}",
                f"{r['jerk_angular']:.4f}",
                f"{p.jerk_angular:g}",
                f"{r['traversal_time']:.1f}",
                f"{p.traversal_time:g}",
                f"{r['jerk_linear_true']:.2f}",
                f"{r['jerk_angular_true']:.2f}",
                f"{r['cte_rms_points']:.3f}",
                f"{r['jerk_linear_cmd']:.4f}",
                f"{r['jerk_angular_cmd']:.4f}",
                f"{r['collisions']} ({r['missions_with_collision']})",
                f"{r['success_pct']:.0f}",
                f"{r['control_hz']:.0f}",
            ]
        )
    worlds = table[0]["worlds"] if table else 0
    notes = [
        check(table)[1],
        f"Means over {worlds} random paper worlds per row (the same worlds in every row).",
        "J eq.15: eq. 15-16 exactly as printed (dT cancels: the mean absolute second difference "
        "of v and w per tick), to compare with the paper's columns; J m/s³, rad/s³: the "
        "dimensionally correct mean absolute second derivative. The two differ by dT² and "
        "depend on the control period, so neither compares across simulators in absolute terms.",
        "CTE to points, J cmd: the paper's likely readings (the distance to the nearest "
        "reference point, which adds the along-track gap between points; eq. 15-16 on the "
        "commanded v and w).",
        "Profile: "
        + (
            "the authors' controller (`--profile paper`, `MissionConfig.paper()`: greedy by A* "
            "grid steps, replanning every tick, their reached rule, map rule, references, "
            "adaptive horizon, switch-tied weights and MPC at dt = 0.15 s; "
            "`mwnav/experiments/profiles.py`)."
            if profile == "paper"
            else "mwnav's default navigator (`--profile default`)."
        ),
        "Traversal time is the mean over all missions (a mission that times out counts its "
        "max time); success: every reachable waypoint and the goal reached with no collision.",
        f"Paper: Webots with a TIAGo Base on an {paper.MACHINE}; ours: a pymunk stand-in with "
        "a TIAGo-like diff drive and the CasADi MPC (see results/README.md for the machine).",
    ]
    if note:
        notes.append(note)
    title = "Table I: adaptive resolution, turn correction and adaptive weights"
    return markdown_report(title, header, body, notes)


def plot(table: Sequence[dict], path: Path) -> Path:
    """Four panels (CTE, the two eq. 15-16 jerks, traversal time): ours and the paper's bars."""
    combos = [_combo(r) for r in table]
    labels = ["".join("RTW"[k] if c else "-" for k, c in enumerate(combo)) for combo in combos]
    x = np.arange(len(table))
    panels = (
        ("cte_rms", "cte", "RMS CTE (m)"),
        ("jerk_linear", "jerk_linear", "linear jerk eq. 15"),
        ("jerk_angular", "jerk_angular", "angular jerk eq. 15"),
        ("traversal_time", "traversal_time", "traversal time (s)"),
    )
    with saved_figure(path, figsize=(12, 6)) as fig:
        axes = fig.subplots(2, 2).ravel()
        for ax, (ours, theirs, title) in zip(axes, panels, strict=True):
            ax.bar(x - 0.2, [r[ours] for r in table], 0.4, label="ours")
            ax.bar(x + 0.2, [getattr(paper.TABLE1[c], theirs) for c in combos], 0.4, label="paper")
            ax.set(title=title, xticks=x, xticklabels=labels)
        axes[0].legend()
        fig.suptitle("Table I (R: adaptive resolution, T: turn correction, W: adaptive weights)")
    return path


def build_parser() -> Parser:
    """The options of ``mwnav table1``."""
    p = command_parser("table1", __doc__)
    p.add_argument(
        "--profile",
        choices=PROFILES,
        default="default",
        help="mwnav's navigator (default) or the authors' controller (paper)",
    )
    p.add_argument(
        "--method",
        choices=METHOD_NAMES,
        default=None,
        metavar="NAME",
        help="next-waypoint method: %(choices)s (default: auto, mwnav's; greedy with --profile "
        "paper)",
    )
    p.add_argument(
        "--max-time",
        type=float_range(0.0, MAX_MISSION_TIME, open_lo=True),
        default=600.0,
        help=f"simulated seconds per mission, > 0 and <= {MAX_MISSION_TIME:g} (default 600)",
    )
    p.add_argument(
        "--solver",
        choices=SOLVER_NAMES,
        default="ipopt",
        metavar="NAME",
        help="MPC solver: %(choices)s (default ipopt, the paper's)",
    )
    return add_run_arguments(p, worlds=10, out="results/table1")


def main(argv: list[str] | None = None) -> int:
    """``mwnav table1``: run (or resume); write tasks.csv, table1.csv, table1.md, table1.png."""
    parser = build_parser()
    args = parse_args(parser, argv)
    tasks = make_tasks(
        list(world_seeds(args)),
        method=args.method,
        max_time=args.max_time,
        solver=args.solver,
        profile=args.profile,
    )
    markdown_of = partial(markdown, profile=args.profile)
    return run_experiment(
        EXPERIMENT, args, argv, tasks, run_task, aggregate, markdown_of, plot, unit="missions"
    )

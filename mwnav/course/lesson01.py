"""Lesson 01's exercises: a cell's log-odds from one scan, the cells a ray crosses, blocked or free.

The three pieces of :mod:`mwnav.mapping.occupancy` and :class:`mwnav.mapping.KnownMap` the lesson
teaches:

- ``01.log_odds_update``: ``L <- clip(L + clip(l_hit h - l_free p, +-scan_cap), l_min, l_max)``;
- ``01.ray_samples``: the pass-through samples of one ray, every tenth of a cell from the sensor,
  stopping ``2 * hit_push`` short of the hit;
- ``01.blocked_after``: the hysteresis of blocking (``L >= block_at``) and freeing
  (``L <= clear_at``), with the task's cells never blocked.

Each reference is mwnav's own code (a thin adapter around it), so a student's answer that passes
reproduces what the known map does.
"""

from __future__ import annotations

import numpy as np

from mwnav.course.exercise import Exercise
from mwnav.mapping import KnownMap
from mwnav.mapping.occupancy import MapConfig, OccupancyGrid

__all__ = ["BLOCKED_AFTER", "LOG_ODDS_UPDATE", "RAY_SAMPLES"]


# --- 01.log_odds_update ------------------------------------------------------------------------
def reference_log_odds_update(L, hits, passes, config: MapConfig):
    """mwnav's update (the two lines of ``OccupancyGrid.integrate``), element by element."""
    change = config.l_hit * np.asarray(hits, float) - config.l_free * np.asarray(passes, float)
    delta = np.clip(change, -config.scan_cap, config.scan_cap)
    out = np.clip(np.asarray(L, float) + delta, config.l_min, config.l_max)
    return float(out) if out.ndim == 0 else out


LOG_ODDS_UPDATE = Exercise(
    "01.log_odds_update",
    "a cell's log-odds after one scan",
    points=2,
    reference=reference_log_odds_update,
)

# Wrong answers students write, each with the sentence that says where to look.
_LOG_ODDS_MISTAKES = (
    (
        lambda L, h, p, c: np.clip(L + c.l_hit * h - c.l_free * p, c.l_min, c.l_max),
        "that is the clamp to [l_min, l_max] without the per-scan cap: clip the scan's change "
        "to [-scan_cap, +scan_cap] before adding it to L",
    ),
    (
        lambda L, h, p, c: L + np.clip(c.l_hit * h - c.l_free * p, -c.scan_cap, c.scan_cap),
        "that is L plus the capped change without the final clamp: clip the new L to "
        "[l_min, l_max]",
    ),
    (
        lambda L, h, p, c: np.clip(L + c.l_hit * h - c.l_free * p, -c.scan_cap, c.scan_cap),
        "the scan's change is capped after adding it to L: cap the change, then add it and "
        "clamp L to [l_min, l_max]",
    ),
    (
        lambda L, h, p, c: np.clip(
            L + np.clip(c.l_hit * h + c.l_free * p, -c.scan_cap, c.scan_cap), c.l_min, c.l_max
        ),
        "pass-throughs must lower L (subtract l_free times their count), not raise it",
    ),
    (
        lambda L, h, p, c: np.clip(L + np.clip(h - p, -c.scan_cap, c.scan_cap), c.l_min, c.l_max),
        "hits and pass-throughs are counts: weigh them by config.l_hit and config.l_free",
    ),
)


def _compare_log_odds(update, what, L, hits, passes, config) -> str | None:
    got = update(L, hits, passes, config)
    want = reference_log_odds_update(L, hits, passes, config)
    try:
        got_a = np.asarray(got, dtype=float)
    except (TypeError, ValueError):
        return f"{what}: your function returned {got!r}, not numbers."
    if got_a.shape != np.shape(want):
        return (
            f"{what}: the result has shape {got_a.shape}, the inputs {np.shape(want)}: work "
            "element by element (np.clip does) and return one L per cell."
        )
    if np.allclose(got_a, want, rtol=1e-9, atol=1e-9, equal_nan=True):
        return None
    bad = np.flatnonzero(~np.isclose(got_a, want, rtol=1e-9, atol=1e-9).ravel())[0]
    pick = lambda a: np.ravel(np.broadcast_to(a, np.shape(want)))[bad]  # noqa: E731
    detail = (
        f"from L = {pick(L):g} with {pick(hits):g} hits and {pick(passes):g} pass-throughs, "
        f"L should become {pick(want):g}, yours is {pick(got_a):g}"
    )
    for mistake, hint in _LOG_ODDS_MISTAKES:
        with np.errstate(all="ignore"):
            wrong = np.asarray(mistake(np.asarray(L, float), np.asarray(hits, float),
                                       np.asarray(passes, float), config), dtype=float)  # fmt: skip
        if wrong.shape == got_a.shape and np.allclose(got_a, wrong, rtol=1e-9, atol=1e-9):
            return f"{what}: {detail}; {hint}."
    return f"{what}: {detail}; see the formula for Delta and L above the exercise."


@LOG_ODDS_UPDATE.case
def hits_only(update):
    """two hits on a cell at L = 0.5"""
    return _compare_log_odds(update, "two hits", 0.5, 2, 0, MapConfig())


@LOG_ODDS_UPDATE.case
def passes_only(update):
    """seven pass-throughs of a cell at L = 1"""
    return _compare_log_odds(update, "seven pass-throughs", 1.0, 0, 7, MapConfig())


@LOG_ODDS_UPDATE.case
def per_scan_cap(update):
    """one scan's change capped at scan_cap, both ways"""
    return _compare_log_odds(
        update, "the per-scan cap", np.array([0.0, 5.0]), np.array([10, 0]), np.array([0, 70]),
        MapConfig(),
    )  # fmt: skip


@LOG_ODDS_UPDATE.case
def clamps(update):
    """L clamped to [l_min, l_max]"""
    return _compare_log_odds(
        update, "the clamps", np.array([11.0, -3.5]), np.array([4, 0]), np.array([0, 20]),
        MapConfig(),
    )  # fmt: skip


@LOG_ODDS_UPDATE.case(core=True)
def random_cells_other_weights(update):
    """36 random cells with l_hit = 0.7, l_free = 0.25, scan_cap = 2.5, clamps [-3, 5]"""
    rng = np.random.default_rng(101)
    config = MapConfig(l_hit=0.7, l_free=0.25, scan_cap=2.5, l_min=-3.0, l_max=5.0)
    L = rng.uniform(-3, 5, (6, 6)).round(2)
    hits, passes = rng.integers(0, 6, (6, 6)), rng.integers(0, 16, (6, 6))
    return _compare_log_odds(update, "random cells, other weights", L, hits, passes, config)


@LOG_ODDS_UPDATE.case
def paper_rule(update):
    """the paper's rule: no cap, no clamps, hits only"""
    return _compare_log_odds(update, "MapConfig.paper()", 50.0, 3, 40, MapConfig.paper())


# --- 01.ray_samples ----------------------------------------------------------------------------
def reference_ray_samples(origin, hit, size: int, cell_size: float, hit_push: float) -> np.ndarray:
    """mwnav's pass-through samples (``OccupancyGrid.pass_throughs``) of one ray of weight 1."""
    grid = OccupancyGrid(size, cell_size, MapConfig(hit_push=hit_push))
    ox, oy = (float(v) for v in origin)
    dx, dy = np.array([float(hit[0]) - ox]), np.array([float(hit[1]) - oy])
    return grid.pass_throughs(ox, oy, dx, dy, np.hypot(dx, dy), None)


RAY_SAMPLES = Exercise(
    "01.ray_samples",
    "the cells a ray crosses, sampled",
    points=3,
    reference=reference_ray_samples,
)


def _describe_counts(counts: np.ndarray) -> str:
    cells = [(int(i), int(j)) for i, j in zip(*np.nonzero(counts), strict=True)]
    if not cells:
        return "no samples"
    return ", ".join(f"{c}: {counts[c]:g}" for c in cells[:6]) + (", ..." if len(cells) > 6 else "")


def _in_hit_cell(counts: np.ndarray, hit, cell_size: float) -> float:
    i, j = (int(np.floor(float(v) / cell_size)) for v in hit)
    inside = 0 <= i < counts.shape[0] and 0 <= j < counts.shape[1]
    return float(counts[i, j]) if inside else 0.0


def _compare_rays(ray_samples, what: str, rays, size: int, cell_size: float, hit_push: float):
    for origin, hit in rays:
        got = ray_samples(origin, hit, size, cell_size, hit_push)
        want = reference_ray_samples(origin, hit, size, cell_size, hit_push)
        try:
            got_a = np.asarray(got, dtype=float)
        except (TypeError, ValueError):
            return (
                f"{what}: your function returned {type(got).__name__}, not a {size} x {size} array."
            )
        if got_a.shape != want.shape:
            return (
                f"{what}: return a {size} x {size} array of counts (one per cell, [i, j]), "
                f"yours has shape {got_a.shape}."
            )
        if np.array_equal(got_a, want):
            continue
        ends = " to ".join("({:g}, {:g})".format(*map(float, p)) for p in (origin, hit))
        ray = f"the ray from {ends} (cell {cell_size:g} m, {size} x {size})"
        if np.array_equal(got_a, want.T):
            hint = "the array is transposed: index it [i, j] with i from x and j from y"
        elif got_a.sum() == want.sum() + 1 or got_a.sum() == want.sum() - 1:
            hint = (
                "one sample too many or too few: samples sit at t = (k + 1/2) * cell_size/10, "
                "k = 0, 1, ..., and stop while t < r - 2 * hit_push (strictly)"
            )
        elif _in_hit_cell(got_a, hit, cell_size) > _in_hit_cell(want, hit, cell_size):
            hint = "the ray stops 2 * hit_push short of the hit: the hit's own cell is not crossed"
        elif got_a.sum() > want.sum():
            hint = (
                "too many samples: the step is a tenth of a cell (cell_size / 10), and samples "
                "off the grid are dropped (a negative index would count in the last row)"
            )
        else:
            hint = (
                "too few samples: the step is a tenth of a cell, from the sensor on, "
                "up to r - 2 * hit_push"
            )
        return (
            f"{what}: for {ray} the samples should be {{{_describe_counts(want)}}}, yours are "
            f"{{{_describe_counts(got_a)}}}: {hint}."
        )
    return None


@RAY_SAMPLES.case
def along_x(ray_samples):
    """a ray east along a row, from a cell centre to a face"""
    return _compare_rays(ray_samples, "a ray along +x", [((0.5, 1.5), (4.0, 1.5))], 5, 1.0, 0.05)


@RAY_SAMPLES.case
def along_minus_y(ray_samples):
    """a ray south down a column"""
    return _compare_rays(ray_samples, "a ray along -y", [((2.3, 4.5), (2.3, 1.0))], 5, 1.0, 0.05)


@RAY_SAMPLES.case(core=True)
def random_rays_half_metre_cells(ray_samples):
    """eight random rays on an 8 x 8 grid of 0.5 m cells"""
    rng = np.random.default_rng(7)
    rays = [(tuple(rng.uniform(0.2, 3.8, 2).round(3)), tuple(rng.uniform(0.2, 3.8, 2).round(3)))
            for _ in range(8)]  # fmt: skip
    return _compare_rays(ray_samples, "random rays, 0.5 m cells", rays, 8, 0.5, 0.05)


@RAY_SAMPLES.case
def leaving_the_grid(ray_samples):
    """rays whose hits lie off the grid (the walls)"""
    rays = [((1.2, 1.3), (-0.5, 2.0)), ((0.4, 2.6), (3.6, -0.7)), ((2.5, 0.5), (2.5, 3.4))]
    return _compare_rays(ray_samples, "rays leaving the grid", rays, 3, 1.0, 0.05)


@RAY_SAMPLES.case
def longer_push(ray_samples):
    """hit_push = 0.2 m, random rays on a 6 x 6 grid"""
    rng = np.random.default_rng(11)
    rays = [(tuple(rng.uniform(0.1, 5.9, 2).round(3)), tuple(rng.uniform(0.1, 5.9, 2).round(3)))
            for _ in range(6)]  # fmt: skip
    return _compare_rays(ray_samples, "hit_push = 0.2 m", rays, 6, 1.0, 0.2)


@RAY_SAMPLES.case
def no_push(ray_samples):
    """hit_push = 0: the samples run up to the hit itself"""
    rng = np.random.default_rng(13)
    rays = [
        (tuple(rng.uniform(0.1, 3.9, 2).round(3)), tuple(rng.uniform(0.1, 3.9, 2).round(3)))
        for _ in range(8)
    ]
    return _compare_rays(ray_samples, "hit_push = 0", rays, 4, 1.0, 0.0)


@RAY_SAMPLES.case
def short_rays(ray_samples):
    """a hit at the sensor itself, and one closer than 2 * hit_push"""
    rays = [((1.5, 1.5), (1.5, 1.5)), ((1.5, 1.5), (1.58, 1.5))]
    return _compare_rays(ray_samples, "very short rays", rays, 3, 1.0, 0.05)


# --- 01.blocked_after --------------------------------------------------------------------------
def reference_blocked_after(
    L: float, was_blocked: bool, protected: bool, config: MapConfig
) -> bool:
    """mwnav's decision: a 2 x 2 ``KnownMap`` with cell (0, 0) in that state, after a scan."""
    m = KnownMap(2, config=config)
    if was_blocked:
        m.block([(0, 0)])
    m.evidence.log_odds[0, 0] = float(L)
    # The robot's own cell is protected like the task's cells (and may have been blocked before).
    m.update((1.5, 1.5), [], [], robot_cell=(0, 0) if protected else (1, 1))
    return (0, 0) in m.blocked


BLOCKED_AFTER = Exercise(
    "01.blocked_after",
    "a cell's blocked/free decision from its evidence",
    points=2,
    reference=reference_blocked_after,
)


def _compare_decisions(blocked_after, what: str, rows, config: MapConfig) -> str | None:
    for L, was, protected in rows:
        got = blocked_after(L, was, protected, config)
        want = reference_blocked_after(L, was, protected, config)
        if not isinstance(got, bool | np.bool_):
            return f"{what}: return True or False, yours returned {got!r}."
        if bool(got) == want:
            continue
        state = "blocked" if was else "free"
        where = (
            f"a {'protected ' if protected else ''}{state} cell with L = {L:g} "
            f"(block_at = {config.block_at:g}, clear_at = {config.clear_at:g})"
        )
        if protected:
            hint = "a protected cell (the robot's, or the task's) is never blocked"
        elif was and L == config.clear_at:
            hint = "a blocked cell is freed when L <= clear_at, equality included"
        elif not was and L == config.block_at:
            hint = "a free cell is blocked when L >= block_at, equality included"
        elif config.clear_at < L < config.block_at:
            hint = "between clear_at and block_at a cell keeps the state it had (hysteresis)"
        else:
            hint = "compare L with block_at for a free cell and with clear_at for a blocked one"
        should = "stay blocked" if want and was else "be blocked" if want else "be free"
        return f"{what}: {where} should {should} after the scan, yours says {bool(got)}: {hint}."
    return None


@BLOCKED_AFTER.case
def hysteresis_band(blocked_after):
    """L between clear_at and block_at"""
    rows = [(1.5, True, False), (1.5, False, False), (2.9, False, False), (0.1, True, False)]
    return _compare_decisions(blocked_after, "inside the band", rows, MapConfig())


@BLOCKED_AFTER.case
def exactly_at_block_at(blocked_after):
    """L exactly at block_at"""
    return _compare_decisions(blocked_after, "at block_at", [(3.0, False, False)], MapConfig())


@BLOCKED_AFTER.case
def exactly_at_clear_at(blocked_after):
    """L exactly at clear_at"""
    return _compare_decisions(blocked_after, "at clear_at", [(0.0, True, False)], MapConfig())


@BLOCKED_AFTER.case
def protected_cells(blocked_after):
    """protected cells with high evidence"""
    rows = [(12.0, False, True), (8.0, True, True)]
    return _compare_decisions(blocked_after, "protected cells", rows, MapConfig())


@BLOCKED_AFTER.case
def other_thresholds(blocked_after):
    """block_at = 5, clear_at = -1"""
    config = MapConfig(block_at=5.0, clear_at=-1.0)
    rows = [(4.0, False, False), (5.0, False, False), (-0.5, True, False), (-1.0, True, False),
            (6.0, True, False), (-2.0, False, False)]  # fmt: skip
    return _compare_decisions(blocked_after, "block_at = 5, clear_at = -1", rows, config)


@BLOCKED_AFTER.case(core=True)
def random_states(blocked_after):
    """60 random cells and thresholds"""
    rng = np.random.default_rng(5)
    for _ in range(6):
        clear = round(float(rng.uniform(-2, 1)), 1)
        config = MapConfig(clear_at=clear, block_at=clear + round(float(rng.uniform(0.5, 4)), 1))
        rows = [
            (round(float(rng.uniform(-4, 8)), 1), bool(rng.integers(2)), bool(rng.random() < 0.2))
            for _ in range(10)
        ]
        verdict = _compare_decisions(blocked_after, "random cells", rows, config)
        if verdict:
            return verdict
    return None

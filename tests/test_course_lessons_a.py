"""The exercises of lessons 01-03: each reference passes its own cases, and wrong answers that
students write get the sentence that says where to look (never a traceback)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from mwnav.course import exercises, run_check
from mwnav.mapping import KnownMap
from mwnav.mapping.occupancy import MapConfig, OccupancyGrid
from mwnav.ordering.permutations import sample_ranks, unrank

LESSONS = ("01", "02", "03")


def feedback(exercise_id: str, answer) -> str:
    result = run_check(exercise_id, answer, own_work=False)
    assert not result.passed, f"{exercise_id}: a wrong answer passed every case"
    text = " ".join(result.feedback)
    assert "Traceback" not in text
    return text


def test_three_exercises_per_lesson():
    ids = [e.id for e in exercises(list(LESSONS))]
    for lesson in LESSONS:
        assert sum(i.startswith(lesson + ".") for i in ids) >= 3, lesson
    assert all(len(e.cases) >= 4 for e in exercises(list(LESSONS)))


@pytest.mark.parametrize("ex", exercises(list(LESSONS)), ids=lambda e: e.id)
def test_reference_passes_its_own_cases(ex):
    result = run_check(ex.id, ex.reference, own_work=False)
    assert result.passed, result.feedback
    assert result.score == ex.points


@pytest.mark.parametrize("ex", exercises(list(LESSONS)), ids=lambda e: e.id)
def test_not_done_yet_scores_zero(ex):
    def stub(*args):
        raise NotImplementedError(f"Exercise {ex.id}: write your code here")

    result = run_check(ex.id, stub, own_work=False)
    assert result.score == 0 and "not done yet" in result.feedback[0]


# --- the references are mwnav's own behaviour -------------------------------------------------
def test_log_odds_and_ray_samples_rebuild_a_scan():
    """The two references reproduce OccupancyGrid.integrate on a fan of rays."""
    from mwnav.course.lesson01 import reference_log_odds_update, reference_ray_samples

    config = MapConfig()
    grid = OccupancyGrid(6, 1.0, config)
    origin = (0.7, 2.4)
    angles = np.linspace(-1.2, 1.2, 300)  # a few cells get more hits than scan_cap
    hx, hy = origin[0] + 3.3 * np.cos(angles), origin[1] + 3.3 * np.sin(angles)
    grid.integrate(origin, hx, hy)
    passes = sum(
        reference_ray_samples(origin, (x, y), 6, 1.0, config.hit_push)
        for x, y in zip(hx, hy, strict=True)
    )
    rebuilt = reference_log_odds_update(np.zeros((6, 6)), grid.hits, passes, config)
    assert np.allclose(rebuilt, grid.log_odds)
    assert grid.hits.max() > config.scan_cap and np.abs(grid.log_odds).max() == config.scan_cap


def test_blocked_after_follows_known_map():
    from mwnav.course.lesson01 import reference_blocked_after

    m = KnownMap(3)
    ys = np.linspace(1.05, 1.95, 10)
    m.update((0.5, 1.5), np.ones(10), ys, robot_cell=(0, 1))
    config = m.config
    assert (1, 1) in m.blocked
    assert reference_blocked_after(float(m.log_odds[1, 1]), False, False, config)
    assert not reference_blocked_after(12.0, False, True, config)


# --- wrong answers get the sentence that says where to look -----------------------------------
def test_log_odds_mistakes():
    no_cap = feedback(
        "01.log_odds_update",
        lambda L, h, p, c: np.clip(L + c.l_hit * h - c.l_free * p, c.l_min, c.l_max),
    )
    assert "without the per-scan cap" in no_cap and "should become 6, yours is 10" in no_cap
    wrong_sign = feedback(
        "01.log_odds_update",
        lambda L, h, p, c: np.clip(
            L + np.clip(c.l_hit * h + c.l_free * p, -c.scan_cap, c.scan_cap), c.l_min, c.l_max
        ),
    )
    assert "must lower L" in wrong_sign


def _ray(origin, hit, size, cell_size, hit_push, *, transpose=False, bound=True, short=True):
    counts = np.zeros((size, size))
    dx, dy = hit[0] - origin[0], hit[1] - origin[1]
    r, step = math.hypot(dx, dy), cell_size / 10
    for k in range(math.ceil(r / step)):
        t = (k + 0.5) * step
        if t >= r - (2 * hit_push if short else 0):
            break
        i = math.floor((origin[0] + dx * t / r) / cell_size)
        j = math.floor((origin[1] + dy * t / r) / cell_size)
        if not bound or (0 <= i < size and 0 <= j < size):
            counts[(j, i) if transpose else (i, j)] += 1
    return counts


def test_ray_samples_mistakes():
    assert run_check("01.ray_samples", _ray, own_work=False).passed
    assert "transposed" in feedback("01.ray_samples", lambda *a: _ray(*a, transpose=True))
    assert "negative index" in feedback("01.ray_samples", lambda *a: _ray(*a, bound=False))
    assert "2 * hit_push short" in feedback("01.ray_samples", lambda *a: _ray(*a, short=False))


def test_blocked_after_mistakes():
    strict = feedback(
        "01.blocked_after",
        lambda L, was, prot, c: not prot and (L > c.clear_at if was else L > c.block_at),
    )
    assert "a free cell with L = 3" in strict and "equality included" in strict
    no_memory = feedback("01.blocked_after", lambda L, was, prot, c: not prot and L >= c.block_at)
    assert "keeps the state it had" in no_memory


def test_tour_cost_mistakes():
    def manhattan(start, order):
        path = [start, *order]
        return sum(abs(a[0] - b[0]) + abs(a[1] - b[1]) for a, b in itertools.pairwise(path))

    text = feedback("02.tour_cost", manhattan)
    assert "should be 5 m, yours is 7: that is |dx| + |dy|" in text

    def closed(start, order):
        path = [start, *order, start]
        return sum(math.dist(a, b) for a, b in itertools.pairwise(path))

    assert "does not return to the start" in feedback("02.tour_cost", closed)


def _greedy(start, waypoints, goal, *, manhattan=False, ties_last=False, from_start=False):
    here, left, order = start, list(waypoints), []
    while left:
        origin = start if from_start else here

        def d(w, origin=origin):
            if manhattan:
                return abs(origin[0] - w[0]) + abs(origin[1] - w[1])
            return math.dist(origin, w)

        best = left[0]
        for w in left[1:]:
            if d(w) <= d(best) if ties_last else d(w) < d(best):
                best = w
        left.remove(best)
        order.append(best)
        here = best
    return [*order, goal]


def test_greedy_mistakes():
    assert run_check("02.greedy_order", _greedy, own_work=False).passed
    assert "eq. 1 uses the straight line" in feedback(
        "02.greedy_order", lambda *a: _greedy(*a, manhattan=True)
    )
    assert "listed first" in feedback("02.greedy_order", lambda *a: _greedy(*a, ties_last=True))
    assert "not from the start" in feedback(
        "02.greedy_order", lambda *a: _greedy(*a, from_start=True)
    )
    assert "end with the goal" in feedback("02.greedy_order", lambda *a: _greedy(*a)[:-1])


def _probabilistic(start, wps, goal, gamma, seed, *, multiply=False, zero=False, floor=False):
    n = len(wps)
    k = math.factorial(n) * gamma if multiply else math.factorial(n) / gamma
    k = int(k) if multiply or floor else math.ceil(k)
    min_cost, best = (0.0 if zero else math.inf), None
    for ranks in sample_ranks(math.factorial(n), k, seed):
        for perm in unrank(ranks, n):
            path = [start, *(wps[i] for i in perm), goal]
            cost = sum(math.dist(a, b) for a, b in itertools.pairwise(path))
            if cost < min_cost:
                min_cost, best = cost, path[1:]
    return best, min_cost, k


def test_probabilistic_mistakes():
    assert run_check("02.probabilistic_order", _probabilistic, own_work=False).passed
    multiplied = feedback("02.probabilistic_order", lambda *a: _probabilistic(*a, multiply=True))
    assert "gamma divides" in multiplied
    zero = feedback("02.probabilistic_order", lambda *a: _probabilistic(*a, zero=True))
    assert "min_cost must start at +inf" in zero
    floor = feedback("02.probabilistic_order", lambda *a: _probabilistic(*a, floor=True))
    assert "round n!/gamma up" in floor

    def listing(*args):
        everything = list(itertools.permutations(range(len(args[1]))))
        assert everything
        return _probabilistic(*args)

    assert "do not list all n! orders" in feedback("02.probabilistic_order", listing)


def _points(cells, r, s, *, last=True, corner=False):
    c = (np.asarray(cells, dtype=float) + (0.0 if corner else 0.5)) * s
    pts = [c[k] + q / (r + 1) * (c[k + 1] - c[k]) for k in range(len(c) - 1) for q in range(r + 1)]
    return np.array([*pts, c[-1]] if last else pts).reshape(-1, 2)


def test_path_points_mistakes():
    assert run_check("03.path_points", _points, own_work=False).passed
    assert "closes the path" in feedback("03.path_points", lambda *a: _points(*a, last=False))
    assert "cell centres" in feedback("03.path_points", lambda *a: _points(*a, corner=True))


def test_segment_resolutions_mistakes():
    def leaving_only(cells, turn, straight):
        steps = [(b[0] - a[0], b[1] - a[1]) for a, b in itertools.pairwise(cells)]
        turning = [False] + [steps[k - 1] != steps[k] for k in range(1, len(steps))]
        return [turn if turning[k] else straight for k in range(len(steps))]

    assert "enters the turning cell" in feedback("03.segment_resolutions", leaving_only)


def test_unwrap_yaw_mistakes():
    assert "[0, 2 pi)" in feedback("03.unwrap_yaw", lambda y: np.mod(y, 2 * np.pi))

    def one_turn_at_most(yaws):  # not cumulative: each yaw moved against its raw neighbour
        out = [yaws[0]]
        for k in range(1, len(yaws)):
            out.append(yaws[k] - 2 * math.pi * round((yaws[k] - yaws[k - 1]) / (2 * math.pi)))
        return out

    assert "more than pi" in feedback("03.unwrap_yaw", one_turn_at_most)

    def from_outputs(yaws):  # steps measured from the output: a U-turn flips its sign
        out = [yaws[0]]
        for yaw in yaws[1:]:
            step = yaw - out[-1]
            out.append(
                yaw - 2 * math.pi * round(step / (2 * math.pi)) if abs(step) > math.pi else yaw
            )
        return out

    assert "U-turn" in feedback("03.unwrap_yaw", from_outputs)


def test_a_crash_is_feedback_not_a_traceback():
    text = feedback("03.unwrap_yaw", lambda yaws: [yaws[0] / 0])
    assert "raised ZeroDivisionError" in text

"""mwnav.ordering.held_karp: orders against brute force and the textbook recurrence, layouts,
precisions, ties, inf, reuse."""

from __future__ import annotations

import itertools
import math
import tracemalloc

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mwnav import ordering
from mwnav.ordering import blocked, problem
from mwnav.ordering import held_karp as hk
from mwnav.ordering import held_karp_textbook as textbook
from mwnav.ordering.held_karp import SolveStats
from mwnav.ordering.tables import Tables, buffer_size


def brute_force(first, inner, last, tol=1e-9):
    """The lexicographically first order whose total (summed start to goal) ties the minimum."""
    n = len(last)
    totals = []
    for perm in itertools.permutations(range(n)):
        total = float(first[perm[0]])
        for a, b in itertools.pairwise(perm):
            total += float(inner[a, b])
        totals.append((total + float(last[perm[-1]]), list(perm)))
    low = min(total for total, _ in totals)
    limit = low + tol * max(1.0, abs(low)) if low < math.inf else math.inf
    return next(perm for total, perm in totals if total <= limit)


def costs(n, seed, kind, inf_share=0.0):
    """(first, inner, last) of ``n`` waypoints: grid distances or small multiples (many ties)."""
    rng = np.random.default_rng(seed)
    if kind == "euclidean":  # distinct cells of a 6 x 6 grid, start and goal among them
        cells = rng.choice(36, n + 2, replace=False)
        pts = np.stack([cells // 6, cells % 6], axis=1).astype(float)
        matrix = np.hypot(*(pts[:, None, :] - pts[None, :, :]).transpose(2, 0, 1))
    else:  # "perturbed": near ties below float32's resolution, far above the tie tolerance
        unit = {"integer": 1.0, "tenths": 0.1, "thirds": 1 / 3, "perturbed": 1.0}[kind]
        matrix = unit * rng.integers(1, 4, size=(n + 2, n + 2))
        if kind == "perturbed":
            matrix += 1e-6 * rng.random(matrix.shape)
    matrix[rng.random(matrix.shape) < inf_share] = math.inf
    return matrix[0, 1:-1], matrix[1:-1, 1:-1], matrix[1:-1, -1]


def reference_values(inner, last):
    """g[a, S] by the recurrence in plain Python (float64, the module's summation order)."""
    n, g = len(last), {}
    for size in range(1, n + 1):
        for members in itertools.combinations(range(n), size):
            mask = sum(1 << a for a in members)
            for a in members:
                rest = mask ^ (1 << a)
                g[a, mask] = (
                    min(inner[a, b] + g[b, rest] for b in members if b != a) if rest else last[a]
                )
    return g


@given(
    n=st.integers(0, 7),
    seed=st.integers(0, 2**32 - 1),
    kind=st.sampled_from(["euclidean", "integer", "tenths", "thirds", "perturbed"]),
    inf_share=st.sampled_from([0.0, 0.3]),
    precision=st.sampled_from(["single", "double", "auto"]),
    low_bits=st.sampled_from([None, 0, 1, 2, 5]),
)
@settings(max_examples=200, deadline=None)
def test_solve_is_the_first_optimal_order(n, seed, kind, inf_share, precision, low_bits):
    first, inner, last = costs(n, seed, kind, inf_share)
    order = hk.solve(first, inner, last, precision=precision, low_bits=low_bits)
    assert (
        order
        == (brute_force(first, inner, last) if n else [])
        == textbook.solve(first, inner, last)
    )


def total(first, inner, last, order):
    """The order's cost, summed from the start to the goal."""
    if not order:
        return 0.0
    legs = [first[order[0]], *(inner[a, b] for a, b in itertools.pairwise(order)), last[order[-1]]]
    return math.fsum(float(c) for c in legs)


@given(
    n=st.integers(1, 10),
    seed=st.integers(0, 2**32 - 1),
    kind=st.sampled_from(["euclidean", "integer", "tenths", "thirds", "perturbed"]),
    inf_share=st.sampled_from([0.0, 0.1, 0.4]),
    precision=st.sampled_from(["single", "double", "auto"]),
)
@settings(max_examples=60, deadline=None)
def test_the_tuned_solver_costs_what_the_textbook_recurrence_costs(
    n, seed, kind, inf_share, precision
):
    # Random instances up to 10 waypoints, where brute force is too slow: the same optimum
    # (costs compared: near-ties summed in another order may be broken differently).
    first, inner, last = costs(n, seed, kind, inf_share)
    tuned, plain = (
        hk.solve(first, inner, last, precision=precision),
        textbook.solve(first, inner, last),
    )
    assert sorted(tuned) == sorted(plain) == list(range(n))
    want = total(first, inner, last, plain)
    assert total(first, inner, last, tuned) == pytest.approx(want, rel=1e-9, abs=1e-12) or (
        math.isinf(want) and math.isinf(total(first, inner, last, tuned))
    )


@pytest.mark.parametrize("symmetric", [False, True])  # symmetric: weights mirrored, not gathered
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_every_layout_stores_the_same_values(dtype, symmetric):
    n = 8
    first, inner, last = costs(n, 4, "thirds", inf_share=0.2)
    if symmetric:
        inner = np.minimum(inner, inner.T)
    expected = reference_values(inner.astype(dtype), last.astype(dtype))
    for low_bits in [0, 1, 3, 5, 7, 8]:
        table = Tables(inner, last, range(n), dtype, low_bits)
        for mask in range(1, 1 << n):
            column = table.values(mask)
            for a in range(n):
                assert column[a] == expected.get((a, mask), math.inf), (low_bits, a, mask)


@pytest.mark.parametrize("kind", ["perturbed", "euclidean", "thirds"])
def test_refined_values_are_the_float64_values(kind):
    # Recomputed along the states the float32 table cannot rule out: exactly the float64 DP.
    for seed in range(3):
        first, inner, last = costs(8, seed, kind, inf_share=0.1)
        refine = hk.Refine(inner, last, Tables(inner, last, range(8), np.float32, 3), 10**6)
        for (a, mask), value in reference_values(inner, last).items():
            assert refine(a, mask) == value, (a, mask)


def test_values_of_a_subset_table_use_global_indices():
    first, inner, last = costs(6, 9, "euclidean")
    nodes = [1, 3, 4, 5]
    sub = Tables(inner, last, nodes, np.float64, 2)
    full = reference_values(inner[np.ix_(nodes, nodes)], last[nodes])
    for local in range(1, 16):
        mask = sum(1 << nodes[i] for i in range(4) if local >> i & 1)
        column = sub.values(mask)
        assert [column[a] for a in nodes] == [full.get((i, local), math.inf) for i in range(4)]


def test_exact_ties_in_single_precision_are_decided_in_double():
    # Grid distances tie exactly (mirror images) but are not exact in float32.
    start, goal = (0, 2), (8, 2)
    waypoints = [(2, 3), (2, 1), (4, 3), (4, 1), (6, 3), (6, 1)]
    nodes, matrix = problem.problem(start, waypoints, goal, "euclidean")
    args = matrix[0, 1:-1], matrix[1:-1, 1:-1], matrix[1:-1, -1]
    stats = SolveStats()
    single = hk.solve(*args, precision="single", stats=stats)
    assert stats.tables == ["float32"] and stats.refined > 0, "the tie was not decided in float64"
    assert single == hk.solve(*args, precision="double") == brute_force(*args)
    assert single == textbook.solve(*args)


def test_too_many_near_ties_fall_back_to_a_double_table():
    stats = SolveStats()
    first, inner, last = np.full(7, 0.1), np.full((7, 7), 0.1), np.full(7, 0.1)
    assert hk.solve(first, inner, last, precision="single", stats=stats) == list(range(7))
    assert stats.tables == ["float32", "float64"]  # all tie: too many states to refine
    first, inner, last = costs(7, 3, "thirds")
    stats = SolveStats()
    order = hk.solve(first, inner, last, precision="single", refine_budget=0, stats=stats)
    assert stats.tables == ["float32", "float64"] and stats.refined == 0  # over budget at once
    assert order == brute_force(first, inner, last)
    with pytest.raises(ValueError, match="refine_budget must be an int >= 0"):
        hk.solve(first, inner, last, refine_budget=-1)


def test_integer_costs_need_no_refinement():
    first, inner, last = costs(7, 11, "integer")
    stats = SolveStats()
    order = hk.solve(first, inner, last, precision="single", stats=stats)
    assert stats.tables == ["float32"] and stats.refined == 0
    assert order == brute_force(first, inner, last)


@pytest.mark.parametrize("scale", [-1.0, 1e31, 1e-31], ids=["negative", "huge", "tiny"])
def test_costs_float32_cannot_bound_use_float64(scale):
    first, inner, last = costs(6, 5, "euclidean")
    inner = inner.copy()
    inner[0, 1] = scale * inner[0, 1]
    stats = SolveStats()
    order = hk.solve(first, inner, last, precision="single", stats=stats)
    assert stats.tables == ["float64"] and order == brute_force(first, inner, last)


def test_inf_everywhere_and_tiny_instances():
    assert hk.solve([], np.zeros((0, 0)), []) == []
    assert hk.solve([2.0], [[0.0]], [3.0]) == [0]
    nowhere = np.full(11, math.inf), np.full((11, 11), math.inf), np.full(11, math.inf)
    assert hk.solve(*nowhere) == list(range(11))  # float32 path: every order ties at inf
    # One finite order: 2 -> 0 -> 1, found through the blocked layout too.
    first, inner, last = np.array([9, 9, 1.0]), np.full((3, 3), math.inf), np.array([9, 1, 9.0])
    inner[2, 0] = inner[0, 1] = 1.0
    for low_bits in [0, 1, 3]:
        assert hk.solve(first, inner, last, low_bits=low_bits) == [2, 0, 1]


def test_large_instances_agree_across_layouts_and_precisions():
    rng = np.random.default_rng(18)
    cells = [(int(c // 10), int(c % 10)) for c in rng.choice(100, 20, replace=False)]
    nodes, matrix = problem.problem(cells[0], cells[2:], cells[1], "euclidean")
    args = matrix[0, 1:-1], matrix[1:-1, 1:-1], matrix[1:-1, -1]  # 18 waypoints
    default = hk.solve(*args)  # float32, blocks of 4 low bits
    assert default == hk.solve(*args, low_bits=18)  # float32, one dense block
    assert default == hk.solve(*args, precision="double", low_bits=11)
    full = [0, *(a + 1 for a in default), 19]
    assert problem.path_cost(matrix, full) <= ordering.greedy(cells[0], cells[2:], cells[1]).cost


def test_twenty_waypoints_stay_far_below_half_a_gigabyte():
    rng = np.random.default_rng(20)
    cells = [(int(c // 10), int(c % 10)) for c in rng.choice(100, 22, replace=False)]
    hk.solve(np.ones(20), np.ones((20, 20)), np.ones(20))  # caches filled outside the trace
    tracemalloc.start()
    try:
        result = ordering.exact(cells[0], cells[2:], cells[1])
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 200e6, peak  # float32 layers of about 17 M entries, plus one layer's work
    assert result.cost <= ordering.greedy(cells[0], cells[2:], cells[1]).cost


@pytest.mark.parametrize(
    ("args", "kwargs", "message"),
    [
        (([1.0], [[0.0, 1.0]], [1.0]), {}, r"give n, \(n, n\), n costs"),
        (([1.0, math.nan], np.ones((2, 2)), [1.0, 1.0]), {}, "nan or -inf"),
        (([1.0, 1.0], -np.full((2, 2), math.inf), [1.0, 1.0]), {}, "nan or -inf"),
        (([1.0], [[0.0]], [1.0]), {"precision": "half"}, "precision must be"),
        (([1.0], [[0.0]], [1.0]), {"low_bits": -1}, "low_bits must be"),
        (([1.0], [[0.0]], [1.0]), {"low_bits": 2.0}, "low_bits must be"),
    ],
)
def test_bad_arguments(args, kwargs, message):
    with pytest.raises(ValueError, match=message):
        hk.solve(*args, **kwargs)


@pytest.mark.parametrize("n", [12, 17])  # dense and blocked layouts, both with long rows
def test_numpy_buffer_size_is_restored(n):
    first, inner, last = costs(n, 2, "euclidean")
    before = np.getbufsize()
    try:
        np.setbufsize(4096)  # not numpy's default, nor what the table build uses
        hk.solve(first, inner, last)
        assert np.getbufsize() == 4096
    finally:
        np.setbufsize(before)


def test_numpy_buffer_size_is_restored_after_an_error():
    # The table build changes the buffer size inside buffer_size(): restored on an error too.
    before = np.getbufsize()
    with pytest.raises(MemoryError), buffer_size():
        np.setbufsize(256)
        raise MemoryError("no room")
    assert np.getbufsize() == before
    with buffer_size():  # and without an error
        np.setbufsize(256)
    assert np.getbufsize() == before


@given(
    n=st.integers(1, 8),
    seed=st.integers(0, 2**32 - 1),
    kind=st.sampled_from(["euclidean", "integer", "thirds", "perturbed"]),
    precision=st.sampled_from(["single", "double"]),
)
@settings(max_examples=80, deadline=None)
def test_walk_from_any_start_over_any_subset_is_solve(n, seed, kind, precision):
    first, inner, last = costs(n, seed, kind, inf_share=0.1)
    table = hk.build(inner, last, precision=precision)
    rng = np.random.default_rng(seed)
    for _ in range(3):
        subset = sorted(rng.choice(n, int(rng.integers(1, n + 1)), replace=False).tolist())
        start = rng.random(n) * 3
        expected = hk.solve(start[subset], inner[np.ix_(subset, subset)], last[subset])
        assert hk.walk(table, start, subset) == [subset[a] for a in expected]
        assert brute_force(start[subset], inner[np.ix_(subset, subset)], last[subset]) == expected
        assert (
            textbook.solve(start[subset], inner[np.ix_(subset, subset)], last[subset]) == expected
        )


def test_walk_checks_its_arguments():
    table = hk.build(np.ones((3, 3)), np.ones(3))
    with pytest.raises(ValueError, match="give 3 costs"):
        hk.walk(table, np.ones(2))
    with pytest.raises(ValueError, match=r"subset \[0, 5\]"):
        hk.walk(table, np.ones(3), [0, 5])
    with pytest.raises(ValueError, match="nan"):
        hk.walk(table, np.array([1.0, math.nan, 1.0]))
    with pytest.raises(ValueError, match=r"give \(n, n\) and n costs"):
        hk.build(np.ones((3, 2)), np.ones(3))
    assert hk.walk(table, np.array([-1.0, 0.0, 0.0])) == [0, 1, 2]  # negative: float64
    single, stats = hk.build(np.ones((3, 3)), np.ones(3), precision="single"), SolveStats()
    assert hk.walk(single, np.array([-1.0, 0.0, 0.0]), stats=stats) == [0, 1, 2]
    assert stats.tables == ["float64"]  # float32 cannot bound negative sums: a new table
    assert hk.walk(single, np.ones(3), stats=stats) == [0, 1, 2] and stats.tables == ["float64"]


def test_layout_indices_are_kept_within_their_byte_limit():
    cache = blocked.IndexCache(limit=4000)
    made = []

    def make(size):
        made.append(size)
        return np.zeros(size, dtype=np.intp)  # 8 bytes an entry

    for key in range(6):
        cache.get(("a", key), lambda: make(100))  # 800 bytes each: the sixth pushes one out
    assert cache.used <= 4000 and ("a", 0) not in cache.items and ("a", 5) in cache.items
    assert cache.get(("a", 5), lambda: make(100)).shape == (100,) and len(made) == 6  # reused
    cache.get("big", lambda: make(600))  # over the whole limit: made, never kept
    assert "big" not in cache.items
    with pytest.raises(ValueError):
        cache.get(("a", 5), lambda: make(1))[0] = 1  # read-only: shared between builds


def test_a_prefix_of_the_waypoints_is_a_table_of_its_own():
    first, inner, last = costs(12, 3, "euclidean")
    sub = Tables(inner, last, [0, 1, 2], np.float64, 2)
    assert len(sub.layers) == 4  # three waypoints, not twelve
    full = reference_values(inner[:3, :3], last[:3])
    assert sub.values(0b101) == [full[0, 0b101], math.inf, full[2, 0b101]]


def test_a_layout_too_wide_for_its_indices_is_refused():
    first, inner, last = costs(20, 1, "euclidean")  # 20 waypoints: 0 low bits means 20 high
    with pytest.raises(ValueError, match="low_bits=0 at 20 waypoints .* from 2 to 18"):
        hk.solve(first, inner, last, low_bits=0)
    small = costs(6, 1, "euclidean")
    assert hk.solve(*small, low_bits=np.int64(2)) == hk.solve(*small)  # numpy ints are ints


def test_layouts_whose_indices_outgrow_the_cache_keep_none():
    lay = blocked.plan(5, 16)  # 21 waypoints
    assert lay.index_bytes > blocked.INDICES.limit >= blocked.plan(5, 15).index_bytes
    first, inner, last = costs(21, 2, "euclidean")
    assert hk.default_low_bits(21) == 5
    hk.solve(first, inner, last)
    assert not any(key[1:3] == (5, 16) for key in blocked.INDICES.items if key[0] != "low")

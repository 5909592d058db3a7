"""mwnav.ordering.permutations: distinct, uniform, reproducible samples; ranks decode exactly."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy import stats

from mwnav import ordering
from mwnav.ordering.permutations import MAX_N, sample_orders, sample_ranks, sample_size, unrank


def lehmer_rank(order) -> int:
    """Lexicographic rank of an order of range(n), the slow obvious way."""
    left, rank = sorted(order), 0
    for x in order:
        rank = rank * len(left) + left.index(x)
        left.remove(x)
    return rank


def drawn(n: int, gamma: float, rng) -> tuple[np.ndarray, np.ndarray]:
    blocks = list(sample_orders(n, gamma, rng))
    return np.concatenate([r for r, _ in blocks]), np.concatenate([o for _, o in blocks])


@pytest.mark.parametrize(
    ("n", "gamma"), [(1, 1), (3, 1), (4, 4), (5, 7.5), (6, 2.5), (7, 1000), (8, 1), (8, 2)]
)
def test_exactly_ceil_share_of_distinct_orders(n, gamma):
    ranks, orders = drawn(n, gamma, rng=n)
    expected = max(1, math.ceil(math.factorial(n) / gamma))
    assert sample_size(n, gamma) == expected == len(ranks) == len(orders)
    assert orders.shape == (expected, n) and orders.dtype == np.intp
    assert len({tuple(o) for o in orders.tolist()}) == expected  # distinct orders
    assert all(sorted(o) == list(range(n)) for o in orders.tolist())  # each a permutation
    assert [lehmer_rank(o) for o in orders.tolist()] == ranks.tolist()  # row r has rank r
    if gamma == 1:  # the whole space, spread over several blocks at n = 8 (8! > 16384)
        assert sorted(ranks.tolist()) == list(range(math.factorial(n)))


def test_sample_size_is_exact_rational_ceiling():
    assert sample_size(5, 1.5) == 80  # 120 / 1.5 exactly, no float round-up to 81
    assert sample_size(6, 7) == 103  # ceil(720 / 7) = ceil(102.86)
    assert sample_size(0, 3) == 1 and sample_size(4, 1e30) == 1


@pytest.mark.parametrize(("n", "gamma"), [(4, 5), (4, 7.5), (3, 2)])
def test_every_order_equally_likely_over_seeds(n, gamma):
    total, count, draws = math.factorial(n), sample_size(n, gamma), 1500
    hits = np.zeros(total)
    for seed in range(draws):
        ranks, orders = drawn(n, gamma, rng=seed)
        hits[[lehmer_rank(o) for o in orders.tolist()]] += 1
    p = count / total
    # Each order is in a sample with probability p: a chi-square on the marginals, Bernoulli
    # variances (the cells are not independent, which only makes the statistic smaller).
    statistic = float(np.sum((hits - draws * p) ** 2 / (draws * p * (1 - p))))
    assert statistic < stats.chi2.ppf(0.9999, df=total - 1), hits
    # And not the same few samples shifted around: the first order drawn varies with the seed.
    firsts = {tuple(next(iter(sample_orders(n, gamma, rng=s)))[1][0]) for s in range(60)}
    assert len(firsts) > min(total // 2, 15)


def test_samples_are_not_rotations_of_one_set():
    # The random rotation alone makes every order equally likely; the Feistel keys must also
    # change which orders come together (else every sample would be one set, shifted).
    total = math.factorial(5)  # samples of sample_size(5, 10) = 12 orders

    def up_to_rotation(ranks: np.ndarray) -> tuple[int, ...]:
        return min(tuple(sorted(((ranks - r) % total).tolist())) for r in ranks.tolist())

    shapes = {up_to_rotation(drawn(5, 10, rng=s)[0].astype(int)) for s in range(40)}
    assert len(shapes) > 30, len(shapes)


def test_reproducible_with_seed_or_generator_and_advances_it():
    a_ranks, a_orders = drawn(7, 3, rng=42)
    generator = np.random.default_rng(42)
    b_ranks, b_orders = drawn(7, 3, rng=generator)
    assert np.array_equal(a_ranks, b_ranks) and np.array_equal(a_orders, b_orders)
    c_ranks, _ = drawn(7, 3, rng=generator)  # the generator moved on: another sample
    assert not np.array_equal(a_ranks, c_ranks)
    assert not np.array_equal(a_ranks, drawn(7, 3, rng=43)[0])
    # sample_ranks alone: the same draw as the orders' ranks.
    direct = np.concatenate(list(sample_ranks(math.factorial(7), sample_size(7, 3), rng=42)))
    assert np.array_equal(direct, a_ranks)


@pytest.mark.parametrize("n", range(0, 7))
def test_unrank_inverts_the_lexicographic_rank(n):
    orders = unrank(np.arange(math.factorial(n)), n)
    assert orders.shape == (math.factorial(n), n)
    assert orders.tolist() == [list(p) for p in itertools.permutations(range(n))]
    assert [lehmer_rank(o) for o in orders.tolist()] == list(range(math.factorial(n)))


def test_large_n_uses_64_bit_ranks_and_stays_exact():
    ranks, orders = drawn(MAX_N, 1e17, rng=5)  # 20! / 1e17: 25 orders out of 2.4e18
    assert len(ranks) == 25 == len(set(ranks.tolist())) and ranks.dtype == np.uint64
    assert all(sorted(o) == list(range(MAX_N)) for o in orders.tolist())
    assert [lehmer_rank(o) for o in orders.tolist()] == [int(r) for r in ranks]
    last = unrank(np.array([math.factorial(MAX_N) - 1], dtype=np.uint64), MAX_N)
    assert last.tolist() == [list(range(MAX_N - 1, -1, -1))]


CASES = [(3, 1, 0), (5, 2, 1), (6, 7.5, 2), (7, 4, 3), (8, 2, 4)]  # n, gamma, seed


@pytest.mark.parametrize(("n", "gamma", "seed"), CASES)
def test_sample_orders_is_what_probabilistic_examines(n, gamma, seed):
    cells = np.random.default_rng(100 + seed).choice(64, size=n + 2, replace=False)
    start, goal, *waypoints = [(int(c) // 8, int(c) % 8) for c in cells]
    nodes = [start, *waypoints, goal]
    pts = np.array(nodes, dtype=float)
    matrix = np.hypot(*(pts[:, None, :] - pts[None, :, :]).transpose(2, 0, 1))
    g_mine, g_theirs = np.random.default_rng(seed), np.random.default_rng(seed)
    result = ordering.probabilistic(start, waypoints, goal, gamma=gamma, rng=g_theirs)
    ranks, orders = drawn(n, gamma, rng=g_mine)
    ends = np.ones((len(orders), 1), int)
    legs = np.hstack([0 * ends, orders + 1, (n + 1) * ends])  # node indices, start to goal
    costs = matrix[legs[:, :-1], legs[:, 1:]].sum(axis=1)
    assert result.examined == len(orders)
    assert result.cost == pytest.approx(costs.min(), abs=1e-9)
    assert result.order[:-1] in [[nodes[k + 1] for k in o] for o in orders.tolist()]
    # Both consumed the same numbers: the generators are in the same state afterwards.
    assert g_mine.integers(1 << 62) == g_theirs.integers(1 << 62)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: sample_ranks(0, 0), "n_orders must be an int from"),
        (lambda: sample_ranks(10, 11), "k must be an int from"),
        (lambda: sample_ranks(10.0, 2), "n_orders must be an int"),
        (lambda: sample_ranks(1 << 63, 2), "n_orders must be an int from"),
        (lambda: sample_orders(4, 0.5), "gamma must be a finite real number >= 1"),
        (lambda: sample_orders(4, "2"), "gamma must be a finite real number"),
        (lambda: sample_orders(MAX_N + 1, 2), "n must be an int from"),
        (lambda: unrank(np.array([6]), 3), r"ranks must lie in \[0, 3!\)"),
        (lambda: unrank(np.array([-1]), 3), "ranks must lie in"),
        (lambda: unrank(np.array([0.5]), 3), "ranks must be integers"),
    ],
)
def test_bad_arguments_fail_on_the_call_not_later(call, message):
    with pytest.raises(ValueError, match=message):
        call()  # not iterated: sample_ranks and sample_orders check their arguments eagerly

"""Lesson 07, reproducing the paper: a Table II accuracy from raw runs, and a percentile.

- ``07.accuracy``: ``accuracy(costs, optimum)``, the share (%) of runs whose tour cost equals the
  optimum within 1e-9, Table II's definition (:func:`mwnav.experiments.table2.aggregate`);
- ``07.percentile``: ``percentile(value, samples)``, the share (%) of samples below ``value``,
  ties counting half, where the paper's number falls among 10-world means
  (:func:`mwnav.experiments.bootstrap.subset_percentiles`).
"""

from __future__ import annotations

import numpy as np

from mwnav.course.exercise import Exercise, close

__all__ = ["ACCURACY", "PERCENTILE"]


def reference_accuracy(costs, optimum) -> float:
    costs, optimum = np.asarray(costs, dtype=float), np.asarray(optimum, dtype=float)
    return 100.0 * float(np.mean(np.abs(costs - optimum) <= 1e-9))


def reference_percentile(value, samples) -> float:
    samples = np.asarray(samples, dtype=float)
    below, tied = np.mean(samples < value), np.mean(np.isclose(samples, value))
    return 100.0 * float(below + tied / 2)


ACCURACY = Exercise("07.accuracy", "a Table II accuracy from raw runs", points=2,
                    reference=reference_accuracy)  # fmt: skip
PERCENTILE = Exercise("07.percentile", "where the paper's value falls", points=2,
                      reference=reference_percentile)  # fmt: skip


@ACCURACY.case
def some_runs_miss(accuracy):
    """3 of 4 runs at the optimum"""
    got = accuracy([10.0, 10.0, 12.0, 10.0], [10.0, 10.0, 10.0, 10.0])
    if not close(got, 75.0):
        hint = "a share, in percent" if close(got, 0.75) else "count the runs at the optimum"
        return f"3 of 4 runs reach the optimum, so the accuracy is 75 %; yours is {got}: {hint}."
    return None


@ACCURACY.case
def rounding_is_not_a_miss(accuracy):
    """sums of square roots that differ in the last bits"""
    got = accuracy([0.1 + 0.2, 7.000000000001], [0.3, 7.0])
    if not close(got, 100.0):
        return (
            f"0.1 + 0.2 and 0.3 differ by 5e-17: Table II counts costs equal within 1e-9, so "
            f"both runs are optimal (100 %); yours is {got}. Compare with a tolerance, not ==."
        )
    return None


@ACCURACY.case
def per_world_optimum(accuracy):
    """each run against its own world's optimum"""
    got = accuracy([5.0, 8.0, 8.0], [5.0, 8.0, 6.0])
    if not close(got, 200.0 / 3.0):
        return (
            f"the optimum differs per world: runs (5, 8, 8) against optima (5, 8, 6) give 2 of 3 "
            f"= 66.7 %; yours is {got}. Compare each run with the optimum beside it."
        )
    return None


@PERCENTILE.case
def below_and_above(percentile):
    """a value inside, below and above the samples"""
    samples = [60.0, 70.0, 80.0, 90.0]
    for value, want in ((85.0, 75.0), (10.0, 0.0), (99.0, 100.0)):
        got = percentile(value, samples)
        if not close(got, want):
            return (
                f"{value:g} among {samples}: {want:g} % of the samples lie below it, yours "
                f"says {got}. The percentile is the share of samples below, in percent."
            )
    return None


@PERCENTILE.case
def ties_count_half(percentile):
    """a value equal to some samples"""
    got = percentile(80.0, [70.0, 80.0, 80.0, 90.0])
    if not close(got, 50.0):
        hint = "ties count half" if close(got, 25.0) or close(got, 75.0) else "count ties half"
        return (
            f"80 among (70, 80, 80, 90): one below, two tied, so 25 % + 2/4 / 2 = 50 %; yours "
            f"is {got}: {hint}, or a 10-world mean equal to the paper's would look unlikely."
        )
    return None

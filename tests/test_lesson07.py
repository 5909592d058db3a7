"""Lesson 07's exercises: the reference passes, one-operator mutants fail with a sentence."""

from __future__ import annotations

import numpy as np
import pytest

from mwnav.course import run_check
from mwnav.course.lesson07 import reference_accuracy, reference_percentile


def test_the_references_pass_every_case():
    for exercise_id, answer in (
        ("07.accuracy", reference_accuracy),
        ("07.percentile", reference_percentile),
    ):
        result = run_check(exercise_id, answer, own_work=False)
        assert result.score == result.max and not result.feedback


@pytest.mark.parametrize(
    "mutant",
    [
        lambda c, o: float(np.mean(np.abs(np.subtract(c, o)) <= 1e-9)),  # a share, not %
        lambda c, o: 100.0 * float(np.mean(np.equal(c, o))),  # == instead of a tolerance
        lambda c, o: 100.0 * float(np.mean(np.abs(np.subtract(c, o)) >= 1e-9)),  # >= for <=
        lambda c, o: 100.0 * float(np.mean(np.abs(np.subtract(c, min(o))) <= 1e-9)),  # one optimum
    ],
)
def test_accuracy_mutants_fail(mutant):
    result = run_check("07.accuracy", mutant, own_work=False)
    assert result.score < result.max and result.feedback


@pytest.mark.parametrize(
    "mutant",
    [
        lambda v, s: 100.0 * float(np.mean(np.asarray(s) <= v)),  # ties count whole
        lambda v, s: 100.0 * float(np.mean(np.asarray(s) < v)),  # ties count nothing
        lambda v, s: 100.0 * float(np.mean(np.asarray(s) > v)),  # above, not below
    ],
)
def test_percentile_mutants_fail(mutant):
    result = run_check("07.percentile", mutant, own_work=False)
    assert result.score < result.max and result.feedback

"""Lesson 08's exercises: the reference passes, one-operator mutants fail with a sentence."""

from __future__ import annotations

import math

import pytest

from mwnav.course import run_check
from mwnav.course.lesson08 import reference_nees, reference_position_std


def test_references_pass():
    assert run_check("08.position_std", reference_position_std, own_work=False).passed
    assert run_check("08.nees", reference_nees, own_work=False).passed


def _smaller_axis(cov):
    a, b, d = cov[0][0], cov[0][1], cov[1][1]
    return math.sqrt(0.5 * (a + d) - math.sqrt(0.25 * (a - d) ** 2 + b * b))


@pytest.mark.parametrize(
    "mutant",
    [
        _smaller_axis,
        lambda cov: math.sqrt(max(cov[0][0], cov[1][1])),  # ignores the correlation
        lambda cov: max(cov[0][0], cov[1][1]),  # a variance, not a std
        lambda cov: math.sqrt(0.5 * (cov[0][0] + cov[1][1]) + abs(cov[0][1])),  # wrong if a != d
    ],
)
def test_position_std_mutants_fail(mutant):
    result = run_check("08.position_std", mutant, own_work=False)
    assert not result.passed and all(f.endswith(".") for f in result.feedback)


def _times_cov(e, cov):
    return e[0] * e[0] * cov[0][0] + 2 * e[0] * e[1] * cov[0][1] + e[1] * e[1] * cov[1][1]


def _plus_b(e, cov):
    a, b, d = cov[0][0], cov[0][1], cov[1][1]
    return (e[0] ** 2 * d + 2 * e[0] * e[1] * b + e[1] ** 2 * a) / (a * d - b * b)


def _diagonal_only(e, cov):
    return e[0] ** 2 / cov[0][0] + e[1] ** 2 / cov[1][1]


@pytest.mark.parametrize("mutant", [_times_cov, _plus_b, _diagonal_only])
def test_nees_mutants_fail(mutant):
    result = run_check("08.nees", mutant, own_work=False)
    assert not result.passed and result.feedback

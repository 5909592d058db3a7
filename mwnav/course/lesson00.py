"""Lesson 00: the pattern every lesson's exercises follow, small enough to read in one go.

It is not a lesson of the course (``exercises()`` leaves it out); the docstrings and the tests of
:mod:`mwnav.course` use it. A lesson module declares its exercises and their cases; the checks
call the student's function on inputs the lesson's text does not print, and each failing case
says what is wrong in a sentence.
"""

from __future__ import annotations

from mwnav.course.exercise import Exercise

__all__ = ["ADD"]


def reference_add(a: float, b: float) -> float:
    return a + b


ADD = Exercise("00.add", "adding two numbers", points=2, reference=reference_add)


@ADD.case
def small_numbers(add):
    """2 + 3"""
    got = add(2, 3)
    if got != 5:
        hint = "add, do not subtract" if got == -1 else "the sum of the two arguments"
        return f"2 + 3 should be 5, yours is {got}: {hint}."
    return None


@ADD.case
def negative_numbers(add):
    """-4 + 1.5"""
    got = add(-4, 1.5)
    if got != -2.5:
        return f"-4 + 1.5 should be -2.5, yours is {got}: check the signs."
    return None

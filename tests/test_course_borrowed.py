"""An answer that calls the function the exercise asks for scores nothing, and is told what."""

import numpy as np
import pytest

import mwnav
from mwnav import ordering
from mwnav.course import run_check
from mwnav.course.borrowed import borrowed, resolve
from mwnav.course.exercise import exercises
from mwnav.ordering.greedy import greedy


def test_every_forbidden_name_of_every_exercise_resolves_to_a_function():
    for ex in exercises():
        assert all(callable(f) for f in ex.forbidden_functions()), ex.id


def test_a_dotted_name_that_does_not_exist_fails_loudly():
    with pytest.raises(LookupError, match="has no 'greedier'"):
        resolve("mwnav.ordering.greedier")
    with pytest.raises(LookupError, match="no module 'nonexistent_mwnav_module'"):
        resolve("nonexistent_mwnav_module.f")
    assert resolve("mwnav.ordering.greedy") is greedy  # the function, not its module


def by_module(start, waypoints, goal):
    return ordering.greedy(start, waypoints, goal).order


def by_package(start, waypoints, goal):
    return mwnav.ordering.greedy(start, waypoints, goal).order


def by_name(start, waypoints, goal):
    return greedy(start, waypoints, goal).order


def in_a_lambda(start, waypoints, goal):
    run = lambda: mwnav.order_waypoints(start, waypoints, goal, method="greedy")  # noqa: E731
    return run().order


@pytest.mark.parametrize("answer", [by_module, by_package, by_name, in_a_lambda])
def test_calling_mwnavs_greedy_in_any_spelling_scores_nothing(answer):
    result = run_check("02.greedy_order", answer)
    assert result.score == 0
    (sentence,) = result.feedback
    assert sentence.startswith("your answer calls mwnav.ordering.")
    assert "write it yourself" in sentence


def test_handing_in_mwnavs_own_function_or_the_reference_scores_nothing():
    assert run_check("02.tour_cost", ordering.tour_cost).score == 0
    reference = next(ex for ex in exercises() if ex.id == "04.rk4_step").reference
    assert "calls mwnav.course.lesson04" in run_check("04.rk4_step", reference).feedback[0]


def test_a_library_shortcut_is_caught_and_a_written_answer_is_not():
    def unwrap_yaw(yaws):
        return np.unwrap(np.asarray(yaws, dtype=float))

    assert "numpy.unwrap" in run_check("03.unwrap_yaw", unwrap_yaw).feedback[0]

    def written(yaws):
        out = [float(yaws[0])]
        for y in yaws[1:]:
            step = (float(y) - out[-1] + np.pi) % (2 * np.pi) - np.pi
            out.append(out[-1] + step)
        return np.array(out)

    assert borrowed(written, [np.unwrap]) is None


def test_helpers_the_student_may_use_are_not_flagged():
    # The unicycle model is given in lesson 04; only the integrator itself is the exercise.
    from mwnav.robot import unicycle

    def euler(x, u, h):
        return x + h * unicycle(x, u)

    assert run_check("04.euler_step", euler).score == 1

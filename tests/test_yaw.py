"""Yaw wrapping, Algorithm 2 on each of its branches, and unwrapping towards the robot."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mwnav.reference.yaw import fix_yaw, unwrap_towards, wrap_to_pi

PI = math.pi
angles = st.floats(min_value=-PI, max_value=PI, allow_nan=False)


def test_wrap_to_pi_range_and_values():
    a = np.linspace(-20, 20, 1001)
    w = wrap_to_pi(a)
    assert np.all(w > -PI) and np.all(w <= PI)
    assert np.allclose(np.cos(w), np.cos(a)) and np.allclose(np.sin(w), np.sin(a))
    assert wrap_to_pi(PI) == PI and wrap_to_pi(-PI) == PI
    assert wrap_to_pi(3 * PI / 2) == pytest.approx(-PI / 2)
    assert isinstance(wrap_to_pi(1.0), float)


def test_wrap_to_pi_of_a_float_is_the_array_answer_to_the_bit():
    rng = np.random.default_rng(3)
    special = [0.0, -0.0, PI, -PI, 2 * PI, -2 * PI, 3 * PI, 1e300, -1e300, 5e-324, np.inf, np.nan]
    a = np.concatenate([rng.normal(0, s, 2000) for s in (1, 10, 1e6)] + [np.array(special)])
    with np.errstate(invalid="ignore"):
        array = wrap_to_pi(a)
        for kind in (float, np.float64):
            scalar = np.array([wrap_to_pi(kind(v)) for v in a])
            assert np.array_equal(scalar.view(np.int64), array.view(np.int64))


# Hand-computed cases, one per branch of Algorithm 2 (line numbers as printed).
@pytest.mark.parametrize(
    ("cur", "ref", "expected", "branch"),
    [
        (-3.0, PI, (-3.0 + 2 * PI, PI), "lines 1-2: ref == pi, cur < 0 -> cur + 2 pi"),
        (3.0, -PI, (3.0 - 2 * PI, -PI), "lines 3-4: ref == -pi, cur > 0 -> cur - 2 pi"),
        (PI, -PI / 2, (PI, 3 * PI / 2), "lines 5-6, 9-10: cur > 0 -> ref + 2 pi (paper's example)"),
        (-2.5, 2.5, (-2.5, 2.5 - 2 * PI), "lines 5-8: cur < 0 -> ref - 2 pi"),
        (-1.0, 1.0, (-1.0, 1.0), "line 6 false: opposite signs, only 2 rad apart"),
        (0.5, 1.0, (0.5, 1.0), "line 5 false: same signs"),
        (0.0, -PI / 2, (0.0, -PI / 2), "line 5 false: product is 0"),
        (1.0, PI, (1.0, PI), "ref == pi but cur > 0: nothing to do"),
    ],
)
def test_fix_yaw_branches(cur, ref, expected, branch):
    got = fix_yaw(cur, ref)
    assert got == pytest.approx(expected), branch


def test_fix_yaw_paper_example_turns_short_way_counter_clockwise():
    # Section IV-C: at yaw pi, asked for -pi/2. The error ref - cur becomes +pi/2: a quarter
    # turn counter-clockwise (positive yaw rate), not 3*pi/2 clockwise through 0.
    cur, ref = fix_yaw(PI, -PI / 2)
    assert ref - cur == pytest.approx(PI / 2)


def test_fix_yaw_equality_test_is_exact_as_printed():
    # A reference a hair below pi misses lines 1-2; lines 5-10 still give the short turn, but by
    # moving the reference, not the robot's yaw.
    ref = math.nextafter(PI, 0.0)
    cur, new_ref = fix_yaw(-3.0, ref)
    assert cur == -3.0 and new_ref == pytest.approx(ref - 2 * PI)


@given(angles, angles)
def test_fix_yaw_short_turn_property(cur, ref):
    new_cur, new_ref = fix_yaw(cur, ref)
    assert abs(new_cur - new_ref) <= PI + 1e-12
    # Equal to the inputs modulo a whole turn.
    for a, b in ((new_cur, cur), (new_ref, ref)):
        k = (a - b) / (2 * PI)
        assert abs(k - round(k)) < 1e-9


@given(st.floats(-50, 50), st.floats(-50, 50))
def test_unwrap_towards_property(ref, cur):
    out = unwrap_towards(ref, cur)
    assert abs(out - cur) <= PI + 1e-9
    k = (out - ref) / (2 * PI)
    assert abs(k - round(k)) < 1e-9


def test_unwrap_towards_arrays_broadcast():
    refs = np.array([-PI / 2, 0.0, 7.0])
    out = unwrap_towards(refs, PI)
    assert out.shape == (3,)
    assert np.allclose(out, [3 * PI / 2, 0.0, 7.0 - 2 * PI])
    assert np.all(np.abs(out - PI) <= PI)


# --- Algorithm 2 against the loop's unwrapping -----------------------------------------------
# The loop never calls fix_yaw: reference_window shifts the window's yaws by whole turns so the
# first is within pi of the robot's (wrapped) yaw. What the MPC sees of a yaw is the error
# reference - state, so the two agree when they give the same error for the first reference
# (the one Algorithm 2 is applied to, in the paper and in the authors' code). They may only
# differ at an exact half turn, where both directions are equally short.
def _algorithm2_error(cur: float, ref: float) -> float:
    fixed_cur, fixed_ref = fix_yaw(cur, ref)
    return fixed_ref - fixed_cur


def _half_turn(error: float) -> bool:
    return abs(abs(error) - PI) < 1e-9


@given(angles, angles)
def test_unwrapping_gives_algorithm_2s_yaw_error(cur, ref):
    alg2 = _algorithm2_error(cur, ref)
    ours = unwrap_towards(ref, cur) - cur
    assert math.remainder(alg2 - ours, 2 * PI) == pytest.approx(0.0, abs=1e-12)
    if not _half_turn(alg2):
        assert ours == pytest.approx(alg2, abs=1e-12)
    assert abs(ours) <= PI + 1e-12 and abs(alg2) <= PI + 1e-12  # both the short way


@settings(deadline=None)  # the first example imports SciPy (the path's KD-tree): ~0.5 s
@given(
    angles,
    st.floats(min_value=-12.0, max_value=12.0, allow_nan=False),
    st.floats(min_value=-PI / 2, max_value=PI / 2),
)
def test_reference_window_first_yaw_matches_algorithm_2(cur, path_yaw, bend):
    from mwnav.reference import ReferencePath, reference_window

    # A two-point path whose yaws are any continuous pair (a path's yaw leaves [-pi, pi]).
    points = np.array([[0.0, 0.0], [1.0, 0.0]])
    path = ReferencePath(
        points=points,
        yaw=np.array([path_yaw, path_yaw + bend]),
        turn_indices=np.array([], dtype=int),
        cell_indices=np.array([0, 1]),
        cells=((0, 0), (1, 0)),
        cell_size=1.0,
        arc=np.array([0.0, 1.0]),
        tree=None,
    )
    window = reference_window(path, (0.0, 0.0, cur), 2, start_index=0, turn_correction=False)
    ours = window[0, 2] - cur
    alg2 = _algorithm2_error(cur, float(wrap_to_pi(path_yaw)))
    if not _half_turn(alg2):
        assert ours == pytest.approx(alg2, abs=1e-9)
    # The rest of the window keeps the path's continuity (one shift for all), where Algorithm 2
    # applied point by point could put a 2*pi jump inside the window.
    assert window[1, 2] - window[0, 2] == pytest.approx(bend, abs=1e-9)


def test_at_a_half_turn_both_are_half_turns_possibly_opposite():
    cur, ref = PI / 2, -PI / 2
    assert abs(_algorithm2_error(cur, ref)) == pytest.approx(PI)
    assert abs(unwrap_towards(ref, cur) - cur) == pytest.approx(PI)

"""Yaw wrapping, Algorithm 2 on each of its branches, and unwrapping towards the robot."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from mwnav.yaw import fix_yaw, unwrap_towards, wrap_to_pi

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

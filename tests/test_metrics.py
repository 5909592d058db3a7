"""The paper's metrics on hand-computed cases."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from mwnav.mission.metrics import Metrics, cross_track_error, jerk_paper, jerk_true, rms


def test_cross_track_error_is_distance_to_segments_not_vertices():
    path = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]])
    assert cross_track_error([1.0, 0.3], path) == pytest.approx(0.3)
    assert cross_track_error([2.5, 1.0], path) == pytest.approx(0.5)
    # Beyond the end the nearest point is the last vertex.
    assert cross_track_error([2.0, 3.0], path) == pytest.approx(1.0)


def test_cross_track_error_handles_repeated_vertices():
    path = np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0]])
    assert cross_track_error([0.5, -0.25], path) == pytest.approx(0.25)


def test_rms_by_hand():
    assert rms(np.array([1.0, -1.0, 1.0, -1.0])) == pytest.approx(1.0)
    assert rms(np.array([0.0, 3.0, 4.0])) == pytest.approx(np.sqrt(25 / 3))
    assert np.isnan(rms(np.array([])))


def test_jerk_paper_is_mean_absolute_second_difference():
    # v = 0, 1, 0, 1, 0 -> second differences -2, 2, -2; eq. 15-16 with any dT gives 2.
    v = np.array([0.0, 1.0, 0.0, 1.0, 0.0])
    for dt in (0.01, 0.1, 1.0):
        assert jerk_paper(v, dt) == pytest.approx(2.0)


def test_jerk_true_has_units_of_a_second_derivative():
    v = np.array([0.0, 1.0, 0.0, 1.0, 0.0])
    assert jerk_true(v, 0.1) == pytest.approx(2.0 / 0.01)
    # A parabola v = t^2 has v'' = 2 everywhere, whatever the sampling.
    t = np.arange(0.0, 1.0, 0.05)
    assert jerk_true(t**2, 0.05) == pytest.approx(2.0)
    assert jerk_paper(t**2, 0.05) == pytest.approx(2.0 * 0.05**2)


def test_jerk_rejects_a_non_positive_dt():
    with pytest.raises(ValueError, match="dt"):
        jerk_paper(np.zeros(4), 0.0)
    with pytest.raises(ValueError, match="dt"):
        jerk_true(np.zeros(4), -1.0)


def test_short_signals_have_zero_jerk():
    assert jerk_paper(np.array([1.0, 2.0]), 0.1) == 0.0
    assert jerk_true(np.array([1.0]), 0.1) == 0.0


def test_metrics_to_dict_and_table():
    m = Metrics(0.05, 0.1, 0.2, 3.0, 4.0, 120.0, 50.0, 12.0, 0, [(1, 2), (9, 9)], [(4, 4)], True)
    d = m.to_dict()
    assert d["reached"] == [[1, 2], [9, 9]] and d["unreachable"] == [[4, 4]]
    text = m.table()
    rows = dict(line.rsplit("  ", 1) for line in text.splitlines())
    assert [v.strip() for k, v in rows.items() if k.startswith("cross-track")] == ["0.0500"]
    assert "(4, 4)" in text
    assert [v.strip() for k, v in rows.items() if k.startswith("CTE to nearest")] == ["nan"]


# --- the paper's reading: distance to the nearest reference point ------------------------------
def test_nearest_point_distance_counts_the_gap_between_points():
    from mwnav.mission.metrics import nearest_point_distance

    line = np.array([[0.0, 0.0], [0.25, 0.0], [0.5, 0.0]])
    assert nearest_point_distance(np.array([0.125, 0.0]), line) == pytest.approx(0.125)
    assert cross_track_error(np.array([0.125, 0.0]), line) == 0.0
    assert nearest_point_distance(np.array([0.25, 0.3]), line) == pytest.approx(0.3)


@given(
    st.lists(st.tuples(st.floats(-5, 5), st.floats(-5, 5)), min_size=1, max_size=12),
    st.floats(-6, 6),
    st.floats(-6, 6),
)
def test_nearest_point_is_never_nearer_than_the_polyline(vertices, x, y):
    from mwnav.mission.metrics import nearest_point_distance

    poly = np.array(vertices)
    near = nearest_point_distance(np.array([x, y]), poly)
    cte = cross_track_error(np.array([x, y]), poly)
    assert near >= cte - 1e-9
    gap = np.max(np.hypot(*np.diff(poly, axis=0).T)) if len(poly) > 1 else 0.0
    assert near <= np.hypot(cte, gap / 2) + 1e-9  # at most half a segment along it

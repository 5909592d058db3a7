"""Point tracking (Section IV-D5) against path tracking, in the closed loop."""

from __future__ import annotations

import numpy as np
import pytest

import mwnav
from mwnav.mission import MissionConfig
from mwnav.navigation.navigator import NavigatorConfig


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"tracking": "points"}, "NavigatorConfig.tracking must be .*'points'"),
        ({"point_radius": -0.1}, "point_radius must be a finite real number >= 0 m, got -0.1"),
    ],
)
def test_tracking_settings_are_checked(kwargs, match):
    with pytest.raises(ValueError, match=match):
        NavigatorConfig(**kwargs)


def test_point_tracking_finishes_a_mission_more_slowly_than_path_tracking():
    world = mwnav.GridWorld.random(0, n_waypoints=4)
    runs = {
        tracking: mwnav.simulate(
            world, config=MissionConfig(navigator=NavigatorConfig(tracking=tracking)), max_time=200
        )
        for tracking in ("path", "point")
    }
    for result in runs.values():
        assert result.metrics.success, result.metrics
    path, point = runs["path"].metrics, runs["point"].metrics
    assert point.traversal_time > path.traversal_time
    speed = {k: float(np.mean(np.abs(r.trajectory.v))) for k, r in runs.items()}
    assert speed["point"] < speed["path"]

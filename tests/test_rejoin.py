"""Back to the centre line before driving on: the lead-in of a robot that replans off its path."""

import math

import numpy as np
import pytest

from mwnav.mapping.known_map import KnownMap
from mwnav.navigation.targets import rejoin_point

NORTH = math.pi / 2


def test_a_lead_in_only_when_the_disc_carried_along_the_path_would_touch_a_known_cell():
    known = KnownMap(6)
    pose, here = np.array([2.87, 2.5, 0.0]), np.array([2.5, 2.5])  # 0.37 m east of the line
    assert rejoin_point(pose, here, NORTH, known, radius=0.27) is None  # nothing beside it
    known.block([(3, 4)])  # two cells ahead, beside the path: beyond the one-cell sweep
    assert rejoin_point(pose, here, NORTH, known, radius=0.27) is None
    known.block([(3, 3)])  # north-east of the robot's cell: the sweep reaches its west edge
    x, y, yaw = rejoin_point(pose, here, NORTH, known, radius=0.27)
    assert (x, y) == (2.87, 2.5) and yaw == pytest.approx(math.pi)  # facing the centre line
    # Within half a cell less the radius of the line, the disc stays in the path's cells.
    assert rejoin_point(np.array([2.72, 2.5, 0.0]), here, NORTH, known, radius=0.27) is None
    # Blocked on the other side only: the robot's offset keeps it away from that one.
    other = KnownMap(6)
    other.block([(1, 3)])
    assert rejoin_point(pose, here, NORTH, other, radius=0.27) is None


def test_the_lead_in_yaw_is_unwrapped_near_the_robot_yaw():
    # Facing west at yaw -3.1, 0.37 m east of the line: the way back is yaw -pi here, not +pi,
    # which would ask the MPC for a full turn on the spot.
    known = KnownMap(6)
    known.block([(3, 3)])
    pose, here = np.array([2.87, 2.5, -3.1]), np.array([2.5, 2.5])
    assert rejoin_point(pose, here, NORTH, known, radius=0.27)[2] == pytest.approx(-math.pi)


def test_the_outer_wall_counts_as_blocked():
    pose, here = np.array([0.13, 2.5, NORTH]), np.array([0.5, 2.5])  # 0.37 m west of the line
    lead = rejoin_point(pose, here, NORTH, KnownMap(6), radius=0.27)
    assert lead is not None and lead[2] == pytest.approx(0.0)


@pytest.mark.slow
def test_a_big_world_whose_replans_off_the_line_touched_corners_is_driven_clean():
    # 40 x 40, 30 waypoints, realistic noise: without the lead-in the robot replanned mid-cell
    # 0.37 m off its new path and cut across a blocked corner (three contacts).
    from mwnav.mission import MissionConfig, simulate
    from mwnav.sim import noise_preset
    from mwnav.world import GridWorld

    world = GridWorld.random(7700006, size=40, n_waypoints=30, n_obstacles=(400, 560))
    result = simulate(world, seed=7700006, config=MissionConfig(sim=noise_preset("realistic")))
    assert result.metrics.collisions == 0 and result.metrics.success

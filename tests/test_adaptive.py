"""Table I's switches and the adaptive weight schedule of Section IV-E1."""

from __future__ import annotations

import numpy as np
import pytest

from mwnav.navigation.adaptive import AdaptiveWeights, Features, WeightSchedule


def straight_window(n: int = 12, yaw: float = 0.0) -> np.ndarray:
    s = 0.2 * np.arange(1, n + 1)
    return np.column_stack([s * np.cos(yaw), s * np.sin(yaw), np.full(n, yaw)])


def l_window(n: int = 12, corner: int = 5) -> np.ndarray:
    """East for ``corner`` points, then north: a 90-degree turn inside the window."""
    pts = [(0.2 * (k + 1), 0.0, 0.0) for k in range(corner)]
    pts += [(0.2 * corner, 0.2 * (k + 1), np.pi / 2) for k in range(n - corner)]
    return np.array(pts)


def bent_window(angle: float, n: int = 12) -> np.ndarray:
    """A window whose heading changes by ``angle`` in total."""
    w = straight_window(n)
    w[n // 2 :, 2] = angle
    return w


def test_features_switches_and_table_one_order():
    assert Features() == Features(True, True, True)
    rows = Features.combinations()
    assert len(set(rows)) == 8
    assert rows[0] == Features(False, False, False) and rows[-1] == Features(True, True, True)
    assert rows[1] == Features(adaptive_resolution=False, turn_correction=False)  # AW alone
    assert [r.label for r in rows[:4]] == ["none", "AW", "TC", "AR"]
    with pytest.raises(ValueError, match="Features.turn_correction must be a bool"):
        Features(turn_correction="yes")


def test_schedule_follows_the_paper():
    s = WeightSchedule()
    assert s.straight[3] < s.turn[3]  # lower R11 on a straight run: the robot speeds up
    assert s.turn[2] > s.straight[2]  # higher Q33 before a sharp turn ...
    assert s.turn[4] < s.straight[4]  # ... and a lower R22
    assert s.align[2] > s.align[0]  # far off heading: the yaw dominates


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"turn": (1, 1, 1, 1)}, "WeightSchedule.turn must be 5 finite real numbers >= 0"),
        (
            {"straight": (1, 1, -1, 1, 1)},
            "WeightSchedule.straight must be 5 finite real numbers >= 0",
        ),
        ({"turn_enter": 0.2, "turn_exit": 0.3}, "WeightSchedule.turn_exit must satisfy"),
        ({"align_enter": 0.4, "align_exit": 0.5}, "WeightSchedule.align_exit must satisfy"),
    ],
)
def test_invalid_schedule_names_the_field(kwargs, message):
    with pytest.raises(ValueError, match=message):
        WeightSchedule(**kwargs)


def test_modes_for_a_straight_an_l_and_a_backwards_window():
    aw = AdaptiveWeights()
    assert aw.update(straight_window(), np.zeros(3)) == aw.schedule.straight
    assert aw.mode == "straight" and aw.switches == 0
    assert aw.update(l_window(), np.zeros(3)) == aw.schedule.turn and aw.mode == "turn"
    assert aw.update(straight_window(yaw=np.pi), np.zeros(3)) == aw.schedule.align
    assert aw.mode == "align" and aw.switches == 2
    aw.reset()
    assert (aw.mode, aw.switches) == ("straight", 0)


def test_weights_change_only_when_the_mode_does():
    aw = AdaptiveWeights()
    pose = np.zeros(3)
    seen = [aw.update(straight_window(), pose) for _ in range(20)]
    assert aw.switches == 0 and len(set(seen)) == 1
    # The corner moves through the window over many ticks: one switch in, one out.
    modes = []
    for corner in range(12, -1, -1):
        window = l_window(corner=corner)
        aw.update(window, np.array([0.0, 0.0, window[0, 2]]))  # the robot turns with the path
        modes.append(aw.mode)
    for _ in range(5):
        aw.update(straight_window(yaw=np.pi / 2), np.array([0.0, 0.0, np.pi / 2]))
        modes.append(aw.mode)
    assert aw.switches == 2, modes
    assert modes[-1] == "straight" and "turn" in modes


def test_hysteresis_stops_chatter_near_a_threshold():
    s = WeightSchedule()
    aw = AdaptiveWeights(s)
    middle = (s.turn_enter + s.turn_exit) / 2
    # Noisy heading change between the exit and enter thresholds: no switch either way.
    rng = np.random.default_rng(0)
    for _ in range(50):
        aw.update(bent_window(middle + rng.uniform(-0.1, 0.1)), np.zeros(3))
    assert aw.mode == "straight" and aw.switches == 0
    aw.update(bent_window(s.turn_enter + 0.05), np.zeros(3))
    assert aw.mode == "turn"
    for _ in range(50):
        aw.update(bent_window(middle + rng.uniform(-0.1, 0.1)), np.zeros(3))
    assert aw.mode == "turn" and aw.switches == 1
    aw.update(bent_window(s.turn_exit - 0.05), np.zeros(3))
    assert aw.mode == "straight" and aw.switches == 2


def test_align_can_be_disabled_and_bad_input_is_rejected():
    aw = AdaptiveWeights(WeightSchedule(align_enter=None))
    aw.update(straight_window(yaw=np.pi), np.zeros(3))
    assert aw.mode == "straight"
    with pytest.raises(ValueError, match=r"x_ref_window must have shape \(N, 3\)"):
        aw.update(np.zeros((4, 2)), np.zeros(3))
    with pytest.raises(ValueError, match="must be finite"):
        aw.update(straight_window(), np.array([0.0, np.nan, 0.0]))


# --- the authors' scheme: yaw error held small for hold_ticks ticks --------------------------
def _window(yaw: float) -> np.ndarray:
    return np.column_stack([np.arange(5) * 0.25, np.zeros(5), np.full(5, yaw)])


def test_yaw_hold_schedule_turns_holds_then_settles():
    from mwnav.navigation.adaptive import YawHoldSchedule

    s = YawHoldSchedule(hold_ticks=3)
    aw = AdaptiveWeights(s)
    assert aw.mode == "holding"
    assert aw.update(_window(0.5), np.zeros(3)) == s.turning
    modes = [aw.update(_window(0.01), np.zeros(3)) for _ in range(5)]
    assert modes == [s.holding] * 3 + [s.settled] * 2  # settled after more than 3 small ticks
    assert aw.update(_window(-0.2), np.zeros(3)) == s.turning  # a large error restarts the count
    assert aw.update(_window(0.0), np.zeros(3)) == s.holding
    # The yaw error is wrapped: 2*pi + 0.01 is a small error.
    assert aw.update(_window(2 * np.pi + 0.01), np.zeros(3)) == s.holding


def test_paper_weights_scale_controls_by_the_model_units():
    from mwnav.navigation.adaptive import PAPER_WEIGHTS, paper_weights
    from mwnav.robot import DiffDrive

    robot = DiffDrive()
    k_v, k_w = 1 / robot.wheel_radius, robot.wheel_separation / (2 * robot.wheel_radius)
    assert 9.5 < k_v < 10.5 and 1.9 < k_w < 2.2  # "v about 10x, w about 2x"
    for name, model in PAPER_WEIGHTS.items():
        si = paper_weights(name, robot=robot)
        ratio = si[0] / model[0]  # the common factor
        assert si[:3] == pytest.approx(tuple(ratio * q for q in model[:3]))
        assert si[3] == pytest.approx(ratio * model[3] * k_v**2)
        assert si[4] == pytest.approx(ratio * model[4] * k_w**2)
    with pytest.raises(ValueError, match="unknown weight set 'fast'"):
        paper_weights("fast")


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (
            {"tolerance": 0.0},
            "YawHoldSchedule.tolerance must be a finite real number > 0 rad, got 0.0",
        ),
        ({"hold_ticks": -1}, "YawHoldSchedule.hold_ticks must be an int >= 0, got -1"),
        ({"hold_ticks": 2.5}, "YawHoldSchedule.hold_ticks must be an int >= 0, got 2.5"),
        ({"settled": (1, 2, 3)}, "YawHoldSchedule.settled must be 5 finite real numbers >= 0"),
    ],
)
def test_yaw_hold_schedule_checks_its_fields(kwargs, match):
    from mwnav.navigation.adaptive import YawHoldSchedule

    with pytest.raises(ValueError, match=match):
        YawHoldSchedule(**kwargs)

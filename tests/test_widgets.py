"""Every notebook panel, driven as a user would: set a control in code, check what changed."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mwnav
from mwnav.mapping import KnownMap
from mwnav.viz import widgets as W

L_CELLS = [(0, 0), (1, 0), (2, 0), (3, 0), (3, 1), (3, 2), (3, 3)]


def _png(panel) -> bytes:
    value = panel.image.value
    assert value[:8] == b"\x89PNG\r\n\x1a\n", "the panel did not render a PNG"
    return value


# --- 01 --------------------------------------------------------------------------------------
def test_mapping_replay_slider_shows_each_frame():
    world = mwnav.GridWorld(4, (0, 0), (3, 3), [(0, 3)], [(2, 1), (2, 2)])
    kmap = KnownMap(4, protected=[(0, 0), (3, 3), (0, 3)])
    frames = [W.MappingFrame.capture(0.0, (0.5, 0.5, 0.0), kmap, [np.inf], [np.inf])]
    kmap.block([(2, 1)])
    frames.append(W.MappingFrame.capture(1.0, (0.5, 1.5, 0.0), kmap, [2.0, 2.0], [1.2, 1.4]))
    kmap.block([(2, 2)])
    frames.append(W.MappingFrame.capture(2.0, (0.5, 2.5, 0.0), kmap))
    panel = W.mapping_replay_panel(world, frames)
    assert panel.current is frames[0] and "0 cells blocked" in panel.label.value
    assert "16 graph vertices" in panel.label.value and "0 hit points" in panel.label.value
    first = _png(panel)
    panel.frame.value = 1
    assert panel.current is frames[1]
    assert "1 cells blocked" in panel.label.value and "2 hit points" in panel.label.value
    panel.frame.value = 2
    assert "2 cells blocked" in panel.label.value and "14 graph vertices" in panel.label.value
    assert _png(panel) != first
    # A frame is a snapshot: later changes to the map do not leak into it.
    kmap.block([(1, 1)])
    assert frames[2].blocked == {(2, 1), (2, 2)} and frames[2].graph.number_of_nodes() == 14
    with pytest.raises(ValueError, match="at least one MappingFrame"):
        W.mapping_replay_panel(world, [])


# --- 03 --------------------------------------------------------------------------------------
def test_yaw_dials_follow_algorithm_2():
    panel = W.yaw_dials_panel()  # the paper's example: pi -> -pi/2
    r = panel.result
    assert r.fixed_ref == pytest.approx(3 * math.pi / 2) and r.direction == "counter-clockwise"
    assert r.turn == pytest.approx(math.pi / 2) and r.naive_turn == pytest.approx(-3 * math.pi / 2)
    assert "lines 5-10" in panel.label.value and "<b>counter-clockwise</b>" in panel.label.value
    panel.yaw_ref.value = math.pi  # a reference on the discontinuity itself
    panel.yaw_cur.value = -3.0
    r = panel.result
    assert r.fixed_cur == pytest.approx(-3.0 + 2 * math.pi) and r.fixed_ref == math.pi
    assert r.direction == "clockwise" and "lines 1-4" in panel.label.value
    panel.yaw_cur.value, panel.yaw_ref.value = 0.2, 1.0
    assert panel.result.turn == pytest.approx(0.8) and "no fix needed" in panel.label.value
    assert panel.result == W.YawFix(0.2, 1.0, 0.2, 1.0, 0.8, 0.8, panel.result.branch)
    _png(panel)


def test_path_resolution_panel_counts_points():
    panel = W.path_resolution_panel(L_CELLS)
    adaptive = len(panel.path)
    assert f"adaptive resolution: {adaptive} points" in panel.label.value
    panel.adaptive.value = False
    panel.resolution.value = 4
    assert len(panel.path) == 6 * (4 + 1) + 1  # 6 segments, 4 points between each pair of cells
    assert "fixed resolution: 31 points" in panel.label.value
    panel.resolution.value = 1
    assert len(panel.path) == 6 * 2 + 1
    panel.adaptive.value = True
    panel.straight_resolution.value = 0
    assert len(panel.path) < adaptive  # sparser straight runs, the turn as dense as before
    np.testing.assert_allclose(panel.path.points[-1], (3.5, 3.5))


def test_corrective_turn_panel_hides_points_after_a_far_turn():
    panel = W.corrective_turn_panel(L_CELLS, horizon=20)
    turn = panel.path.points[panel.path.turn_indices[0]]
    np.testing.assert_allclose(turn, (3.5, 0.5))
    # 3 m before the turn, the window ends at the turning point: nothing north of y = 0.5.
    assert np.all(panel.window[:, 1] == 0.5) and "points after the turn hidden" in panel.label.value
    np.testing.assert_allclose(panel.window[-1, :2], turn)
    panel.turn_correction.value = False
    assert panel.window[:, 1].max() > 0.5 and "filter off" in panel.label.value
    panel.turn_correction.value = True
    panel.distance.value = 2.8  # 0.2 m before the corner: within the 0.43 m threshold
    assert panel.window[:, 1].max() > 0.5 and "within the threshold" in panel.label.value
    panel.threshold.value = 0.1
    assert np.all(panel.window[:, 1] == 0.5)
    panel.distance.value = panel.distance.max
    assert "past the last turn" in panel.label.value
    _png(panel)


def test_corrective_turn_robot_moves_with_every_slider_step():
    panel = W.corrective_turn_panel(L_CELLS, horizon=20)
    pictures = set()
    for d in (1.0, 1.05, 1.1):  # between two path points (0.5 m apart)
        panel.distance.value = d
        robot = next(p for p in panel.fig.axes[0].patches if p.get_gid() == "robot")
        assert math.isclose(robot.center[0], 0.5 + d) and robot.center[1] == 0.5
        pictures.add(_png(panel))
    assert len(pictures) == 3


def test_panels_show_their_picture_at_natural_size_beside_the_label():
    panel = W.yaw_dials_panel()
    assert "mwnav-panel" in panel._dom_classes
    body = panel.children[-1]
    assert body.children == (panel.image, panel.label)
    # A flex box would stretch the picture to the cell's width: it must keep its own.
    assert panel.image.layout.align_self == "flex-start" and panel.image.layout.width == "auto"
    assert body.layout.flex_flow == "row wrap"  # the label goes below on a narrow screen
    primary = [w for w in panel.children if "mwnav-primary" in w._dom_classes]
    assert primary == [panel.yaw_ref]


# --- 04 --------------------------------------------------------------------------------------
def test_shooting_panel_compares_both_transcriptions():
    config = mwnav.PathConfig(resolution=10)
    path = mwnav.build_reference_path(L_CELLS, config=config, adaptive=False)
    panel = W.shooting_panel(path, config=mwnav.MPCConfig(horizon=10), ticks=3, horizons=(5, 10, 5))
    first = panel.stats
    assert {s.horizon for s in first.values()} == {10} and "N = 10" in panel.label.value
    panel.horizon.value = 5
    stats = panel.stats
    assert {name: s.shooting for name, s in stats.items()} == {
        "single": "single",
        "multiple": "multiple",
    }
    for s in stats.values():
        assert s.horizon == 5 and s.prediction.shape == (6, 3) and len(s.iterations) == 3
        assert s.solve_ms > 0 and s.build_s > 0
    np.testing.assert_allclose(stats["single"].first_control, stats["multiple"].first_control,
                               atol=1e-4)  # fmt: skip
    assert "N = 5" in panel.label.value and "multiple" in panel.label.value
    lines = {line.get_gid(): line for line in panel.fig.axes[0].lines if line.get_gid()}
    np.testing.assert_allclose(lines["multiple"].get_xydata(), stats["multiple"].prediction[:, :2])
    panel.horizon.value = 10
    assert panel.stats["single"] is first["single"]  # cached: no rebuild when coming back


# --- 02 --------------------------------------------------------------------------------------
def test_ordering_panel_follows_gamma_and_n():
    panel = W.ordering_panel(n=6, n_range=(4, 7), worlds=2, repeats=2, gammas=(1.0, 2.0, 4.0))
    assert panel.point.n == 6 and panel.point.gamma == 2.0
    assert panel.point.computation == pytest.approx(0.5)  # ceil(4! / 2) of 4! orders
    panel.gamma.value = 1.0
    assert panel.point.accuracy == 1.0 and panel.point.computation == 1.0
    assert "accuracy 100 %" in panel.label.value
    panel.gamma.value = 4.0
    assert panel.point.computation == pytest.approx(0.25)
    lines = {line.get_gid(): line for line in panel.fig.axes[0].lines if line.get_gid()}
    np.testing.assert_allclose(lines["computation"].get_ydata(), [100, 50, 25])
    assert lines["gamma"].get_xdata()[0] == 4.0
    panel.n_waypoints.value = 7
    assert panel.point.n == 7 and "120 orders" in panel.fig.axes[0].get_title()
    assert panel.point.computation == pytest.approx(30 / 120)
    # gamma = 1 always finds the optimum, the one exact computed
    for start, waypoints, goal, best in panel.instances(7):
        assert best == mwnav.ordering.best_cost(start, waypoints, goal).cost


# --- 05 and 06: closed-loop panels (short missions on tiny worlds) ------------------------------
def _corridor(size: int = 4) -> mwnav.GridWorld:
    free = {(i, 0) for i in range(size)} | {(size - 1, j) for j in range(size)}
    every = {(i, j) for i in range(size) for j in range(size)}
    return mwnav.GridWorld(size, (0, 0), (size - 1, size - 1), [], every - free)


@pytest.mark.slow
def test_adaptive_panel_runs_what_its_controls_say():
    world = _corridor()
    panel = W.adaptive_panel(world, features=mwnav.Features(False, False, False), max_time=20.0)
    assert panel.result is None and "press Run" in panel.label.value
    panel.q_xy.value, panel.q_yaw.value, panel.r_v.value, panel.r_w.value = 20.0, 2.0, 0.5, 0.2
    assert panel.config.Q == (20.0, 20.0, 2.0) and panel.config.R == (0.5, 0.2)
    first = panel.run()
    assert panel.result is first and panel.previous is None
    assert "<b>no features</b>, Q, R = (20.0, 20.0, 2.0, 0.5, 0.2)" in panel.label.value
    panel.turn_correction.value = panel.adaptive_weights.value = True
    second = panel.run()
    assert panel.previous is first and panel.result is second
    assert panel.runs[-1][1] == mwnav.Features(False, True, True)
    assert "<b>TC+AW</b>, adaptive weight schedule" in panel.label.value
    assert f"{second.metrics.cte_rms:.3f} m" in panel.label.value
    legend = panel.fig.axes[0].get_legend_handles_labels()[1]
    assert any(t.startswith("current run: TC+AW;") for t in legend), legend
    assert any(t.startswith("previous run: no features, Q 20/20/2, R 0.5/0.2;") for t in legend)
    lines = {line.get_gid(): line for line in panel.fig.axes[0].lines if line.get_gid()}
    np.testing.assert_allclose(lines["current"].get_xdata(), second.trajectory.x)
    np.testing.assert_allclose(lines["previous"].get_xdata(), first.trajectory.x)
    assert second.metrics.reached == [world.goal]
    _png(panel)


def test_adaptive_panel_names_runs_that_differ_only_in_q_apart():
    features = mwnav.Features(False, True, False)
    config = mwnav.MPCConfig()
    other = mwnav.MPCConfig(Q=(config.Q[0], config.Q[1], 2 * config.Q[2]))
    from mwnav.viz.panels_control import run_name

    assert run_name(features, config) != run_name(features, other)
    assert run_name(mwnav.Features(False, False, False), config).startswith("no features, Q ")
    assert run_name(mwnav.Features(), other) == "AR+TC+AW"  # adaptive: Q and R are unused


@pytest.mark.slow
def test_mission_panel_runs_on_its_button():
    options = {"size": 4, "n_waypoints": 1, "n_obstacles": (1, 2)}
    panel = W.mission_panel(seed=3, world_options=options, max_time=40.0, animation=False)
    assert panel.result is None and panel.world() == mwnav.GridWorld.random(3, **options)
    panel.method.value, panel.gamma.value = "probabilistic", 1.0
    panel.adaptive_resolution.value = False
    panel.run_button.click()  # what the button does: run the mission
    r = panel.result
    assert r is not None and r.world == panel.world()
    assert r.metrics.reached[-1] == r.world.goal and r.metrics.success
    assert "seed 3, TC+AW, probabilistic" in panel.label.value and panel.animation.value == ""
    panel.show_animation.value = True
    panel.seed.value = 4
    r = panel.run()
    assert r.world == mwnav.GridWorld.random(4, **options)
    assert "srcdoc=" in panel.animation.value and "seed 4" in panel.label.value
    _png(panel)


# --- controls that do nothing say so; sizes; the replay's pace -------------------------------
def _px(width: str) -> float:
    assert width.endswith("em"), width
    return 13 * float(width[:-2])  # JupyterLab's 13 px font


def test_a_long_slider_label_leaves_the_track_room():
    panel = W.ordering_panel(n=5, n_range=(4, 6), worlds=1, repeats=1, gammas=(1.0, 2.0))
    for slider in (panel.n_waypoints, panel.gamma):
        label_px = 7 * len(slider.description)  # a generous 7 px per character
        track_px = _px(slider.layout.width) - label_px - 60  # the readout takes about 60 px
        assert track_px >= 120, (slider.description, slider.layout.width, track_px)
        assert _px(slider.layout.width) <= 900


def test_resolution_controls_grey_out_in_the_mode_that_ignores_them():
    panel = W.path_resolution_panel(L_CELLS)
    assert panel.adaptive.value and panel.resolution.disabled
    assert "adaptive" in panel.resolution.tooltip and "unused" in panel.label.value
    assert not panel.turn_resolution.disabled and not panel.straight_resolution.disabled
    panel.adaptive.value = False
    assert not panel.resolution.disabled and panel.resolution.tooltip is None
    assert panel.turn_resolution.disabled and panel.straight_resolution.disabled


def test_turn_controls_grey_out_where_no_turn_is_in_reach():
    panel = W.corrective_turn_panel(L_CELLS + [(3, 4), (3, 5), (3, 6)], horizon=6)
    assert panel.distance.value == 0.0 and "beyond the horizon" in panel.label.value
    assert panel.turn_correction.disabled and panel.threshold.disabled
    panel.distance.value = 2.0  # the corner is inside the window now
    assert not panel.turn_correction.disabled and not panel.threshold.disabled
    panel.turn_correction.value = False
    assert panel.threshold.disabled and "turn correction is off" in panel.threshold.tooltip
    panel.turn_correction.value = True
    panel.distance.value = panel.distance.max  # past the last turn
    assert "past the last turn" in panel.label.value and panel.turn_correction.disabled


def test_gamma_and_the_weights_grey_out_when_unused():
    panel = W.mission_panel(seed=3, world_options={"size": 4, "n_waypoints": 1}, animation=False)
    assert panel.method.value == "exact" and panel.gamma.disabled
    panel.method.value = "probabilistic"
    assert not panel.gamma.disabled
    panel.method.value = "greedy"
    assert panel.gamma.disabled and "probabilistic" in panel.gamma.tooltip
    adaptive = W.adaptive_panel(_corridor(), features=mwnav.Features(False, False, True))
    assert all(s.disabled for s in (adaptive.q_xy, adaptive.q_yaw, adaptive.r_v, adaptive.r_w))
    adaptive.adaptive_weights.value = False
    assert not any(s.disabled for s in (adaptive.q_xy, adaptive.r_w))


def test_mapping_replay_keeps_one_colour_scale_and_paces_play_to_its_draws():
    world = mwnav.GridWorld(4, (0, 0), (3, 3), [(0, 3)], [(2, 1), (2, 2)])
    kmap = KnownMap(4, protected=[(0, 0), (3, 3), (0, 3)])
    frames = [W.MappingFrame.capture(0.0, (0.5, 0.5, 0.0), kmap)]
    kmap.block([(2, 1)])
    kmap.block([(2, 2)])
    frames.append(W.MappingFrame.capture(1.0, (0.5, 1.5, 0.0), kmap, [2.0, 2.0], [1.2, 1.4]))
    panel = W.mapping_replay_panel(world, frames)

    def scale():
        image = panel.fig.axes[0].images[0]
        return image.norm.vmin, image.norm.vmax

    first = scale()
    panel.frame.value = 1
    assert scale() == first, "the colour scale changed between frames"
    assert panel.play.interval >= 300
    assert panel.pace(0.8) >= 1200  # a 0.8 s draw: a step of at least 1.2 s
    assert panel.pace(0.01) == 300


# --- pictures for given values: the widget and the course site draw the same ----------------
def test_render_gives_the_pictures_the_widget_shows():
    panel = W.ordering_panel(n=5, n_range=(4, 6), worlds=1, repeats=1, gammas=(1.0, 2.0, 4.0))
    panel.gamma.value = 4.0  # through the widget's callback
    shown = _png(panel)
    other = W.ordering_panel(n=5, n_range=(4, 6), worlds=1, repeats=1, gammas=(1.0, 2.0, 4.0))
    assert other.render({"gamma": 4.0}) == shown and other.gamma.value == 4.0
    assert other.render({"gamma": 1.0}) != shown
    with pytest.raises(ValueError, match="no control 'beta'"):
        other.render({"beta": 1.0})


def test_precompute_covers_the_site_grid_and_puts_the_controls_back():
    panel = W.ordering_panel(n=6, n_range=(4, 7), worlds=1, repeats=1, gammas=(1.0, 2.0, 4.0))
    assert panel.site_grid() == {"n_waypoints": (4, 5, 6), "gamma": (1.0, 2.0, 4.0)}
    before = _png(panel)
    out = panel.precompute()
    assert [c["name"] for c in out["controls"]] == ["n_waypoints", "gamma"]
    assert out["controls"][1]["model_id"] == panel.gamma.model_id
    assert len(out["frames"]) == 9 == len(set(out["frames"].values()))  # 9 distinct pictures
    assert "gamma = 4.00" in out["labels"]["[5, 4.0]"]
    assert panel.gamma.value == 2.0 and panel.n_waypoints.value == 6 and _png(panel) == before
    path = mwnav.build_reference_path(L_CELLS, config=mwnav.PathConfig(resolution=10))
    shooting = W.shooting_panel(path, ticks=2, horizons=(5, 15, 5))
    assert shooting.site_grid() == {"horizon": (5, 10, 15)}


@pytest.mark.slow
def test_adaptive_panel_precomputes_each_switch_combination_as_one_run():
    panel = W.adaptive_panel(_corridor(), features=mwnav.Features(False, False, False),
                             max_time=15.0)  # fmt: skip
    panel.run()
    shown = panel.result
    out = panel.precompute()
    assert len(out["frames"]) == 8 and len(set(out["frames"].values())) >= 4
    assert "<b>AR+TC+AW</b>" in out["labels"]["[true, true, true]"]
    assert "<b>no features</b>" in out["labels"]["[false, false, false]"]
    assert panel.result is shown and len(panel.runs) == 1  # the notebook's run is back

"""Whole missions: a closed-loop regression against a stored trajectory, the result's contract,
and ``mwnav run`` on good and bad input."""

import json
import runpy
from pathlib import Path

import numpy as np
import pytest

from mwnav import Features, GridWorld, MPCConfig
from mwnav.cli.main import main as cli_main
from mwnav.events import EventKind
from mwnav.mission import MissionConfig, MissionResult, simulate

DATA = Path(__file__).parent / "data"
SPEC = json.loads((DATA / "regression_mission.json").read_text())  # the world and the run
REFERENCE = DATA / "regression_mission.npz"
FIELDS = ("t", "x", "y", "yaw", "v", "w")


def _regression_world() -> GridWorld:
    # Small and fixed: two waypoints around an L of obstacles, so the run has turns, a discovery
    # and a replan, and finishes in a few hundred ticks.
    return GridWorld.from_json(json.dumps(SPEC["world"]))


@pytest.fixture(scope="module")
def regression_run() -> MissionResult:
    return simulate(_regression_world(), **SPEC["simulate"])


def test_closed_loop_matches_the_stored_reference_trajectory(regression_run):
    """Tolerance: 2 cm and 0.02 rad pointwise. IPOPT's iterates differ in the last bits across BLAS
    builds; over a closed loop those differences stay far below a centimetre unless the behaviour
    changed (a different path, a different turn), which moves the robot by decimetres.

    The stored trajectory is only read here: ``python scripts/regenerate_golden.py`` runs the
    mission of ``tests/data/regression_mission.json`` and rewrites it, when a change of
    behaviour is meant."""
    traj = regression_run.trajectory
    ref = np.load(REFERENCE)
    assert len(traj.t) == len(ref["t"]), "the mission took a different number of ticks"
    for k, tol in zip(FIELDS, (1e-9, 0.02, 0.02, 0.02, 0.02, 0.05), strict=True):
        np.testing.assert_allclose(getattr(traj, k), ref[k], atol=tol, err_msg=k)


def test_the_regeneration_script_writes_what_the_test_compares(regression_run, tmp_path, capsys):
    script = runpy.run_path(str(Path(__file__).parents[1] / "scripts" / "regenerate_golden.py"))
    out = tmp_path / "golden.npz"
    assert script["main"](["--out", str(out)]) == 0
    assert f"wrote {out}" in capsys.readouterr().out
    written = np.load(out)
    for k in FIELDS:  # the same mission as the fixture's, in the same process: the same floats
        np.testing.assert_allclose(written[k], getattr(regression_run.trajectory, k), atol=1e-9)


def test_regression_mission_succeeds_with_its_events(regression_run):
    m = regression_run.metrics
    assert m.success and m.collisions == 0
    assert m.reached[-1] == (4, 4) and set(m.reached) == {(4, 0), (2, 2), (4, 4)}
    assert regression_run.order == m.reached
    assert regression_run.discovered <= set(_regression_world().obstacles)
    assert regression_run.events_of(EventKind.OBSTACLE_FOUND)
    assert m.cte_rms < 0.10
    assert 0 < m.traversal_time < 120.0
    assert m.control_hz > 0 and m.realtime_factor > 0


def test_result_arrays_line_up(regression_run):
    r = regression_run
    n = len(r.trajectory.t)
    assert all(len(getattr(r.trajectory, k)) == n for k in FIELDS)
    assert r.references.shape[1] == 3 and len(r.references) == len(r.cte) <= n
    assert np.all(np.diff(r.trajectory.t) > 0)
    assert all(p.ndim == 2 and p.shape[1] == 2 for p in r.paths)


def test_result_to_json_round_trips_metrics_and_events(regression_run):
    data = json.loads(regression_run.to_json(trajectory=True))
    assert data["metrics"]["success"] is True
    assert data["metrics"]["reached"][-1] == [4, 4]
    kinds = {e["kind"] for e in data["events"]}
    assert {"replanned", "waypoint_reached", "obstacle_found"} <= kinds
    assert len(data["trajectory"]["x"]) == len(regression_run.trajectory.x)
    assert GridWorld.from_json(json.dumps(data["world"])) == _regression_world()


def test_features_off_still_completes_the_regression_world():
    result = simulate(_regression_world(), features=Features(False, False, False), max_time=150)
    assert result.metrics.reached[-1] == (4, 4)


def test_simulate_rejects_bad_arguments():
    with pytest.raises(TypeError, match="GridWorld"):
        simulate({"size": 5})
    with pytest.raises(ValueError, match="max_time"):
        simulate(_regression_world(), max_time=0)
    with pytest.raises(ValueError, match="control_period"):
        MissionConfig(control_period=-1.0)


def test_mwnav_run_writes_json_and_png(tmp_path, capsys):
    world_file = tmp_path / "world.json"
    world_file.write_text(_regression_world().to_json())
    out_json, out_png = tmp_path / "m.json", tmp_path / "m.png"
    code = cli_main(
        [
            "run",
            "--world",
            str(world_file),
            "--quiet",
            "--json",
            str(out_json),
            "--png",
            str(out_png),
        ]
    )
    printed = capsys.readouterr().out
    assert code == 0
    assert "cross-track error RMS (m)" in printed
    assert ["success", "True"] in [line.split() for line in printed.splitlines()]
    assert json.loads(out_json.read_text())["metrics"]["success"] is True
    assert out_png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_mwnav_run_says_why_a_mission_ended_early(capsys):
    # Without GPS and IMU the robot is soon lost and, 40 s later, ends the mission: the printout
    # names the reason, not only the JSON.
    code = cli_main(["run", "--seed", "5", "--noise", "realistic", "--fault", "gps-imu-gone",
                     "--size", "6", "--waypoints", "2", "--quiet"])  # fmt: skip
    printed = capsys.readouterr().out
    assert code == 1
    assert "x localization_lost" in printed
    (ending,) = [line for line in printed.splitlines() if line.startswith("ended at ")]
    assert "localisation lost" in ending


def test_mwnav_run_bad_world_exits_2_with_the_invalid_world_message(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text('{"size": 5, "start": [0, 0], "goal": [4, 4], "waypoints": [[9, 9]], '
                   '"obstacles": []}')  # fmt: skip
    assert cli_main(["run", "--world", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "--world" in err and "(9, 9)" in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert cli_main(["run", "--world", str(tmp_path / "missing.json")]) == 2
    assert cli_main(["run", "--gamma", "0.5"]) == 2


def test_mwnav_run_unknown_solver_is_a_clear_error(capsys):
    assert cli_main(["run", "--solver", "magic", "--quiet"]) == 2
    assert "solver" in capsys.readouterr().err


def test_fast_solver_mission_also_succeeds():
    result = simulate(_regression_world(), mpc=MPCConfig(solver="rti"), max_time=120.0)
    assert result.metrics.success


def test_noisy_sensors_with_the_pose_filter_still_complete_the_mission():
    """Realistic noise on every sensor: the EKF and the log-odds map keep the map clean."""
    from mwnav.sim import noise_preset

    config = MissionConfig(sim=noise_preset("realistic"))
    world = GridWorld.random(1)
    result = simulate(world, config=config, seed=1, max_time=300.0)
    assert result.metrics.success, result.metrics.table()
    assert result.discovered <= world.obstacles
    assert result.log.position_std[1:].max() < 0.1  # the filter knew where it was


def test_success_is_judged_against_the_ground_truth(monkeypatch):
    # Make the navigator wrongly give up on a reachable waypoint (as a falsely confirmed wall
    # would): the goal is still reached, but the mission is not a success.
    import mwnav.navigation.targets as targets
    from mwnav.mapping.reachability import Reachability, check_reachability

    def walled_2_2(known_map, source, target):
        if tuple(target) == (2, 2):
            return Reachability(False, True)
        return check_reachability(known_map, source, target)

    monkeypatch.setattr(targets, "check_reachability", walled_2_2)
    result = simulate(_regression_world(), max_time=120.0)
    assert result.metrics.reached[-1] == (4, 4) and result.metrics.collisions == 0
    assert result.metrics.unreachable == [(2, 2)]
    assert not result.metrics.success


def test_time_consistent_window_option_completes_with_the_rti_solver():
    from mwnav.navigation.navigator import NavigatorConfig

    config = MissionConfig(navigator=NavigatorConfig(resample_window=True))
    result = simulate(_regression_world(), mpc=MPCConfig(solver="rti"), config=config)
    assert result.metrics.success and result.metrics.cte_rms < 0.06


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"config": "x"}, "config must be a MissionConfig"),
        ({"features": "x"}, "features must be a Features"),
        ({"mpc": "ipopt"}, "mpc must be a MPCConfig"),
        ({"seed": -1}, "seed must be an int >= 0"),
    ],
)
def test_simulate_names_a_bad_argument(kwargs, words):
    with pytest.raises((TypeError, ValueError), match=words):
        simulate(_regression_world(), **kwargs)

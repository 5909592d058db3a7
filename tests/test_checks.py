"""The checks vocabulary (``mwnav.checks``) and every settings class that speaks it.

A real number is any ``numbers.Real`` but a bool; an int any ``numbers.Integral`` but a bool;
numpy scalars are both. Every settings class refuses ``True`` for a real field and an int field,
and accepts ``np.float32`` and ``np.int64``, with an :class:`InvalidSetting` naming the field.
"""

from __future__ import annotations

import dataclasses
import math
import os
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from mwnav import checks
from mwnav.checks import InvalidSetting


@pytest.mark.parametrize(
    "value", [2, 2.5, np.float32(2.0), np.float64(2.0), np.int64(2), Fraction(5, 2)]
)
def test_real_numbers_accepted(value):
    assert checks.real(value, "X.f") == float(value)
    assert isinstance(checks.real(value, "X.f"), float)


@pytest.mark.parametrize("value", [True, False, np.bool_(True), "2", None, 1j, [2.0], math.nan])
def test_not_real_numbers_refused(value):
    with pytest.raises(InvalidSetting, match=r"^X\.f must be a finite real number, got "):
        checks.real(value, "X.f")


def test_infinity_only_when_asked():
    with pytest.raises(InvalidSetting, match="finite"):
        checks.positive(math.inf, "X.f")
    assert checks.positive(math.inf, "X.f", finite=False) == math.inf
    with pytest.raises(InvalidSetting, match="must be a real number > 0, got nan"):
        checks.positive(math.nan, "X.f", finite=False)


def test_bounds_open_and_closed():
    assert checks.positive(1e-300, "X.f") == 1e-300
    with pytest.raises(InvalidSetting, match="> 0, got 0"):
        checks.positive(0, "X.f")
    assert checks.non_negative(0, "X.f") == 0.0
    with pytest.raises(InvalidSetting, match=">= 0, got -1e-09"):
        checks.non_negative(-1e-9, "X.f")
    assert checks.real(0.1, "X.f", lo=0, hi=0.1, lo_open=True) == 0.1
    with pytest.raises(InvalidSetting, match=r"in \(0, 0.1\] s, got 0.2"):
        checks.real(0.2, "X.f", lo=0, hi=0.1, lo_open=True, unit="s")
    with pytest.raises(InvalidSetting, match="< 0"):
        checks.real(0.0, "X.f", hi=0, hi_open=True)
    assert checks.positive(None, "X.f", optional=True) is None
    with pytest.raises(InvalidSetting, match="> 0 or None, got 0"):
        checks.positive(0, "X.f", optional=True)
    with pytest.raises(InvalidSetting, match="> 0, got None"):
        checks.positive(None, "X.f")


@pytest.mark.parametrize("value", [3, np.int64(3), np.int32(3), np.uint8(3)])
def test_ints_accepted(value):
    out = checks.integer(value, "X.n", lo=0)
    assert out == 3 and type(out) is int


@pytest.mark.parametrize("value", [True, np.bool_(False), 3.0, np.float32(3), "3", None])
def test_not_ints_refused(value):
    with pytest.raises(InvalidSetting, match=r"^X\.n must be an int >= 0, got "):
        checks.integer(value, "X.n", lo=0)


def test_int_bounds():
    assert checks.integer(9, "X.n", lo=0, hi=9) == 9
    with pytest.raises(InvalidSetting, match="X.n must be an int from 0 to 9, got 10"):
        checks.integer(10, "X.n", lo=0, hi=9)


def test_probability_and_names_and_flags():
    assert checks.probability(np.float32(0.5), "X.p") == 0.5
    assert checks.probability(0, "X.p") == 0.0 and checks.probability(1, "X.p") == 1.0
    for bad in (1.01, -0.01, True, math.nan):
        with pytest.raises(InvalidSetting, match=r"X.p must be a probability in \[0, 1\]"):
            checks.probability(bad, "X.p")
    with pytest.raises(InvalidSetting, match=r"in \(0, 1\), got 0"):
        checks.probability(0, "X.p", open_=True)
    assert checks.one_of("b", "X.s", ("a", "b")) == "b"
    for bad in ("c", ["a"], None):
        with pytest.raises(InvalidSetting, match="X.s must be one of 'a', 'b', got "):
            checks.one_of(bad, "X.s", ("a", "b"))
    assert checks.boolean(np.bool_(True), "X.b") is True
    with pytest.raises(InvalidSetting, match="X.b must be a bool, got 1"):
        checks.boolean(1, "X.b")


def test_sequences_of_reals():
    assert checks.reals(np.array([1, 2.5]), "X.q", size=2, lo=0) == (1.0, 2.5)
    for bad in ((1.0,), (1.0, True), (1.0, -1.0), (1.0, math.inf), 3.0, "ab"):
        with pytest.raises(InvalidSetting, match="X.q must be 2 finite real numbers >= 0"):
            checks.reals(bad, "X.q", size=2, lo=0)
    assert checks.interval((np.float32(-1), 1), "X.b") == (-1.0, 1.0)
    with pytest.raises(InvalidSetting, match=r"X.b must be \(lo, hi\) finite with lo < hi"):
        checks.interval((1, 1), "X.b")


def test_invalid_setting_is_a_value_and_a_type_error():
    assert issubclass(InvalidSetting, ValueError) and issubclass(InvalidSetting, TypeError)


def test_long_values_are_cut_in_the_message():
    with pytest.raises(InvalidSetting) as err:
        checks.real("9" * 5000, "X.f")
    assert len(str(err.value)) < 120 and "(5002 characters)" in str(err.value)


def test_paths_to_write(tmp_path):
    a_file = tmp_path / "a_file"
    a_file.write_text("")
    assert checks.path_to_write(tmp_path / "new" / "x.json", "--json") == tmp_path / "new/x.json"
    cases = [
        (lambda: checks.path_to_write(tmp_path, "--json"), "is a directory"),
        (lambda: checks.path_to_write(a_file / "x.json", "--json"), "is a file, not a folder"),
        (lambda: checks.path_to_write("x.txt", "--json", suffixes=(".json",)), "end in .json"),
        (lambda: checks.path_to_write("d" * 256 + ".json", "--json"), "261 bytes"),
        (lambda: checks.path_to_write("a/" * 2100 + "x", "--json"), "a path of 4201 bytes"),
        (lambda: checks.path_to_write(3, "--json"), "must be a path"),
        (lambda: checks.folder_to_write(a_file, "--out"), "is a file, not a folder"),
        (lambda: checks.folder_to_write(tmp_path / ("d" * 300), "--out"), "at most 255"),
        (lambda: checks.folder_to_write("", "--out"), "--out '': an empty path"),
        (lambda: checks.path_to_write("", "--json"), "--json '': an empty path"),
    ]
    for call, words in cases:
        with pytest.raises(InvalidSetting, match=words):
            call()
    assert checks.folder_to_write(tmp_path / "new", "--out") == tmp_path / "new"
    assert not (tmp_path / "new").exists()  # checking creates nothing


def test_an_output_that_cannot_be_written_says_what_failed_and_why(tmp_path):
    from mwnav.arguments import UsageError, prepare_outputs

    locked = tmp_path / "locked"
    locked.mkdir()
    (locked / "old.json").write_text("{}")
    locked.chmod(0o500)  # files in it can be neither created nor replaced
    try:
        cases = [
            ({"--out": Path("/proc/mwnav-x")}, "cannot create the folder '/proc/mwnav-x': No such"),
            ({"--png": Path("/proc/x.png")}, "cannot create a file in '/proc': No such"),
        ]
        if os.geteuid() != 0:  # root writes anywhere
            cases.append(({"--json": locked / "x.json"}, "cannot create a file in .*Permission"))
        for outputs, words in cases:
            with pytest.raises(UsageError, match=words):
                prepare_outputs(outputs, folders=["--out"])
    finally:
        locked.chmod(0o700)


def _settings():
    """(make(**fields) -> instance, real field, int field or None) for every settings class."""
    from mwnav.course.grade import GradeLimits
    from mwnav.estimation import EstimatorConfig
    from mwnav.mapping.known_map import MapConfig
    from mwnav.mapping.scan_votes import ScanVoteRule
    from mwnav.mission import MissionConfig
    from mwnav.mpc import MPCConfig
    from mwnav.navigation.adaptive import WeightSchedule, YawHoldSchedule
    from mwnav.navigation.authors import StoppedReach, SwitchTiedWeights
    from mwnav.navigation.config import NavigatorConfig
    from mwnav.navigation.contact import ContactConfig
    from mwnav.navigation.localization import LocalizationConfig
    from mwnav.ordering.heuristic import HeuristicConfig
    from mwnav.reference.paths import PathConfig
    from mwnav.robot import DiffDrive
    from mwnav.sim import GpsConfig, ImuConfig, LidarConfig, OdometryConfig, SimConfig

    def made(cls, base=None):
        base = cls() if base is None else base
        return lambda **kw: dataclasses.replace(base, **kw)

    return [
        (made(DiffDrive), "max_angular_speed", None),
        (made(NavigatorConfig), "cruise_speed", "max_recoveries"),
        (made(MapConfig), "l_hit", "confirm_hits"),
        (made(MPCConfig), "dt", "horizon"),
        (made(SimConfig), "mass", None),
        (made(GpsConfig), "noise_std", None),
        (made(ImuConfig), "dropout", None),
        (made(OdometryConfig), "scale_error", None),
        (made(LidarConfig), "max_range", "n_rays"),
        (made(EstimatorConfig), "gps_std", "max_rejections"),
        (made(LocalizationConfig), "lost_std", "blind_ticks"),
        (made(ContactConfig), "backoff_time", "max_contacts"),
        (made(PathConfig), "turn_threshold", "resolution"),
        (made(WeightSchedule), "turn_enter", None),
        (made(YawHoldSchedule), "tolerance", "hold_ticks"),
        (made(ScanVoteRule), "protect_radius", "block_over"),
        (made(StoppedReach), "tolerance", "ticks"),
        (made(HeuristicConfig), "seconds", "kicks"),
        (made(MissionConfig), "control_period", None),
        (made(GradeLimits), "timeout", "memory_mb"),
        (made(SwitchTiedWeights, SwitchTiedWeights.paper()), None, None),
    ]


SETTINGS = _settings()


@pytest.mark.parametrize(
    ("make", "real", "whole"), SETTINGS, ids=[repr(s[0]()).split("(")[0] for s in SETTINGS]
)
def test_every_settings_class_speaks_the_vocabulary(make, real, whole):
    default = make()
    owner = type(default).__name__
    if real is not None:
        value = getattr(default, real)
        value = 0.5 if value is None else value
        assert getattr(make(**{real: np.float32(value)}), real) == pytest.approx(value, rel=1e-6)
        with pytest.raises(InvalidSetting, match=rf"^{owner}\.{real} must be .*, got True"):
            make(**{real: True})
    if whole is not None:
        value = getattr(default, whole)
        assert getattr(make(**{whole: np.int64(value)}), whole) == value
        with pytest.raises(InvalidSetting, match=rf"^{owner}\.{whole} must be an int.*, got True"):
            make(**{whole: True})
    if owner == "SwitchTiedWeights":
        with pytest.raises(InvalidSetting, match="SwitchTiedWeights.fixed must be 5 finite real"):
            make(fixed=(True, 1, 1, 1, 1))
        tied = make(v_bounds=(np.float32(-1), np.float32(1)))
        assert tied.v_bounds == (-1.0, 1.0)


def test_gamma_is_checked_in_one_place_with_one_exception():
    from mwnav.ordering import order_waypoints
    from mwnav.ordering.permutations import sample_size
    from mwnav.ordering.planner import OrderingPlanner

    calls = [
        lambda g: order_waypoints((0, 0), [(1, 1)], (2, 2), method="probabilistic", gamma=g),
        lambda g: sample_size(4, g),
        lambda g: OrderingPlanner(gamma=g),
    ]
    for call in calls:
        assert call(np.float32(2.0)) is not None
        for bad in (True, 0.5, math.inf, "2"):
            with pytest.raises(InvalidSetting, match="gamma must be a finite real number >= 1"):
                call(bad)


def test_no_settings_module_keeps_its_own_number_check():
    root = Path(__file__).resolve().parents[1] / "mwnav"
    for path in root.rglob("*.py"):
        text = path.read_text()
        for pattern in ("def _number(v", "def _is_number(v", "def is_number(", "def _finite_n"):
            assert pattern not in text, f"{path.relative_to(root)}: {pattern} (use mwnav.checks)"


def test_constants_have_one_owner():
    import re

    from mwnav.arguments import FAULT_NAMES, NOISE_NAMES, SOLVER_NAMES
    from mwnav.experiments.costs import COSTS as EXPERIMENT_COSTS
    from mwnav.mpc import SOLVERS
    from mwnav.navigation.config import ORDERING_COSTS
    from mwnav.ordering.problem import COSTS
    from mwnav.sim import FAULT_PRESETS, NOISE_PRESETS

    assert SOLVER_NAMES == SOLVERS and NOISE_NAMES == NOISE_PRESETS
    assert FAULT_NAMES == FAULT_PRESETS
    assert ORDERING_COSTS[: len(COSTS)] == COSTS == EXPERIMENT_COSTS[: len(COSTS)]
    owners = {
        r"^(SHOOTINGS, )?SOLVERS\s*=\s*\(": "mpc/config.py",
        r"^NOISE_PRESETS\s*=": "sim/noise.py",
        r"^FAULT_PRESETS\s*=": "sim/faults.py",
        r"\(\s*\"none\",\s*\"realistic\",\s*\"harsh\"\s*\)": "sim/noise.py",
        r"\"exact\" if .* <= AUTO_EXACT_MAX": "ordering/methods.py",
        r"\(\s*\"euclidean\",\s*\"manhattan\"": "ordering/problem.py",
    }
    root = Path(__file__).resolve().parents[1] / "mwnav"
    for path in root.rglob("*.py"):
        text, name = path.read_text(), str(path.relative_to(root))
        for pattern, owner in owners.items():
            if name != owner and re.search(pattern, text, flags=re.MULTILINE):
                raise AssertionError(f"{name} copies what {owner} owns ({pattern})")


@pytest.mark.parametrize("value", [float("nan"), float("inf"), -float("inf")])
def test_plain_floats_take_the_same_checks(value):
    # Plain floats have a fast path (the tick loop checks its odometry with these): it must
    # still refuse what the general path refuses.
    with pytest.raises(checks.InvalidSetting):
        checks.real(value, "PoseEstimator.v")
    assert checks.is_real(value) is False
    assert checks.is_real(value, finite=False) is (value == value)
    assert checks.real(-2.5, "PoseEstimator.v") == -2.5
    with pytest.raises(checks.InvalidSetting, match="> 0"):
        checks.positive(-2.5, "PoseEstimator.dt")


def test_finite_reading_fast_path_matches_the_array_path():
    from mwnav.interfaces import finite_reading

    cases = [(1.0, 2.5), (np.float64(1.0), 2.0), (float("nan"), 0.0), (0.0, float("inf")),
             (-0.0, 1e300), (1.0,), (1.0, 2.0, 3.0)]  # fmt: skip
    for value in cases:
        general = finite_reading(list(value), 2)  # a list takes the array path
        fast = finite_reading(value, 2)
        assert fast == general and all(type(v) is float for v in fast or ())
        if fast is not None:
            assert [math.copysign(1, v) for v in fast] == [math.copysign(1, v) for v in general]
    assert finite_reading(0.25, 1) == finite_reading([0.25], 1) == (0.25,)
    assert finite_reading(np.float64("nan"), 1) is None
    assert type(finite_reading(np.float64(0.5), 1)[0]) is float

"""The named sensor-noise presets of the simulator."""

from __future__ import annotations

import pytest

import mwnav.sim
from mwnav.sim import NOISE_PRESETS, LidarConfig, SimConfig, noise_preset

# (lidar std m, lidar dropout, gps std m, gps dropout, imu std rad, imu dropout)
EXPECTED = {
    "none": (0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    "realistic": (0.015, 0.02, 0.05, 0.05, 0.01, 0.05),
    "harsh": (0.03, 0.05, 0.10, 0.10, 0.02, 0.10),
}


def _values(sim: SimConfig) -> tuple[float, ...]:
    return (
        sim.lidar.noise_std,
        sim.lidar.dropout,
        sim.gps.noise_std,
        sim.gps.dropout,
        sim.imu.noise_std,
        sim.imu.dropout,
    )


def test_names_in_order_of_severity():
    assert NOISE_PRESETS == ("none", "realistic", "harsh")
    assert "noise_preset" in mwnav.sim.__all__ and "NOISE_PRESETS" in mwnav.sim.__all__


@pytest.mark.parametrize("name", NOISE_PRESETS)
def test_preset_values(name):
    sim = noise_preset(name)
    assert isinstance(sim, SimConfig)
    assert _values(sim) == pytest.approx(EXPECTED[name], abs=0)


def test_none_is_the_default_simulator():
    assert noise_preset("none") == SimConfig()


def test_harsher_is_never_quieter():
    levels = [_values(noise_preset(n)) for n in NOISE_PRESETS]
    for quieter, louder in zip(levels, levels[1:], strict=False):
        assert all(a < b for a, b in zip(quieter, louder, strict=True))


def test_base_keeps_everything_but_the_noise():
    base = SimConfig(physics_dt=0.005, mass=20.0, lidar=LidarConfig(n_rays=90, noise_std=0.5))
    sim = noise_preset("realistic", base=base)
    assert (sim.physics_dt, sim.mass, sim.lidar.n_rays) == (0.005, 20.0, 90)
    assert sim.lidar.max_range == base.lidar.max_range
    assert _values(sim) == EXPECTED["realistic"]
    # base's own noise is replaced, not added to: "none" silences it
    assert _values(noise_preset("none", base=base)) == EXPECTED["none"]


@pytest.mark.parametrize("bad", ["loud", "Realistic", "", None, 1])
def test_unknown_name_lists_the_presets(bad):
    with pytest.raises(ValueError, match="'none', 'realistic', 'harsh'") as info:
        noise_preset(bad)
    assert repr(bad) in str(info.value)


def test_base_must_be_a_sim_config():
    with pytest.raises(TypeError, match="SimConfig"):
        noise_preset("none", base=LidarConfig())

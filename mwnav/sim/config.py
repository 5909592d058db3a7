"""The simulator's settings: physics substep, the robot's mass and bumper, and every sensor.

One frozen object, checked once, so two simulators (clean and noisy, or a fault preset beside the
noise it starts from) can be compared side by side; :mod:`mwnav.sim.noise` and
:mod:`mwnav.sim.faults` build named ones.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from mwnav import checks
from mwnav.sim.lidar import LidarConfig
from mwnav.sim.sensors import GpsConfig, ImuConfig, OdometryConfig

__all__ = ["SimConfig"]


@dataclass(frozen=True)
class SimConfig:
    """Settings of the simulator.

    Parameters
    ----------
    physics_dt : float
        Physics substep (s). At the robot's top speed (1 m/s) 0.01 s moves it 1 cm per substep.
    mass : float
        Robot mass (kg); TIAGo Base is about 30 kg. The moment is that of a uniform disc.
    friction : float
        Friction coefficient of the robot's bumper against obstacles and walls. 0 lets a grazing
        robot slide along a wall instead of locking against it; contacts are recorded either way.
    contact_slop : float
        Overlap (m) pymunk allows before it pushes shapes apart (pymunk's default, 0.1, is meant
        for pixels, not metres).
    lidar, gps, imu, odometry : LidarConfig, GpsConfig, ImuConfig, OdometryConfig
        Sensor settings (noise and dropouts are off by default).

    Examples
    --------
    >>> from mwnav.sim import SimConfig
    >>> SimConfig().physics_dt
    0.01
    >>> SimConfig(physics_dt=0)
    Traceback (most recent call last):
    ...
    mwnav.checks.InvalidSetting: SimConfig.physics_dt must be a ... number in (0, 0.1] s, got 0
    """

    physics_dt: float = 0.01
    mass: float = 30.0
    friction: float = 0.0
    contact_slop: float = 0.002
    lidar: LidarConfig = field(default_factory=LidarConfig)
    gps: GpsConfig = field(default_factory=GpsConfig)
    imu: ImuConfig = field(default_factory=ImuConfig)
    odometry: OdometryConfig = field(default_factory=OdometryConfig)

    def __post_init__(self) -> None:
        # Above 0.1 s a 1 m/s robot moves 10 cm per substep: contacts get coarse.
        checks.real(self.physics_dt, "SimConfig.physics_dt", lo=0, hi=0.1, lo_open=True, unit="s")
        checks.positive(self.mass, "SimConfig.mass", unit="kg")
        checks.non_negative(self.friction, "SimConfig.friction")
        checks.real(self.contact_slop, "SimConfig.contact_slop", lo=0, hi=0.05, unit="m")
        kinds = (
            ("lidar", LidarConfig),
            ("gps", GpsConfig),
            ("imu", ImuConfig),
            ("odometry", OdometryConfig),
        )
        for name, kind in kinds:
            if not isinstance(getattr(self, name), kind):
                raise checks.InvalidSetting(
                    f"SimConfig.{name} must be a {kind.__name__}, got {getattr(self, name)!r}"
                )

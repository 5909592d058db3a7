"""The simulated world: a pymunk space with obstacle boxes, walls and a round diff-drive robot.

pymunk stands in for Webots. Obstacle cells and the four walls are static boxes; the robot is a
dynamic disc (TIAGo Base: 0.54 m across, about 30 kg). A command ``(v, w)`` goes through the
diff-drive model (saturation that keeps the turn radius, wheel speeds, back to body speeds) and
sets the body's velocity at every physics substep, so pymunk's contact solver still stops the robot
at an obstacle and pushes it out; it is never teleported. Every contact of the robot with an
obstacle or a wall is recorded once, when it begins.

Only this module reads the world's obstacles: the navigator receives :class:`Observation`.

A note on timing: pymunk moves bodies at the *start* of a step with the velocity the solver left
at the end of the previous one. The simulator therefore reports the pose the solver has committed
to, ``position + velocity * dt`` (semi-implicit Euler), so a command takes effect in the very
substep it is given and a contact-free velocity is never integrated into an obstacle.

The wheel encoders see what the body did, not what it was told: the odometry of a tick is the
mean, over its substeps, of the velocity the contact solver left along the heading (and the turn
rate), so a robot pushing against a wall reads about zero. The bumper reports a contact that is
on now or began since the last observation.

Examples
--------
>>> from mwnav.sim import Simulator
>>> world = mwnav.GridWorld(5, (0, 0), (4, 4), [], [(2, 0)])
>>> sim = Simulator(world)
>>> sim.step(0.5, 0.0, 1.0)
>>> [round(p, 3) for p in sim.true_pose]
[1.0, 0.5, 0.0]
>>> sim.step(0.5, 0.0, 3.0)  # drives into the box of cell (2, 0) and is stopped there
>>> sim.collisions[0].cell, round(sim.true_pose[0] + 0.27, 2)
((2, 0), 2.0)
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import pymunk

from mwnav.interfaces import Observation
from mwnav.reference.yaw import wrap_to_pi
from mwnav.robot import DiffDrive, body_velocity, saturate, wheel_speeds
from mwnav.sim.config import SimConfig
from mwnav.sim.lidar import (
    LidarScan,
    boxes_near,
    cast_boxes,
    cast_pymunk,
    cell_boxes,
    corrupt_ranges,
    wall_boxes,
)
from mwnav.sim.sensors import (
    read_gps,
    read_imu,
    read_odometry,
)
from mwnav.world.grid import Cell, GridWorld

__all__ = ["Contact", "SimConfig", "Simulator"]

# Collision types (for the handlers) and filter categories (for the LiDAR's queries).
_ROBOT, _OBSTACLE, _WALL = 1, 2, 3
_CAT_ROBOT, _CAT_OBSTACLE, _CAT_WALL = 0b001, 0b010, 0b100


@dataclass(frozen=True)
class Contact:
    """A contact that began at time ``t`` (s) at ``(x, y)`` (m), with ``cell`` (None = a wall)."""

    t: float
    x: float
    y: float
    cell: Cell | None


class Simulator:
    """A pymunk world with the robot in it; ground truth lives here and nowhere else.

    Parameters
    ----------
    world : GridWorld
        The world, obstacles included (only the simulator may read them).
    robot : DiffDrive
        The robot's parameters (size and speed limits).
    config : SimConfig
        Physics and sensor settings.
    seed : int or numpy.random.Generator
        Seeds the sensor noise and dropouts (one independent stream per sensor).
    start_yaw : float
        Initial heading (rad); the robot starts at the centre of ``world.start``.

    Attributes
    ----------
    t : float
        Simulated time (s).
    collisions : list of Contact
        Every contact of the robot with an obstacle or a wall, once per touch.
    command : (v, w)
        The body speeds last applied, after saturation.
    wheel_speeds : (omega_left, omega_right)
        The wheel speeds (rad/s) realising ``command``.
    obstacles : frozenset of Cell
        The obstacle cells now in the space (see :meth:`replace_obstacles`).
    space : pymunk.Space
        The physics world itself (for drawings and tests; drive through :meth:`step`).
    """

    def __init__(
        self,
        world: GridWorld,
        *,
        robot: DiffDrive = DiffDrive(),  # noqa: B008 (frozen, shared safely)
        config: SimConfig = SimConfig(),  # noqa: B008
        seed: int | np.random.Generator | None = 0,
        start_yaw: float = 0.0,
    ) -> None:
        if not isinstance(world, GridWorld):
            raise TypeError(f"world must be a GridWorld (with obstacles), got {type(world)!r}")
        if not math.isfinite(start_yaw):
            raise ValueError(f"start_yaw must be a finite angle (rad), got {start_yaw!r}")
        self.world, self.robot, self.config = world, robot, config
        self.rng = np.random.default_rng(seed)
        # Spawned children are fixed by their index: the odometry's stream, added fourth, left the
        # first three's draws as they were.
        self._lidar_rng, self._gps_rng, self._imu_rng, self._odo_rng = self.rng.spawn(4)
        self._dt = config.physics_dt
        self._steps = 0
        self._v = self._w = 0.0
        self.command: tuple[float, float] = (0.0, 0.0)
        self.wheel_speeds: tuple[float, float] = (0.0, 0.0)
        self.collisions: list[Contact] = []
        self._touching = 0  # contacts on now (begin minus separate)
        self._bumped = False  # a contact began since the last observation
        self._odometry: tuple[float, float] = (0.0, 0.0)  # the body's mean twist over the tick
        self._angles = config.lidar.angles()
        self._angles.flags.writeable = False  # shared by every scan
        self._lidar_filter = pymunk.ShapeFilter(mask=_CAT_OBSTACLE | _CAT_WALL)

        self.space = pymunk.Space()  # gravity (0, 0): a top-down world
        self.space.collision_slop = config.contact_slop
        radius = robot.diameter / 2
        self._body = pymunk.Body(config.mass, pymunk.moment_for_circle(config.mass, 0, radius))
        self._body.position = world.center(world.start)
        self._body.angle = float(start_yaw)
        # The wheels set the body's velocity between substeps (step); while touching, inside
        # each substep (_drive), where the contact solver sees it.
        self._robot_shape = pymunk.Circle(self._body, radius)
        self._robot_shape.collision_type = _ROBOT
        self._robot_shape.filter = pymunk.ShapeFilter(categories=_CAT_ROBOT)
        self._robot_shape.friction, self._robot_shape.elasticity = config.friction, 0.0
        self.space.add(self._body, self._robot_shape)

        self._walls = wall_boxes(world.extent, world.cell_size)
        for box in self._walls:
            self.space.add(self._box_shape(box, _WALL, _CAT_WALL))
        self._obstacle_shapes: dict[pymunk.Shape, Cell] = {}
        self.obstacles: frozenset[Cell] = frozenset()
        self.replace_obstacles(world.obstacles)
        for kind in (_OBSTACLE, _WALL):
            self.space.on_collision(_ROBOT, kind, begin=self._on_begin, separate=self._on_separate)

    # --- ground truth (for the recorder and tests; the navigator never sees it) ---------------
    @property
    def t(self) -> float:
        """Simulated time (s): substeps taken times ``physics_dt`` (no drift from summing)."""
        return self._steps * self._dt

    @property
    def true_pose(self) -> tuple[float, float, float]:
        """True ``(x, y, yaw)``, yaw wrapped to ``(-pi, pi]``; for the recorder only."""
        b, dt = self._body, self._dt
        p, vel = b.position, b.velocity
        return (p.x + vel.x * dt, p.y + vel.y * dt, wrap_to_pi(b.angle + b.angular_velocity * dt))

    @property
    def true_velocity(self) -> tuple[float, float]:
        """True body speeds ``(v, w)`` after contacts (v along the heading); for the recorder."""
        b = self._body
        yaw = b.angle + b.angular_velocity * self._dt
        return (b.velocity.x * math.cos(yaw) + b.velocity.y * math.sin(yaw), b.angular_velocity)

    # --- driving --------------------------------------------------------------------------------
    def step(self, v: float, w: float, duration: float) -> None:
        """Hold the command ``(v, w)`` for ``duration`` s: ``round(duration / physics_dt)`` steps.

        The command is saturated keeping its turn radius, turned into wheel speeds and back into
        the body speeds the wheels can deliver; those set the robot's velocity at every substep.
        """
        if not (math.isfinite(v) and math.isfinite(w)):
            raise ValueError(f"command must be finite, got v={v!r}, w={w!r}")
        if not (math.isfinite(duration) and duration >= 0):
            raise ValueError(f"duration must be a finite number of seconds >= 0, got {duration!r}")
        n = round(duration / self._dt)
        if n == 0 and duration > 0:
            raise ValueError(
                f"duration {duration} s is shorter than half a physics step "
                f"({self._dt} s): lower SimConfig.physics_dt or step longer"
            )
        left, right = wheel_speeds(*saturate(v, w, self.robot), self.robot)
        self.wheel_speeds = (float(left), float(right))
        vb, wb = body_velocity(left, right, self.robot)
        self._v, self._w = float(vb), float(wb)
        self.command = (self._v, self._w)
        step, body, dt = self.space.step, self._body, self._dt
        v, w, half_turn = self._v, self._w, 0.5 * self._w * dt
        # pymunk's velocity update (w * 1.0 + 0.0) keeps a turn rate exactly, except -0.0
        spin_kept = math.copysign(1.0, w) > 0
        sum_v = sum_w = 0.0
        touched, spin_set = False, False
        for _ in range(n):
            step(dt)
            self._steps += 1
            if not self._touching:  # no contact, no impulse: the wheels turned as commanded
                # The velocity the next substep moves with: what _drive would set inside it
                # (pymunk's own velocity update, with no gravity, force or damping, keeps it),
                # without a call from C back into Python at every substep.
                a = body.angle + half_turn
                body.velocity = (v * math.cos(a), v * math.sin(a))
                if not spin_set:
                    body.angular_velocity = w
                    spin_set = spin_kept
                sum_v += v
                sum_w += w
                continue
            # pymunk moves the body first, then calls _drive, then solves contacts: what the
            # solver left along _drive's heading is what the wheels rolled this substep.
            touched, spin_set = True, False
            a = body.angle + 0.5 * self._w * dt
            vel = body.velocity
            sum_v += vel.x * math.cos(a) + vel.y * math.sin(a)
            sum_w += body.angular_velocity
        if n:
            # Untouched, the command itself (no round-off from summing it n times).
            self._odometry = (sum_v / n, sum_w / n) if touched else (self._v, self._w)

    def _drive(self, body: pymunk.Body, gravity: object, damping: float, dt: float) -> None:
        # pymunk's velocity callback runs inside each step, before the contact solver, so the
        # solver removes whatever part of the commanded velocity points into an obstacle.
        # Heading at mid-substep: the chord of the arc swept with (v, w), so arcs stay arcs.
        a = body.angle + 0.5 * self._w * dt
        body.velocity = (self._v * math.cos(a), self._v * math.sin(a))
        body.angular_velocity = self._w

    def _on_begin(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        a, b = arbiter.shapes
        other = b if a is self._robot_shape else a
        points = arbiter.contact_point_set.points
        if points:
            x = sum(p.point_a.x + p.point_b.x for p in points) / (2 * len(points))
            y = sum(p.point_a.y + p.point_b.y for p in points) / (2 * len(points))
        else:  # pymunk always reports a point at begin; the robot centre is a safe fallback
            x, y = self._body.position
        # The step has not been counted yet: the contact belongs to the pose reported at self.t.
        self.collisions.append(
            Contact(self.t, float(x), float(y), self._obstacle_shapes.get(other))
        )
        self._touching += 1
        self._bumped = True
        # Begin runs before this substep's velocity update: _drive sets it, then the solver acts.
        self._body.velocity_func = self._drive

    def _on_separate(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        self._touching = max(0, self._touching - 1)
        if not self._touching:  # free again: step() sets the velocity after each substep
            self._body.velocity_func = pymunk.Body.update_velocity

    # --- the world's obstacles ------------------------------------------------------------------
    def _box_shape(self, box: np.ndarray, kind: int, category: int) -> pymunk.Poly:
        x0, y0, x1, y1 = (float(c) for c in box)
        shape = pymunk.Poly(self.space.static_body, [(x0, y0), (x1, y0), (x1, y1), (x0, y1)])
        shape.collision_type, shape.filter = kind, pymunk.ShapeFilter(categories=category)
        shape.friction, shape.elasticity = 1.0, 0.0  # friction is the robot's: products of the two
        return shape

    def replace_obstacles(self, cells: Iterable[Cell]) -> None:
        """Rebuild the obstacle boxes from ``cells`` (the LiDAR and the physics see the new set).

        Raises ``ValueError`` for a cell outside the grid or one that would overlap the robot
        where it stands (pymunk would then shove it out: a teleport in disguise).
        """
        new = frozenset((int(i), int(j)) for i, j in cells)
        x, y, _ = self.true_pose
        r = self.robot.diameter / 2
        for cell in sorted(new):
            if not self.world.in_bounds(cell):
                raise ValueError(f"obstacle cell {cell} is outside the {self.world.size}^2 grid")
            x0, y0, x1, y1 = cell_boxes([cell], self.world.cell_size)[0]
            if (np.clip(x, x0, x1) - x) ** 2 + (np.clip(y, y0, y1) - y) ** 2 < r * r:
                raise ValueError(
                    f"obstacle cell {cell} overlaps the robot at ({x:.3f}, {y:.3f}): "
                    "choose cells the robot does not touch"
                )
        if self._obstacle_shapes:
            self.space.remove(*self._obstacle_shapes)
        boxes = cell_boxes(new, self.world.cell_size)
        self._obstacle_shapes = {
            self._box_shape(box, _OBSTACLE, _CAT_OBSTACLE): cell
            for box, cell in zip(boxes, sorted(new), strict=True)
        }
        self.space.add(*self._obstacle_shapes)
        self.obstacles = new
        # The same cells as a grid, for the LiDAR's lookup of the boxes within its range.
        self._occupied = np.zeros((self.world.size, self.world.size), dtype=bool)
        for i, j in new:
            self._occupied[i, j] = True

    # --- sensors --------------------------------------------------------------------------------
    def cast(self, origin: Iterable[float], yaw: float, *, method: str = "boxes") -> np.ndarray:
        """Noise-free LiDAR ranges from any ``origin`` and ``yaw`` (ground truth, for tests).

        ``method="boxes"`` is the vectorised slab caster; ``"pymunk"`` asks pymunk's segment
        queries (the robot's own disc is filtered out).
        """
        max_range = self.config.lidar.max_range
        if method == "boxes":
            near = boxes_near(self._occupied, self.world.cell_size, origin, max_range)
            boxes = np.concatenate((near, self._walls))
            return cast_boxes(origin, yaw, self._angles, boxes, max_range)
        if method == "pymunk":
            return cast_pymunk(self.space, origin, yaw, self._angles, max_range, self._lidar_filter)
        raise ValueError(f"method must be 'boxes' or 'pymunk', got {method!r}")

    def scan(self, pose: tuple[float, float, float] | None = None) -> LidarScan:
        """A LiDAR scan from the true pose (``pose``: it, already read), with the configured
        noise and dropouts."""
        x, y, yaw = self.true_pose if pose is None else pose
        ranges = corrupt_ranges(self.cast((x, y), yaw), self.config.lidar, self._lidar_rng)
        return LidarScan(self._angles, ranges)

    @property
    def touching(self) -> bool:
        """Whether the robot touches an obstacle or a wall now."""
        return self._touching > 0

    def observe(self) -> Observation:
        """What the sensors report now: GPS, IMU yaw, LiDAR scan, wheel odometry, bumper.

        The odometry is the body's motion over the last :meth:`step` as the encoders count it;
        the bumper is pressed while touching or when a contact began since the last call.
        """
        pose = x, y, yaw = self.true_pose
        gps = read_gps((x, y), self.config.gps, self._gps_rng, t=self.t)
        imu = read_imu(yaw, self.config.imu, self._imu_rng)
        odometry = read_odometry(self._odometry, self.config.odometry, self._odo_rng)
        bumper = self._bumped or self._touching > 0
        self._bumped = False
        return Observation(self.t, gps, imu, self.scan(pose), odometry, bumper)

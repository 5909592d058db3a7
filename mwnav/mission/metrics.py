"""The paper's evaluation metrics (Section V-B), written as the paper defines them.

Cross-track error
    "the minimum distance of the robot from the reference path at a particular time"; Table I
    reports its RMS over the mission.
Jerk, eq. 15-16
    ``J = sum_{t=2}^{N-1} |f''(t)| * dT / (N - 2)`` with the central difference
    ``f''(t) = (f[t+1] - 2 f[t] + f[t-1]) / dT``. As printed, eq. 16 divides by ``dT`` instead of
    ``dT**2`` and eq. 15 multiplies by ``dT`` again, so ``dT`` cancels and the paper's "jerk" is the
    mean absolute second *difference* of the velocity, in m/s (rad/s), not m/s^3. We keep that
    formula (:func:`jerk_paper`) to compare with Table I, and offer the dimensionally correct mean
    absolute second derivative of the velocity (:func:`jerk_true`, m/s^3 and rad/s^3).
Traversal time, control frequency
    simulated seconds from start to the goal; control ticks per wall-clock second of the whole
    stack.

As the paper most likely computed them
    The authors' code logs, each tick, the distance to the nearest *reference point* (its KD-tree
    query over the path's points, 0.25 m apart) and the *commanded* velocities. So
    :class:`Metrics` also carries ``cte_rms_points`` (:func:`nearest_point_distance`: the
    distance to the nearest vertex, which adds the along-track offset between points, up to
    half their spacing, to the cross-track error) and ``jerk_linear_cmd``/``jerk_angular_cmd``
    (eq. 15-16 as printed on the commands, not on the executed velocities).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

__all__ = [
    "Metrics",
    "cross_track_error",
    "nearest_point_distance",
    "cross_track_errors",
    "nearest_point_distances",
    "rms",
    "jerk_paper",
    "jerk_true",
]


def cross_track_error(point: np.ndarray, polyline: np.ndarray) -> float:
    """Minimum distance from ``point`` (x, y) to a polyline of shape (M, 2).

    Distances are to the segments, not only to the vertices, so a sparse reference path (adaptive
    resolution on a straight run) is not penalised for its spacing.

    Examples
    --------
    >>> cross_track_error(np.array([0.5, 0.2]), np.array([[0.0, 0.0], [1.0, 0.0]]))
    0.2
    >>> cross_track_error(np.array([3.0, 4.0]), np.array([[0.0, 0.0]]))
    5.0
    """
    return float(cross_track_errors(np.reshape(point, (1, 2)), polyline)[0])


def cross_track_errors(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """:func:`cross_track_error` of each of ``points`` (P, 2) at once: shape (P,).

    The same arithmetic per point, so the same floats; a mission computes them once at its end,
    a path's ticks together, instead of one call per tick.

    Examples
    --------
    >>> cross_track_errors(np.array([[0.5, 0.2], [2.0, 0.0]]), np.array([[0.0, 0.0], [1.0, 0.0]]))
    array([0.2, 1. ])
    """
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    poly = np.atleast_2d(np.asarray(polyline, dtype=float))
    if len(poly) == 1:
        return np.hypot(p[:, 0] - poly[0, 0], p[:, 1] - poly[0, 1])
    a, b = poly[:-1], poly[1:]
    ab = b - a
    length2 = np.einsum("ij,ij->i", ab, ab)
    # Degenerate (repeated) vertices have zero length: project onto the vertex itself.
    safe = np.where(length2 > 0, length2, 1.0)
    s = np.where(length2 > 0, np.einsum("pij,ij->pi", p[:, None, :] - a, ab) / safe, 0.0)
    closest = a + np.clip(s, 0.0, 1.0)[..., None] * ab  # (P, segments, 2)
    gap = closest - p[:, None, :]
    return np.min(np.hypot(gap[..., 0], gap[..., 1]), axis=1)


def nearest_point_distance(point: np.ndarray, points: np.ndarray) -> float:
    """Distance from ``point`` (x, y) to the nearest of ``points`` (M, 2): the vertices only.

    The paper's reading of the cross-track error (see the module docstring): unlike
    :func:`cross_track_error`, a robot exactly on the path between two points is counted as
    off it by its distance to the nearer point.

    Examples
    --------
    >>> line = np.array([[0.0, 0.0], [0.25, 0.0]])
    >>> nearest_point_distance(np.array([0.1, 0.0]), line), cross_track_error([0.1, 0.0], line)
    (0.1, 0.0)
    """
    return float(nearest_point_distances(np.reshape(point, (1, 2)), points)[0])


def nearest_point_distances(queries: np.ndarray, points: np.ndarray) -> np.ndarray:
    """:func:`nearest_point_distance` of each of ``queries`` (P, 2) at once: shape (P,)."""
    q = np.asarray(queries, dtype=float).reshape(-1, 2)
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    return np.min(np.hypot(pts[:, 0] - q[:, :1], pts[:, 1] - q[:, 1:]), axis=1)


def rms(values: np.ndarray) -> float:
    """Root mean square; NaN for an empty array.

    Examples
    --------
    >>> rms(np.array([3.0, 4.0]))
    3.5355...
    """
    values = np.asarray(values, dtype=float)
    return float(np.sqrt(np.mean(values**2))) if values.size else float("nan")


def _second_difference(f: np.ndarray) -> np.ndarray:
    f = np.asarray(f, dtype=float)
    return f[2:] - 2.0 * f[1:-1] + f[:-2]


def jerk_paper(f: np.ndarray, dt: float) -> float:
    """Average "jerk" of a velocity signal by eq. 15-16 exactly as printed.

    ``sum_{t=2}^{N-1} |(f[t+1] - 2 f[t] + f[t-1]) / dT| * dT / (N - 2)``: the ``dT`` cancels, so
    this is the mean absolute second difference, in the units of ``f`` (m/s for v, rad/s for w).

    Examples
    --------
    A velocity ramp has no second difference; a single kick of 1 m/s gives 1, 2, 1 on three of the
    N - 2 = 3 interior samples:

    >>> jerk_paper(np.array([0.0, 0.1, 0.2, 0.3]), 0.1)
    0.0
    >>> jerk_paper(np.array([0.0, 0.0, 1.0, 0.0, 0.0]), 0.1)
    1.3333...
    """
    if dt <= 0:
        raise ValueError(f"dt must be positive, got {dt}")
    d2 = _second_difference(f)
    return float(np.sum(np.abs(d2 / dt) * dt) / d2.size) if d2.size else 0.0


def jerk_true(f: np.ndarray, dt: float) -> float:
    """Mean absolute second time-derivative of a velocity signal: jerk in m/s^3 (rad/s^3).

    The central difference divided by ``dT**2``, as the definition of a second derivative requires.

    Examples
    --------
    >>> jerk_true(np.array([0.0, 0.0, 1.0, 0.0, 0.0]), 0.1)
    133.33...
    """
    if dt <= 0:
        raise ValueError(f"dt must be positive, got {dt}")
    d2 = _second_difference(f)
    return float(np.mean(np.abs(d2)) / dt**2) if d2.size else 0.0


@dataclass(frozen=True)
class Metrics:
    """The metrics of one mission (Table I's columns and the closed loop's health).

    Attributes
    ----------
    cte_rms : float
        RMS cross-track error to the active reference path, m.
    jerk_linear, jerk_angular : float
        Eq. 15-16 as printed (comparable with Table I), m/s and rad/s in truth.
    jerk_linear_true, jerk_angular_true : float
        Mean absolute second derivative of v and w, m/s^3 and rad/s^3.
    traversal_time : float
        Simulated seconds from the start until the goal was reached (or the mission stopped).
    control_hz : float
        Control ticks per wall-clock second of the whole stack (sensing, mapping, planning, MPC,
        physics).
    realtime_factor : float
        Simulated seconds per wall-clock second.
    collisions : int
        Contacts of the robot with obstacles or walls counted by the simulator.
    reached : list of tuple
        Cells reached, in visit order (the goal last when reached).
    unreachable : list of tuple
        Waypoints the robot found walled in on its known map and skipped.
    success : bool
        Every reachable waypoint and the goal reached, with no collision.
    cte_rms_points : float
        RMS distance to the nearest *point* of the active reference path, m (the paper's most
        likely reading; NaN when not computed).
    jerk_linear_cmd, jerk_angular_cmd : float
        Eq. 15-16 as printed on the *commanded* v and w (the authors' code logs the commands;
        NaN when not computed).
    """

    cte_rms: float
    jerk_linear: float
    jerk_angular: float
    jerk_linear_true: float
    jerk_angular_true: float
    traversal_time: float
    control_hz: float
    realtime_factor: float
    collisions: int
    reached: list[tuple[int, int]] = field(default_factory=list)
    unreachable: list[tuple[int, int]] = field(default_factory=list)
    success: bool = False
    cte_rms_points: float = float("nan")
    jerk_linear_cmd: float = float("nan")
    jerk_angular_cmd: float = float("nan")

    def to_dict(self) -> dict:
        """A JSON-ready dictionary (cells as lists)."""
        d = asdict(self)
        d["reached"] = [list(c) for c in self.reached]
        d["unreachable"] = [list(c) for c in self.unreachable]
        return d

    def table(self) -> str:
        """The metrics as an aligned two-column text table, for the CLI."""
        rows = [
            ("success", str(self.success)),
            ("targets reached (waypoints + goal)", f"{len(self.reached)}"),
            ("unreachable", ", ".join(map(str, self.unreachable)) or "none"),
            ("collisions", f"{self.collisions}"),
            ("cross-track error RMS (m)", f"{self.cte_rms:.4f}"),
            ("linear jerk, eq. 15-16", f"{self.jerk_linear:.4f}"),
            ("angular jerk, eq. 15-16", f"{self.jerk_angular:.4f}"),
            ("linear jerk (m/s^3)", f"{self.jerk_linear_true:.3f}"),
            ("angular jerk (rad/s^3)", f"{self.jerk_angular_true:.3f}"),
            ("CTE to nearest point RMS (m)", f"{self.cte_rms_points:.4f}"),
            ("commanded linear jerk, eq. 15-16", f"{self.jerk_linear_cmd:.4f}"),
            ("commanded angular jerk, eq. 15-16", f"{self.jerk_angular_cmd:.4f}"),
            ("traversal time (s)", f"{self.traversal_time:.2f}"),
            ("control frequency (Hz)", f"{self.control_hz:.1f}"),
            ("real-time factor", f"{self.realtime_factor:.1f}x"),
        ]
        width = max(len(k) for k, _ in rows)
        return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)

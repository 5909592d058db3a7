"""What the MPC tracks: reference paths from cell paths, the window cut from them, and yaw.

:mod:`~mwnav.reference.paths` builds a :class:`ReferencePath` from A*'s cells,
:mod:`~mwnav.reference.windows` cuts each tick's window from it, :mod:`~mwnav.reference.yaw`
wraps and unwraps angles (the paper's Algorithm 2).
"""

from mwnav.reference.paths import PathConfig, ReferencePath, build_reference_path
from mwnav.reference.windows import (
    heading_change,
    nearest_index,
    point_window,
    project_onto_path,
    reference_window,
    resample_window,
)
from mwnav.reference.yaw import fix_yaw, unwrap_towards, wrap_to_pi

__all__ = [
    "PathConfig",
    "ReferencePath",
    "build_reference_path",
    "fix_yaw",
    "heading_change",
    "nearest_index",
    "point_window",
    "project_onto_path",
    "reference_window",
    "resample_window",
    "unwrap_towards",
    "wrap_to_pi",
]

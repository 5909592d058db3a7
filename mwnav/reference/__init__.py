"""What the MPC tracks: reference paths from cell paths, the window cut from them, and yaw.

:mod:`~mwnav.reference.paths` builds a :class:`ReferencePath` from A*'s cells,
:mod:`~mwnav.reference.windows` cuts each tick's window from it, :mod:`~mwnav.reference.yaw`
wraps and unwraps angles (the paper's Algorithm 2).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from mwnav.lazy import lazy_exports

# Where each name lives: imported on first use (module ``__getattr__``), so that a light
# module of the package (read by ``mwnav --help`` or a usage check) does not load the rest.
_WHERE = {
    "PathConfig": "paths",
    "ReferencePath": "paths",
    "build_reference_path": "paths",
    "heading_change": "windows",
    "nearest_index": "windows",
    "point_window": "windows",
    "project_onto_path": "windows",
    "reference_window": "windows",
    "resample_window": "windows",
    "fix_yaw": "yaw",
    "unwrap_towards": "yaw",
    "wrap_to_pi": "yaw",
}

if TYPE_CHECKING:  # for type checkers and editors: the same names, imported eagerly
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

__getattr__, __dir__ = lazy_exports(__name__, _WHERE, __all__)

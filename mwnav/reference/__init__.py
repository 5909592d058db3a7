"""What the MPC tracks: reference paths from cell paths, the window cut from them, and yaw.

:mod:`~mwnav.reference.paths` builds a :class:`ReferencePath` from A*'s cells,
:mod:`~mwnav.reference.windows` cuts each tick's window from it, :mod:`~mwnav.reference.yaw`
wraps and unwraps angles (the paper's Algorithm 2).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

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


def __getattr__(name: str) -> object:
    """Import a re-exported name, or a submodule, on first use."""
    if name in _WHERE:
        value = getattr(importlib.import_module(f"{__name__}.{_WHERE[name]}"), name)
    else:
        try:
            value = importlib.import_module(f"{__name__}.{name}")
        except ModuleNotFoundError as err:
            if err.name != f"{__name__}.{name}":
                raise  # a missing dependency of a real submodule: say so
            raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    globals()[name] = value  # cached: the next lookup does not come here
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})

"""A mission: the simulator and the navigator run together, and what the run leaves behind.

:mod:`~mwnav.mission.simulation` holds :func:`simulate` and :class:`MissionConfig`,
:mod:`~mwnav.mission.result` the :class:`MissionResult`, :mod:`~mwnav.mission.metrics` the
paper's measures (CTE, jerk), :mod:`~mwnav.mission.time_limit` the default time limit.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

# Where each name lives: imported on first use (module ``__getattr__``), so that a light
# module of the package (read by ``mwnav --help`` or a usage check) does not load the rest.
_WHERE = {
    "MissionResult": "result",
    "Trajectory": "result",
    "MissionConfig": "simulation",
    "simulate": "simulation",
    "with_sensor_specs": "simulation",
    "default_max_time": "time_limit",
}

if TYPE_CHECKING:  # for type checkers and editors: the same names, imported eagerly
    from mwnav.mission.result import MissionResult, Trajectory
    from mwnav.mission.simulation import MissionConfig, simulate, with_sensor_specs
    from mwnav.mission.time_limit import default_max_time

__all__ = [
    "MissionConfig",
    "MissionResult",
    "Trajectory",
    "default_max_time",
    "simulate",
    "with_sensor_specs",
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

"""Model predictive control of the robot on CasADi (paper Section IV-D).

- :mod:`mwnav.mpc.controller`: :class:`MPC`, one builder for single and multiple shooting, and
  :meth:`MPC.solve`, called once per control tick;
- :mod:`mwnav.mpc.config`: :class:`MPCConfig` (validated settings) and :class:`MPCSolution`;
- :mod:`mwnav.mpc.rti`: the real-time iteration solver (one Gauss-Newton SQP step, HPIPM);
- :mod:`mwnav.mpc.casadi_tools`: evaluating CasADi Functions in place, cached C compiles.

Examples
--------
>>> from mwnav.mpc import MPC, MPCConfig
>>> MPC(MPCConfig(horizon=5)).horizon
5
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from mwnav.lazy import lazy_exports

# Where each name lives: imported on first use (module ``__getattr__``), so that a light
# module of the package (read by ``mwnav --help`` or a usage check) does not load the rest.
_WHERE = {
    "Buffered": "casadi_tools",
    "compile_cached": "casadi_tools",
    "merge_options": "config",
    "SHOOTINGS": "config",
    "SOLVERS": "config",
    "MPCConfig": "config",
    "MPCSolution": "config",
    "MPC": "controller",
    "RTI_DEFAULTS": "config",
    "RealTimeIteration": "rti",
}

if TYPE_CHECKING:  # for type checkers and editors: the same names, imported eagerly
    from mwnav.mpc.casadi_tools import Buffered, compile_cached
    from mwnav.mpc.config import (
        RTI_DEFAULTS,
        SHOOTINGS,
        SOLVERS,
        MPCConfig,
        MPCSolution,
        merge_options,
    )
    from mwnav.mpc.controller import MPC
    from mwnav.mpc.rti import RealTimeIteration

__all__ = [
    "MPC",
    "MPCConfig",
    "MPCSolution",
    "RTI_DEFAULTS",
    "SHOOTINGS",
    "SOLVERS",
    "Buffered",
    "RealTimeIteration",
    "compile_cached",
    "merge_options",
]

__getattr__, __dir__ = lazy_exports(__name__, _WHERE, __all__)

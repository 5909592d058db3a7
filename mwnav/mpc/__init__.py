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

from mwnav.mpc.casadi_tools import Buffered, compile_cached, merge_options
from mwnav.mpc.config import SHOOTINGS, SOLVERS, MPCConfig, MPCSolution
from mwnav.mpc.controller import MPC
from mwnav.mpc.rti import RTI_DEFAULTS, RealTimeIteration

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

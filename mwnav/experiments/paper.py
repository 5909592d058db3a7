"""The paper's published numbers (Sood et al. 2021, Section V), transcribed from Tables I and II.

These are the values the experiments print beside ours. They are copied as printed, errata
included: the jerks of Table I come from eq. 15-16 as printed (``dT`` instead of ``dT**2``), so
they are mean absolute second *differences* of the velocity, not m/s^3.

Examples
--------
>>> from mwnav.experiments import paper
>>> paper.TABLE1[(True, True, True)].cte
0.007
>>> paper.TABLE2[12].bcp_time
31.125
>>> len(paper.TABLE1), sorted(paper.TABLE2)
(8, [8, 9, 10, 11, 12])
"""

from __future__ import annotations

from typing import NamedTuple

__all__ = ["Table1Row", "Table2Row", "TABLE1", "TABLE2", "MEMORY_GB", "FIG6_CLAIMS", "MACHINE"]

MACHINE = "i5-10500H, 16 GB RAM, GTX 1650"


class Table1Row(NamedTuple):
    """One row of Table I: RMS cross-track error (m), eq. 15-16 jerks, traversal time (s)."""

    cte: float
    jerk_linear: float
    jerk_angular: float
    traversal_time: float


# Keyed by (adaptive_resolution, turn_correction, adaptive_weights), in the paper's row order.
TABLE1: dict[tuple[bool, bool, bool], Table1Row] = {
    (False, False, False): Table1Row(0.11, 1.728, 16.758, 171.162),
    (False, False, True): Table1Row(0.090, 2.236, 1.260, 181.255),
    (False, True, False): Table1Row(0.071, 10.545, 11.361, 137.948),
    (True, False, False): Table1Row(0.098, 10.717, 10.557, 143.788),
    (False, True, True): Table1Row(0.059, 3.893, 2.243, 138.790),
    (True, False, True): Table1Row(0.090, 2.889, 1.587, 174.889),
    (True, True, False): Table1Row(0.106, 3.393, 19.357, 134.341),
    (True, True, True): Table1Row(0.007, 5.390, 3.842, 152.224),
}


class Table2Row(NamedTuple):
    """One row of Table II: accuracy (%) and average computation time (s) of each method."""

    bcp_accuracy: float
    bcp_time: float
    probabilistic_accuracy: float
    probabilistic_time: float
    greedy_accuracy: float
    greedy_time: float


# Keyed by the paper's "number of waypoints" (start and goal included: see table2's module notes).
TABLE2: dict[int, Table2Row] = {
    8: Table2Row(100, 0.052, 82, 0.0486, 10, 0.005),
    9: Table2Row(100, 0.203, 92, 0.130, 20, 0.013),
    10: Table2Row(100, 1.150, 93, 0.650, 10, 0.065),
    11: Table2Row(100, 11.382, 81, 5.833, 20, 0.583),
    12: Table2Row(100, 31.125, 87, 16.778, 30, 1.678),
}

# Section VI: RAM the paper's best-cost planner needed (it held the list of all permutations).
MEMORY_GB: dict[int, float] = {13: 5.2, 14: 72.5}

# Section VI's reading of Fig. 6 (the figure itself is not in the text): about 80 % accuracy
# with 8 waypoints at ~0.7 of the search space, and with 11-12 waypoints at 1/4 of it.
FIG6_CLAIMS: dict[int, tuple[float, float]] = {8: (1 / 0.7, 80.0), 11: (4.0, 80.0), 12: (4.0, 80.0)}

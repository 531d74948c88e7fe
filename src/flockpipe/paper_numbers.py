"""The numbers the paper reports, typed once, each with the section that reports it.

Baumann & Martinoli (2023) print four sets of numbers that this pipeline recomputes:

- :data:`TABLE1`, Section 4.2: the recorded uM-C transition probabilities p_X-Y per N, measured
  in uM-A on the figure eight;
- :data:`TABLE2`, Section 4.2.2: Gamma_X-Y of eq. 9, by geometrical reasoning and system
  identification;
- :data:`KINEMATICS_P`, Section 3.2: the two-sided Mann-Whitney p-values of uM-A with against
  without kinematics on M_c, 20 runs each, per N;
- :data:`TABLE3`, Sections 5 and 6: speed-ups over wall-clock time per N (Intel i9-11900, one
  thread; sub-uM in Webots), keyed by the paper's column labels (which model of the registry
  each column is says :mod:`flockpipe.registry`).

Every other module reads them from here (the registry's Table 3 column, the comparison tables of
:mod:`flockpipe.analysis.paper_compare`). This module imports nothing of the pipeline.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType
from typing import Any, NamedTuple


class PValue(NamedTuple):
    """A printed p-value: ``value``, or an upper bound when printed as "< value"."""

    value: float
    upper_bound: bool = False

    def significant(self, alpha: float) -> bool | None:
        """p < alpha: True or False, None where the bound cannot tell (p < value, value > alpha)."""
        if not self.upper_bound:
            return self.value < alpha
        return True if self.value <= alpha else None

    def __str__(self) -> str:
        return f"< {self.value:g}" if self.upper_bound else f"{self.value:g}"


class Reported(NamedTuple):
    """One set of the paper's numbers: what it is, where it is printed, and the values."""

    name: str
    """The paper's name for it, e.g. ``"Table 1"``."""
    section: str
    """The section that reports it, e.g. ``"4.2"``."""
    caption: str
    """The paper's caption or sentence, shortened."""
    values: Mapping[Any, Any]


def _frozen(rows: dict) -> Mapping:
    return MappingProxyType(
        {k: MappingProxyType(dict(v)) if isinstance(v, dict) else v for k, v in rows.items()}
    )


TABLE1 = Reported(
    "Table 1",
    "4.2",
    "Recorded uM-C transition probabilities obtained through uM-A simulations (figure eight)",
    # transition "X-Y" -> {N: p_X-Y}
    _frozen(
        {
            "R-F": {4: 0.1043, 8: 0.0941, 10: 0.0887, 20: 0.0444, 40: 0.0220, 100: 0.0118},
            "F-R": {4: 0.0001, 8: 0.0024, 10: 0.0051, 20: 0.0120, 40: 0.0096, 100: 0.0063},
            "F-A": {4: 0.0018, 8: 0.0019, 10: 0.0019, 20: 0.0045, 40: 0.0066, 100: 0.0056},
            "A-F": {4: 0.0053, 8: 0.0017, 10: 0.0013, 20: 0.0012, 40: 0.0008, 100: 0.0003},
        }
    ),
)
"""Table 1: ``values[transition][N]`` = p_X-Y, transitions as in
:data:`flockpipe.calibration.transitions.TRANSITIONS`."""

TABLE2 = Reported(
    "Table 2",
    "4.2.2",
    "Transition probabilities for uM-C obtained through geometrical reasoning and system "
    "identification",
    # eq. 9's Gamma, named as in flockpipe.calibration.sysid.GAMMA_NAMES
    _frozen({"gamma_rf": 0.91, "gamma_fr": 0.09, "gamma_fa": 0.03, "gamma_af": 0.74}),
)
"""Table 2: ``values[gamma name]`` = Gamma_X-Y."""

KINEMATICS_P = Reported(
    "Mann-Whitney p-values",
    "3.2",
    "Mann-Whitney U test of uM-A with against without kinematics on M_c, 20 runs each",
    # N -> p; "< 0.001" is printed for three N and kept as an upper bound
    _frozen(
        {
            4: PValue(0.001, upper_bound=True),
            10: PValue(0.026),
            20: PValue(0.116),
            40: PValue(0.001, upper_bound=True),
            100: PValue(0.001, upper_bound=True),
        }
    ),
)
"""Section 3.2: ``values[N]`` = :class:`PValue` of the M_c test."""

KINEMATICS_RUNS = 20
"""Runs per model behind each Section 3.2 p-value."""

TABLE3 = Reported(
    "Table 3",
    "6",
    "Simulation speedups recorded in our implementations in comparison to wall-clock time",
    # column label -> {N: speed-up}; sub-uM at N = 100 is printed "x ~0.01"
    _frozen(
        {
            "Sub-µM": {4: 25, 10: 8, 20: 2, 40: 0.5, 100: 0.01},
            "Sub-µM (kin)": {4: 28, 10: 9, 20: 2.3, 40: 0.5, 100: 0.01},
            "µM-A": {4: 200, 10: 67, 20: 26, 40: 9, 100: 2},
            "µM-R": {4: 239, 10: 146, 20: 79, 40: 59, 100: 40},
            "µM-C": {4: 15000, 10: 8500, 20: 5000, 40: 3200, 100: 3000},
        }
    ),
)
"""Table 3: ``values[column][N]`` = speed-up (simulated time / wall-clock time)."""

TABLE3_APPROXIMATE = frozenset({("Sub-µM", 100), ("Sub-µM (kin)", 100)})
"""The (column, N) cells of Table 3 printed with "~"."""

ALL = (KINEMATICS_P, TABLE1, TABLE2, TABLE3)
"""Every set of numbers, in the order of their sections."""

"""The one table of the two metrics' names: M_c, the distance to the ideal inter-robot distance
(eq. 3, in m), and M_d, the fraction of the k nearest neighbours within D +- eps (eq. 4).

The tables of the pipeline name them by their column, ``mc`` and ``md``; the summary writes them
as text, the figures as the eq. 5 mean over steps with its unit.
"""

from __future__ import annotations

from typing import NamedTuple


class Metric(NamedTuple):
    """How one metric is written: ``name`` in text ('M_c'), ``symbol`` in the figures (the
    eq. 5 mean in LaTeX) and ``unit`` ('m'; '-' for a fraction)."""

    name: str
    symbol: str
    unit: str


METRICS: dict[str, Metric] = {
    "mc": Metric("M_c", r"$\overline{\mathcal{M}}_c$", "m"),
    "md": Metric("M_d", r"$\overline{\mathcal{M}}_d$", "-"),
}
"""The metrics by their column name, M_c first."""


def axis_label(metric: str) -> str:
    """A figure's axis label of ``metric``: its symbol and unit ('$...M_c$ [m]'); a column that
    is not one of :data:`METRICS` as it is."""
    if metric not in METRICS:
        return metric
    m = METRICS[metric]
    return f"{m.symbol} [{m.unit}]"

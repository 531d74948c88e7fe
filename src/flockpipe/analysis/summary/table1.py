"""The measure of the claims on Table 1 (Section 4.2): each transition's statistic over N against
its threshold, as :func:`flockpipe.analysis.paper_compare.table1_claims` computes them."""

from __future__ import annotations

import numpy as np

from flockpipe.analysis.markdown import fmt
from flockpipe.analysis.summary.inputs import Inputs, Missing
from flockpipe.analysis.summary.verdicts import Finding, Measure, count, most
from flockpipe.analysis.uncertainty import Interval

TRANSITION_ROWS = ("R-F", "F-R", "F-A", "A-F")
"""Table 1's rows; the row 'all' of paper_claims (medians) is not judged."""


def table1_claim(name: str, statistic: str) -> Measure:
    """A claim on Table 1's rows: each transition's ``statistic`` (from paper_claims) above its
    threshold, interval included, for most of the four transitions. The sentence states a
    shape over N, not a size, so the magnitude test has nothing to add and holds."""

    def measure(inp: Inputs) -> tuple[Finding, Finding]:
        c = inp.paper_claims
        if c.empty or name not in set(c["claim"]):
            raise Missing("needs Table 1 beside the paper's (rule compare_paper)")
        rows = c[(c["claim"] == name) & c["transition"].isin(TRANSITION_ROWS)]
        if rows.empty or not np.isfinite(rows["threshold"].astype(float)).any():
            raise Missing(f"needs Table 1 at enough N for a {statistic} threshold")
        per = {
            r.transition: (Interval(r.point, r.lo, r.hi), float(r.threshold))
            for r in rows.itertuples()
        }
        flags = [v.above(t) for v, t in per.values()]
        text = ", ".join(f"p_{t} {v} (threshold {fmt(th)})" for t, (v, th) in per.items())
        direction = Finding(
            most(flags),
            f"{statistic} of each row over N, 95 % bootstrap over runs: {text}; {count(flags)}",
            f"{statistic} not above its threshold for most transitions ({count(flags)}: "
            + ", ".join(
                f"p_{t} {v}"
                for (t, (v, th)), f in zip(per.items(), flags, strict=True)
                if f is not True
            )
            + ")",
            text,
        )
        return direction, Finding(True, "a shape over N; no size to test")

    return measure

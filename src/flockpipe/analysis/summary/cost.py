"""The measures of the cost claims: the saving of omitting the kinematics (Section 3.2) and the
speed-ups of Table 3 (Section 6).

A speed-up comes with the spread of its repeated timings (columns speedup_lo, speedup_hi of
Table 3); a ratio of two speed-ups carries both spreads
(:func:`flockpipe.analysis.uncertainty.ratio_of_spreads`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence

import numpy as np
import pandas as pd

from flockpipe.analysis import uncertainty as unc
from flockpipe.analysis.markdown import fmt, pct, pct_interval, span, times
from flockpipe.analysis.speedups import kinematics_saving_interleaved, kinematics_saving_of
from flockpipe.analysis.summary.inputs import Inputs, Missing, two_n
from flockpipe.analysis.summary.verdicts import Finding, count, most
from flockpipe.analysis.uncertainty import Interval
from flockpipe.registry import label

# The models of Table 3 besides uM-C (the one it puts fastest).
TABLE3_RIVALS_OF_MMC = ("submicro", "submicro-kin", "mma", "mmr-gmm")

SAVING_WITHOUT_KINEMATICS = (0.15, 0.35)  # "~25%": 25 % give or take 10 points
HIGH_SPEEDUP = 10.0  # "a high amount of speedup": one order of magnitude over real time
MMR_GAIN_GROWTH = 10**0.5  # "an even more significant impact for larger numbers": half an order


def orders_of_magnitude(orders: int) -> tuple[float, float]:
    """The speed-ups (or ratios) that round to ``orders`` orders of magnitude: [10^(o - 1/2),
    10^(o + 1/2)). The paper's Table 3 is "an indicator of the order of magnitude"."""
    return 10 ** (orders - 0.5), 10 ** (orders + 0.5)


def _x(speedup: float) -> str:
    """A speed-up as Table 3 writes it: 'x 217.5'."""
    return f"x {fmt(float(speedup))}"


def _speed(inp: Inputs, model: str) -> pd.DataFrame:
    """Per N, the median speed-up of ``model``'s repeated timings and its spread (columns
    speedup, lo, hi); NaN spread where the timings were not repeated."""
    rows = inp.speedups[inp.speedups["model"] == model]
    if rows.empty:
        raise Missing(f"needs the speed-ups of {label(model)}")
    rows = rows.drop_duplicates("n").set_index("n").sort_index()
    nan = pd.Series(np.nan, index=rows.index)
    return pd.DataFrame(
        {
            "speedup": rows["speedup"].astype(float),
            "lo": rows["speedup_lo"].astype(float) if "speedup_lo" in rows else nan,
            "hi": rows["speedup_hi"].astype(float) if "speedup_hi" in rows else nan,
        }
    )


def _speed_ratios(inp: Inputs, fast: str, slow: str) -> dict[int, Interval]:
    """Per common N, speed-up(fast) / speed-up(slow): the ratio of the medians and the extreme
    range of the two spreads (:func:`flockpipe.analysis.uncertainty.ratio_of_spreads`)."""
    a, b = _speed(inp, fast), _speed(inp, slow)
    common = a.index.intersection(b.index).sort_values()
    if common.empty:
        raise Missing(f"needs the speed-ups of {label(fast)} and {label(slow)} at a common N")
    return {int(n): unc.ratio_of_spreads(tuple(a.loc[n]), tuple(b.loc[n])) for n in common}


def _against_paper(inp: Inputs, model: str, ns: Iterable[int]) -> str:
    """How fast our ``model`` runs against the paper's Table 3 at ``ns`` ('' without a figure)."""
    s = inp.speedups
    rows = s[s["model"] == model].drop_duplicates("n").set_index("n")
    rows = rows.loc[rows.index.intersection(list(ns))]
    rows = rows[np.isfinite(rows["paper_speedup"].astype(float))]
    if rows.empty:
        return ""
    ratio = rows["speedup"] / rows["paper_speedup"]
    return f"our {label(model)} runs {span(ratio)} as fast as the paper's (Table 3)"


def _with_paper(cause: str, *comparisons: str) -> str:
    """``cause``, followed by whichever comparisons with the paper's Table 3 there are."""
    known = [c for c in comparisons if c]
    return f"{cause}; {', '.join(known)}" if known else cause


def _has_batches(timing: pd.DataFrame, models: Sequence[str]) -> bool:
    """Whether an interleaved timing table holds at least two batches of each of ``models``
    at a common N."""
    if timing.empty or "cpu_s" not in timing:
        return False
    counts = timing.groupby(["n", "model"]).size().unstack("model")
    return set(models) <= set(counts.columns) and bool((counts[list(models)] >= 2).all(1).any())


def _has_repeats(speedups: pd.DataFrame, models: Sequence[str]) -> bool:
    """Whether every row of ``models`` keeps the CPU seconds of each timed run."""
    if "cpu_repeats_s" not in speedups:
        return False
    rows = speedups[speedups["model"].isin(models)]
    return set(rows["model"]) == set(models) and all(
        np.ndim(t) == 1 and len(t) > 0 for t in rows["cpu_repeats_s"]
    )


def cost_saved(inp: Inputs) -> tuple[Finding, Finding]:
    """Cost saved by omitting the kinematics, 1 - t(no kin) / t(kin), per N and its mean over N,
    each with its percentile bootstrap interval
    (:func:`flockpipe.analysis.speedups.kinematics_saving`): over the alternating batches of one job
    where rule kinematics_cost ran (drift of the machine between jobs falls on both models alike),
    else over the repeats of Table 3's separate jobs; without either (a table of single timings),
    the spread of the medians by their extremes."""
    boot = {"n_resamples": inp.resamples, "seed": inp.seed}
    if _has_batches(inp.kinematics_timing, ("mma", "mma-nokin")):
        per_n_table, mean_t = kinematics_saving_interleaved(inp.kinematics_timing, **boot)
        how = "one job, alternating batches: median of the batches [95 % bootstrap over batches]"
    elif _has_repeats(inp.speedups, ("mma", "mma-nokin")):
        per_n_table, mean_t = kinematics_saving_of(inp.speedups, **boot)
        how = "median of the repeats [95 % bootstrap over repeats]"
    else:
        per_n_table = None
    if per_n_table is not None:
        saving = {
            int(r.n): Interval(r.saving, r.saving_lo, r.saving_hi) for r in per_n_table.itertuples()
        }
        mean = Interval(*mean_t)
    else:
        ratios = _speed_ratios(inp, "mma", "mma-nokin")
        saving = {n: Interval(1 - r.point, 1 - r.hi, 1 - r.lo) for n, r in ratios.items()}
        mean = Interval(
            float(np.mean([v.point for v in saving.values()])),
            float(np.mean([v.lo for v in saving.values()])),
            float(np.mean([v.hi for v in saving.values()])),
        )
        how = "median [timing spread]"
    if not saving:
        raise Missing("needs the speed-ups of µM-A and µM-A (no kin) at a common N")
    per_n = ", ".join(f"N = {n}: {pct_interval(v)}" for n, v in saving.items())
    interval = f"mean saving {pct_interval(mean)}"
    direction = Finding(
        mean.above(0.0),
        f"cost saved without kinematics, 1 - t(no kin)/t(kin), {how}: {per_n}; mean "
        f"{pct_interval(mean)}",
        f"omitting kinematics does not make µM-A cheaper on average: {interval}",
        interval,
    )
    low, high = SAVING_WITHOUT_KINEMATICS
    magnitude = Finding(
        mean.within(low, high),
        f"mean {pct_interval(mean)} against {pct(low)}-{pct(high)}",
        f"omitting kinematics saves {pct_interval(mean)} on average, against the paper's ~25 % "
        f"({pct(low)}-{pct(high)})",
        interval,
    )
    return direction, magnitude


def _ratios_text(ratios: Mapping[int, Interval], fmt: Callable[[float], str] = times) -> str:
    return ", ".join(
        f"N = {n}: {fmt(r.point)} [{fmt(r.lo)}, {fmt(r.hi)}]" for n, r in ratios.items()
    )


def _faster(inp: Inputs, fast: str, slow: str) -> Finding:
    """Direction of a speed claim: ``fast`` has the larger speed-up for most N, each N's ratio
    of speed-ups (timing spread carried through) above 1."""
    ratios = _speed_ratios(inp, fast, slow)
    flags = [r.above(1.0) for r in ratios.values()]
    text = f"{label(fast)} / {label(slow)} speed-up, median [spread]: {_ratios_text(ratios)}"
    return Finding(
        most(flags),
        f"{text}; faster: {count(flags)}",
        f"{label(fast)} is not faster than {label(slow)} for most N ({count(flags)})",
        _ratios_text(ratios),
    )


def _rounds_to(
    values: Mapping[int, Interval], orders: int, fmt: Callable[[float], str], says: str, paper
) -> Finding:
    """Magnitude of an 'N orders of magnitude' sentence: ``values`` (per N, with spread) round
    to 10^``orders`` for most N. The cause puts the others in ``says`` ('µM-A is {} faster than
    sub-µM'), with ``paper(N)``, their comparisons with the paper's Table 3."""
    low, high = orders_of_magnitude(orders)
    flags = {n: v.within(low, high) for n, v in values.items()}
    off = {n: values[n] for n, f in flags.items() if f is not True}
    cause = (
        f"{says.format(_ratios_text(off, fmt))}: not {orders} order"
        f"{'s' if orders != 1 else ''} of magnitude "
        f"({fmt(low)} to {fmt(high)}) for most N ({count(list(flags.values()))})"
    )
    return Finding(
        most(flags.values()),
        f"{_ratios_text(values, fmt)}; 10^{orders} ({fmt(low)} to {fmt(high)}): "
        f"{count(list(flags.values()))}",
        _with_paper(cause, *paper(list(off))),
        _ratios_text(values, fmt),
    )


def one_order_over_submicro(inp: Inputs) -> tuple[Finding, Finding]:
    magnitude = _rounds_to(
        _speed_ratios(inp, "mma", "submicro"),
        1,
        times,
        "µM-A is {} faster than sub-µM",
        lambda ns: [_against_paper(inp, m, ns) for m in ("mma", "submicro")],
    )
    return _faster(inp, "mma", "submicro"), magnitude


def mmr_further(inp: Inputs) -> tuple[Finding, Finding]:
    """Magnitude ('an even more significant impact for larger numbers of robots'): µM-R
    (GMM)'s gain over µM-A grows from the smallest to the largest N by half an order of
    magnitude at least (Table 3: 1.2x at N = 4 to 20x at N = 100, a 17-fold growth). That the
    gain grows at all follows from µM-R simulating one robot at every N."""
    ratios = _speed_ratios(inp, "mmr-gmm", "mma")
    ns = sorted(ratios)
    if len(ns) < 2:
        raise Missing("needs the speed-ups of µM-A and µM-R (GMM) at two N at least")
    r0, r1 = ratios[ns[0]], ratios[ns[-1]]
    growth = Interval(r1.point / r0.point, r1.lo / r0.hi, r1.hi / r0.lo)
    text = (
        f"µM-R (GMM)'s gain over µM-A grows {times(growth.point)} [{times(growth.lo)}, "
        f"{times(growth.hi)}] from N = {ns[0]} to {ns[-1]}"
    )
    magnitude = Finding(
        growth.above(MMR_GAIN_GROWTH),
        f"{text} (at least {times(MMR_GAIN_GROWTH)})",
        f"{text}, less than half an order of magnitude ({times(MMR_GAIN_GROWTH)})",
        text,
    )
    return _faster(inp, "mmr-gmm", "mma"), magnitude


def mmc_fastest(inp: Inputs) -> tuple[Finding, Finding]:
    timed = set(inp.speedups["model"])
    rivals = [m for m in TABLE3_RIVALS_OF_MMC if m in timed]
    if not rivals:
        raise Missing("needs the speed-ups of µM-C (recorded) and of another model of Table 3")
    over = {r: _speed_ratios(inp, "mmc-recorded", r) for r in rivals}
    ns = sorted(set.intersection(*(set(v) for v in over.values())))
    if not ns:
        raise Missing(
            "needs the speed-ups of µM-C (recorded) and of "
            + ", ".join(label(r) for r in rivals)
            + " at a common N"
        )
    flags = [unc.all_of(over[r][n].above(1.0) for r in rivals) for n in ns]
    slowest_gap = {n: min((over[r][n] for r in rivals), key=lambda v: v.point) for n in ns}
    direction = Finding(
        most(flags),
        f"µM-C (recorded) over the fastest rival: {_ratios_text(slowest_gap)}; fastest: "
        f"{count(flags)}",
        f"µM-C (recorded) is not the fastest of Table 3's models for most N ({count(flags)}: "
        f"{_ratios_text(slowest_gap)})",
        _ratios_text(slowest_gap),
    )
    own = _speed(inp, "mmc-recorded")
    values = {int(n): Interval(r.speedup, r.lo, r.hi) for n, r in own.iterrows()}
    magnitude = _rounds_to(
        values,
        4,
        _x,
        "µM-C (recorded) runs {}",
        lambda ns: [_against_paper(inp, "mmc-recorded", ns)],
    )
    return direction, magnitude


def submicro_at_larger_n(inp: Inputs) -> tuple[Finding, Finding]:
    """Direction: sub-µM's speed-up falls at each step to a larger N (its interval of the ratio
    below 1) for most steps; magnitude: below x 10 for most N above the smallest."""
    s = _speed(inp, "submicro")
    ns = list(s.index)
    two_n(s["speedup"], "the speed-ups of sub-µM")
    steps = {
        int(n1): unc.ratio_of_spreads(tuple(s.loc[n1]), tuple(s.loc[n0]))
        for n0, n1 in zip(ns[:-1], ns[1:], strict=True)
    }
    falls = [r.below(1.0) for r in steps.values()]
    text = "speed-up(N) / speed-up(previous N): " + _ratios_text(steps)
    direction = Finding(
        most(falls),
        f"{text}; falls: {count(falls)}",
        f"sub-µM's speed-up does not fall with N at most steps ({count(falls)})",
        text,
    )
    larger = {int(n): Interval(r.speedup, r.lo, r.hi) for n, r in s.iloc[1:].iterrows()}
    low = {n: v.below(HIGH_SPEEDUP) for n, v in larger.items()}
    high = {n: larger[n] for n, f in low.items() if f is not True}
    magnitude = Finding(
        most(low.values()),
        f"{_ratios_text(larger, _x)}; below {_x(HIGH_SPEEDUP)}: {count(list(low.values()))}",
        _with_paper(
            f"sub-µM still runs {_ratios_text(high, _x)}, not below {_x(HIGH_SPEEDUP)} (one "
            "order of magnitude)",
            _against_paper(inp, "submicro", list(high)),
        ),
        _ratios_text(larger, _x),
    )
    return direction, magnitude

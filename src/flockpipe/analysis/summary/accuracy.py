"""The measures of the accuracy claims: a model against its reference over N (Section 6), with
and without kinematics (Section 3.2), µM-R's precision and the sensitivity to k (Section 6).

Each measure takes the :class:`~flockpipe.analysis.summary.inputs.Inputs` and returns the
direction and the magnitude :class:`~flockpipe.analysis.summary.verdicts.Finding`; every
interval is a bootstrap over runs of the per-run eq. 5 means.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
import pandas as pd
from scipy.stats import f as f_distribution

from flockpipe.analysis import uncertainty as unc
from flockpipe.analysis.markdown import fmt, pct, pct_interval
from flockpipe.analysis.metric_names import METRICS
from flockpipe.analysis.summary.inputs import (
    Inputs,
    Missing,
    Pair,
    every,
    main_rows,
    pair_of,
    run_values,
    two_n,
)
from flockpipe.analysis.summary.verdicts import Finding, Measure, combined, count, most
from flockpipe.registry import label

# Section 6's models (Figure 14): uM-R and uM-C "calibrated with prior experiments using uM-A".
FIGURE14_RIVALS_OF_MMR = ("submicro", "mma", "mmc-recorded")
# Figure 15's models that "no significant impact" is said of (uM-R (GMM) is the exception).
FIGURE15_UNAFFECTED = ("mma", "mmc-recorded")


def _quotient(a: float, b: float) -> float:
    """a / b, infinite where b is 0 (and a is not)."""
    a, b = float(a), float(b)
    if b == 0:
        return float("nan") if a == 0 else float("inf") * np.sign(a)
    return a / b


def _per_n(values: pd.Series, as_text: Callable[[float], str] = fmt) -> str:
    """'N = 4: a, N = 10: b' of a series indexed by N."""
    return ", ".join(f"N = {n}: {as_text(float(v))}" for n, v in values.items())


def _flat(inp: Inputs, reference: pd.Series) -> bool:
    """The reference moves over N by no more than the tolerance of its mean: no direction to
    follow."""
    scale = float(np.abs(reference).mean())
    return float(reference.max() - reference.min()) <= inp.tolerance * scale


def _follows(inp: Inputs, p: Pair) -> Finding:
    """Direction of a match: over every N, the model's means rank as its reference's do,
    Spearman's rho > 0 with its bootstrap interval over runs above 0 (a reference that moves
    over N by no more than the tolerance of its mean gives no direction to follow)."""
    two_n(p.a, f"{label(p.model)} and {label(p.reference)}")
    m = METRICS[p.metric].name
    ns = list(p.a.index)
    series = (
        f"{m} over N = {', '.join(map(str, ns))}: {label(p.model)} "
        f"{' -> '.join(fmt(v) for v in p.a)}, {label(p.reference)} "
        f"{' -> '.join(fmt(v) for v in p.b)}"
    )
    if _flat(inp, p.b):
        return Finding(True, f"{series}; {label(p.reference)} flat within the tolerance")
    rho = unc.rank_correlation_of_means(
        [p.runs_a[n] for n in ns], [p.runs_b[n] for n in ns], seed=inp.seed, resamples=inp.resamples
    )
    holds = rho.above(0.0)
    interval = f"rho({label(p.model)}, {label(p.reference)}; {m}) {rho}"
    cause = (
        f"{label(p.model)}'s {m} does not rank over N as {label(p.reference)}'s "
        f"(Spearman rho {rho}, 95 % bootstrap over runs)"
    )
    return Finding(holds, f"{series}; Spearman rho {rho}", cause, interval)


def _within(inp: Inputs, p: Pair) -> Finding:
    """Magnitude of a match: the relative error (model - reference) / |reference| within
    +-tolerance at every N, each N's bootstrap interval over runs inside the band."""
    tol = inp.tolerance
    m = METRICS[p.metric].name
    rel = {
        n: unc.relative_difference(
            p.runs_a[n], p.runs_b[n], seed=inp.seed + n, resamples=inp.resamples
        )
        for n in p.a.index
    }
    decisions = {n: r.within(-tol, tol) for n, r in rel.items()}
    evidence = (
        f"({label(p.model)} - {label(p.reference)}) / {label(p.reference)} on {m}: "
        + ", ".join(f"N = {n}: {r}" for n, r in rel.items())
        + f" (tolerance +-{pct(tol)})"
    )
    off = [n for n, d in decisions.items() if d is not True]
    cause = (
        f"{label(p.model)} vs {label(p.reference)} on {m} (tolerance +-{pct(tol)}): "
        + ", ".join(
            f"N = {n} {'misses' if decisions[n] is False else 'undecided'} by "
            f"{pct(rel[n].point)} [{pct(rel[n].lo)}, {pct(rel[n].hi)}] "
            f"({fmt(p.a[n])} vs {fmt(p.b[n])})"
            for n in off
        )
    )
    interval = ", ".join(
        f"{label(p.model)} {m} N = {n}: {pct(rel[n].point)} [{pct(rel[n].lo)}, {pct(rel[n].hi)}]"
        for n in (off or [max(rel, key=lambda n: abs(rel[n].point))])
    )
    return Finding(unc.all_of(decisions.values()), evidence, cause, interval)


def accuracy(pairs: Sequence[tuple[str, str, str]]) -> Measure:
    """A match claim on (model, reference, metric) ``pairs``: each pair follows and is within."""

    def measure(inp: Inputs) -> tuple[Finding, Finding]:
        compared = every(lambda pair: pair_of(inp, *pair), pairs)
        return (
            combined(_follows(inp, p) for p in compared),
            combined(_within(inp, p) for p in compared),
        )

    return measure


def _significant(inp: Inputs, kin: pd.DataFrame) -> Finding:
    """Direction: the Mann-Whitney test tells with from without kinematics (p < alpha) at one N
    at least (the paper concludes 'significant' from its p-values at five N)."""
    significant = kin["p"] < inp.alpha
    spread = np.sqrt((kin["std_model"] ** 2 + kin["std_ref"] ** 2) / 2)
    evidence = (
        f"p(M_c) < {fmt(inp.alpha)} at {int(significant.sum())} of {len(kin)} N: {_per_n(kin['p'])}"
    )
    per_n = ", ".join(
        f"N = {r.Index}: p = {fmt(r.p)}, no kin - kin {fmt(r.error)} m = "
        f"{fmt(_quotient(r.error, s))} std over runs ({r.n_model} and {r.n_ref} runs)"
        for r, s in zip(kin.itertuples(), spread, strict=True)
    )
    cause = f"µM-A with and without kinematics do not differ significantly on M_c at any N: {per_n}"
    return Finding(bool(significant.any()), evidence, cause)


def _smaller_than_gap(inp: Inputs, kin: Pair, gap: Pair) -> Finding:
    """Magnitude: the kinematics change M_c less than µM-A misses sub-µM, for most N:
    |µM-A - sub-µM| - |µM-A (no kin) - µM-A| > 0, its bootstrap interval over runs above 0."""
    common = [n for n in kin.a.index if n in gap.a.index]
    if not common:
        raise Missing("needs µM-A with and without kinematics and sub-µM at a common N")
    wider = {
        n: unc.abs_gap_difference(
            (kin.runs_a[n], kin.runs_b[n]),
            (gap.runs_a[n], gap.runs_b[n]),
            seed=inp.seed + n,
            resamples=inp.resamples,
        )
        for n in common
    }
    flags = [w.above(0.0) for w in wider.values()]
    per_n = ", ".join(
        f"N = {n}: {fmt(abs(kin.a[n] - kin.b[n]))} vs {fmt(abs(gap.a[n] - gap.b[n]))}, "
        f"difference {w}"
        for n, w in wider.items()
    )
    evidence = (
        f"|µM-A (no kin) - µM-A| vs |µM-A - sub-µM| on M_c, m (|gap| - |kinematics|, 95 % "
        f"bootstrap): {per_n}; {count(flags)}"
    )
    cause = (
        "the kinematics change M_c by no less than µM-A misses sub-µM at "
        + ", ".join(f"N = {n}" for n, f in zip(common, flags, strict=True) if f is not True)
        + f" ({count(flags)})"
    )
    interval = ", ".join(f"N = {n}: {w}" for n, w in wider.items())
    return Finding(most(flags), evidence, cause, interval)


def kinematics(inp: Inputs) -> tuple[Finding, Finding]:
    k = main_rows(inp, inp.kinematics)
    k = k[k["metric"] == "mc"].drop_duplicates("n").set_index("n").sort_index()
    if k.empty:
        raise Missing("needs µM-A with and without kinematics")
    return _significant(inp, k), _smaller_than_gap(
        inp, pair_of(inp, "mma-nokin", "mma", "mc"), pair_of(inp, "mma", "submicro", "mc")
    )


def _log_std_ratio(x, y, axis):
    """log(std(x) / std(y)) over runs (> 0 when x spreads more)."""
    return np.log(x.std(axis, ddof=1)) - np.log(y.std(axis, ddof=1))


def precision(inp: Inputs) -> tuple[Finding, Finding]:
    """µM-R (GMM)'s spread over runs against one robot of each spatial rival of Figure 14.

    Eq. 14 scores µM-R's one central robot; the rivals' per-run values average N robots and
    spread less for that alone. So µM-R is compared with the same score of one robot of sub-µM
    and of µM-A (columns mc_robot, md_robot of the per-run summaries; µM-C has no robot to score):
    what is left is the randomisation of its neighbourhood, the cause the paper names.
    Direction: the std ratio's bootstrap interval above 1 against the widest rival, in most
    (N, metric) cases; magnitude ('significant'): a one-sided F-test p < alpha there.
    """
    rivals = [m for m in FIGURE14_RIVALS_OF_MMR if m in ("submicro", "mma")]
    direction_flags, magnitude_flags, shown = [], [], []
    for metric, names in METRICS.items():
        m = names.name
        own = run_values(inp, "mmr-gmm", metric)
        their = {}
        for r in rivals:
            try:
                their[r] = run_values(inp, r, f"{metric}_robot")
            except (Missing, KeyError):
                continue
        for n, x in own.items():
            there = {r: v[n] for r, v in their.items() if n in v and v[n].size > 1}
            if not there or x.size < 2:
                continue
            widest = max(there, key=lambda r: float(np.std(there[r], ddof=1)))
            y = there[widest]
            ratio = unc.bootstrap_interval(
                (x, y), _log_std_ratio, seed=inp.seed + n, resamples=inp.resamples
            ).map(np.exp)
            f = (np.std(x, ddof=1) / np.std(y, ddof=1)) ** 2 if np.std(y) > 0 else np.inf
            p_f = float(f_distribution.sf(f, x.size - 1, y.size - 1))
            direction_flags.append(ratio.above(1.0))
            magnitude_flags.append(p_f < inp.alpha)
            shown.append(
                f"N = {n} {m}: std µM-R (GMM) {fmt(float(np.std(x, ddof=1)))} / one robot of "
                f"{label(widest)} {fmt(float(np.std(y, ddof=1)))} = {ratio}, "
                f"F-test p = {fmt(p_f)}"
            )
    if not shown:
        raise Missing("needs µM-R (GMM) and one robot of sub-µM or µM-A (mc_robot, md_robot)")
    text = "; ".join(shown)
    direction = Finding(
        most(direction_flags),
        f"{text}; wider: {count(direction_flags)}",
        f"µM-R (GMM) does not spread more than one robot of its rivals in most cases "
        f"({count(direction_flags)})",
        text,
    )
    magnitude = Finding(
        most(magnitude_flags),
        f"F-test p < {fmt(inp.alpha)}: {count(magnitude_flags)}",
        f"µM-R (GMM)'s variance is not significantly above one robot's in most cases "
        f"({count(magnitude_flags)})",
        text,
    )
    return direction, magnitude


def _growth_stat(*samples, axis):
    """|relative error| at the largest k minus at the smallest, of (model k0, reference k0,
    model k1, reference k1) samples; with eight samples, the first growth minus the second."""

    def growth(m0, r0, m1, r1):
        e0 = np.abs((m0.mean(axis) - r0.mean(axis)) / np.abs(r0.mean(axis)))
        e1 = np.abs((m1.mean(axis) - r1.mean(axis)) / np.abs(r1.mean(axis)))
        return e1 - e0

    if len(samples) == 4:
        return growth(*samples)
    return growth(*samples[:4]) - growth(*samples[4:])


def _sensitivity_cases(inp: Inputs) -> dict[str, dict[str, list[np.ndarray]]]:
    """Per (N, metric) case of Figure 15, per model of it that ran: the per-run values
    (model at the smallest k, its reference there, model at the largest k, reference there)."""
    s = inp.sensitivity
    s = s[(s["traj"] == inp.traj) & s["model"].isin(("mmr-gmm", *FIGURE15_UNAFFECTED))]
    if "mmr-gmm" not in set(s["model"]):
        raise Missing("needs the sensitivity comparisons of µM-R (GMM)")
    if s["model"].nunique() < 2:
        raise Missing("needs the sensitivity comparisons of µM-A or µM-C (recorded)")
    cases: dict[str, dict[str, list[np.ndarray]]] = {}
    for (n, metric), g in s.groupby(["n", "metric"]):
        models = {}
        for model, gm in g.groupby("model"):
            ks = sorted(gm["k"].unique())
            if len(ks) < 2:
                raise Missing(f"needs {label(model)} at two k at least")
            ref = str(gm["reference"].iloc[0])
            got = []
            for k in (ks[0], ks[-1]):
                got += [
                    run_values(inp, model, metric, int(k))[int(n)],
                    run_values(inp, ref, metric, int(k))[int(n)],
                ]
            models[model] = got
        if "mmr-gmm" in models and len(models) > 1:
            cases[f"N = {n} {METRICS[metric].name}"] = models
    if not cases:
        raise Missing("needs µM-R (GMM) and µM-A or µM-C (recorded) at a common N and metric")
    return cases


def sensitivity(inp: Inputs) -> tuple[Finding, Finding]:
    """Direction: µM-R (GMM)'s |relative error| grows from the smallest to the largest k more
    than each other model's (interval of the difference above 0); magnitude: the others' growth
    below the tolerance and µM-R (GMM)'s above it; each in most (N, metric) cases."""
    cases = _sensitivity_cases(inp)

    def boot(samples, seed):
        return unc.bootstrap_interval(
            samples, _growth_stat, seed=inp.seed + seed, resamples=inp.resamples
        )

    direction_flags, magnitude_flags, shown, off = [], [], [], []
    for i, (case, models) in enumerate(cases.items()):
        growth = {m: boot(v, i) for m, v in models.items()}
        others = [m for m in models if m != "mmr-gmm"]
        more = {m: boot(models["mmr-gmm"] + models[m], 100 + i) for m in others}
        d = unc.all_of(more[m].above(0.0) for m in others)
        mag = unc.all_of(
            [growth["mmr-gmm"].above(inp.tolerance)]
            + [growth[m].below(inp.tolerance) for m in others]
        )
        direction_flags.append(d)
        magnitude_flags.append(mag)
        shown.append(
            f"{case}: growth of |relative error| from the smallest to the largest k: "
            + ", ".join(f"{label(m)} {pct_interval(g)}" for m, g in growth.items())
        )
        if d is not True or mag is not True:
            off.append(case)
    evidence = "; ".join(shown)
    direction = Finding(
        most(direction_flags),
        f"{evidence}; µM-R (GMM) grows most: {count(direction_flags)}",
        f"µM-R (GMM)'s error does not grow with k more than the others' ({count(direction_flags)}"
        f"; at {', '.join(off)})",
        evidence,
    )
    magnitude = Finding(
        most(magnitude_flags),
        f"only µM-R (GMM) beyond the tolerance +-{pct(inp.tolerance)}: {count(magnitude_flags)}",
        f"the growths do not separate at the tolerance +-{pct(inp.tolerance)} "
        f"({count(magnitude_flags)}; at {', '.join(off)})",
        evidence,
    )
    return direction, magnitude

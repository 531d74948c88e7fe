"""Inputs of flockpipe.analysis.summary built from per-run values (the ``summary`` artifacts): per
(model, N, k), a set of runs with a chosen mean and spread, a tight spread where a test must decide
and a wide one where its interval must straddle the threshold; the comparison tables derived from
them with flockpipe.analysis.stats, and Table 3 with the spread of repeated timings."""

from collections.abc import Mapping

import numpy as np
import pandas as pd

from flockpipe.analysis import stats
from flockpipe.analysis.speedups import SPEEDUP_COLUMNS
from flockpipe.analysis.summary import claims, document
from flockpipe.analysis.summary.inputs import Inputs

N_RUNS = 10
RESAMPLES = 300  # bootstrap resamples of every test input (the workflow uses 2000)
NS = (4, 10, 20)
TIGHT = 0.01  # the half-width of a run set that decides (values mean +- TIGHT)
RUN_COLUMNS = ["model", "traj", "n", "run", "k", "mc", "md", "mc_robot", "md_robot"]
TIMING_SPREAD = 0.01  # the relative spread of a speed-up given as one number


def spaced(mean, spread=TIGHT, n=N_RUNS):
    """``n`` per-run values evenly spaced over mean +- spread: their mean is ``mean``."""
    return mean + spread * np.linspace(-1.0, 1.0, n)


def block(model, n, k=3, traj="eight", **metrics):
    """The per-run rows of ``model`` at N = ``n`` and ``k``: each of ``metrics`` (mc, md,
    mc_robot, md_robot) an array of per-run values, all of one length; the others NaN."""
    (length,) = {len(v) for v in metrics.values()}
    cols = {c: np.full(length, np.nan) for c in ("mc", "md", "mc_robot", "md_robot")}
    cols |= {c: np.asarray(v, dtype=float) for c, v in metrics.items()}
    return pd.DataFrame(
        {"model": model, "traj": traj, "n": n, "run": np.arange(length), "k": k, **cols}
    )[RUN_COLUMNS]


def run_table(blocks):
    """The per-run table of ``blocks`` (each from :func:`block`); an empty one with its
    columns when there are none."""
    blocks = list(blocks)
    if not blocks:
        return pd.DataFrame(columns=RUN_COLUMNS)
    return pd.concat(blocks, ignore_index=True)


def speedups(values, paper=None):
    """Table 3 with the spread of repeated timings: ``values`` maps (model, N) to the median
    speed-up and its (lo, hi) spread, or to one number (spread +-TIMING_SPREAD of it), or to
    (median, None, None) for a speed-up timed once (no spread); ``paper`` maps (model, N) to
    the paper's figure."""
    rows = []
    for (m, n), v in values.items():
        median, lo, hi = (
            (v, v * (1 - TIMING_SPREAD), v * (1 + TIMING_SPREAD)) if np.isscalar(v) else v
        )
        rows.append(
            {
                "model": m,
                "n": n,
                "steps": 2400,
                "warmup_s": 0.1,
                "wall_s": 120 / median,
                "cpu_s": 120 / median,
                "speedup": float(median),
                "paper_speedup": (paper or {}).get((m, n), np.nan),
                "speedup_lo": np.nan if lo is None else float(lo),
                "speedup_hi": np.nan if hi is None else float(hi),
            }
        )
    return pd.DataFrame(
        rows, columns=list(dict.fromkeys([*SPEEDUP_COLUMNS, "speedup_lo", "speedup_hi"]))
    )


def comparisons(rows=()):
    """A comparison table (stats.compare's columns) of ``rows``."""
    return pd.DataFrame(list(rows), columns=list(stats.COMPARISON_COLUMNS))


def inputs(
    blocks=(),
    speed: Mapping | None = None,
    paper: Mapping | None = None,
    *,
    sensitivity: tuple[int, tuple[int, ...]] | None = None,
    errors: bool = False,
    **kw,
):
    """Inputs of the per-run ``blocks`` and the speed-ups ``speed``: the kinematics
    test derived from the runs (stats.kinematics_test), the sensitivity comparisons too when
    ``sensitivity`` = (N, ks) is given, the model errors when ``errors``; RESAMPLES resamples."""
    runs = run_table(blocks)
    derived = stats.model_errors(runs) if (errors or sensitivity) and len(runs) else comparisons()
    sens = comparisons()
    if sensitivity is not None and len(derived):
        sens = stats.sensitivity(derived, sensitivity[0], list(sensitivity[1]))
    return Inputs(
        errors=derived if errors else comparisons(),
        kinematics=stats.kinematics_test(runs) if len(runs) else comparisons(),
        speedups=speedups(speed or {}, paper),
        sensitivity=sens,
        models=sorted(set(runs["model"])),
        runs=runs,
        resamples=kw.pop("resamples", RESAMPLES),
        **kw,
    )


def judge(inp, name):
    """The verdict of the claim (or result beyond the paper) called ``name``."""
    (claim,) = [c for c in claims.claims() + claims.beyond_the_paper() if c.name == name]
    return claim.judge(inp)


def row(inp, name):
    """The judged row (document.CLAIM_COLUMNS) of the claim called ``name``."""
    claim_list = claims.claims() + claims.beyond_the_paper()
    (claim,) = [c for c in claim_list if c.name == name]
    return document.judged(inp, [claim]).iloc[0]


# --- accuracy: each model of a claim against its reference over N ----------------------------

MATCH_CLAIMS = {
    "mma-matches": [("mma", "submicro", "mc"), ("mma", "submicro", "md")],
    "calibrated-match": [("mmr-gmm", "mma", "mc"), ("mmr-gmm", "mma", "md")]
    + [("mmc-recorded", "mma", "md")],
    "geometric-similar": [("mmr-lattice", "mma", "mc"), ("mmc-geometric", "mma", "md")],
    "meanfield": [("meanfield", "mmc-recorded", "md")],
    "lattice-md": [("mmr-lattice", "mma", "md")],
}
MATCH_CASES = [(c, *pair) for c, pairs in MATCH_CLAIMS.items() for pair in pairs]
REF_MEANS = {4: 1.0, 10: 1.5, 20: 2.0}  # every reference rises over N, by more than 20 %
MATCH_REL = 0.05  # the relative error of every model but the one a test changes


def off_by(rel, means=REF_MEANS):
    """The means, per N, of a model ``rel`` (relative) off the references."""
    return {n: m * (1 + rel) for n, m in means.items()}


def match_inputs(claim, changed=None, means=None, spread=TIGHT, ref_means=REF_MEANS, **kw):
    """Every pair of ``claim`` on its metric at N = 4, 10, 20: each reference at ``ref_means``,
    each model MATCH_REL above it, tight; but the model of the pair ``changed`` at ``means`` (per
    N) with ``spread`` (one half-width, or per N). Rows of another trajectory and another k,
    far off, are there too and must not be read."""
    pairs = MATCH_CLAIMS[claim]
    blocks = []

    def add(model, metric, by_n, half_width):
        for n, m in by_n.items():
            hw = half_width[n] if isinstance(half_width, Mapping) else half_width
            blocks.append(block(model, n, **{metric: spaced(m, hw)}))
            blocks.append(block(model, n, traj="static", **{metric: spaced(100 * m)}))
            blocks.append(block(model, n, k=5, **{metric: spaced(-100 * m)}))

    for ref, metric in dict.fromkeys((r, m) for _, r, m in pairs):
        add(ref, metric, ref_means, TIGHT)
    for model, ref, metric in pairs:
        if (model, ref, metric) == changed:
            add(model, metric, means, spread)
        else:
            add(model, metric, off_by(MATCH_REL, ref_means), TIGHT)
    return inputs(blocks, **kw)


# --- Section 3.2 -----------------------------------------------------------------------------

KIN_SPREAD = 0.002


def per_n(value, ns=NS):
    """A value per N: ``value`` itself when it is a mapping, else the same at every N."""
    return dict(value) if isinstance(value, Mapping) else dict.fromkeys(ns, value)


def kinematics_inputs(kin=0.02, gap=0.5, kin_spread=KIN_SPREAD, gap_spread=KIN_SPREAD, **kw):
    """M_c of uM-A (1.0), of uM-A without kinematics (1 + ``kin``) and of sub-uM (1 + ``gap``)
    at N = 4, 10, 20 (each a value or per N), their runs +- KIN_SPREAD, ``kin_spread`` and
    ``gap_spread``; the Mann-Whitney test of the kinematics derived from these runs."""
    kin, gap = per_n(kin), per_n(gap)
    blocks = []
    for n in NS:
        blocks.append(block("mma", n, mc=spaced(1.0, KIN_SPREAD), md=spaced(0.5)))
        blocks.append(block("mma-nokin", n, mc=spaced(1.0 + kin[n], kin_spread), md=spaced(0.5)))
        blocks.append(block("submicro", n, mc=spaced(1.0 + gap[n], gap_spread)))
    return inputs(blocks, **kw)


def saving_inputs(kin, nokin=1000.0, ns=(4, 10)):
    """uM-A timed at ``kin`` with and ``nokin`` without kinematics at each N of ``ns`` (a speed-up
    or its (median, lo, hi))."""
    speed = {}
    for n in ns:
        speed |= {("mma", n): kin, ("mma-nokin", n): nokin}
    return inputs(speed=speed)


# --- Section 6: precision --------------------------------------------------------------------


def alternating(mean, spread, n=N_RUNS):
    """``n`` per-run values alternating mean - spread, mean + spread (two-point: a spread the
    bootstrap pins down far better than the F-test's normal theory says)."""
    return mean + spread * np.tile([-1.0, 1.0], n // 2)


def precision_inputs(own, rival, values=spaced, n_runs=N_RUNS, rivals=("submicro", "mma")):
    """uM-R (GMM)'s M_c and M_d over runs +- ``own`` at N = 4, 10, 20 against one robot of each
    of ``rivals`` (mc_robot, md_robot) +- ``rival``, ``values`` making the runs; uM-C
    (recorded), which has no robot to score, spread far wider and is not looked at."""
    blocks = []
    for n in NS:
        own_runs = {m: values(1.0 + i, own, n_runs) for i, m in enumerate(("mc", "md"))}
        blocks.append(block("mmr-gmm", n, **own_runs))
        for r in rivals:
            one = {f"{m}_robot": values(1.0 + i, rival, n_runs) for i, m in enumerate(("mc", "md"))}
            blocks.append(
                block(r, n, mc=spaced(1.0, 0.001, n_runs), md=spaced(2.0, 0.001, n_runs), **one)
            )
        blocks.append(block("mmc-recorded", n, md=spaced(2.0, 10 * own + 1)))
    return inputs(blocks)


# --- Section 6: sensitivity to k -------------------------------------------------------------

SENS_N = 20
SENS_KS = (3, 19)
SENS_MODELS = {  # each model of Figure 15 with its reference and its metrics
    "mma": ("submicro", ("mc", "md")),
    "mmr-gmm": ("mma", ("mc", "md")),
    "mmc-recorded": ("mma", ("md",)),
}


def sensitivity_inputs(growth, spread=None, **kw):
    """At N = 20, k = 3 and 19: each model of Figure 15 exactly at its reference's mean at k = 3
    and ``growth[model]`` (relative) off it at k = 19, on each of its metrics (sub-uM at 1.0 on
    M_c, 2.0 on M_d); runs +- TIGHT, or ``spread[(model, k)]`` (relative) where given. The
    sensitivity comparisons are derived from these runs (stats.model_errors, stats.sensitivity)."""
    spread = spread or {}
    blocks = []
    for k in SENS_KS:
        means = {("submicro", "mc"): 1.0, ("submicro", "md"): 2.0}
        for model, (ref, metrics) in SENS_MODELS.items():  # references first
            for metric in metrics:
                rel = growth.get(model, 0.0) if k == SENS_KS[-1] else 0.0
                means[model, metric] = means[ref, metric] * (1 + rel)
        for (model, metric), m in means.items():
            hw = spread.get((model, k), TIGHT) * m
            blocks.append(block(model, SENS_N, k=k, **{metric: spaced(m, hw)}))
    return inputs(blocks, sensitivity=(SENS_N, SENS_KS), **kw)

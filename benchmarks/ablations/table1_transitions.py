"""Table 1 ablations: the recorded uM-C probabilities with one open decision changed at a time.

    python benchmarks/ablations/table1_transitions.py [--results results] [--resamples 2000]
        [--seed 2023] [--n 4 8 10 20 40 100] [--out DIR]

Reads the run in ``results`` (the uM-A figure-eight trajectories of Table 1, its motor table and
its Table 1) and counts the transitions of Section 4.2 as ``flockpipe.calibration.transitions``
does (per control period T, k >= k_start, zones R: z < D - eps, F, A: z > D + eps), then once for
each variant below, each changing ONE decision:

- ``default``: the run's trajectories, each robot's N_ngb nearest (eq. 18), pairs nearest at k and
  k + 1 (the pipeline's Table 1; checked equal to it);
- ``population: within R_S``: the same trajectories, every pair within R_S = R_w at k and k + 1
  (zone A is then D + eps < z <= R_S, the A of eq. 8);
- ``population: all N - 1``: the same trajectories, every pair of the flock;
- ``noise-free sensing``: uM-A re-run from the same placements with the aggregated sensor's range
  and bearing sigmas 0 (the motor coefficient kept);
- ``sensing sigmas x 0.5``: the same with both sigmas halved (a second level of the same decision);
- ``k_nav = 0``: uM-A re-run with velocity feed-forward only (no navigational feedback, so a
  looser flock; docs/scenario.md, Controller).

Per variant and N it prints p_R-F, p_F-R, p_F-A, p_A-F with their intervals, their ratio to the
paper's Table 1, the ratio to ``default`` (runs paired), the population's mean zone counts, and
the fraction of R -> F (and A -> F) transitions that return to R (to A) at the very next step
(how much of the counted flow is a neighbour flickering across a zone border). Then the rank
correlation of p_A-F with N over N >= 10 (the paper's falls: -1). Every interval: 95 %
percentile bootstrap over runs (scipy.stats.bootstrap, ``--resamples``, seeded).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd
from calibration_common import (
    interval,
    recorded_poses,
    recorded_seed,
    rerun_mma,
    run_scenario,
    with_interval,
)
from scipy.stats import spearmanr

from flockpipe.analysis.markdown import markdown_table
from flockpipe.calibration.transitions import TRANSITIONS, transition_counts
from flockpipe.geometry import n_neighbours
from flockpipe.io import read_table
from flockpipe.scenario import MAIN_CASE

PAPER_TABLE1 = {  # Table 1 of the paper, N -> (p_R-F, p_F-R, p_F-A, p_A-F)
    4: (0.1043, 0.0001, 0.0018, 0.0053),
    8: (0.0941, 0.0024, 0.0019, 0.0017),
    10: (0.0887, 0.0051, 0.0019, 0.0013),
    20: (0.0444, 0.0120, 0.0045, 0.0012),
    40: (0.0220, 0.0096, 0.0066, 0.0008),
    100: (0.0118, 0.0063, 0.0056, 0.0003),
}
POPULATIONS = ("nearest", "range", "all")
# (source, target) zone codes of p_R-F, p_F-R, p_F-A, p_A-F (0 R, 1 F, 2 A)
PAIRS = ((0, 1), (1, 0), (1, 2), (2, 1))
RETURNS = ((0, 1), (2, 1))  # R -> F -> R and A -> F -> A
CHUNK = 200  # steps whose distance matrices are held at once


def zones_and_members(xy, population, n_ngb, r_r, r_a, r_s):
    """Zone codes (S, N, N) int8 of z_ij[k] and the population mask (S, N, N) of one run,
    xy (S, N, 2): ``nearest`` i's n_ngb nearest (ties to the lower index, as the pipeline),
    ``range`` every j with z_ij <= r_s, ``all`` every j != i."""
    steps, n = xy.shape[:2]
    zones = np.empty((steps, n, n), dtype=np.int8)
    members = np.zeros((steps, n, n), dtype=bool)
    eye = np.eye(n, dtype=bool)
    for s0 in range(0, steps, CHUNK):
        p = xy[s0 : s0 + CHUNK]
        z = np.hypot(p[:, None, :, 0] - p[:, :, None, 0], p[:, None, :, 1] - p[:, :, None, 1])
        zones[s0 : s0 + CHUNK] = np.where(z < r_r, 0, np.where(z <= r_a, 1, 2))
        if population == "nearest":
            order = np.argsort(np.where(eye, np.inf, z), axis=-1, kind="stable")[..., :n_ngb]
            np.put_along_axis(members[s0 : s0 + CHUNK], order, True, axis=-1)
        elif population == "range":
            members[s0 : s0 + CHUNK] = (z <= r_s) & ~eye
        else:
            members[s0 : s0 + CHUNK] = ~eye
    return zones, members


def run_counts(xy, population, n_ngb, r_r, r_a, r_s):
    """(transition counts (9,) X*3+Y, returns (2, 2) [returned, transitions] of RETURNS,
    mean zone counts of the population per robot and step (3,)) of one run, xy (S, N, 2) from
    k_start on."""
    zones, members = zones_and_members(xy, population, n_ngb, r_r, r_a, r_s)
    both = members[:-1] & members[1:]
    code = 3 * zones[:-1].astype(np.int64) + zones[1:]
    counts = np.bincount(code[both], minlength=9)
    three = both[:-1] & members[2:]
    returns = np.zeros((2, 2), dtype=np.int64)
    for r, (a, b) in enumerate(RETURNS):
        went = three & (zones[:-2] == a) & (zones[1:-1] == b)
        returns[r] = (np.count_nonzero(went & (zones[2:] == a)), np.count_nonzero(went))
    robot_steps = (zones.shape[0] - 1) * zones.shape[1]
    occupancy = np.bincount(zones[:-1][members[:-1]], minlength=3) / robot_steps
    return counts, returns, occupancy


def count_runs(poses, population, n_ngb, r_r, r_a, r_s, k_start):
    """Per-run arrays (R, 9), (R, 2, 2), (R, 3) of :func:`run_counts`, poses (R, S+1, N, 3)."""
    out = [run_counts(run[k_start:, :, :2], population, n_ngb, r_r, r_a, r_s) for run in poses]
    return tuple(np.stack(a) for a in zip(*out, strict=True))


def probabilities(counts, returns, ix):
    """(p_R-F, p_F-R, p_F-A, p_A-F, return R-F-R, return A-F-A) of runs ``ix``."""
    c = counts[ix].sum(axis=0).reshape(3, 3)
    p = [c[a, b] / c[a].sum() if c[a].sum() else np.nan for a, b in PAIRS]
    r = returns[ix].sum(axis=0)
    back = [r[i, 0] / r[i, 1] if r[i, 1] else np.nan for i in range(len(RETURNS))]
    return np.array(p + back)


def quieter(scen, factor: float):
    """The scenario with the aggregated sensor's range and bearing sigmas times ``factor``."""
    se = scen.sensing
    return scen.with_(range_noise=factor * se.range_noise, bearing_noise=factor * se.bearing_noise)


def variant_poses(results, scen, n, runs, seed):
    """The poses each variant counts on: the run's trajectories, and the re-runs."""
    recorded = recorded_poses(results, "mma", n)
    again = rerun_mma(scen, n, runs, seed)
    if not np.allclose(again, recorded, rtol=0.0, atol=1e-5):  # the table stores float32
        raise RuntimeError(f"N = {n}: a re-run of uM-A does not reproduce the run's trajectories")
    return {
        "default": (recorded, "nearest"),
        "population: within R_S": (recorded, "range"),
        "population: all N - 1": (recorded, "all"),
        "noise-free sensing": (rerun_mma(quieter(scen, 0.0), n, runs, seed), "nearest"),
        "sensing sigmas x 0.5": (rerun_mma(quieter(scen, 0.5), n, runs, seed), "nearest"),
        "k_nav = 0": (rerun_mma(scen.with_(k_nav=0.0), n, runs, seed), "nearest"),
    }


def check_default(table, counts, poses, n, n_ngb, scen):
    """The default variant's counts are the pipeline's (its function and its Table 1)."""
    ours = counts.sum(axis=0).reshape(3, 3)
    again, _ = transition_counts(poses, n_ngb, scen.controller.D, scen.eps, scen.k_start)
    sub = table[(table["n"] == n) & (table["traj"] == MAIN_CASE.traj)]
    recorded = np.zeros((3, 3), dtype=np.int64)
    for r in sub.itertuples():
        recorded["RFA".index(r.source), "RFA".index(r.target)] = r.count
    if not (np.array_equal(ours, again) and np.array_equal(ours, recorded)):
        raise RuntimeError(f"N = {n}: default counts differ from the pipeline's Table 1")


def variant_rows(name, n, per_run, n_resamples, seed) -> list[dict]:
    """The four rows (one a transition) of variant ``name`` at N = n, with intervals."""
    counts, returns, occupancy = per_run[(name, n)]
    base = per_run[("default", n)][:2]
    runs = np.arange(counts.shape[0])
    value = probabilities(counts, returns, runs)
    low, high = interval((runs,), lambda ix: probabilities(counts, returns, ix), n_resamples, seed)

    def ratio(ix):  # runs paired: the variants start from the default's placements
        with np.errstate(invalid="ignore", divide="ignore"):  # a zone never left: NaN
            return (probabilities(counts, returns, ix) / probabilities(*base, ix))[:4]

    r_low, r_high = interval((runs,), ratio, n_resamples, seed)
    occ = ", ".join(f"{v:.3g}" for v in occupancy.mean(axis=0))
    rows = []
    for i, t in enumerate(TRANSITIONS):
        paper = PAPER_TABLE1[n][i]
        rows.append(
            {
                "variant": name,
                "N": n,
                "transition": t,
                "p": value[i],
                "low": low[i],
                "high": high[i],
                "paper": paper,
                "ours/paper": value[i] / paper,
                "ours/paper low": low[i] / paper,
                "ours/paper high": high[i] / paper,
                "vs default": ratio(runs)[i],
                "vs default low": r_low[i],
                "vs default high": r_high[i],
                "return R-F-R": value[4],
                "return R-F-R low": low[4],
                "return R-F-R high": high[4],
                "return A-F-A": value[5],
                "return A-F-A low": low[5],
                "return A-F-A high": high[5],
                "N_R, N_F, N_A": occ,
            }
        )
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--results", type=Path, default=Path("results"))
    ap.add_argument("--configfile", nargs="*", default=[], help="the run's config overlays")
    ap.add_argument("--resamples", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=2023, help="seed of the bootstrap")
    ap.add_argument("--n", type=int, nargs="+", default=list(PAPER_TABLE1))
    ap.add_argument("--out", type=Path, default=None, help="write the rows as CSV here")
    a = ap.parse_args()
    scen = run_scenario(a.results, a.configfile)
    table = read_table(a.results / "calibration" / "transitions.parquet", "transitions")
    r_r, r_a, r_s = scen.controller.D - scen.eps, scen.controller.D + scen.eps, scen.sensing.range
    rows, per_run = [], {}
    for n in a.n:
        n_ngb = n_neighbours(n, scen.controller.D, r_s)
        poses = recorded_poses(a.results, "mma", n)
        variants = variant_poses(
            a.results, scen, n, poses.shape[0], recorded_seed(a.results, "mma", n)
        )
        for name, (pv, population) in variants.items():
            per_run[(name, n)] = count_runs(pv, population, n_ngb, r_r, r_a, r_s, scen.k_start)
        check_default(table, per_run[("default", n)][0], poses, n, n_ngb, scen)
        for name in variants:
            rows += variant_rows(name, n, per_run, a.resamples, a.seed)
    out = pd.DataFrame(rows)
    print(f"95 % percentile intervals, {a.resamples} resamples over runs, seed {a.seed}\n")
    print(compact_tables(out))
    print(trend_table(per_run, a.n, a.resamples, a.seed))
    if a.out is not None:  # every column, for the record
        a.out.mkdir(parents=True, exist_ok=True)
        out.to_csv(a.out / "table1_ablations.csv", index=False)


def cell(row, column: str) -> str:
    """``value [low, high]`` of ``column`` in a row of :func:`variant_rows`."""
    return with_interval(row[column], row[f"{column} low"], row[f"{column} high"])


def compact_tables(out: pd.DataFrame) -> str:
    """Three Markdown tables: p with its interval and the paper's; each variant's p over the
    default's (runs paired); the border returns and zone counts of each variant."""
    out = out.assign(
        **{"p low": out["low"], "p high": out["high"]},
        transition=pd.Categorical(out["transition"], categories=list(TRANSITIONS), ordered=True),
    )
    key = ["transition", "N"]
    p = out.assign(cell=out.apply(cell, axis=1, column="p")).pivot(
        index=key, columns="variant", values="cell"
    )
    p["paper"] = out.groupby(key)["paper"].first()
    p["default / paper"] = (
        out[out["variant"] == "default"].set_index(key).apply(cell, axis=1, column="ours/paper")
    )
    ratio = out.assign(cell=out.apply(cell, axis=1, column="vs default")).pivot(
        index=key, columns="variant", values="cell"
    )
    first = out[out["transition"] == TRANSITIONS[0]]
    flicker = first.assign(
        rfr=first.apply(cell, axis=1, column="return R-F-R"),
        afa=first.apply(cell, axis=1, column="return A-F-A"),
    )[["variant", "N", "rfr", "afa", "N_R, N_F, N_A"]].rename(
        columns={"rfr": "R-F then back to R", "afa": "A-F then back to A"}
    )
    order = list(dict.fromkeys(out["variant"]))
    return "\n".join(
        [
            "p_X-Y per variant:\n",
            markdown_table(p[[*order, "paper", "default / paper"]].reset_index()),
            "variant / default (paired over runs):\n",
            markdown_table(ratio[order[1:]].reset_index()),
            "fraction of transitions undone at the next step, population's zone counts:\n",
            markdown_table(flicker),
        ]
    )


def trend_table(per_run, ns, n_resamples, seed) -> str:
    """Spearman's rho of p_A-F against N over N >= 10, per variant, with its interval (runs
    resampled within each N); the paper's Table 1 gives -1."""
    big = [n for n in ns if n >= 10]
    rows = []
    for name in dict.fromkeys(v for v, _ in per_run):

        def rho(*ix, name=name):
            p = [probabilities(*per_run[(name, n)][:2], i)[3] for n, i in zip(big, ix, strict=True)]
            return spearmanr(big, p).statistic

        samples = tuple(np.arange(per_run[(name, n)][0].shape[0]) for n in big)
        low, high = interval(samples, rho, n_resamples, seed, paired=False)
        value = with_interval(rho(*samples), float(low), float(high))
        rows.append({"variant": name, "N": str(big), "rho p_A-F [interval]": value})
    paper = spearmanr(big, [PAPER_TABLE1[n][3] for n in big]).statistic
    rows.append({"variant": "paper", "N": str(big), "rho p_A-F [interval]": f"{paper:.3g}"})
    return markdown_table(pd.DataFrame(rows))


if __name__ == "__main__":
    main()

"""Table 2 ablations: Gamma refitted (eq. 13) with one open decision changed, its bootstrap
intervals, the cost of one refit, and the profile of eq. 13 in Gamma_A-F.

    python benchmarks/ablations/sysid_gamma.py [--results results] [--resamples 200]
        [--seed 2023] [--skip-bootstrap]

Reads the run's perturbation experiments (``calibration/perturbation/N*.metrics.parquet`` and
``.speed.parquet``) and its Table 2 (``calibration/gamma.parquet``, whose metadata gives the fit
N_i, gamma0, max_calls, tolerance, init and R_p). The default refit is checked equal to the
run's Table 2. Variants, each changing ONE decision of the fit:

- ``N_i = {4, 10, 20, 100}``: the flock sizes Section 4.2.2 says the perturbation experiments were
  made at (the same section fits "N_i in {4, 10, 20, 40}", the default);
- ``md_mode = plugin``: the candidate model's M_d is min(N_F, max(0, k - N_R)) / k of the expected
  counts (eq. 9 read as deterministic counts) instead of the expectation of M_d;
- ``init = area``: the chains start from the zones' area fractions instead of eqs. 10-12 as printed;
- ``V = mean |v_ref|``: V of eq. 8 is the reference trajectory's mean speed over k >= k_start (the
  speed of the flock's travel) instead of the robots' mean step length over T;
- ``noise-free perturbation runs``: the perturbation experiments re-run with the aggregated
  sensor's sigmas 0 (the response and V both change).

Per variant: the four Gamma, V, P_T(A-F)|A of eq. 8 and the effective p_A-F = P_T Gamma_A-F,
with the 95 % percentile bootstrap interval of each Gamma over perturbation runs resampled
within each N (``flockpipe.calibration.sysid_bootstrap.gamma_bootstrap``, ``--resamples``,
seeded). Then the profile: for Gamma_A-F on a grid, the other three refitted, eq. 13's loss
above its minimum, and the largest change of the eq. 5 mean of M^_d over the fit N.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import pandas as pd
from calibration_common import run_scenario, with_interval
from scipy.optimize import minimize

from flockpipe.analysis.markdown import markdown_table
from flockpipe.calibration.sysid import (
    GAMMA_NAMES,
    candidate_md,
    eq13_loss,
    fit_gamma,
    perturbation_experiments,
    response_from_metrics,
)
from flockpipe.calibration.sysid_bootstrap import gamma_bootstrap
from flockpipe.geometry import scenario_radii, transition_zone_probabilities
from flockpipe.io import read_metadata, read_table

PAPER_GAMMA = (0.91, 0.09, 0.03, 0.74)  # Table 2
PAPER_TEXT_NS = [4, 10, 20, 100]  # "perturbation experiments ... for N = 4, 10, 20, 100"
PROFILE = (0.05, 0.1, 0.15, 0.2, 0.285, 0.35, 0.45, 0.55, 0.65, 0.74, 0.85, 1.0)


def perturbation(results: Path, n: int, k: int):
    """(Response, per-run speeds) of the run's perturbation experiments at N = n."""
    base = results / "calibration" / "perturbation" / f"N{n}"
    metrics = read_table(f"{base}.metrics.parquet", "metrics")
    speeds = read_table(f"{base}.speed.parquet", "speed").sort_values("run")["speed"].to_numpy()
    return response_from_metrics(metrics, n, k), speeds


def reference_speed(scen) -> float:
    """Mean |v_ref(kT)| of the reference trajectory over k_start <= k <= n_steps [m/s]."""
    t = np.arange(scen.k_start, scen.n_steps + 1) * scen.dt
    return float(np.linalg.norm(scen.trajectory.velocity(t), axis=-1).mean())


def noise_free(scen, ns, runs, seed, k):
    """Perturbation experiments re-run with the aggregated sensor's sigmas 0, per N."""
    quiet = scen.with_(range_noise=0.0, bearing_noise=0.0)
    out = {}
    for n in ns:
        metrics, speed = perturbation_experiments(quiet, n, runs, seed)
        out[n] = (response_from_metrics(metrics, n, k), speed["speed"].to_numpy())
    return out


def check_rerun(scen, recorded, n, runs, seed, k) -> None:
    """A re-run of the perturbation experiments at N = n reproduces the run's M_d and speeds."""
    metrics, speed = perturbation_experiments(scen, n, runs, seed)
    again = response_from_metrics(metrics, n, k).md
    if not (np.array_equal(again, recorded[0].md) and np.allclose(speed["speed"], recorded[1])):
        raise RuntimeError(f"N = {n}: re-run perturbation experiments differ from the run's")


def cpu_of_refit(data, fit_ns, scen, k, opts, repeat=3) -> float:
    """Median CPU seconds of one default refit (``fit_gamma``), JIT compiled beforehand."""
    resp = [data[n][0] for n in fit_ns]
    speed = float(np.concatenate([data[n][1] for n in fit_ns]).mean())
    times = []
    for _ in range(repeat):
        t0 = time.process_time()
        fit_gamma(resp, speed, scen, k, **opts)
        times.append(time.process_time() - t0)
    return float(np.median(times))


def profile(resp, speed, scen, k, opts, best) -> pd.DataFrame:
    """Eq. 13 with Gamma_A-F held at each PROFILE value and the other three refitted from
    ``best`` (Nelder-Mead, the fit's budget and tolerance)."""
    extra = (resp, speed, scen, k, opts["init"], "exact", opts["R_p"])
    base = eq13_loss(best, *extra)
    md_best = [candidate_md(best, speed, scen, r.n_robots, r.md.shape[1] - 1, k) for r in resp]
    rows = []
    for g in PROFILE:
        res = minimize(
            lambda x, g=g: eq13_loss(np.append(x, g), *extra),
            best[:3],
            method="Nelder-Mead",
            options={"maxfev": opts["max_calls"], "xatol": opts["tolerance"]},
        )
        gamma = np.append(np.clip(res.x, 0, 1), g)
        shift = [
            candidate_md(gamma, speed, scen, r.n_robots, r.md.shape[1] - 1, k)[
                scen.k_start :
            ].mean()
            - m[scen.k_start :].mean()
            for r, m in zip(resp, md_best, strict=True)
        ]
        rows.append(
            {
                "Gamma_A-F": g,
                "Gamma_R-F, F-R, F-A refitted": ", ".join(f"{v:.3g}" for v in gamma[:3]),
                "loss": res.fun,
                "loss / min - 1": res.fun / base - 1.0,
                "largest |shift| of mean M^_d over fit N": float(np.max(np.abs(shift))),
            }
        )
    return pd.DataFrame(rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--results", type=Path, default=Path("results"))
    ap.add_argument("--configfile", nargs="*", default=[], help="the run's config overlays")
    ap.add_argument("--resamples", type=int, default=200)
    ap.add_argument("--seed", type=int, default=2023)
    ap.add_argument("--skip-bootstrap", action="store_true")
    a = ap.parse_args()
    scen = run_scenario(a.results, a.configfile)
    gpath = a.results / "calibration" / "gamma.parquet"
    table2, meta = read_table(gpath, "gamma"), read_metadata(gpath)
    k, fit_ns = int(meta["k"]), [int(n) for n in meta["fit_n"]]
    opts = {
        "gamma0": list(meta["fit"]["gamma0"]),
        "max_calls": int(meta["fit"]["max_calls"]),
        "tolerance": float(meta["fit"]["tolerance"]),
        "init": meta["init"],
        "R_p": meta["R_p"],
    }
    pert = a.results / "calibration" / "perturbation"
    ns = [n for n in (4, 10, 20, 40, 100) if (pert / f"N{n}.metrics.parquet").exists()]
    data = {n: perturbation(a.results, n, k) for n in sorted({*fit_ns, *ns})}
    runs = data[fit_ns[0]][0].md.shape[0]
    v_ref = reference_speed(scen)
    seed = int(
        read_metadata(a.results / "calibration" / "perturbation" / f"N{fit_ns[0]}.metrics.parquet")[
            "seed"
        ]
    )
    check_rerun(scen, data[fit_ns[0]], fit_ns[0], runs, seed, k)
    quiet = noise_free(scen, fit_ns, runs, seed, k)
    variants = {  # name -> (responses, speeds, fit options that differ, V override)
        "default": (fit_ns, data, {}, None),
        "N_i = {4, 10, 20, 100}": (PAPER_TEXT_NS, data, {}, None),
        "md_mode = plugin": (fit_ns, data, {"md_mode": "plugin"}, None),
        "init = area": (fit_ns, data, {"init": "area"}, None),
        "V = mean |v_ref|": (fit_ns, data, {}, v_ref),
        "noise-free perturbation runs": (fit_ns, quiet, {}, None),
    }
    if not set(PAPER_TEXT_NS) <= set(data):
        del variants["N_i = {4, 10, 20, 100}"]
    r_r, r_a, r_s = scenario_radii(scen)
    rows = []
    for name, (vns, source, change, v_fixed) in variants.items():
        resp = [source[n][0] for n in vns]
        speeds = [source[n][1] if v_fixed is None else 0 * source[n][1] + v_fixed for n in vns]
        fit_opts = {**opts, **change}
        gamma0 = fit_opts.pop("gamma0")
        speed = float(np.concatenate(speeds).mean())
        fit = fit_gamma(resp, speed, scen, k, gamma0, **fit_opts)
        gamma = fit[list(GAMMA_NAMES)].to_numpy()[0]
        if name == "default":
            np.testing.assert_allclose(gamma, table2[list(GAMMA_NAMES)].to_numpy()[0], atol=1e-9)
            best = gamma
        row = {"variant": name, "N_i": str(vns), "V [m/s]": speed}
        bounds = None
        if not a.skip_bootstrap:
            bounds = gamma_bootstrap(
                resp, speeds, scen, k, gamma0, n_resamples=a.resamples, seed=a.seed, **fit_opts
            )
        for i, g in enumerate(GAMMA_NAMES):
            row[g] = (
                f"{gamma[i]:.3g}"
                if bounds is None
                else with_interval(gamma[i], bounds["low"].iloc[i], bounds["high"].iloc[i])
            )
        pt = transition_zone_probabilities(speed, scen.dt, r_r, r_a, r_s, opts["R_p"])
        row["P_T(A-F)|A"] = pt[3]
        row["p_A-F = P_T Gamma"] = pt[3] * gamma[3]
        row["loss"] = float(fit["loss"].iloc[0])
        rows.append(row)
    rows.append({"variant": "paper (Table 2)", **dict(zip(GAMMA_NAMES, PAPER_GAMMA, strict=True))})
    print(f"resamples per interval: {a.resamples}, seed {a.seed}")
    print(markdown_table(pd.DataFrame(rows)))
    print(f"one refit: {cpu_of_refit(data, fit_ns, scen, k, opts):.3f} CPU s (median of 3)")
    print(f"mean |v_ref| over k >= k_start: {v_ref:.4f} m/s")
    speed = float(np.concatenate([data[n][1] for n in fit_ns]).mean())
    print(markdown_table(profile([data[n][0] for n in fit_ns], speed, scen, k, opts, best)))


if __name__ == "__main__":
    main()

"""Bootstrap intervals of Table 2: Gamma refitted (eq. 13) on perturbation runs resampled per N.

The uncertainty of Gamma comes from the L perturbation runs of each N_i (Section 4.2.2). A
resample draws L_i runs with replacement from each N_i separately (strata: the flock sizes of
eq. 13's outer sum), recomputes V of eq. 8 as the mean of the resampled runs' speeds, and refits
Gamma by :func:`flockpipe.calibration.sysid.fit_gamma` with the same start, call budget and
tolerance. The interval of each Gamma is the percentile interval of scipy.stats.bootstrap over
those refits. One refit costs what one ``fit_gamma`` costs (a few hundred eq. 13 evaluations).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd
import pyarrow as pa
from scipy.stats import bootstrap

from flockpipe.calibration.sysid import GAMMA_NAMES, Response, fit_gamma
from flockpipe.io import register_schema
from flockpipe.scenario import Scenario

register_schema(
    "gamma_interval",
    {
        "gamma": pa.string(),
        "estimate": pa.float64(),
        "low": pa.float64(),
        "high": pa.float64(),
        "std": pa.float64(),
        "n_resamples": pa.int64(),
        "confidence_level": pa.float64(),
        "seed": pa.int64(),
    },
)


def _fit_subset(
    indices: Sequence[np.ndarray],
    responses: Sequence[Response],
    speeds: Sequence[np.ndarray],
    fit_args: tuple,
    fit_options: dict,
) -> np.ndarray:
    """Gamma (4,) fitted on runs ``indices[i]`` of ``responses[i]``, V their mean speed;
    ``fit_args`` and ``fit_options`` are :func:`fit_gamma`'s (scenario, k, gamma0) and keywords."""
    picked = [
        Response(r.n_robots, r.md[np.asarray(ix, dtype=np.int64)])
        for r, ix in zip(responses, indices, strict=True)
    ]
    speed = float(
        np.concatenate(
            [s[np.asarray(ix, dtype=np.int64)] for s, ix in zip(speeds, indices, strict=True)]
        ).mean()
    )
    fit = fit_gamma(picked, speed, *fit_args, **fit_options)
    return fit[list(GAMMA_NAMES)].to_numpy(dtype=np.float64)[0]


def gamma_bootstrap(
    responses: Sequence[Response],
    speeds: Sequence[np.ndarray],
    scenario: Scenario,
    k: int,
    gamma0,
    *,
    n_resamples: int = 200,
    seed: int = 0,
    confidence_level: float = 0.95,
    **fit_options,
) -> pd.DataFrame:
    """Table 2 with a percentile bootstrap interval for each Gamma (one row per Gamma).

    ``responses[i]`` holds the L_i measured M_d,k curves (L_i, S+1) at one N_i, ``speeds[i]``
    the L_i per-run mean speeds [m/s] of the same runs, in the same order (the perturbation
    tables' ``speed`` column). ``scenario``, ``k``, ``gamma0`` and ``fit_options`` (max_calls,
    tolerance, init, md_mode, R_p) are passed to :func:`fit_gamma` unchanged. Columns:
    ``gamma`` (name), ``estimate`` (the fit on every run, as the pipeline's Table 2),
    ``low``/``high`` (percentile interval, ``confidence_level``), ``std`` (the bootstrap
    distribution's standard deviation), ``n_resamples``, ``confidence_level``, ``seed``.
    Cost: ``n_resamples + 1`` fits.
    """
    if len(responses) != len(speeds) or not responses:
        raise ValueError(
            f"need one speed array per response, got {len(responses)} and {len(speeds)}"
        )
    speeds = [np.asarray(s, dtype=np.float64) for s in speeds]
    for r, s in zip(responses, speeds, strict=True):
        if s.shape != (r.md.shape[0],):
            raise ValueError(
                f"N = {r.n_robots}: {r.md.shape[0]} runs of M_d but speeds of shape {s.shape}"
            )
        if r.md.shape[0] < 2:
            raise ValueError(f"N = {r.n_robots}: a bootstrap over runs needs at least 2 runs")
    fit_args = (scenario, k, gamma0)

    def statistic(*indices):
        return _fit_subset(indices, responses, speeds, fit_args, fit_options)

    every = [np.arange(r.md.shape[0]) for r in responses]
    estimate = statistic(*every)
    res = bootstrap(
        tuple(every),
        statistic,
        n_resamples=int(n_resamples),
        vectorized=False,
        paired=False,
        confidence_level=confidence_level,
        method="percentile",
        rng=np.random.default_rng(seed),
    )
    return pd.DataFrame(
        {
            "gamma": list(GAMMA_NAMES),
            "estimate": estimate,
            "low": res.confidence_interval.low,
            "high": res.confidence_interval.high,
            "std": res.standard_error,
            "n_resamples": np.full(4, int(n_resamples), dtype=np.int64),
            "confidence_level": np.full(4, float(confidence_level)),
            "seed": np.full(4, int(seed), dtype=np.int64),
        }
    )

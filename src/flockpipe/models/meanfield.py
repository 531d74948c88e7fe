"""Macroscopic counterpart of uM-C (Section 6: "can be derived easily"): expected zone counts.

Each neighbour of a robot is an independent three-state chain R <-> F <-> A (eqs. 6-7), so the
expected counts follow the linear map n[k+1] = A n[k] with the column-stochastic matrix A of
:func:`transition_matrix`. The chain is a birth-death chain, so its stationary state satisfies
detailed balance: pi proportional to (p_F-R / p_R-F, 1, p_F-A / p_A-F), times N_ngb.

M_d,k is not linear in the counts. With each neighbour's initial zone drawn independently from
the fractions f0 (as uM-C does), the counts at step k are exactly Multinomial(N_ngb, A^k f0), so
the expected M_d,k of the stochastic uM-C is computed exactly (``md="exact"``); ``md="plugin"``
applies min(N_F, max(0, k - N_R)) / k to the expected counts (the deterministic reading of eq. 9).
"""

from __future__ import annotations

from functools import partial
from typing import Any

import numba as nb
import numpy as np

from flockpipe.metrics import check_ks
from flockpipe.models.base import Result, metrics_frame
from flockpipe.models.canonical import (
    chain_probabilities,
    chain_start,
    check_probabilities,
    md_from_counts,
    run_metadata,
)
from flockpipe.scenario import Scenario

MD_MODES = ("exact", "plugin")


def transition_matrix(p) -> np.ndarray:
    """A with n[k+1] = A n[k] for counts n = (N_R, N_F, N_A); columns sum to 1 (eqs. 6-7)."""
    rf, fr, fa, af = check_probabilities(p)
    return np.array([[1.0 - rf, fr, 0.0], [rf, 1.0 - fr - fa, af], [0.0, fa, 1.0 - af]])


def stationary_fractions(p) -> np.ndarray:
    """Closed-form stationary zone fractions pi (detailed balance of the R-F-A chain)."""
    rf, fr, fa, af = check_probabilities(p)
    w = np.ones(3)
    for i, (inflow, outflow, name) in ((0, (fr, rf, "R")), (2, (fa, af, "A"))):
        if outflow > 0:
            w[i] = inflow / outflow
        elif inflow > 0:
            raise ValueError(
                f"zone {name} is absorbing (p out = 0, p in > 0): no mixed stationary state"
            )
        else:
            w[i] = 0.0
    return w / w.sum()


def stationary_counts(p, n_ngb: int) -> np.ndarray:
    """Stationary expected counts N_ngb * pi."""
    return n_ngb * stationary_fractions(p)


@nb.njit(cache=True)
def _binomial_head(n, p, m, out):
    """out[j] = P(Bin(n, p) = j) for j = 0 .. m (zero for j > n)."""
    out[:] = 0.0
    if p >= 1.0:
        if n <= m:
            out[n] = 1.0
        return
    out[0] = (1.0 - p) ** n
    ratio = p / (1.0 - p)
    for j in range(min(m, n)):
        out[j + 1] = out[j] * (n - j) / (j + 1) * ratio


@nb.njit(cache=True)
def _expected_md(q, n_ngb, k, pr, pf):
    """E[min(N_F, max(0, k - N_R))] / k for counts ~ Multinomial(n_ngb, q)."""
    _binomial_head(n_ngb, q[0], k, pr)
    rest = 1.0 - q[0]
    total = 0.0
    for r in range(min(k - 1, n_ngb) + 1):
        if pr[r] == 0.0:
            continue
        pfr = min(1.0, q[1] / rest) if rest > 0.0 else 0.0
        m = min(k - r, n_ngb - r)
        _binomial_head(n_ngb - r, pfr, m, pf)
        tail = 1.0
        inner = 0.0
        for j in range(1, m + 1):
            tail -= pf[j - 1]
            inner += max(tail, 0.0)
        total += pr[r] * inner
    return total / k


@nb.njit(cache=True)
def md_curve(A, q0, n_ngb, n_steps, ks, exact, counts_out, md_out):
    """Iterate q[k+1] = A q[k]; counts_out[k] = N_ngb q[k], md_out[k] = expected M_d,k per k."""
    q = q0.copy()
    nxt = np.empty(3)
    kmax = ks.max()
    pr = np.empty(kmax + 1)
    pf = np.empty(kmax + 1)
    for step in range(n_steps + 1):
        for i in range(3):
            counts_out[step, i] = n_ngb * q[i]
        for ik in range(ks.size):
            if exact:
                md_out[step, ik] = _expected_md(q, n_ngb, ks[ik], pr, pf)
            else:
                md_out[step, ik] = md_from_counts(n_ngb * q[0], n_ngb * q[1], ks[ik])
        for i in range(3):
            nxt[i] = A[i, 0] * q[0] + A[i, 1] * q[1] + A[i, 2] * q[2]
        q[:] = nxt


def expected_curves(p, n_ngb: int, fractions, n_steps: int, ks, md: str = "exact"):
    """(counts (S+1, 3), md (S+1, K)): expected zone counts and M_d,k from initial fractions."""
    if md not in MD_MODES:
        raise ValueError(f"unknown md mode {md!r}; choose from {MD_MODES}")
    karr = np.asarray(ks, dtype=np.int64)
    counts = np.empty((n_steps + 1, 3))
    out = np.empty((n_steps + 1, karr.size))
    q0 = np.asarray(fractions, dtype=np.float64)
    md_curve(
        transition_matrix(p),
        q0 / q0.sum(),
        int(n_ngb),
        int(n_steps),
        karr,
        md == "exact",
        counts,
        out,
    )
    return counts, out


def stationary_md(p, n_ngb: int, ks, md: str = "exact") -> np.ndarray:
    """Expected M_d,k in the stationary state, per k."""
    _, out = expected_curves(p, n_ngb, stationary_fractions(p), 0, ks, md)
    return out[0]


def simulate(
    scenario: Scenario,
    n_robots: int,
    n_runs: int,
    seed: int,
    source: str = "recorded",
    record_traj: bool = False,
    ks=None,
    init: str = "paper",
    md: str = "exact",
    **options: Any,
) -> Result:
    """Mean-field uM-C: one deterministic run (run 0) of expected M_d,k per step, mc NaN.

    ``n_runs``, ``seed`` and ``record_traj`` are accepted and ignored (nothing is random); the
    probabilities come from :func:`flockpipe.models.canonical.chain_probabilities` (``options``).
    The expected counts of every step are in ``metadata["counts"]`` (steps + 1, 3).
    """
    karr = check_ks(scenario.ks if ks is None else ks, n_robots)
    p = chain_probabilities(scenario, n_robots, source, **options)
    n_ngb, fractions = chain_start(scenario, n_robots, init)
    counts, out = expected_curves(p, n_ngb, fractions, scenario.n_steps, karr, md)
    meta = run_metadata(
        "meanfield",
        scenario,
        n_robots,
        seed,
        1,
        p,
        n_ngb,
        init,
        md=md,
        source=source,
        counts=counts,
    )
    return Result(metrics=partial(metrics_frame, None, out[None], karr, scenario.dt), metadata=meta)

"""Macroscopic counterpart of uM-C (Section 6: "can be derived easily"): expected zone counts.

Each neighbour of a robot is an independent three-state chain R <-> F <-> A (eqs. 6-7), so the
expected counts follow the linear map n[k+1] = A n[k] with the column-stochastic matrix A of
:func:`transition_matrix`. The chain is a birth-death chain, so its stationary state satisfies
detailed balance: pi proportional to (p_F-R / p_R-F, 1, p_F-A / p_A-F), times N_ngb.

M_d,k is not linear in the counts. With each neighbour's initial zone drawn independently from
the fractions f0 (as uM-C does), the counts at step k are exactly Multinomial(N_ngb, A^k f0), so
the expected M_d,k of the stochastic uM-C is computed exactly (``md="exact"``); ``md="plugin"``
applies min(N_F, max(0, k - N_R)) / k to the expected counts (the deterministic reading of eq. 9).
The exact M_d,k is a difference of two sums of binomial CDFs (:func:`_md_of`), evaluated without
division for all steps in SIMD lanes, in the same pass as the counts (:func:`expected_counts`).
"""

from __future__ import annotations

import functools
import math
from typing import Any, NamedTuple

import numba as nb
import numpy as np

from flockpipe.geometry import chain_start
from flockpipe.indexing import ix
from flockpipe.metrics import check_ks
from flockpipe.models.base import Result, Runs, result, with_run_fields
from flockpipe.models.canonical import (
    chain_probabilities,
    check_probabilities,
    md_from_counts,
    run_metadata,
)
from flockpipe.scenario import Scenario

MD_MODES = ("exact", "plugin")


def transition_matrix(p) -> np.ndarray:
    """A with n[k+1] = A n[k] for counts n = (N_R, N_F, N_A); columns sum to 1 (eqs. 6-7)."""
    return _matrix(check_probabilities(p))


@nb.njit(cache=True)
def _matrix(p):
    """The matrix of :func:`transition_matrix` from checked probabilities (R-F, F-R, F-A, A-F)."""
    rf, fr, fa, af = p[0], p[1], p[2], p[3]
    A = np.zeros((3, 3))
    A[0, 0], A[0, 1] = 1.0 - rf, fr
    A[1, 0], A[1, 1], A[1, 2] = rf, 1.0 - fr - fa, af
    A[2, 1], A[2, 2] = fa, 1.0 - af
    return A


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


POWER_BLOCK = 8  # counts[s] = A^8 counts[s - 8]: eight independent recurrences, in SIMD lanes
FLUSH_BELOW = 1e-150  # expected counts of R and A below this are set to 0 (no subnormal floats)


@nb.njit(cache=True, error_model="numpy")
def expected_counts(p, n_ngb, fractions, zones, k, bits, weights, exact, md_row):
    """zones[:, s] = A^s n0 for s = 0 .. S (n[k+1] = A n[k]), n0 = N_ngb * fractions / their sum,
    and md_row[s] the expected M_d,k of step s (:func:`_md_of`; ``exact`` or plug-in).

    ``zones`` is (3, S + 1): each zone's counts contiguous over the steps. The first POWER_BLOCK
    steps iterate A; after them zones[:, s] = A^B zones[:, s - B], B interleaved recurrences that
    do not wait on each other, so the steps run in SIMD lanes (the plain recurrence is bound by
    the latency of its multiply-adds). M_d is computed in the same pass, from the new counts.

    A zone without inflow (p_F-R = 0 or p_F-A = 0, as Table 1 records at N = 4) drains
    geometrically, and its count, then the powers of it in M_d, pass through subnormal floats,
    whose arithmetic costs about a hundred cycles an operation (they would make the N = 4 run
    about 70 % slower). The counts of R and A are therefore set to 0 below FLUSH_BELOW = 1e-150
    neighbours, which changes M_d by less than 1e-149 and keeps x^2 of the exact M_d above the
    subnormals.
    """
    A = _matrix(p)
    n_r, n_f, n_a = zones[0], zones[1], zones[2]
    inv_n, inv_k = 1.0 / n_ngb, 1.0 / k
    scale = n_ngb / (fractions[0] + fractions[1] + fractions[2])
    r, f, a = scale * fractions[0], scale * fractions[1], scale * fractions[2]
    for s in range(min(POWER_BLOCK, zones.shape[1])):
        n_r[s], n_f[s], n_a[s] = r, f, a
        md_row[s] = _md_of(r, f, a, inv_n, k, inv_k, bits, weights, exact)
        r, f, a = (
            _flushed(A[0, 0] * r + A[0, 1] * f),
            A[1, 0] * r + A[1, 1] * f + A[1, 2] * a,
            _flushed(A[2, 1] * f + A[2, 2] * a),
        )
    M = A.copy()  # M = A^B
    for _ in range(POWER_BLOCK - 1):
        M = _times(A, M)
    m00, m01, m02 = M[0, 0], M[0, 1], M[0, 2]
    m10, m11, m12 = M[1, 0], M[1, 1], M[1, 2]
    m20, m21, m22 = M[2, 0], M[2, 1], M[2, 2]
    for s in range(POWER_BLOCK, zones.shape[1]):
        src = ix(s - POWER_BLOCK)
        r, f, a = n_r[src], n_f[src], n_a[src]
        r, f, a = (
            _flushed(m00 * r + m01 * f + m02 * a),
            m10 * r + m11 * f + m12 * a,
            _flushed(m20 * r + m21 * f + m22 * a),
        )
        n_r[ix(s)], n_f[ix(s)], n_a[ix(s)] = r, f, a
        md_row[ix(s)] = _md_of(r, f, a, inv_n, k, inv_k, bits, weights, exact)


@nb.njit(cache=True, error_model="numpy")
def md_of_counts(zones, n_ngb, k, bits, weights, exact, md_row):
    """md_row[s] = the expected M_d,k of zones[:, s] (a further k of :func:`expected_counts`)."""
    n_r, n_f, n_a = zones[0], zones[1], zones[2]
    inv_n, inv_k = 1.0 / n_ngb, 1.0 / k
    for s in range(zones.shape[1]):
        i = ix(s)
        md_row[i] = _md_of(n_r[i], n_f[i], n_a[i], inv_n, k, inv_k, bits, weights, exact)


@nb.njit(cache=True, inline="always")
def _flushed(x):
    """x, or 0 below FLUSH_BELOW (see :func:`expected_counts`)."""
    return x if x >= FLUSH_BELOW else 0.0


@nb.njit(cache=True, inline="always")
def _times(X, Y):
    """X @ Y of two 3 x 3 matrices (numba's @ goes through BLAS: microseconds for 27 products)."""
    Z = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            Z[i, j] = X[i, 0] * Y[0, j] + X[i, 1] * Y[1, j] + X[i, 2] * Y[2, j]
    return Z


_WEIGHT_MAX = 10**300  # w_i above this could overflow H(x, y) (float64 ends at 1.8e308)


@functools.lru_cache(maxsize=256)
def md_terms(n_ngb: int, k: int) -> tuple[tuple[int, ...], tuple[float, ...]]:
    """(bits, weights) of :func:`_md_of` at N_ngb and k, with m = min(k, N_ngb).

    bits: the binary digits of e = N_ngb - m + 1, lowest first (y^e by squaring); weights:
    w_i = (m - i) C(N_ngb, i), i < m, since sum_{j<m} P(Bin(n, x) <= j) = sum_{i<m} w_i x^i y^(n-i).
    """
    m = min(k, n_ngb)
    e = n_ngb - m + 1
    weights = [(m - i) * math.comb(n_ngb, i) for i in range(m)]  # exact integers
    if max(weights) > _WEIGHT_MAX:
        raise ValueError(
            f"exact mean-field M_d overflows for N_ngb = {n_ngb}, k = {k}; use md='plugin'"
        )
    return tuple((e >> b) & 1 for b in range(e.bit_length())), tuple(map(float, weights))


@nb.njit(cache=True, inline="always")
def _md_of(n_r, n_f, n_a, inv_n, k, inv_k, bits, weights, exact):
    """Expected M_d,k of counts (n_r, n_f, n_a), inv_n = 1 / N_ngb and inv_k = 1 / k: exact under
    Multinomial(N_ngb, counts / N_ngb), or the plug-in min(N_F, max(0, k - N_R)) / k of the
    counts themselves.

    Exact: the k nearest fill R first, then F (eq. 9's reading of M_d), so min(N_F, max(0,
    k - N_R)) is sum_{j<k} [1(N_R <= j) - 1(N_R + N_F <= j)]; N_R ~ Bin(n, q_R) and N_R + N_F ~
    Bin(n, 1 - q_A), and terms with j >= n vanish, so with m = min(k, n) the expectation is
    sum_{j<m} [P(N_R <= j) - P(N_R + N_F <= j)], each sum of CDFs a :func:`_cdf_sum`. No division,
    and ``bits`` and ``weights`` (:func:`md_terms`) are tuples: their lengths are compile-time
    constants, so the inner loops unroll and the steps run in SIMD lanes.
    """
    if not exact:
        return md_from_counts(n_r, n_f, k)
    q_r = n_r * inv_n
    q_a = n_a * inv_n
    return (
        _cdf_sum(q_r, 1.0 - q_r, bits, weights) - _cdf_sum(1.0 - q_a, q_a, bits, weights)
    ) * inv_k


@nb.njit(cache=True, inline="always")
def _cdf_sum(x, y, bits, weights):
    """sum_{j<m} P(Bin(n, x) <= j) = sum_{i<m} w_i x^i y^(n-i) = y^e H(x, y), e = n - m + 1:
    y^e by squaring over ``bits`` (e's binary digits), H by the homogeneous Horner scheme."""
    t = 1.0
    b = y
    for i in range(len(bits)):
        if i > 0:
            b *= b
        t = t * b if bits[i] else t
    h = weights[0]
    xp = 1.0
    for i in range(1, len(weights)):
        xp *= x
        h = h * y + weights[i] * xp
    return h * t


def expected_curves(p, n_ngb: int, fractions, n_steps: int, ks, md: str = "exact"):
    """(counts (S+1, 3), md (S+1, K)): expected zone counts and M_d,k from initial fractions.

    ``counts`` is a transposed view of the (3, S+1) array the kernel fills.
    """
    terms = _kernel_terms(int(n_ngb), ks, md)
    return _curves(
        check_probabilities(p), int(n_ngb), np.asarray(fractions, np.float64), n_steps, terms
    )


def _kernel_terms(n_ngb: int, ks, md: str) -> list[tuple]:
    """The (k, bits, weights, exact) arguments of the kernels, one tuple per k."""
    _check_md(md)
    ks = np.asarray(ks).reshape(-1).tolist()
    if not ks:
        raise ValueError("the mean-field curves need at least one k")
    if md == "exact":
        return [(int(k), *md_terms(n_ngb, int(k)), True) for k in ks]
    return [(int(k), (1,), (1.0,), False) for k in ks]


def _check_md(md: str) -> None:
    if md not in MD_MODES:
        raise ValueError(f"unknown md mode {md!r}; choose from {MD_MODES}")


def _curves(p, n_ngb: int, fractions, n_steps: int, terms: list[tuple]):
    """:func:`expected_curves` of checked arguments and the :func:`_kernel_terms` of the k."""
    zones = np.empty((3, n_steps + 1))
    out = np.empty((len(terms), n_steps + 1))
    expected_counts(p, n_ngb, fractions, zones, *terms[0], out[0])
    for i in range(1, len(terms)):
        md_of_counts(zones, n_ngb, *terms[i], out[i])
    return zones.T, out.T


def stationary_md(p, n_ngb: int, ks, md: str = "exact") -> np.ndarray:
    """Expected M_d,k in the stationary state, per k."""
    _, out = expected_curves(p, n_ngb, stationary_fractions(p), 0, ks, md)
    return out[0]


class Setup(NamedTuple):
    """What a mean-field run needs (:func:`setup`)."""

    scenario: Scenario
    p: np.ndarray  # (4,) p_R-F, p_F-R, p_F-A, p_A-F
    n_ngb: int
    fractions: np.ndarray  # (3,) initial zone fractions
    ks: np.ndarray  # (K,) checked k
    terms: list[tuple]  # per k, the kernel's M_d terms (:func:`_kernel_terms`)
    metadata: dict[str, Any]  # provenance, seed still None


def setup(
    scenario: Scenario,
    n_robots: int,
    source: str = "recorded",
    record_traj: bool = False,
    ks=None,
    init: str = "paper",
    md: str = "exact",
    **options: Any,
) -> Setup:
    """The checked probabilities, N_ngb, fractions, k and provenance of a mean-field run.

    ``record_traj`` is accepted and ignored (nothing is spatial); the probabilities come from
    :func:`flockpipe.models.canonical.chain_probabilities` (``options``).
    """
    _check_md(md)  # before the calibration is read
    karr = check_ks(scenario.ks if ks is None else ks, n_robots)
    p = chain_probabilities(scenario, n_robots, source, **options)
    n_ngb, fractions = chain_start(scenario, n_robots, init)
    terms = _kernel_terms(n_ngb, karr, md)
    meta = run_metadata(
        "meanfield", scenario, n_robots, None, 1, p, n_ngb, init, md=md, source=source
    )
    return Setup(scenario, p, n_ngb, fractions, karr, terms, meta)


def run(s: Setup, n_runs: int, seed: int) -> Runs:
    """Mean-field uM-C: one deterministic run (run 0) of expected M_d,k per step, mc None.

    ``n_runs`` and ``seed`` are accepted and ignored (nothing is random); the expected counts
    of every step are in ``metadata["counts"]`` (steps + 1, 3).
    """
    counts, out = _curves(s.p, s.n_ngb, s.fractions, s.scenario.n_steps, s.terms)
    meta = with_run_fields(s.metadata, seed=seed, counts=counts)
    return Runs(None, out[None], s.ks, s.scenario.dt, meta)


def simulate(scenario: Scenario, n_robots: int, n_runs: int, seed: int, **options: Any) -> Result:
    """The mean-field run as a table: :func:`run` of :func:`setup` (whose keywords ``options``
    are)."""
    return result(run(setup(scenario, n_robots, **options), n_runs, seed))

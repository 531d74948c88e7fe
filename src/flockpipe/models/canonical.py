"""uM-C, the canonical microscopic model (Section 4): zone counts of each robot's neighbours.

Every robot is one Markov chain on its counts (N_R, N_F, N_A), N_R + N_F + N_A = N_ngb (eq. 18).
Per step each neighbour in R moves to F with probability p_R-F, each in F to R or A with p_F-R or
p_F-A, each in A to F with p_A-F, independently (eqs. 6-7): the new counts are binomial draws.
The probabilities are recorded from uM-A (Table 1, ``source="recorded"``) or geometric (eq. 8)
times Gamma (eq. 9, Table 2, ``source="geometric"``). M_d,k follows from the counts: the k nearest
fill R first, then F, so M_d,k = min(N_F, max(0, k - N_R)) / k.

Sampling: the count vector takes S = (N_ngb + 1)(N_ngb + 2) / 2 values, so the exact one-step law
of eq. 7 (the convolution of the four binomials) is tabulated once per run set, and a step of a
chain is one draw from Walker's alias table of its row: 32 random bits per chain-step instead of
N_ngb Bernoulli trials, with the same distribution up to terms below 1e-15 (dropped) and the
32-bit resolution of the draw (slot from the high word of bits * row length, acceptance from the
low word: an error below row length / 2^32, about 3e-8, per slot). A table of up to
EAGER_STATES states (N_ngb <= 61; the paper's 23 has 300) is built whole once per process, so
the chains' loop holds no check for rows still to build; larger ones are built on first visits.
"""

from __future__ import annotations

import functools
import math
from typing import Any, NamedTuple

import numba as nb
import numpy as np

from flockpipe.geometry import chain_start, geometric_probabilities
from flockpipe.indexing import ix
from flockpipe.metrics import check_ks
from flockpipe.models.base import Result, Runs, provenance, result, with_run_fields
from flockpipe.registry import names_by_option
from flockpipe.rng import kernel_states, uniform, xoshiro_step
from flockpipe.scenario import Scenario

SOURCES = ("recorded", "geometric")
MODEL_NAMES = names_by_option(__name__, "source")  # {"recorded": "mmc-recorded", ...}
UNVISITED_P = (
    0.5  # outflow of a zone uM-A never visited after k_start: Section 4.2.2's random guess
)
_DROP = 1e-15
_TINY = 1e-18  # partial products below this cannot lift a next-state probability over _DROP
_U32 = np.uint64(0xFFFFFFFF)
_U16 = np.uint64(0xFFFF)
_S32 = np.uint64(32)
_S16 = np.uint64(16)
_S24 = np.uint64(24)
_LENGTH = np.uint64((1 << 24) - 1)  # length field of a row index (rows[s] of new_table)
_FULL = np.uint64(0xFFFFFFFF)  # threshold of a slot that always keeps its own column


@nb.njit(cache=True, inline="always")
def md_from_counts(n_r, n_f, k):
    """M_d,k of one robot from its zone counts: min(N_F, max(0, k - N_R)) / k (works for reals)."""
    return min(n_f, max(0.0, k - n_r)) / k


@nb.njit(cache=True)
def _binomial_pmfs(p, n_max):
    """pmf[n, j] = P(Bin(n, p) = j) for n, j <= n_max, by the Pascal recursion."""
    pmf = np.zeros((n_max + 1, n_max + 1))
    pmf[0, 0] = 1.0
    for n in range(1, n_max + 1):
        pmf[n, 0] = pmf[n - 1, 0] * (1.0 - p)
        for j in range(1, n + 1):
            pmf[n, j] = pmf[n - 1, j] * (1.0 - p) + pmf[n - 1, j - 1] * p
    return pmf


@nb.njit(cache=True)
def state_tables(n_ngb):
    """Index of every count vector: sid[n_R, n_A] -> state, and counts[state] = (n_R, n_F, n_A)."""
    sid = -np.ones((n_ngb + 1, n_ngb + 1), dtype=np.int64)
    n_states = (n_ngb + 1) * (n_ngb + 2) // 2
    counts = np.empty((n_states, 3), dtype=np.int64)
    s = 0
    for r in range(n_ngb + 1):
        for a in range(n_ngb + 1 - r):
            sid[r, a] = s
            counts[s, 0] = r
            counts[s, 1] = n_ngb - r - a
            counts[s, 2] = a
            s += 1
    return sid, counts


@nb.njit(cache=True)
def _transition_row(r, f, a, b_rf, b_fr, b_fa, b_af, grid, xbuf, ybuf):
    """grid[r', a'] = P(next counts = (r', ., a') | (r, f, a)) under eq. 7 (F-R first, then F-A);
    only r' <= r + f, a' <= a + f are reachable (and written)."""
    grid[: r + f + 1, : a + f + 1] = 0.0
    for b in range(f + 1):  # b neighbours F -> R
        wb = b_fr[f, b]
        if wb < _TINY:
            continue
        xbuf[:] = 0.0
        for i in range(r + 1):  # i neighbours R -> F
            xbuf[r - i + b] += b_rf[r, i]
        ybuf[:] = 0.0
        for c in range(f - b + 1):  # c of the remaining F -> A
            wc = b_fa[f - b, c]
            if wc < _TINY:
                continue
            for d in range(a + 1):  # d neighbours A -> F
                ybuf[a - d + c] += wc * b_af[a, d]
        for rr in range(r + b + 1):
            xr = wb * xbuf[rr]
            if xr > _TINY:
                for aa in range(a + f - b + 1):
                    grid[rr, aa] += xr * ybuf[aa]


class AliasTable(NamedTuple):
    """Walker alias table of the one-step law of eq. 7 (:func:`new_table`), S states."""

    pmfs: np.ndarray  # (4, N_ngb + 1, N_ngb + 1) binomial pmfs R-F, F-R, F-A | not R, A-F
    sid: np.ndarray  # (N_ngb + 1, N_ngb + 1) int64: state of counts (n_R, n_A), -1 if none
    counts: np.ndarray  # (S, 3) int64: counts (n_R, n_F, n_A) of each state
    rows: np.ndarray  # (S + 1,) uint64: (offset << 24) | length of each row, rows[S] next free
    packed: np.ndarray  # (S * S,) uint64: the slots, (threshold << 32) | (column << 16) | alias
    scratch: np.ndarray  # float64 work space of the row builder


@nb.njit(cache=True)
def new_table(p, n_ngb):
    """Empty :class:`AliasTable` of the one-step law of eq. 7 for probabilities
    p = (p_R-F, p_F-R, p_F-A, p_A-F) (checked, :func:`check_probabilities`) and N_ngb.

    Rows are built on a chain's first visit (:func:`build_row`): a run visits few of the S states.
    ``scratch`` is the work space of the row builder.
    rows[s] = (offset << 24) | length of row s in ``packed``, 0 while unbuilt (a built row has
    length >= 1), and rows[S] the next free slot: one load finds a row. Each slot of ``packed``
    is (threshold << 32) | (column << 16) | alias, column and alias being state indices.
    """
    p_rf, p_fr, p_fa, p_af = p[0], p[1], p[2], p[3]
    sid, counts = state_tables(n_ngb)
    n_states = counts.shape[0]
    pmfs = np.empty((4, n_ngb + 1, n_ngb + 1))
    pmfs[0] = _binomial_pmfs(p_rf, n_ngb)
    pmfs[1] = _binomial_pmfs(p_fr, n_ngb)
    pmfs[2] = _binomial_pmfs(p_fa / (1.0 - p_fr) if p_fr < 1.0 else 0.0, n_ngb)  # F-A | not R
    pmfs[3] = _binomial_pmfs(p_af, n_ngb)
    if n_states > 0xFFFF:
        raise ValueError("uM-C's alias slots hold state indices in 16 bits: N_ngb <= 360")
    rows = np.zeros(n_states + 1, dtype=np.uint64)
    scratch = np.empty((n_ngb + 3) * (n_ngb + 1) + 6 * n_states)
    packed = np.empty(n_states * n_states, dtype=np.uint64)
    return AliasTable(pmfs, sid, counts, rows, packed, scratch)


EAGER_STATES = 2000  # tables with at most this many states are built whole (N_ngb <= 61)


@functools.lru_cache(maxsize=8)
def shared_table(p: tuple[float, ...], n_ngb: int) -> AliasTable:
    """:func:`new_table` of (p, N_ngb), one per process: the rows a run builds serve every later
    run with the same law (a row is a function of p, N_ngb and its state only).

    With at most EAGER_STATES states every row is built at once (N_ngb = 23: 300 rows, about
    1 ms and 300 kB), so :func:`run_chains` needs no check for unbuilt rows; larger tables are
    built on the chains' first visits. The draws are the same either way.
    """
    table = new_table(np.asarray(p, dtype=np.float64), n_ngb)
    if table.counts.shape[0] <= EAGER_STATES:
        build_rows(table)
    return table


@nb.njit(cache=True)
def build_rows(table):
    """Build every row of an :class:`AliasTable` not built yet."""
    pmfs, sid, counts, rows = table.pmfs, table.sid, table.counts, table.rows
    packed, scratch = table.packed, table.scratch
    for s in range(counts.shape[0]):
        if rows[s] == 0:
            build_row(s, pmfs, sid, counts, rows, packed, scratch)


@nb.njit(cache=True)
def build_row(s, pmfs, sid, counts, rows, packed, scratch):
    """Tabulate row s: the exact law of the next counts, then Walker's alias slots (Vose).

    ``scratch`` holds the work arrays; rows are appended to ``packed`` after the last built one.
    """
    n_ngb = sid.shape[0] - 1
    n_states = counts.shape[0]
    m1 = n_ngb + 1
    grid = scratch[: m1 * m1].reshape((m1, m1))
    xbuf = scratch[m1 * m1 : m1 * m1 + m1]
    ybuf = scratch[m1 * m1 + m1 : m1 * m1 + 2 * m1]
    work = scratch[m1 * (m1 + 2) :]
    _transition_row(
        counts[s, 0],
        counts[s, 1],
        counts[s, 2],
        pmfs[0],
        pmfs[1],
        pmfs[2],
        pmfs[3],
        grid,
        xbuf,
        ybuf,
    )
    prob = work[:n_states]
    cols = work[n_states : 2 * n_states].view(np.int64)
    m = 0
    total = 0.0
    r, f, a = counts[s, 0], counts[s, 1], counts[s, 2]
    for rr in range(r + f + 1):
        for aa in range(min(a + f, n_ngb - rr) + 1):
            w = grid[rr, aa]
            if w > _DROP:
                cols[m] = sid[rr, aa]
                prob[m] = w
                total += w
                m += 1
    thresh = work[2 * n_states : 3 * n_states].view(np.uint64)
    alias = work[3 * n_states : 4 * n_states].view(np.int64)
    small = work[4 * n_states : 5 * n_states].view(np.int64)
    large = work[5 * n_states : 6 * n_states].view(np.int64)
    alias[:m] = cols[:m]
    ns = 0
    nl = 0
    for j in range(m):
        prob[j] = prob[j] * m / total
        thresh[j] = _FULL
        if prob[j] < 1.0:
            small[ns] = j
            ns += 1
        else:
            large[nl] = j
            nl += 1
    while ns > 0 and nl > 0:
        ns -= 1
        j = small[ns]
        g = large[nl - 1]
        thresh[j] = np.uint64(prob[j] * 4294967296.0)
        alias[j] = cols[g]
        prob[g] = prob[g] + prob[j] - 1.0
        if prob[g] < 1.0:
            nl -= 1
            small[ns] = g
            ns += 1
    off = rows[n_states]  # rows are packed back to back in the order they are built
    for j in range(m):
        packed[off + j] = (thresh[j] << _S32) | (np.uint64(cols[j]) << _S16) | np.uint64(alias[j])
    rows[s] = (off << _S24) | np.uint64(m)
    rows[n_states] = off + np.uint64(m)


@nb.njit(cache=True)
def row_law(table, s):
    """The next-state probabilities of state s as the alias table encodes them (for tests)."""
    pmfs, sid, counts, rows = table.pmfs, table.sid, table.counts, table.rows
    packed, scratch = table.packed, table.scratch
    if rows[s] == 0:
        build_row(s, pmfs, sid, counts, rows, packed, scratch)
    law = np.zeros(counts.shape[0])
    off, m = rows[s] >> _S24, np.int64(rows[s] & _LENGTH)
    for j in range(m):
        e = packed[off + j]
        keep = float(e >> _S32) / 4294967296.0 if (e >> _S32) != _FULL else 1.0
        law[np.int64((e >> _S16) & _U16)] += keep / m
        law[np.int64(e & _U16)] += (1.0 - keep) / m
    return law


@nb.njit(cache=True)
def _initial_state(n_ngb, fractions, sid, state):
    """Counts of one chain at k = 0: each neighbour's zone drawn from the eqs. 10-12 fractions."""
    r = 0
    a = 0
    for _ in range(n_ngb):
        u = uniform(state)
        if u < fractions[0]:
            r += 1
        elif u >= fractions[0] + fractions[1]:
            a += 1
    return sid[r, a]


@nb.njit(inline="always")
def _chain_means(cur, md_rows, inv, out):
    """out[ik] = the mean over the chains of md_rows[ik, state], summed in chain order."""
    for ik in range(md_rows.shape[0]):
        md_k = md_rows[ik]
        acc = 0.0
        for c in range(cur.size):
            acc += md_k[ix(cur[c])]
        out[ik] = acc * inv


@nb.njit(cache=True)
def _build_rows_of(cur, c0, c1, table):
    """Build the unbuilt rows of the states of chains c0 .. c1 - 1."""
    pmfs, sid, counts, rows = table.pmfs, table.sid, table.counts, table.rows
    packed, scratch = table.packed, table.scratch
    for c in range(c0, c1):
        if rows[ix(cur[c])] == 0:
            build_row(cur[c], pmfs, sid, counts, rows, packed, scratch)


@nb.njit(inline="always")
def _alias_draw(row, v, packed):
    """The next state from row index ``row`` (:func:`new_table`) and 32 random bits v: the slot
    from the high word of v * length, the uniform fraction that picks column or alias from the
    low word."""
    prod = v * (row & _LENGTH)
    e = packed[(row >> _S24) + (prod >> _S32)]
    keep = (prod & _U32) < (e >> _S32)
    return np.int64((e >> _S16) & _U16) if keep else np.int64(e & _U16)


@nb.njit(cache=True)
def run_chains(n_chains, n_steps, fractions, table, md_rows, state, md_out, states_out, record):
    """One run: n_chains chains for n_steps steps; md_out[k] is the chain mean of md_rows
    (:func:`md_table`, one contiguous row per k).

    With ``record`` the state of every chain at every step goes to states_out (S+1, chains).
    The loop is compiled twice: for a table whose rows are all built (:func:`shared_table`
    builds them when there are few states) it holds no row check and no call of the row
    builder. That call passes the table's six arrays (about forty machine words), and with it
    in the loop the generator's state is spilled to memory, about 12 % of a 100-chain run.
    """
    rows = table.rows
    for s in range(rows.size - 1):
        if rows[s] == 0:
            _run_chains(
                n_chains, n_steps, fractions, table, md_rows, state, md_out, states_out, record,
                True,
            )  # fmt: skip
            return
    _run_chains(
        n_chains, n_steps, fractions, table, md_rows, state, md_out, states_out, record, False
    )


@nb.njit(inline="always")
def _run_chains(
    n_chains, n_steps, fractions, table, md_rows, state, md_out, states_out, record, lazy
):
    """:func:`run_chains` for a literal ``lazy``: build a row on a chain's first visit to it.

    The generator's state is kept in registers for the run (through memory, each draw waits
    for the stores of the one before: about 6 % of a 100-chain run); one 64-bit draw serves a pair
    of chains (its low word the first). With one k (the paper's), the new states' M_d is summed
    in the transition loop itself, in chain order: the same sum as a pass of its own, faster.
    """
    sid, rows, packed = table.sid, table.rows, table.packed
    n_ngb = sid.shape[0] - 1
    cur = np.empty(n_chains, dtype=np.int64)
    for c in range(n_chains):
        cur[c] = _initial_state(n_ngb, fractions, sid, state)
    n_k = md_rows.shape[0]
    md_first = md_rows[0]
    inv = 1.0 / n_chains
    s0, s1, s2, s3 = state[0], state[1], state[2], state[3]
    acc = 0.0  # sum of md_first over the chains' current states (one k)
    for k in range(n_steps + 1):
        if k == 0 or n_k > 1:
            _chain_means(cur, md_rows, inv, md_out[k])
        else:
            md_out[k, 0] = acc * inv
        if record:
            states_out[k, :] = cur
        if k == n_steps:
            break
        acc = 0.0
        c = 0
        while c + 1 < n_chains:  # pairs of chains; an odd last one below
            row0 = rows[ix(cur[ix(c)])]
            row1 = rows[ix(cur[ix(c + 1)])]
            if lazy and (row0 == 0 or row1 == 0):
                _build_rows_of(cur, c, c + 2, table)
                continue
            u, s0, s1, s2, s3 = xoshiro_step(s0, s1, s2, s3)
            nxt = _alias_draw(row0, u & _U32, packed)
            cur[ix(c)] = nxt
            acc += md_first[ix(nxt)]
            nxt = _alias_draw(row1, u >> _S32, packed)
            cur[ix(c + 1)] = nxt
            acc += md_first[ix(nxt)]
            c += 2
        if c < n_chains:
            if lazy:
                _build_rows_of(cur, c, c + 1, table)
            u, s0, s1, s2, s3 = xoshiro_step(s0, s1, s2, s3)
            nxt = _alias_draw(rows[ix(cur[ix(c)])], u & _U32, packed)
            cur[ix(c)] = nxt
            acc += md_first[ix(nxt)]
    state[0], state[1], state[2], state[3] = s0, s1, s2, s3


def md_table(counts: np.ndarray, ks: np.ndarray) -> np.ndarray:
    """M_d,k of every k (rows) and state (columns), each row contiguous."""
    nr = counts[None, :, 0].astype(float)
    nf = counts[None, :, 1].astype(float)
    k = np.asarray(ks, dtype=float)[:, None]
    return np.ascontiguousarray(np.minimum(nf, np.maximum(0.0, k - nr)) / k)


def check_probabilities(p) -> np.ndarray:
    """(p_R-F, p_F-R, p_F-A, p_A-F) as float64, each in [0, 1] and p_F-R + p_F-A <= 1.

    The checks run on Python floats: four values, where NumPy's reductions would cost
    microseconds each (the mean-field model runs in about ten).
    """
    arr = np.asarray(p, dtype=np.float64).reshape(-1)
    vals = arr.tolist()
    if len(vals) != 4 or not all(math.isfinite(v) for v in vals):
        raise ValueError(f"need four finite probabilities (R-F, F-R, F-A, A-F), got {p!r}")
    if not all(0.0 <= v <= 1.0 for v in vals) or vals[1] + vals[2] > 1 + 1e-12:
        raise ValueError(f"probabilities must lie in [0, 1] with p_F-R + p_F-A <= 1, got {arr}")
    return arr


def chain_probabilities(
    scenario: Scenario,
    n_robots: int,
    source: str,
    *,
    p=None,
    gamma=None,
    speed: float | None = None,
    R_p: float | None = None,
) -> np.ndarray:
    """The four transition probabilities (p_R-F, p_F-R, p_F-A, p_A-F) of the chains at N.

    ``p`` wins (``recorded``: Table 1's row of N, see
    :func:`flockpipe.calibration.inputs.recorded_chain_probabilities`). ``geometric``: eq. 9, P_T of
    eq. 8 at V = ``speed`` [m/s] times ``gamma`` (Gamma_R-F, Gamma_F-R, Gamma_F-A, Gamma_A-F of
    Table 2), with transition-zone width ``R_p`` [m] (default: the robot's diameter).
    """
    if p is not None:
        return check_probabilities(p)
    if source == "recorded":
        raise ValueError(
            "uM-C recorded needs its probabilities p=[p_R-F, p_F-R, p_F-A, p_A-F] "
            "(or --option transitions=PATH on the command line)"
        )
    if source == "geometric":
        if gamma is None or speed is None:
            raise ValueError(
                "uM-C geometric needs gamma=[four Gammas] and speed=V "
                "(or --option gamma=PATH on the command line)"
            )
        return check_probabilities(geometric_probabilities(scenario, float(speed), gamma, R_p))
    raise ValueError(f"unknown source {source!r}; choose from {SOURCES}")


def run_metadata(
    model: str,
    scenario: Scenario,
    n_robots: int,
    seed: int,
    runs: int,
    p,
    n_ngb: int,
    init: str,
    **extra: Any,
) -> dict[str, Any]:
    """Provenance of a uM-C or mean-field run set (stored in the metrics table)."""
    return provenance(
        model,
        scenario,
        n_robots,
        seed,
        runs,
        p=np.asarray(p).tolist(),
        n_ngb=n_ngb,
        init=init,
        **extra,
    )


class Setup(NamedTuple):
    """What the runs of a uM-C run set share (:func:`setup`)."""

    scenario: Scenario
    n_robots: int
    ks: np.ndarray  # (K,) checked k
    fractions: np.ndarray  # (3,) initial zone fractions of each chain
    table: AliasTable  # the alias table of the one-step law (:func:`shared_table`)
    md_rows: np.ndarray  # (states, K) M_d,k of each count vector
    record_counts: bool
    metadata: dict[str, Any]  # provenance, seed and runs still None


def setup(
    scenario: Scenario,
    n_robots: int,
    source: str = "recorded",
    record_traj: bool = False,
    ks=None,
    init: str = "paper",
    record_counts: bool = False,
    **options: Any,
) -> Setup:
    """Checked k, probabilities, alias table, M_d of its states and provenance of a uM-C run set.

    ``record_traj`` is accepted and ignored (the model is not spatial). ``options`` are those of
    :func:`chain_probabilities` (p, or gamma and speed, R_p).
    """
    karr = check_ks(scenario.ks if ks is None else ks, n_robots)
    p = chain_probabilities(scenario, n_robots, source, **options)
    n_ngb, fractions = chain_start(scenario, n_robots, init)
    table = shared_table(tuple(p.tolist()), n_ngb)
    model = MODEL_NAMES.get(source, "mmc")
    meta = run_metadata(model, scenario, n_robots, None, None, p, n_ngb, init)
    md_rows = md_table(table.counts, karr)
    return Setup(scenario, n_robots, karr, fractions, table, md_rows, record_counts, meta)


def run(s: Setup, n_runs: int, seed: int) -> Runs:
    """uM-C: ``n_runs`` runs of one chain per robot, metrics M_d,k per step (mc None).

    With ``record_counts`` the metadata holds ``counts``, an int array (runs, steps + 1,
    chains, 3) of the zone counts.
    """
    scen, n = s.scenario, s.n_robots
    states = kernel_states(seed, s.metadata["model"], n, scen.trajectory.kind, n_runs=n_runs)
    steps = scen.n_steps
    md = np.empty((n_runs, steps + 1, s.ks.size))
    rec = np.empty((n_runs, steps + 1, n) if s.record_counts else (n_runs, 1, 1), np.int64)
    for r in range(n_runs):
        run_chains(
            n, steps, s.fractions, s.table, s.md_rows, states[r], md[r], rec[r], s.record_counts
        )
    meta = with_run_fields(s.metadata, seed=seed, runs=n_runs)
    if s.record_counts:
        meta["counts"] = s.table.counts[rec]
    return Runs(None, md, s.ks, scen.dt, meta)


def simulate(scenario: Scenario, n_robots: int, n_runs: int, seed: int, **options: Any) -> Result:
    """uM-C's run set as tables: :func:`run` of :func:`setup` (whose keywords ``options`` are)."""
    return result(run(setup(scenario, n_robots, **options), n_runs, seed))

"""uM-C (eqs. 6-7): the alias-table chain, zone counts, metric from counts, options."""

import itertools
import math

import numba as nb
import numpy as np
import pandas as pd
import pytest
from scipy.stats import chisquare

from flockpipe.calibration.inputs import recorded_chain_probabilities
from flockpipe.models.canonical import (
    _alias_draw,
    build_rows,
    chain_probabilities,
    check_probabilities,
    md_from_counts,
    md_table,
    new_table,
    row_law,
    run_chains,
    simulate,
    state_tables,
)
from flockpipe.scenario import Scenario

P = np.array([0.2, 0.1, 0.05, 0.03])
SCEN = Scenario().with_(n_steps=300)


def binom(n, k, p):
    return math.comb(n, k) * p**k * (1 - p) ** (n - k)


def brute_force_law(r, f, a, p):
    """Next-count law of eq. 7 by enumerating every neighbour's Bernoulli outcome counts."""
    law = {}
    for i, b, c, d in itertools.product(range(r + 1), range(f + 1), range(f + 1), range(a + 1)):
        if b + c > f:
            continue
        w = (
            binom(r, i, p[0])
            * binom(a, d, p[3])
            * math.factorial(f)
            / (math.factorial(b) * math.factorial(c) * math.factorial(f - b - c))
            * p[1] ** b
            * p[2] ** c
            * (1 - p[1] - p[2]) ** (f - b - c)
        )
        key = (r - i + b, a - d + c)
        law[key] = law.get(key, 0.0) + w
    return law


@pytest.mark.parametrize("n_ngb", [1, 3, 5])
def test_alias_rows_are_the_law_of_eq7(n_ngb):
    table = new_table(P, n_ngb)
    sid, counts = state_tables(n_ngb)
    for s in range(counts.shape[0]):
        r, f, a = counts[s]
        law = row_law(table, s)
        assert law.sum() == pytest.approx(1.0, abs=1e-12)
        expected = np.zeros_like(law)
        for (rr, aa), w in brute_force_law(r, f, a, P).items():
            expected[sid[rr, aa]] += w
        np.testing.assert_allclose(law, expected, atol=1e-9)


def law_vector(s, sid, counts, p):
    """The brute-force eq. 7 law of the next state of state s, indexed by state."""
    r, f, a = counts[s]
    law = np.zeros(counts.shape[0])
    for (rr, aa), w in brute_force_law(int(r), int(f), int(a), p).items():
        law[sid[rr, aa]] += w
    return law


def chi_square_p(observed, law, min_expected=5.0):
    """p-value of the chi-square test of ``observed`` counts per state against ``law``.

    States the law gives (essentially) no mass must never be drawn; cells expecting fewer than
    ``min_expected`` draws are pooled into one cell.
    """
    n = observed.sum()
    assert observed[law < 1e-15].sum() == 0, "a draw landed where eq. 7 puts no mass"
    expected = n * law / law.sum()
    big = expected >= min_expected
    obs = np.append(observed[big], observed[~big].sum())
    exp = np.append(expected[big], expected[~big].sum())
    if exp[-1] < min_expected:  # too little to pool on its own: fold it into the largest cell
        i = int(np.argmax(exp[:-1]))
        obs[i] += obs[-1]
        exp[i] += exp[-1]
        obs, exp = obs[:-1], exp[:-1]
    assert obs.size >= 2, "a one-cell law cannot be tested"
    return chisquare(obs, exp).pvalue


@nb.njit
def alias_draws(row, bits, packed, out):
    """out[i] = the sampler's next state from row index ``row`` and the 32 random bits[i]."""
    for i in range(bits.size):
        out[i] = _alias_draw(row, bits[i], packed)


DRAWS = 200_000
ALPHA = 1e-4  # per row; the draws are seeded, so a pass is reproducible


@pytest.mark.parametrize(
    "n_ngb, states",
    [
        (3, None),  # every state of N_ngb = 3
        (5, [(0, 5, 0), (2, 2, 1), (1, 1, 3), (3, 1, 1), (0, 0, 5)]),
        (23, [(5, 8, 10), (12, 6, 5), (2, 19, 2)]),  # the paper's N_ngb: rows of 100+ slots
    ],
)
def test_alias_draws_follow_the_law_of_eq7(n_ngb, states):
    """Chi-square test of the sampler's own draws (:func:`_alias_draw`, called in compiled
    code as the chains call it) against the brute-force law of eq. 7, row by row."""
    p = np.array([0.35, 0.25, 0.2, 0.3])  # large enough that every row has many next states
    table = new_table(p, n_ngb)
    build_rows(table)
    sid, counts = state_tables(n_ngb)
    rows, packed = table.rows, table.packed
    assert states is None or all(sum(c) == n_ngb for c in states)
    picked = range(counts.shape[0]) if states is None else [sid[r, a] for r, _, a in states]
    rng = np.random.default_rng(n_ngb)
    for s in picked:
        bits = rng.integers(0, 2**32, size=DRAWS, dtype=np.uint64)
        out = np.empty(DRAWS, dtype=np.int64)
        alias_draws(rows[s], bits, packed, out)
        observed = np.bincount(out, minlength=counts.shape[0])
        pval = chi_square_p(observed, law_vector(s, sid, counts, p))
        assert pval > ALPHA, (tuple(counts[s]), pval)


def test_chain_steps_follow_the_law_of_eq7():
    """The one-step transitions of :func:`run_chains` (the alias draws of pairs of chains from
    one 64-bit word, the odd last chain from the low word) against eq. 7, per visited state."""
    from flockpipe.rng import kernel_states

    p = np.array([0.35, 0.25, 0.2, 0.3])
    n_ngb, n_chains, steps = 3, 501, 400
    table = new_table(p, n_ngb)
    build_rows(table)
    sid, counts = state_tables(n_ngb)
    state = kernel_states(9, "test", n_chains, n_runs=1)[0]
    md = np.empty((steps + 1, 1))
    rec = np.empty((steps + 1, n_chains), np.int64)
    fractions = np.array([0.3, 0.3, 0.4])
    run_chains(n_chains, steps, fractions, table, md_table(counts, [2]), state, md, rec, True)
    n_states = counts.shape[0]
    pairs = np.zeros((n_states, n_states), dtype=np.int64)
    np.add.at(pairs, (rec[:-1].ravel(), rec[1:].ravel()), 1)
    tested = 0
    for s in range(n_states):
        if pairs[s].sum() >= 5000:
            pval = chi_square_p(pairs[s], law_vector(s, sid, counts, p))
            assert pval > ALPHA, (tuple(counts[s]), pval)
            tested += 1
    assert tested >= 5


@pytest.mark.parametrize("n_chains", [5, 6])
def test_whole_and_lazily_built_tables_draw_the_same(n_chains):
    """The table built whole (few states) and the one built on first visits give the same runs;
    an odd number of chains takes the low word of one more draw."""
    from flockpipe.models.canonical import md_table, run_chains, shared_table
    from flockpipe.rng import kernel_states

    n_ngb, steps = 9, 200
    whole = shared_table(tuple(P.tolist()), n_ngb)
    assert np.all(whole[3][:-1] != 0)
    lazy = new_table(P, n_ngb)
    fractions = np.array([0.3, 0.3, 0.4])
    runs = []
    for table in (whole, lazy):
        state = kernel_states(3, "test", n_chains, n_runs=1)[0]
        md = np.empty((steps + 1, 2))
        rec = np.empty((steps + 1, n_chains), np.int64)
        run_chains(
            n_chains, steps, fractions, table, md_table(table.counts, [2, 3]), state, md, rec, True
        )
        runs.append((md, rec, state))
    for a, b in zip(*runs, strict=True):
        np.testing.assert_array_equal(a, b)
    assert np.any(lazy[3][:-1] == 0)  # a run visits few of the 55 states


def test_alias_slots_refuse_state_indices_beyond_16_bits():
    """N_ngb = 361 has 65,703 count vectors; a slot holds column and alias in 16 bits each."""
    with pytest.raises(ValueError, match="16 bits"):
        new_table(P, 361)


def test_md_from_counts_by_hand():
    assert md_from_counts(0.0, 5.0, 3) == 1.0
    assert md_from_counts(1.0, 2.0, 3) == pytest.approx(2 / 3)
    assert md_from_counts(1.0, 1.0, 3) == pytest.approx(1 / 3)
    assert md_from_counts(3.0, 5.0, 3) == 0.0
    assert md_from_counts(0.0, 0.0, 3) == 0.0


@pytest.mark.parametrize("n_robots", [4, 10, 40])
def test_counts_non_negative_and_sum_to_n_ngb(n_robots):
    res = simulate(SCEN, n_robots, 3, 7, p=P, record_counts=True)
    counts = res.metadata["counts"]
    assert counts.shape == (3, SCEN.n_steps + 1, n_robots, 3)
    assert counts.min() >= 0
    assert (counts.sum(axis=-1) == res.metadata["n_ngb"]).all()
    md = res.metrics["md"].to_numpy().reshape(3, -1)
    expected = np.minimum(counts[..., 1], np.maximum(0, 3 - counts[..., 0])).mean(axis=-1) / 3
    np.testing.assert_allclose(md, expected)
    assert res.metrics["mc"].isna().all()


def test_seeded_and_independent_runs():
    a = simulate(SCEN, 10, 2, 1, p=P).metrics
    b = simulate(SCEN, 10, 2, 1, p=P).metrics
    c = simulate(SCEN, 10, 2, 2, p=P).metrics
    pd.testing.assert_frame_equal(a, b)
    assert not np.allclose(a["md"], c["md"])
    assert not np.allclose(a[a.run == 0]["md"].to_numpy(), a[a.run == 1]["md"].to_numpy())


def test_probability_checks():
    with pytest.raises(ValueError):
        check_probabilities([0.1, 0.7, 0.5, 0.1])  # F outflows add to more than 1
    with pytest.raises(ValueError):
        check_probabilities([-0.1, 0.1, 0.1, 0.1])
    with pytest.raises(ValueError):
        check_probabilities([0.1, 0.1, 0.1])
    for bad in (np.nan, np.inf, 1.5):
        with pytest.raises(ValueError):
            check_probabilities([0.1, 0.1, 0.1, bad])
    ok = check_probabilities([0, 1, 0, 1])
    assert ok.dtype == np.float64 and ok.tolist() == [0.0, 1.0, 0.0, 1.0]


def test_sources_and_options():
    table = pd.DataFrame(
        [
            {
                "traj": "eight",
                "n": 4,
                "source": s,
                "target": t,
                "count": 0,
                "total": 0,
                "p": {("R", "F"): np.nan, ("F", "R"): 0.0, ("F", "A"): 0.01, ("A", "F"): 0.02}.get(
                    (s, t), 0.5
                ),
                "speed": 0.2,
            }
            for s in "RFA"
            for t in "RFA"
        ]
    )
    rec = recorded_chain_probabilities(table, 4, "eight")
    np.testing.assert_allclose(rec, [0.5, 0.0, 0.01, 0.02])  # unvisited zone R: outflow 0.5
    geo = chain_probabilities(SCEN, 4, "geometric", gamma=[1.0, 1.0, 1.0, 1.0], speed=0.1)
    assert geo[1] == pytest.approx(((0.46) ** 2 - 0.45**2) / (0.75**2 - 0.45**2))
    half = chain_probabilities(SCEN, 4, "geometric", gamma=[0.5] * 4, speed=0.1)
    np.testing.assert_allclose(half, geo / 2)
    with pytest.raises(ValueError, match="transitions"):
        chain_probabilities(SCEN, 4, "recorded")
    with pytest.raises(ValueError, match="speed"):
        chain_probabilities(SCEN, 4, "geometric", gamma=[0.5] * 4)
    with pytest.raises(ValueError, match="source"):
        chain_probabilities(SCEN, 4, "other")


def test_cli_simulate_and_bench(tmp_path, capsys):
    from flockpipe.cli import main

    out = tmp_path / "m.parquet"
    assert (
        main(
            [
                "simulate",
                "mmc-recorded",
                "--n",
                "10",
                "--runs",
                "2",
                "--steps",
                "50",
                "--option",
                "p=[0.2,0.1,0.05,0.03]",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    assert (
        main(
            [
                "bench",
                "mmc-geometric",
                "--n",
                "4",
                "--steps",
                "50",
                "--repeat",
                "1",
                "--option",
                "gamma=[0.5,0.5,0.5,0.5]",
                "--option",
                "speed=0.2",
            ]
        )
        == 0
    )
    assert "speedup" in capsys.readouterr().out

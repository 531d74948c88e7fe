"""Mean-field uM-C: linear map of the expected counts, closed-form stationary state, exact M_d."""

import itertools
import math

import numpy as np
import pandas as pd
import pytest

from flockpipe.calibration.inputs import model_inputs
from flockpipe.geometry import initial_fractions
from flockpipe.models import canonical, meanfield
from flockpipe.scenario import Scenario

P = np.array([0.2, 0.1, 0.05, 0.03])


def test_matrix_and_stationary_state():
    A = meanfield.transition_matrix(P)
    np.testing.assert_allclose(A.sum(axis=0), 1.0)
    pi = meanfield.stationary_fractions(P)
    np.testing.assert_allclose(A @ pi, pi, atol=1e-15)
    np.testing.assert_allclose(pi, np.array([0.5, 1.0, 5 / 3]) / (0.5 + 1.0 + 5 / 3))
    np.testing.assert_allclose(meanfield.stationary_counts(P, 23), 23 * pi)
    np.testing.assert_allclose(meanfield.stationary_fractions([0.2, 0.0, 0.05, 0.03])[0], 0.0)
    with pytest.raises(ValueError, match="absorbing"):
        meanfield.stationary_fractions([0.0, 0.1, 0.05, 0.03])


def multinomial_md(q, n, k):
    total = 0.0
    for r, f in itertools.product(range(n + 1), range(n + 1)):
        if r + f > n:
            continue
        w = (
            math.factorial(n)
            / (math.factorial(r) * math.factorial(f) * math.factorial(n - r - f))
            * q[0] ** r
            * q[1] ** f
            * q[2] ** (n - r - f)
        )
        total += w * min(f, max(0, k - r)) / k
    return total


@pytest.mark.parametrize("n_ngb,k", [(3, 3), (9, 3), (19, 5), (23, 10), (3, 5), (1, 1), (23, 23)])
@pytest.mark.parametrize(
    "q", [(0.15, 0.3, 0.55), (0.0, 0.4, 0.6), (0.3, 0.7, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, 1.0)]
)
def test_exact_md_is_the_multinomial_expectation(n_ngb, k, q):
    """Also k > N_ngb (the sum stops at N_ngb) and empty or full zones (no 0 * inf)."""
    q = np.array(q)
    counts, md = meanfield.expected_curves(P, n_ngb, q, 0, [k])
    assert md[0, 0] == pytest.approx(multinomial_md(q, n_ngb, k), abs=1e-12)
    np.testing.assert_allclose(counts[0], n_ngb * q)


def test_every_k_of_one_call_equals_its_own_call():
    q = np.array([0.2, 0.3, 0.5])
    for md in meanfield.MD_MODES:
        _, several = meanfield.expected_curves(P, 23, q, 40, [2, 3, 7], md)
        for i, k in enumerate([2, 3, 7]):
            _, one = meanfield.expected_curves(P, 23, q, 40, [k], md)
            np.testing.assert_array_equal(several[:, i], one[:, 0])


def test_exact_md_refuses_weights_that_overflow_and_no_k():
    with pytest.raises(ValueError, match="at least one k"):
        meanfield.expected_curves(P, 10, [0.2, 0.3, 0.5], 3, [])
    with pytest.raises(ValueError, match="plugin"):
        meanfield.expected_curves(P, 2000, [0.2, 0.3, 0.5], 3, [1000])
    _, md = meanfield.expected_curves(P, 2000, [0.2, 0.3, 0.5], 3, [1000], md="plugin")
    assert np.all((md >= 0) & (md <= 1))


def test_plugin_md_uses_expected_counts():
    q = np.array([0.1, 0.2, 0.7])
    _, md = meanfield.expected_curves(P, 10, q, 0, [3], md="plugin")
    assert md[0, 0] == pytest.approx(min(2.0, 3 - 1.0) / 3)


def test_expected_counts_follow_the_linear_map():
    """Every step, before and after the kernel switches to A^B on the step B back."""
    q0 = np.array([0.2, 0.3, 0.5])
    steps = 5 * meanfield.POWER_BLOCK + 3
    counts, _ = meanfield.expected_curves(P, 10, q0 / 2, steps, [3])  # fractions are normalised
    A = meanfield.transition_matrix(P)
    for s in range(steps + 1):
        np.testing.assert_allclose(counts[s], 10 * np.linalg.matrix_power(A, s) @ q0, rtol=1e-13)
    np.testing.assert_allclose(counts.sum(axis=1), 10.0, rtol=1e-13)
    assert np.all(counts >= 0)


def test_stochastic_mean_converges_to_mean_field():
    """Mean counts and M_d of many uM-C chains vs the mean-field prediction, within 4.5 standard
    errors of the chain mean (the tolerance shrinks as 1 / sqrt(number of chains))."""
    scen = Scenario().with_(n_steps=60)
    n_robots, n_runs = 20, 60
    res = canonical.simulate(scen, n_robots, n_runs, 3, p=P, record_counts=True)
    counts = res.metadata["counts"].reshape(n_runs, scen.n_steps + 1, -1, 3)
    chains = counts.transpose(1, 0, 2, 3).reshape(scen.n_steps + 1, -1, 3).astype(float)
    n_chains = chains.shape[1]
    f0 = initial_fractions(0.45, 0.75, 1.5, "paper")
    mf_counts, mf_md = meanfield.expected_curves(P, res.metadata["n_ngb"], f0, scen.n_steps, [3])
    se = chains.std(axis=1) / math.sqrt(n_chains) + 1e-12
    for step in (0, 10, 30, 60):
        assert np.all(np.abs(chains[step].mean(axis=0) - mf_counts[step]) < 4.5 * se[step])
    md_chain = np.minimum(chains[..., 1], np.maximum(0, 3 - chains[..., 0])) / 3
    md_se = md_chain.std(axis=1) / math.sqrt(n_chains)
    for step in (0, 10, 30, 60):
        assert abs(md_chain[step].mean() - mf_md[step, 0]) < 4.5 * md_se[step] + 1e-12


def test_simulate_is_one_deterministic_run():
    scen = Scenario().with_(n_steps=100)
    a = meanfield.simulate(scen, 10, 5, 1, p=P)
    b = meanfield.simulate(scen, 10, 5, 2, p=P)
    assert a.metrics["run"].unique().tolist() == [0]
    assert a.metrics["mc"].isna().all()
    np.testing.assert_array_equal(a.metrics["md"], b.metrics["md"])
    assert a.metadata["counts"].shape == (101, 3)
    stat = meanfield.stationary_md(P, 9, [3])
    far = meanfield.simulate(Scenario().with_(n_steps=3000), 10, 1, 1, p=P)
    assert far.metrics["md"].iloc[-1] == pytest.approx(stat[0], abs=1e-6)


def transitions_file(path, p_rf):
    from flockpipe.calibration.transitions import TRANSITIONS
    from flockpipe.io import write_table

    p = dict(zip(TRANSITIONS, [p_rf, 0.1, 0.05, 0.03], strict=True))
    rows = [
        {
            "traj": "eight",
            "n": 10,
            "n_ngb": 9,
            "source": s,
            "target": t,
            "count": 1,
            "total": 10,
            "p": p.get(f"{s}-{t}", 0.0),
            "occupancy": 3.0,
            "speed": 0.2,
        }
        for s in "RFA"
        for t in "RFA"
    ]
    write_table(pd.DataFrame(rows), path, "transitions")
    return str(path)


def test_a_rewritten_calibration_gives_new_probabilities(tmp_path):
    """The probabilities come from the table as it is when read: a rewritten table, read
    again, changes the run; an unknown M_d mode is refused."""
    scen = Scenario().with_(n_steps=50)
    path = transitions_file(tmp_path / "t.parquet", 0.2)
    p = model_inputs(scen, 10, transitions=path)["p"]
    first = meanfield.simulate(scen, 10, 1, 0, p=p)
    direct = meanfield.simulate(scen, 10, 1, 0, p=[0.2, 0.1, 0.05, 0.03])
    np.testing.assert_array_equal(first.metrics["md"], direct.metrics["md"])
    transitions_file(path, 0.3)
    changed = meanfield.simulate(scen, 10, 1, 0, **model_inputs(scen, 10, transitions=path))
    assert changed.metadata["p"][0] == 0.3
    assert not np.array_equal(changed.metrics["md"], first.metrics["md"])
    with pytest.raises(ValueError, match="md mode"):
        meanfield.simulate(scen, 10, 1, 0, p=p, md="other")

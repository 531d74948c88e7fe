"""uM-C calibrated on the population it simulates: each robot's N_ngb nearest neighbours.

A synthetic population with known zone chains (N = N_ngb + 1, so every other robot is always
among the nearest) checks that the recorded probabilities recover the chains' law and that
uM-C, run on them, holds the population's mean zone counts; hand-built cases check who belongs
to the population and that zone A is not bounded by R_S.
"""

import re

import numpy as np
import pytest

from flockpipe.calibration.transitions import (
    TRANSITIONS,
    fit_transitions,
    mean_occupancy,
    population_counts,
    probabilities,
    stationary_counts,
    table1,
    transition_counts,
)
from flockpipe.models.canonical import simulate

D, EPS, R_S = 0.6, 0.15, 1.5
# the known law of every pair's zone chain: p_R-F, p_F-R, p_F-A, p_A-F
LAW = np.array([0.20, 0.10, 0.15, 0.30])
ZONE_DISTANCE = (0.3, 0.6, 2.5)  # one distance inside R, F and A (A beyond R_S on purpose)


def zone_chains(n_pairs: int, n_steps: int, seed: int) -> np.ndarray:
    """(n_steps + 1, n_pairs) zones 0/1/2 (R/F/A): independent birth-death chains of LAW."""
    p_rf, p_fr, p_fa, p_af = LAW
    rng = np.random.default_rng(seed)
    zones = np.empty((n_steps + 1, n_pairs), dtype=np.int64)
    zones[0] = rng.integers(0, 3, n_pairs)
    for k in range(n_steps):
        u, z = rng.random(n_pairs), zones[k]
        nxt = z.copy()
        nxt[(z == 0) & (u < p_rf)] = 1
        nxt[(z == 1) & (u < p_fr)] = 0
        nxt[(z == 1) & (u >= p_fr) & (u < p_fr + p_fa)] = 2
        nxt[(z == 2) & (u < p_af)] = 1
        zones[k + 1] = nxt
    return zones


def synthetic_population(n_robots: int, n_steps: int, seed: int = 3) -> np.ndarray:
    """(n_steps + 1, N, N) symmetric distances whose pairs follow :func:`zone_chains`."""
    iu = np.triu_indices(n_robots, 1)
    zones = zone_chains(iu[0].size, n_steps, seed)
    z = np.zeros((n_steps + 1, n_robots, n_robots))
    z[:, iu[0], iu[1]] = np.asarray(ZONE_DISTANCE)[zones]
    return z + z.transpose(0, 2, 1)


def test_recorded_probabilities_recover_the_zone_chains_of_a_synthetic_population():
    n_ngb = 5
    z = synthetic_population(n_ngb + 1, 20_000)
    counts, occupancy = population_counts(z, n_ngb, D, EPS, k_start=0)
    p = probabilities(counts)
    recorded = np.array([p[0, 1], p[1, 0], p[1, 2], p[2, 1]])
    totals = counts.sum(axis=1)[[0, 1, 1, 2]]
    sigma = np.sqrt(LAW * (1 - LAW) / totals)
    assert np.all(np.abs(recorded - LAW) < 4 * sigma), (recorded, LAW, sigma)
    assert counts[0, 2] == counts[2, 0] == 0  # the chains never jump R <-> A
    # every robot sees its N_ngb = N - 1 others at every step: nothing leaves the population
    assert counts.sum() == occupancy.sum() == 20_000 * (n_ngb + 1) * n_ngb


def test_chains_on_the_recorded_probabilities_hold_the_populations_mean_counts(scenario):
    n_ngb = 5
    z = synthetic_population(n_ngb + 1, 20_000)
    counts, occupancy = population_counts(z, n_ngb, D, EPS, k_start=0)
    population = mean_occupancy(occupancy, n_ngb)
    p = probabilities(counts)
    recorded = np.array([p[0, 1], p[1, 0], p[1, 2], p[2, 1]])
    np.testing.assert_allclose(stationary_counts(recorded, n_ngb), population, rtol=0.03)
    # the stochastic uM-C itself, run on those probabilities, after its transient
    res = simulate(scenario, n_ngb + 1, 4, 11, p=recorded, record_counts=True)
    chains = res.metadata["counts"][:, 400:].reshape(-1, 3).mean(axis=0)
    assert chains.sum() == pytest.approx(n_ngb)
    np.testing.assert_allclose(chains, population, rtol=0.05)


def test_stationary_counts_by_hand():
    # pi_R : pi_F : pi_A = p_FR / p_RF : 1 : p_FA / p_AF = 0.5 : 1 : 0.5
    np.testing.assert_allclose(stationary_counts(LAW, 8), [2.0, 4.0, 2.0])
    # no law where zone R or zone A is never left: three NaN counts, one per zone
    for p in ([0.0, 0.1, 0.1, 0.1], [np.nan, 0.1, 0.1, 0.1], [0.1, 0.1, 0.1, 0.0]):
        got = stationary_counts(p, 8)
        assert got.shape == (3,) and np.isnan(got).all(), p


def test_mean_occupancy_by_hand():
    """Zone counts / robot-steps, times N_ngb: the mean zone counts of a robot's N_ngb nearest,
    in float64 whatever the dtype of the counts; NaN per zone without a counted step."""
    np.testing.assert_array_equal(mean_occupancy(np.array([2, 6, 8]), 1), [0.125, 0.375, 0.5])
    np.testing.assert_array_equal(mean_occupancy(np.array([0, 1, 0]), 4), [0.0, 4.0, 0.0])
    thirds = mean_occupancy(np.ones(3, dtype=np.float32), 1)
    assert thirds.dtype == np.float64 and (thirds == 1 / 3).all()
    none = mean_occupancy(np.zeros(3, dtype=np.int64), 5)
    assert none.shape == (3,) and none.dtype == np.float64 and np.isnan(none).all()


def test_only_neighbours_nearest_at_both_steps_are_counted():
    # three robots on a line, N_ngb = 1: robot 0 at 0, robot 1 at 0.5 then 1.0, robot 2 at 0.7
    x = np.array([[0.0, 0.5, 0.7], [0.0, 1.0, 0.7]])
    z = np.abs(x[:, None, :] - x[:, :, None])
    counts, occupancy = population_counts(z, 1, D, EPS, k_start=0)
    # step 0 nearest: 0 -> 1 (0.5, F), 1 -> 2 (0.2, R), 2 -> 1 (R); step 1: 0 -> 2, 1 -> 2,
    # 2 -> 1. Kept: 1 -> 2 and 2 -> 1 (R -> R, 0.3); 0 -> 1 leaves the set and is not counted
    np.testing.assert_array_equal(counts, [[2, 0, 0], [0, 0, 0], [0, 0, 0]])
    np.testing.assert_array_equal(occupancy, [2, 1, 0])


def test_zone_A_is_every_nearest_neighbour_beyond_D_plus_eps():
    poses = np.zeros((1, 3, 2, 3))
    poses[0, :, 1, 0] = [1.0, 2.0, 9.0]  # A, then beyond R_S twice: still A
    counts, occupancy = transition_counts(poses, 1, D, EPS, k_start=0)
    np.testing.assert_array_equal(counts, [[0, 0, 0], [0, 0, 0], [0, 0, 4]])
    np.testing.assert_array_equal(occupancy, [0, 0, 4])


def test_poses_and_distances_give_the_same_counts():
    rng = np.random.default_rng(5)
    poses = rng.uniform(-2, 2, (1, 60, 12, 3))
    xy = poses[0, :, :, :2]
    z = np.linalg.norm(xy[:, None, :, :] - xy[:, :, None, :], axis=-1)
    a = transition_counts(poses, 7, D, EPS, k_start=10)
    b = population_counts(z, 7, D, EPS, k_start=10)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)


def test_table_records_n_ngb_and_the_population_counts_beside_the_stationary_ones():
    rng = np.random.default_rng(2)
    poses = rng.uniform(-1.5, 1.5, (2, 80, 30, 3))
    df = fit_transitions(poses, 30, D, EPS, R_S, 5, 0.05)
    assert (df["n_ngb"] == 23).all()
    occ = df.drop_duplicates("source").set_index("source")["occupancy"]
    assert occ.sum() == pytest.approx(23)
    t1 = table1(df)["N=30"]
    assert t1["N_ngb"] == 23
    assert [t1[f"N_{z} uM-A"] for z in "RFA"] == pytest.approx(occ[list("RFA")].tolist())
    p = [t1[f"p_{t}"] for t in TRANSITIONS]
    assert [t1[f"N_{z} chains"] for z in "RFA"] == pytest.approx(stationary_counts(p, 23).tolist())


def test_population_counts_are_int64():
    counts, occupancy = population_counts(synthetic_population(4, 5), 3, D, EPS, k_start=0)
    assert counts.dtype == occupancy.dtype == np.int64
    assert counts.sum() == occupancy.sum() == 5 * 4 * 3


@pytest.mark.parametrize("shape", [(4, 4), (3, 4, 5), (2, 3, 3, 3)])
def test_distances_must_be_square_matrices_per_step(shape):
    with pytest.raises(
        ValueError,
        match=rf"^distances must have shape \(steps, N, N\), got {re.escape(str(shape))}$",
    ):
        population_counts(np.ones(shape), 1, D, EPS, k_start=0)


@pytest.mark.parametrize("n_ngb", [0, 6])
def test_population_must_fit_the_flock(n_ngb):
    z = synthetic_population(6, 3)
    with pytest.raises(ValueError, match=r"N_ngb must be in \[1, N - 1\] = \[1, 5\]"):
        population_counts(z, n_ngb, D, EPS, k_start=0)

"""Random streams, Parquet artifacts, and the scenario built from the config."""

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from flockpipe import io
from flockpipe.rng import fill_normal_pairs, generator, kernel_states, uniform
from flockpipe.scenario import Scenario, Trajectory, initial_poses, initial_positions


def test_normal_draws_are_standard_normal():
    s = kernel_states(3, "test", n_runs=1)[0].copy()
    out = np.empty(400_000)
    fill_normal_pairs(s, out)
    assert abs(out.mean()) < 0.01 and abs(out.std() - 1) < 0.01
    assert stats.kstest(out, "norm").pvalue > 1e-3
    assert abs(stats.kurtosis(out)) < 0.05
    # the two halves of one 64-bit draw are independent normals, each on its own
    first, second = out[0::2], out[1::2]
    for half in (first, second):
        assert stats.kstest(half, "norm").pvalue > 1e-3
    assert abs(stats.pearsonr(first, second)[0]) < 0.01
    assert abs(stats.spearmanr(np.abs(first), np.abs(second))[0]) < 0.01
    # tail beyond the base layer (3.44): two-sided probability 5.76e-4, about 230 draws
    expected = 2 * stats.norm.sf(3.442620) * out.size
    assert abs((np.abs(out) > 3.442620).sum() - expected) < 5 * np.sqrt(expected)


def test_normal_values_resolve_2e7():
    """A 25-bit value per normal: draws are multiples of their layer's width / 2^24."""
    from flockpipe.rng import _WN

    assert _WN.max() < 2.3e-7
    s = kernel_states(5, "res", n_runs=1)[0].copy()
    out = np.empty(200_000)
    fill_normal_pairs(s, out)
    assert np.unique(out).size > 0.99 * out.size


def test_batched_normals_are_the_single_draws():
    """fill_normal_pairs (state kept in registers) continues the very stream normal_pair()
    draws, pair by pair."""
    from flockpipe.rng import normal_pair

    a = kernel_states(4, "batch", n_runs=1)[0].copy()
    b = a.copy()
    out = np.empty(40_000)
    fill_normal_pairs(a, out[:10_000])
    fill_normal_pairs(a, out[10_000:])
    np.testing.assert_array_equal(out, np.ravel([normal_pair(b) for _ in range(out.size // 2)]))
    np.testing.assert_array_equal(a, b)
    # the tail (|x| > 3.44) and wedge paths are among them
    assert (np.abs(out) > 3.44).any()
    with pytest.raises(ValueError, match="even"):
        fill_normal_pairs(a, np.empty(3))


def test_uniform_in_open_interval():
    s = kernel_states(3, "u", n_runs=1)[0].copy()
    u = np.array([uniform(s) for _ in range(10_000)])
    assert (u > 0).all() and (u < 1).all() and abs(u.mean() - 0.5) < 0.02


KEY = {"seed": 1, "model": "mma", "N": 10, "traj": "eight"}
OTHER = {"seed": 2, "model": "mma-nokin", "N": 11, "traj": "static"}


def _key(**change):
    k = {**KEY, **change}
    return k["seed"], k["model"], k["N"], k["traj"]


def test_streams_depend_on_every_key_part():
    """Seed, model, N, trajectory and run each change the noise stream; all but the model
    change the placement's stream (common start poses, SCENARIO.md, Runs).

    Catches a stream key that drops or ignores any one part (e.g. every run keyed as run 0, or
    the model name left out): the two streams that differ in that part only would coincide.
    """
    seed, model, n, traj = _key()
    base = kernel_states(seed, model, n, traj, n_runs=3)
    assert np.array_equal(base, kernel_states(seed, model, n, traj, n_runs=3))  # reproducible
    assert len({tuple(row) for row in base}) == 3  # run
    init = [generator(seed, "init", n, traj, run).random(4) for run in range(3)]
    assert len({tuple(v) for v in init}) == 3
    for part, value in OTHER.items():
        s, m, nn, t = _key(**{part: value})
        other = kernel_states(s, m, nn, t, n_runs=3)
        assert not (other == base).all(axis=1).any(), f"{part} does not change the noise stream"
        for run in range(3):
            v = generator(s, "init", nn, t, run).random(4)
            assert np.array_equal(v, init[run]) == (part == "model"), part
    assert generator(1, "x").random() == generator(1, "x").random()


def test_every_run_starts_from_its_own_placement():
    """``initial_poses``: run r is drawn from the stream (seed, init, N, traj, r), so the runs'
    start poses differ pairwise, and changing any key part but the model moves them too.

    Catches the planted bug "scenario.initial_poses keys every run as run 0" (all runs start
    alike, the spread over runs is then noise only), and a placement ignoring a key part.
    """
    seed, _, n, traj = _key()
    poses = initial_poses(seed, traj, n, 4, 0.14)
    assert poses.shape == (4, n, 3)
    for a in range(4):
        rng = generator(seed, "init", n, traj, a)
        np.testing.assert_array_equal(poses[a, :, :2], initial_positions(rng, n, 0.14))
        np.testing.assert_array_equal(poses[a, :, 2], rng.uniform(-np.pi, np.pi, size=n))
        for b in range(a):
            assert not np.isclose(poses[a], poses[b]).any(), f"runs {a} and {b} share a start"
    for part, value in OTHER.items():
        if part == "model":
            continue
        s, _, nn, t = _key(**{part: value})
        other = initial_poses(s, t, nn, 4, 0.14)
        assert not np.isclose(other[:, :n], poses[:, : min(n, nn)]).all(axis=-1).any(), part


def test_every_spatial_model_starts_run_r_from_the_same_placement():
    """Common start poses (SCENARIO.md, Runs): step 0 of run r is the same in sub-uM (both
    modes), uM-A with and without kinematics, while their noise streams differ by model."""
    from flockpipe.models import absolute, submicro
    from flockpipe.models.base import traj_array
    from flockpipe.scenario import Scenario

    scen = Scenario().with_(n_steps=3)
    runs = {
        "mma": absolute.simulate(scen, 6, 3, seed=5),
        "mma-nokin": absolute.simulate(scen, 6, 3, seed=5, kinematics=False),
        "submicro": submicro.simulate(scen, 6, 3, seed=5),
        "submicro-kin": submicro.simulate(scen, 6, 3, seed=5, mode="kin"),
    }
    want = initial_poses(5, "eight", 6, 3, scen.robot.diameter).astype(np.float32)
    for model, res in runs.items():
        np.testing.assert_array_equal(traj_array(res.traj)[:, 0], want, err_msg=model)
    streams = {m: kernel_states(5, m, 6, "eight", n_runs=3).tobytes() for m in runs}
    assert len(set(streams.values())) == len(runs)


def test_simulated_runs_start_apart():
    """The runs of one ``absolute.simulate`` call start from different placements.

    Catches the planted bug "scenario.initial_poses keys every run as run 0" where it reaches the
    artifacts: step 0 of every run of the trajectory table would be the same.
    """
    from flockpipe.models import absolute
    from flockpipe.models.base import traj_array

    poses = traj_array(absolute.simulate(Scenario().with_(n_steps=2), 6, 3, seed=4).traj)
    starts = poses[:, 0]
    for a in range(3):
        for b in range(a):
            assert not np.isclose(starts[a], starts[b]).any(), f"runs {a} and {b} start alike"


def test_initial_positions_respect_min_distance():
    pts = initial_positions(np.random.default_rng(0), 100, 0.14)
    d = np.linalg.norm(pts[:, None] - pts[None], axis=-1)
    np.fill_diagonal(d, np.inf)
    assert d.min() >= 0.14 and np.abs(pts).max() <= 5.0


def test_eight_velocity_is_derivative_of_position():
    tr = Trajectory("eight", 2.0, 120.0)
    t = np.linspace(0, 120, 1001)
    num = np.gradient(tr.position(t), t, axis=0)
    assert np.allclose(num[1:-1], tr.velocity(t)[1:-1], atol=1e-4)
    assert np.allclose(tr.position(np.array([0.0, 120.0])), 0.0, atol=1e-12)
    with pytest.raises(ValueError, match="unknown trajectory"):
        Trajectory("circle")


def test_config_matches_builtin_defaults(config):
    """The CLI's built-in defaults are the paper config (no silent drift between the two)."""
    assert Scenario.from_config(config, traj="eight") == Scenario()


def test_parquet_roundtrip_metadata_and_schema(tmp_path):
    df = pd.DataFrame({"run": [0], "step": [1], "t": [0.05], "k": [3], "mc": [0.1], "md": [0.5]})
    path = io.write_table(df, tmp_path / "m.parquet", "metrics", model="mma", n=4)
    assert io.read_metadata(path)["model"] == "mma"
    back = io.read_table(path, "metrics")
    assert back["k"].dtype == np.int16 and back["mc"].iloc[0] == 0.1
    with pytest.raises(io.ArtifactError, match="traj"):
        io.read_table(path, "traj")
    assert not list(tmp_path.glob("*.tmp"))


def test_truncated_and_foreign_files_are_named(tmp_path):
    df = pd.DataFrame({"run": [0], "step": [1], "t": [0.05], "k": [3], "mc": [0.1], "md": [0.5]})
    path = io.write_table(df, tmp_path / "m.parquet", "metrics")
    bad = tmp_path / "bad.parquet"
    bad.write_bytes(path.read_bytes()[:-20])
    with pytest.raises(io.ArtifactError, match="bad.parquet"):
        io.read_table(bad, "metrics")
    foreign = tmp_path / "foreign.parquet"
    df.to_parquet(foreign)
    with pytest.raises(io.ArtifactError, match="foreign.parquet"):
        io.read_table(foreign, "metrics")
    with pytest.raises(io.ArtifactError, match="missing columns"):
        io.write_table(df.drop(columns="md"), tmp_path / "x.parquet", "metrics")


def test_config_readme_documents_every_key():
    from flockpipe import configdoc

    assert configdoc.main(["--check"]) == 0, "run: python -m flockpipe.configdoc"

"""The kinematics cost (Section 3.2): is the cost saved by omitting uM-A's kinematics, which
flips sign from one single-run timing to the next, timing noise or structure?

    NUMBA_NUM_THREADS=1 python benchmarks/ablations/kinematics_cost.py [--repeats 12]

Three measurements, all on one thread, the full 2400-step run of the figure eight:

1. **timing**: uM-A with (A, ``mma``) and without (B, ``mma-nokin``) kinematics timed
   interleaved, A B B A A B ... (rule kinematics_cost's timing), ``--repeats`` batches of each at
   every N. A batch is one setup run as often as fills ``--batch-s`` seconds (the same count for
   A and B at one N, the same fresh seeds), and its process CPU seconds per run are kept. The
   saving 1 - t(B) / t(A) per N and its mean over N come with the seeded percentile bootstrap
   interval over batches of :func:`flockpipe.analysis.speedups.kinematics_saving`. The noise floor
   is the same 'saving' of A against A: its even against its odd batches, interleaved with B alike.
2. **mechanism**: what each run does, from one recorded run per model and N (seed ``--seed``):
   readings per robot and step (neighbours within R_w; the noise draws, the flocking terms and
   the sums of a step scale with them).
3. **profile**: where the step's time goes with and without kinematics, the step replayed stage
   by stage on each model's own recorded poses (``benchmarks/profile_mma.py``; ``controller``
   is the move: differential-drive arc with kinematics, holonomic step without), best CPU
   seconds of ``--profile-repeat`` rounds.
4. **the move alone**: on the poses of uM-A's recorded run, the step replayed up to its flocking
   terms, then with the move with kinematics, then with the move without, interleaved (order
   rotated each round), ``--repeats`` rounds; the move's CPU seconds (full replay minus terms)
   and the difference of the two moves, each the median over rounds with its bootstrap
   interval.

The machine's load average (1, 5, 15 min) is printed before and after. Tables are printed as
Markdown and written as CSV under ``--out``.
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import yaml  # noqa: E402
from scipy import stats  # noqa: E402

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(HERE.parent))

import profile_mma  # noqa: E402

from flockpipe.analysis.markdown import markdown_table  # noqa: E402
from flockpipe.analysis.speedups import kinematics_saving, time_interleaved  # noqa: E402
from flockpipe.models.loader import model_stages  # noqa: E402
from flockpipe.scenario import MAIN_CASE, Scenario  # noqa: E402

KIN, NOKIN = "mma", "mma-nokin"
NS = (4, 10, 20, 40, 100)


def interleaved_times(scen: Scenario, ns, repeats: int, batch_s: float, seed: int) -> pd.DataFrame:
    """CPU and wall seconds per run of every batch, A and B alternating at each N in turn
    (:func:`flockpipe.analysis.speedups.time_interleaved`, as rule kinematics_cost times them;
    columns model, n, batch, order, runs, cpu_s, wall_s)."""
    calls = {m: (model_stages(m), scen, {"record_traj": False}) for m in (KIN, NOKIN)}
    tables = [time_interleaved(calls, n, seed, repeats, batch_s) for n in ns]
    return pd.concat(tables, ignore_index=True)


def savings(times: pd.DataFrame, n_resamples: int, seed: int) -> tuple[pd.DataFrame, tuple]:
    """The saving of B against A per N and over N, and the A-against-A noise floor (even
    against odd batches), each with its bootstrap interval; one table, column ``what``."""

    def by_n(model: str, parity: int | None = None) -> dict[int, np.ndarray]:
        sub = times[times["model"] == model]
        if parity is not None:
            sub = sub[sub["batch"] % 2 == parity]
        return {int(n): g["cpu_s"].to_numpy() for n, g in sub.groupby("n")}

    opts = {"n_resamples": n_resamples, "seed": seed}
    per_n, mean = kinematics_saving(by_n(KIN), by_n(NOKIN), **opts)
    noise, noise_mean = kinematics_saving(by_n(KIN, 0), by_n(KIN, 1), **opts)
    table = pd.concat(
        [
            per_n.assign(what="A (kin) vs B (no kin)"),
            noise.assign(what="A vs A (even vs odd batches)"),
        ],
        ignore_index=True,
    )
    return table, (mean, noise_mean)


def recorded_poses(scen: Scenario, model: str, n: int, seed: int) -> np.ndarray:
    """Poses (S+1, N, 3) of one recorded run of ``model`` at N."""
    setup, run = model_stages(model)
    return run(setup(scen, n, record_traj=True), 1, seed).poses[0]


def readings_per_robot(poses: np.ndarray, range_m: float) -> float:
    """Mean over steps and robots of the neighbours within ``range_m`` (R_w) of a robot."""
    d = poses[:, :, None, :2] - poses[:, None, :, :2]
    within = (d**2).sum(-1) <= range_m**2
    n = poses.shape[1]
    return float((within.sum() - within.shape[0] * n) / (within.shape[0] * n))


def mechanism_and_profile(scen: Scenario, ns, seed: int, repeat: int):
    """Readings per robot and step, and the stage times of each model on its own poses."""
    mech, prof = [], []
    for n in ns:
        for m, kin in ((KIN, True), (NOKIN, False)):
            poses = recorded_poses(scen, m, n, seed)
            mech.append(
                {"n": n, "model": m, "readings": readings_per_robot(poses, scen.sensing.range)}
            )
            t = profile_mma.stage_times(scen, poses, False, repeat=repeat, kin=kin)
            prev = 0.0
            for name in profile_mma.STAGES:
                prof.append({"n": n, "model": m, "stage": name, "added_s": t[name] - prev})
                prev = t[name]
    prof = pd.DataFrame(prof)
    total = prof.groupby(["n", "model"])["added_s"].transform("sum")
    return pd.DataFrame(mech), prof.assign(share=prof["added_s"] / total)


def _median_interval(x: np.ndarray, n_resamples: int, seed: int) -> tuple[float, float, float]:
    """Median of ``x`` and its 95 % percentile bootstrap interval."""
    res = stats.bootstrap(
        (x,),
        np.median,
        n_resamples=n_resamples,
        method="percentile",
        rng=np.random.default_rng(seed),
    )
    return (
        float(np.median(x)),
        float(res.confidence_interval.low),
        float(res.confidence_interval.high),
    )


def move_cost(scen: Scenario, ns, seed: int, rounds: int, n_resamples: int) -> pd.DataFrame:
    """The move's CPU seconds per run with and without kinematics on the same poses (uM-A's),
    from interleaved replays (measurement 4): one row per N and quantity (``move kin``, ``move
    no kin``, ``no kin - kin``, and ``step kin``, the full replay), median and interval."""
    order = [(3, True), (4, True), (4, False)]
    rows = []
    for n in ns:
        replay = profile_mma.replayer(scen, recorded_poses(scen, KIN, n, seed), False)
        t = {key: [] for key in order}
        for r in range(rounds):
            for key in order[r % 3 :] + order[: r % 3]:
                t[key].append(replay(*key))
        terms, kin, nokin = (np.asarray(t[key]) for key in order)
        for what, x in (
            ("step kin", kin),
            ("move kin", kin - terms),
            ("move no kin", nokin - terms),
            ("no kin - kin", nokin - kin),
        ):
            rows.append((n, what, *_median_interval(x, n_resamples, seed), np.median(kin)))
    return pd.DataFrame(rows, columns=["n", "what", "cpu_s", "lo", "hi", "step_kin_s"])


def _pct(v: float) -> str:
    return f"{100 * v:+.1f} %"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=12, help="timed batches per model and N")
    ap.add_argument("--batch-s", type=float, default=0.25, help="seconds a batch lasts")
    ap.add_argument("--ns", type=int, nargs="+", default=list(NS))
    ap.add_argument("--seed", type=int, default=20230601)
    ap.add_argument("--resamples", type=int, default=9999, help="bootstrap resamples")
    ap.add_argument("--profile-repeat", type=int, default=5)
    ap.add_argument("--out", default="results/ablations/kinematics_cost")
    args = ap.parse_args(argv)
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    scen = Scenario.from_config(cfg, traj=MAIN_CASE.traj)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    load0, t0 = os.getloadavg(), time.perf_counter()
    times = interleaved_times(scen, args.ns, args.repeats, args.batch_s, args.seed)
    load1, t1 = os.getloadavg(), time.perf_counter()
    table, (mean, noise) = savings(times, args.resamples, args.seed)
    mech, prof = mechanism_and_profile(scen, args.ns, args.seed, args.profile_repeat)
    moves = move_cost(scen, args.ns, args.seed, args.repeats, args.resamples)
    load2 = os.getloadavg()
    times.to_csv(out / "times.csv", index=False)
    table.to_csv(out / "savings.csv", index=False)
    mech.to_csv(out / "readings.csv", index=False)
    prof.to_csv(out / "profile.csv", index=False)
    moves.to_csv(out / "move.csv", index=False)

    print(f"load average before timing {load0}, after {load1}, after the rest {load2}")
    print(f"timing: {t1 - t0:.0f} s, {args.repeats} batches per model and N of >= {args.batch_s} s")
    med = times.groupby(["n", "model"])["cpu_s"].agg(["median", "min", "max", "count"])
    med = med.join(times.groupby(["n", "model"])["runs"].first())
    print("\nCPU s per run (over batches)\n")
    print(markdown_table(med.reset_index()))
    shown = table.assign(
        saving=table["saving"].map(_pct),
        interval=[
            f"{_pct(a)} to {_pct(b)}"
            for a, b in zip(table["saving_lo"], table["saving_hi"], strict=True)
        ],
    )[["what", "n", "saving", "interval", "repeats_kin", "repeats_nokin"]]
    print(f"\nsaving 1 - t(B)/t(A), 95 % percentile bootstrap, {args.resamples} resamples\n")
    print(markdown_table(shown))
    print(f"mean over N: {_pct(mean[0])} ({_pct(mean[1])} to {_pct(mean[2])})")
    print(f"noise floor, A vs A: {_pct(noise[0])} ({_pct(noise[1])} to {_pct(noise[2])})")
    wide = mech.pivot(index="n", columns="model", values="readings")
    wide["ratio"] = wide[NOKIN] / wide[KIN]
    print("\nreadings per robot and step (one recorded run)\n")
    print(markdown_table(wide.reset_index()))
    ctl = prof.pivot_table(index="n", columns=["model", "stage"], values="share")
    shares = pd.DataFrame({m: ctl[(m, "controller")] for m in (KIN, NOKIN)})
    print("\nshare of the replayed step that is the move ('controller' stage)\n")
    print(markdown_table(shares.reset_index()))
    print("\nthe move alone, interleaved replays on uM-A's poses: CPU s per run, median over ")
    print(f"{args.repeats} rounds (95 % bootstrap interval); share: of the full replay with kin\n")
    shown = moves.assign(
        interval=[f"{a:.3g} to {b:.3g}" for a, b in zip(moves["lo"], moves["hi"], strict=True)],
        share=[_pct(c / s) for c, s in zip(moves["cpu_s"], moves["step_kin_s"], strict=True)],
    )[["n", "what", "cpu_s", "interval", "share"]]
    print(markdown_table(shown))
    print("\nstage seconds (replay, best of --profile-repeat)\n")
    print(
        markdown_table(
            prof.pivot_table(
                index=["n", "stage"], columns="model", values="added_s", sort=False
            ).reset_index()
        )
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

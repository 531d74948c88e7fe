"""flockpipe's speed, measured side by side in one run; writes BENCHMARKS.md.

    python benchmarks/run.py            # everything (about 10 minutes on a quiet machine)
    python benchmarks/run.py --quick    # fewer N, repeats and steps (a few minutes)

One thread (numba and BLAS), JIT compilation excluded by a short warm-up run of every model and
N before its timed runs. Speed-up = 120 s / wall seconds of one run of 2400 steps (Table 3);
throughput = N * steps / wall seconds (robot-steps per second). Each figure is the median of
``--repeat`` runs with fresh seeds; the CPU seconds of the process are given beside the wall
seconds because a machine shared with other jobs inflates the wall clock. Sections:

1. every model of ``flockpipe.registry.MODELS`` at every N of the config, beside Table 3;
2. the Mesa peer (``mesa_peer.py``): metrics compared statistically, then speed at N = 100;
3. the limit (``limit.py``): a minimal numba kernel of the unavoidable work of a uM-A step;
4. flocks of up to 10,000: Verlet lists against the cell list, and a full 10,000-robot run;
5. where the time goes: uM-A by stage (``profile_mma.py``), the other models by cProfile.
"""

from __future__ import annotations

import os

for _var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import cProfile  # noqa: E402
import datetime  # noqa: E402
import importlib.metadata as im  # noqa: E402
import io  # noqa: E402
import math  # noqa: E402
import platform  # noqa: E402
import pstats  # noqa: E402
import re  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import yaml  # noqa: E402

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

import limit  # noqa: E402
import profile_mma  # noqa: E402

from flockpipe.analysis.speedups import paper_speedup, speedup, timed  # noqa: E402
from flockpipe.models import absolute  # noqa: E402
from flockpipe.models.loader import model_stages  # noqa: E402
from flockpipe.registry import MODELS  # noqa: E402
from flockpipe.scenario import MAIN_CASE, Scenario, initial_poses  # noqa: E402

LEAD_BEGIN = "<!-- lead:begin -->"
LEAD_END = "<!-- lead:end -->"
CALIBRATION = ROOT / "results" / "calibration"
# The calibration tables a model reads are its registry record's (``Model.tables``), each in
# results/calibration/<table>.parquet; without them a uM-C chain runs on placeholder
# probabilities (its speed does not depend on their values) and uM-R GMM is skipped.
PLACEHOLDER = {
    "mmc-recorded": {"p": [0.1, 0.1, 0.1, 0.1]},
    "mmc-geometric": {"p": [0.1, 0.1, 0.1, 0.1]},
    "meanfield": {"p": [0.1, 0.1, 0.1, 0.1]},
}
TARGETS = {
    "mesa_ratio": 300.0,
    "limit_ratio": 2.0,
    "mma100": 2000.0,
    "mma4": 20000.0,
    "mma10k": 6.0,
    "mmc100": 300_000.0,
    "mmc4": 1e6,
    "meanfield": 1e7,
}
# The ``flockpipe bench`` runs the Targets table judges on: (model, N).
BENCH_RUNS = [(m, n) for m in ("mma", "mmc-recorded", "meanfield") for n in (4, 100)]


def one_thread() -> None:
    import numba

    numba.set_num_threads(1)


def model_options(name: str) -> tuple[dict | None, str]:
    """Options for a model's simulate (calibration files where present) and a note."""
    opts, missing = {}, []
    for key in MODELS[name].tables:
        fname = f"{key}.parquet"
        path = CALIBRATION / fname
        if path.exists():
            opts[key] = str(path)
        else:
            missing.append(f"results/calibration/{fname}")
    if not missing:
        return opts, ""
    if name in PLACEHOLDER:
        return PLACEHOLDER[name], f"no {', '.join(missing)}: placeholder probabilities"
    if name == "mmr-lattice":
        return {}, "d(N) solved before the run"
    return None, f"skipped: needs {', '.join(missing)}"


def model_numbers(name: str, scen: Scenario, n: int, opts: dict) -> dict:
    """The keyword arguments of the model at N = n (:func:`model_call`): its calibration
    tables read (before any timing), uM-R's lattice solved when there is no lattice table."""
    from flockpipe.calibration.inputs import model_call, split_inputs

    options, tables = split_inputs(opts)
    call = model_call(name, scen, n, options=options, tables=tables, consumer="benchmarks/run.py")
    return call.kwargs


def bench_cli(model: str, n: int, config: str, options: dict | None = None) -> dict:
    """``flockpipe bench MODEL --n N --config CONFIG [--option K=V ...]``, run in this process:
    the measurement the speed targets are stated in (best of at least 3 runs and 1 s
    of runs, fresh seeds); its last line is parsed for the speed-up."""
    import contextlib

    from flockpipe import cli

    argv = ["bench", model, "--n", str(n), "--config", config]
    for key, value in (options or {}).items():
        argv += ["--option", f"{key}={value}"]
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        cli.main(argv)
    text = buf.getvalue()
    wall = float(re.search(r"wall per run \(best run, JIT excluded\): ([0-9.]+) s", text).group(1))
    command = f"flockpipe bench {model} --n {n}" + "".join(
        f" --option {key}={os.path.relpath(v, ROOT) if os.path.isabs(str(v)) else v}"
        for key, v in (options or {}).items()
    )
    return {"command": command, "wall_s": wall, "speedup": float(text.split()[-1])}


MIN_TIMED_S = 0.5  # short runs are repeated until their wall times add up to this
MAX_REPEAT = 2000


def time_model(
    stages, scen: Scenario, n: int, seed: int, repeat: int, budget_s: float, **opts
) -> dict:
    """Median wall / CPU seconds of one full run (fresh seed each run) of the model's ``run``,
    its setup made before the clock starts (``stages``: :func:`model_stages`); extrapolated
    from a shorter run if slow; millisecond models are repeated until MIN_TIMED_S of runs."""
    setup, run = stages

    def prepared(s: Scenario):
        return setup(s, n, record_traj=False, **opts)

    run(prepared(scen.with_(n_steps=3)), 1, seed)  # compile
    probe = min(scen.n_steps, 50)
    w, _ = timed(run, prepared(scen.with_(n_steps=probe)), 1, seed)
    steps = scen.n_steps
    if w * scen.n_steps / probe > budget_s:
        steps = max(probe, int(budget_s / max(w, 1e-9) * probe / max(repeat, 1)))
        steps = min(steps, scen.n_steps)
    walls, cpus = [], []
    rep = 0
    timed_setup = prepared(scen.with_(n_steps=steps))  # one setup for all runs, as Table 3's
    # at least ``repeat`` runs, and for short runs as many as fill MIN_TIMED_S (median kept)
    while rep < repeat or (sum(walls) < MIN_TIMED_S and rep < MAX_REPEAT):
        w, c = timed(run, timed_setup, 1, seed + 1 + rep)
        walls.append(w * scen.n_steps / steps)
        cpus.append(c * scen.n_steps / steps)
        rep += 1
    return {
        "wall_s": float(np.median(walls)),
        "cpu_s": float(np.median(cpus)),
        "timed_steps": steps,
        "repeat": rep,
    }


def section_models(cfg: dict, ns: list[int], repeat: int, budget_s: float, seed: int):
    rows = []
    for name in MODELS:
        try:
            stages = model_stages(name)
        except NotImplementedError as exc:
            rows.append({"model": name, "note": f"skipped: {exc}"})
            continue
        opts, note = model_options(name)
        if opts is None:
            rows.append({"model": name, "note": note})
            continue
        for n in ns:
            scen = Scenario.from_config(cfg, traj=MAIN_CASE.traj)
            if n - 1 < max(scen.ks):
                scen = scen.with_(ks=(1,))
            print(f"  {name} N={n}", flush=True)
            try:
                numbers = model_numbers(name, scen, n, opts)
                t = time_model(stages, scen, n, seed, repeat, budget_s, **numbers)
            except (ValueError, TypeError, FileNotFoundError, KeyError) as exc:
                rows.append({"model": name, "n": n, "note": f"failed: {exc}"})
                break
            extra = (
                ""
                if t["timed_steps"] == scen.n_steps
                else f"extrapolated from {t['timed_steps']} steps"
            )
            rows.append(
                {
                    "model": name,
                    "n": n,
                    **t,
                    "speedup": speedup(t["wall_s"], scen.n_steps, scen.dt),
                    "speedup_cpu": speedup(t["cpu_s"], scen.n_steps, scen.dt),
                    "robot_steps_per_s": n * scen.n_steps / t["wall_s"],
                    "paper": paper_speedup("mmr-gmm" if name == "mmr-lattice" else name, n),
                    "note": "; ".join(x for x in (note, extra) if x),
                }
            )
    df = pd.DataFrame(rows)
    for col in ("n", "timed_steps", "repeat"):
        if col in df:
            df[col] = df[col].astype("Int64")
    return df


def section_mesa(scen: Scenario, stat_n: int, stat_runs: int, speed_steps: int, seed: int):
    import mesa
    import mesa_peer

    from flockpipe.metrics import time_mean

    print(f"  Mesa metrics check N={stat_n}, {stat_runs} runs", flush=True)
    ours = time_mean(
        absolute.simulate(scen, stat_n, stat_runs, seed, record_traj=False).metrics, scen.k_start
    )
    peer = time_mean(mesa_peer.simulate(scen, stat_n, stat_runs, seed), scen.k_start)
    check = mesa_peer.same_distribution(ours, peer)
    speed = []
    for controller in ("python", "compiled"):
        print(f"  Mesa speed N=100 ({controller} controller, {speed_steps} steps)", flush=True)
        short = scen.with_(n_steps=speed_steps)
        mesa_peer.simulate(scen.with_(n_steps=3), 100, 1, seed, controller)
        w, c = timed(mesa_peer.simulate, short, 100, 1, seed, controller)
        f = scen.n_steps / speed_steps
        speed.append(
            {
                "peer": f"Mesa {mesa.__version__}, {controller} controller",
                "wall_s": w * f,
                "cpu_s": c * f,
                "timed_steps": speed_steps,
            }
        )
    return check, pd.DataFrame(speed)


def section_limit(scen: Scenario, ns: list[int], repeat: int, seed: int):
    """The limit kernel (best run) against uM-A (median run, fresh seeds), timed in alternation,
    one run of each per round: a slow spell of the machine then costs both alike, where it would
    skew a block of limit runs of its own by half their time."""
    rows = []
    for n in ns:
        s = scen.with_(ks=(1,) if n < 4 else scen.ks)
        absolute.simulate(s.with_(n_steps=3), n, 1, seed, record_traj=False)  # compile
        prepared = absolute.setup(s, n, record_traj=False)
        lims, walls = [], []
        for rep in range(max(repeat, 5) if n >= 40 else 40):
            lims.append(limit.time_limit(scen, n, seed, 1))
            walls.append(timed(absolute.run, prepared, 1, seed + 1 + rep)[0])
        lim, mma = min(lims), float(np.median(walls))
        rows.append(
            {
                "n": n,
                "limit_s": lim,
                "mma_s": mma,
                "ratio": mma / lim,
                "limit_robot_steps_per_s": n * scen.n_steps / lim,
            }
        )
    return pd.DataFrame(rows).astype({"n": int})


FULL_RUNS = 2  # timed runs of the 10,000-robot flock (seeds seed + 1, seed + 2), best reported


def section_scaling(scen: Scenario, ns: list[int], steps: int, full_n: int, seed: int):
    """Verlet lists (all-pairs rebuilds) against the cell list: ``steps`` steps up to N = 1000,
    then 200 steps of the cell list and 20 of the Verlet lists (the sparse start of a run)."""
    rows = []
    for n in ns:
        for mode in ("all", "cells"):
            st = steps if n <= 1000 else (200 if mode == "cells" else 20)
            print(f"  scaling N={n} {mode} ({st} steps)", flush=True)
            short = scen.with_(n_steps=st)
            poses = initial_poses(seed, MAIN_CASE.traj, n, 1, scen.robot.diameter)
            states = absolute.kernel_states(seed, "mma", n, MAIN_CASE.traj, n_runs=1)
            absolute.run_arrays(
                scen.with_(n_steps=2), poses, states, record_traj=False, neighbours=mode
            )
            w, c = timed(
                absolute.run_arrays, short, poses, states, record_traj=False, neighbours=mode
            )
            rows.append(
                {
                    "n": n,
                    "neighbours": mode,
                    "steps": st,
                    "wall_s": w,
                    "cpu_s": c,
                    "robot_steps_per_s": n * st / w,
                }
            )
    scal = pd.DataFrame(rows)
    print(f"  full runs N={full_n} (as `flockpipe bench mma --n {full_n} --repeat 2`)", flush=True)
    absolute.simulate(scen.with_(n_steps=2), full_n, 1, seed, record_traj=False)
    prepared = absolute.setup(scen, full_n, record_traj=False)
    runs = [timed(absolute.run, prepared, 1, seed + 1 + rep) for rep in range(FULL_RUNS)]
    w, c = min(runs)  # the best run, as flockpipe bench reports it
    full = {
        "n": full_n,
        "wall_s": w,
        "cpu_s": c,
        "walls": [r[0] for r in runs],
        "speedup": speedup(w, scen.n_steps, scen.dt),
        "robot_steps_per_s": full_n * scen.n_steps / w,
        "neighbours": "cells" if absolute.use_cell_list(full_n) else "all",
    }
    return scal, full


def crossover(scal: pd.DataFrame) -> str:
    rate = scal.assign(rate=scal["n"] * scal["steps"] / scal["cpu_s"])
    piv = rate.pivot(index="n", columns="neighbours", values="rate").dropna()
    win = (piv["cells"] > piv["all"]).sort_index()
    # the smallest N from which the cell list wins at every larger N measured
    beyond = win[::-1].cummin()[::-1]
    if not beyond.any():
        return "the cell list did not overtake the Verlet lists at the N measured"
    return (
        f"the cell list is faster (CPU seconds) from N = {int(beyond[beyond].index.min())} on "
        "among the N "
        "measured "
        f'(uM-A switches at N >= {absolute.CELL_LIST_MIN_N}, `neighbours="auto"`)'
    )


def section_profiles(cfg: dict, profile_n: int, big_n: int, steps: int, seed: int):
    scen = Scenario.from_config(cfg, traj=MAIN_CASE.traj)
    stages = []
    for n, cells in ((profile_n, False), (big_n, True)):
        print(f"  profile uM-A N={n}", flush=True)
        s = scen.with_(n_steps=steps if n > profile_n else scen.n_steps)
        p0 = initial_poses(seed, MAIN_CASE.traj, n, 1, s.robot.diameter)
        states = absolute.kernel_states(seed, "mma", n, MAIN_CASE.traj, n_runs=1)
        poses = absolute.run_arrays(s, p0, states)[2][0]
        t = profile_mma.stage_times(s, poses, cells, repeat=9 if n <= profile_n else 2)
        prev = 0.0
        for name in profile_mma.STAGES:
            stages.append(
                {
                    "n": n,
                    "neighbours": "cells" if cells else "all",
                    "stage": name,
                    "added_s": t[name] - prev,
                    "share": (t[name] - prev) / t[profile_mma.STAGES[-1]],
                }
            )
            prev = t[name]
    prof = {}
    for name in MODELS:
        if name in ("mma", "mma-nokin"):
            continue
        try:
            setup, run = model_stages(name)
        except NotImplementedError:
            continue
        opts, _ = model_options(name)
        if opts is None:
            continue
        s = scen.with_(n_steps=min(steps, scen.n_steps))
        if name == "submicro":
            prof[name] = submicro_share(scen, seed)
            continue
        try:
            numbers = model_numbers(name, s, 20, opts)
            run(setup(s.with_(n_steps=3), 20, record_traj=False, **numbers), 1, seed)
            prepared = setup(s, 20, record_traj=False, **numbers)
            pr = cProfile.Profile()
            pr.enable()
            run(prepared, 1, seed)
            pr.disable()
        except (ValueError, TypeError, FileNotFoundError, KeyError) as exc:
            prof[name] = f"failed: {exc}"
            continue
        buf = io.StringIO()
        pstats.Stats(pr, stream=buf).sort_stats("tottime").print_stats(6)
        prof[name] = _top_lines(buf.getvalue())
    return pd.DataFrame(stages), prof


def submicro_share(scen: Scenario, seed: int) -> str:
    """sub-uM's split between MuJoCo's step and the rest (cProfile cannot see inside the jitted
    run loop that calls mj_step): N = 4 over a whole run, N = 100 over 400 steps."""
    from flockpipe.models import submicro

    lines = ["MuJoCo's own timer (mjTIMER_STEP) against the wall time of one run:"]
    for n, steps in ((4, scen.n_steps), (100, 400)):
        print(f"  profile sub-uM N={n}", flush=True)
        wall, step = submicro.physics_share(scen.with_(n_steps=steps), n, seed)
        lines.append(
            f"N = {n}, {steps} steps: {wall:.3f} s, mj_step {step:.3f} s ({step / wall:.1%}); "
            f"board sensor, controller, metrics and motor ramps {1 - step / wall:.1%}"
        )
    return "\n".join(lines)


def _top_lines(text: str) -> str:
    lines = text.splitlines()
    for i, line in enumerate(lines):
        if line.strip().startswith("ncalls"):
            body = [
                re.sub(r"/\S*/site-packages/|" + re.escape(str(ROOT)) + "/", "", ln)
                for ln in lines[i:]
                if ln.strip()
            ]
            total = next((ln for ln in lines if "function calls" in ln), "").strip()
            return "\n".join([total, *body])
    return text


def machine() -> dict:
    cpu = platform.processor()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    vers = {}
    for pkg in (
        "flockpipe",
        "numpy",
        "numba",
        "llvmlite",
        "scipy",
        "pandas",
        "mesa",
        "mujoco",
        "scikit-learn",
    ):
        try:
            vers[pkg] = im.version(pkg)
        except im.PackageNotFoundError:
            vers[pkg] = "not installed"
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"],
            cwd=ROOT,
            capture_output=True,
            text=True,
            check=False,
        ).stdout.strip()
    except OSError:
        commit = "?"
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "os": platform.platform(),
        "python": platform.python_version(),
        "versions": vers,
        "commit": commit,
        "load": os.getloadavg(),
    }


def md_table(df: pd.DataFrame, fmt: dict | None = None) -> str:
    fmt = fmt or {}
    cols = list(df.columns)
    out = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for _, r in df.iterrows():
        cells = []
        for c in cols:
            v = r[c]
            if isinstance(v, float) and math.isnan(v):
                cells.append("")
            elif c in fmt:
                cells.append(fmt[c](v))
            else:
                cells.append(str(v))
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


def g(x: float) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return ""
    if abs(x) >= 100:
        return f"{x:,.0f}"
    if abs(x) >= 1:
        return f"{x:.2f}"
    return f"{x:.3g}"


def table3(models: pd.DataFrame) -> str:
    ok = models.dropna(subset=["speedup"]) if "speedup" in models else models.iloc[0:0]
    lines = []
    if not ok.empty:
        wide = ok.pivot(index="n", columns="model", values="speedup")
        paper = ok.pivot(index="n", columns="model", values="paper")
        cols = ["N"]
        for m in wide.columns:
            cols += [m, f"{m} (paper)"]
        body = []
        for n in wide.index:
            row = [str(n)]
            for m in wide.columns:
                row += [g(wide.loc[n, m]), g(paper.loc[n, m])]
            body.append(row)
        lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
        lines += ["| " + " | ".join(r) + " |" for r in body]
    return "\n".join(lines)


def lead_block(path: Path) -> str:
    if path.exists():
        text = path.read_text()
        if LEAD_BEGIN in text and LEAD_END in text:
            return text[text.index(LEAD_BEGIN) : text.index(LEAD_END) + len(LEAD_END)]
    return f"{LEAD_BEGIN}\n## Workflow timings\n\n(maintained by the lead)\n{LEAD_END}"


def verdict(ok: bool) -> str:
    return "met" if ok else "**missed**"


def write_report(
    path: Path,
    info: dict,
    args,
    models,
    check,
    mesa_speed,
    lim,
    scal,
    full,
    stages,
    prof,
    mma_ref,
    mma_cpu,
    bench,
    wall_total: float,
    load_end,
) -> None:
    v = info["versions"]
    ver = ", ".join(f"{k} {x}" for k, x in v.items())
    m100 = mma_ref.get(100)
    c100 = mma_cpu.get(100)
    out = [
        "# BENCHMARKS",
        "",
        f"Generated by `{args.command}` on {info['date']} in {wall_total / 60:.1f} min "
        f"(commit {info['commit']}). Regenerate with that one command.",
        "",
        f"- Machine: {info['cpu']}, {info['cores']} cores, {info['os']}; Python {info['python']}",
        f"- Versions: {ver}",
        f"- Load average (1, 5, 15 min) at start {tuple(round(x, 2) for x in info['load'])}, "
        f"at end {tuple(round(x, 2) for x in load_end)}: with load above 1 other jobs shared "
        "the CPU and wall times are inflated; CPU seconds are less affected.",
        "- One thread (numba, BLAS); JIT compilation excluded (warm-up run first); figures are "
        f"medians of at least {args.repeat} runs with fresh seeds (runs shorter than 0.1 s: as "
        f"many as fill {MIN_TIMED_S} s, column repeat); speed-up = 120 s / wall s of one run "
        "of 2400 steps; throughput = N * steps / wall s.",
        "",
        "## Table 3: speed-ups, ours beside the paper's",
        "",
        "Paper: Intel i9-11900, one thread, sub-uM in Webots. uM-R (paper) is the paper's uM-R "
        "(GMM) figure, shown beside both uM-R variants.",
        "",
        table3(models),
        "",
        "All measurements:",
        "",
        md_table(
            models,
            {
                c: g
                for c in ("wall_s", "cpu_s", "speedup", "speedup_cpu", "robot_steps_per_s", "paper")
            },
        ),
        "",
        "## Targets",
        "",
    ]
    mesa_py = mesa_speed.iloc[0]
    ratio = mesa_py["wall_s"] / m100 if m100 else float("nan")
    ratio_cpu = mesa_py["cpu_s"] / c100 if c100 else float("nan")
    lim100 = lim[lim["n"] == 100]
    lratio = float(lim100["ratio"].iloc[0]) if not lim100.empty else float("nan")

    def median_wall(model: str, n: int):
        sel = models[(models["model"] == model) & (models["n"] == n)] if "n" in models else None
        return None if sel is None or sel.empty else float(sel["wall_s"].iloc[0])

    def bench_row(model: str, n: int) -> str:
        b = bench[model, n]
        wall = median_wall(model, n)
        med = f"; median run of the table above {g(120.0 / wall)}x" if wall else ""
        note = f" ({b['note']})" if b.get("note") else ""
        return f"`{b['command']}`: {g(b['speedup'])}x (best run){med}{note}"

    def bench_target(text: str, model: str, n: int, target: str) -> tuple[str, str, str]:
        return (text, bench_row(model, n), verdict(bench[model, n]["speedup"] >= TARGETS[target]))

    targets = [
        bench_target("uM-A N = 100 >= 2,000x real time (`flockpipe bench`)", "mma", 100, "mma100"),
        bench_target("uM-A N = 4 >= 20,000x real time (`flockpipe bench`)", "mma", 4, "mma4"),
        bench_target("uM-C N = 100 >= 300,000x real time", "mmc-recorded", 100, "mmc100"),
        bench_target("uM-C N = 4 >= 10^6 x real time", "mmc-recorded", 4, "mmc4"),
        bench_target("mean field N = 100 >= 10^7 x real time", "meanfield", 100, "meanfield"),
        bench_target("mean field N = 4 >= 10^7 x real time", "meanfield", 4, "meanfield"),
        (
            "uM-A >= 300x faster than Mesa at N = 100",
            f"{g(ratio)}x (CPU seconds: {g(ratio_cpu)}x)",
            verdict(ratio >= TARGETS["mesa_ratio"]),
        ),
        ("uM-A N = 100 <= 2x the limit kernel", f"{g(lratio)}x", verdict(lratio <= 2.0)),
        (
            f"uM-A N = {full['n']:,}: 120 s in < 20 s (>= 6x)",
            f"{full['wall_s']:.1f} s wall, {full['cpu_s']:.1f} s CPU ({g(full['speedup'])}x)",
            verdict(full["speedup"] >= TARGETS["mma10k"]),
        ),
    ]
    out += ["| target | measured | |", "|---|---|---|"]
    out += [f"| {a} | {b} | {c} |" for a, b, c in targets]
    out += [
        "",
        "## The peer: the same uM-A scenario as a Mesa model",
        "",
        "`benchmarks/mesa_peer.py`: Mesa agents in a `ContinuousSpace`, neighbours from "
        "`get_neighbors(pos, R_w)`, NumPy sensor noise (same sigmas), synchronous update, the "
        "same controller and kinematics source (`control.py`, `kinematics.py`) executed by the "
        "interpreter (`python`) or numba-compiled (`compiled`, kind to Mesa), metrics per step "
        "by `metrics_of_positions`. The same initial placements as uM-A (same seed), independent "
        "noise streams (Mesa's NumPy generator).",
        "",
        f"Metrics first (eq. 5 means per run, eight trajectory, N = {args.mesa_n}): "
        "Mann-Whitney U and Kolmogorov-Smirnov p-values; p above 0.05 means no evidence of a "
        "difference.",
        "",
        md_table(check, {"p_mann_whitney": lambda x: f"{x:.3f}", "p_ks": lambda x: f"{x:.3f}"}),
        "",
        "Speed at N = 100 (one run of 2400 steps, extrapolated from the steps timed):",
        "",
        md_table(
            mesa_speed.assign(
                mma_s=m100,
                ratio=mesa_speed["wall_s"] / m100,
                mma_cpu_s=c100,
                ratio_cpu=mesa_speed["cpu_s"] / c100,
            ),
            {
                "wall_s": g,
                "cpu_s": g,
                "mma_s": g,
                "mma_cpu_s": g,
                "ratio": lambda x: f"{g(x)}x",
                "ratio_cpu": lambda x: f"{g(x)}x",
            },
        ),
        "",
        mesa_gap(mesa_py, m100, lim100, stages),
        "",
        "## The limit",
        "",
        "`benchmarks/limit.py`: per step and robot the distance to every other robot and, within "
        "R_w, u(z) (eq. 2, `control.action`) summed into the flocking vector, then a holonomic "
        "move: no noise, no heading, no wheels, no metrics. uM-A on top: two normal draws (one "
        "64-bit draw) and a rotation per reading (Taylor polynomials of the bearing error), the "
        "flocking vector from the noisy readings, per robot one rotation into the body frame, "
        "atan2 of the wheel conversion and the differential-drive arc, and the k nearest for "
        "M_c, M_d; uM-A finds its neighbours from Verlet lists (an all-pairs pass every few "
        "steps), which the limit does not have. It takes the robots in blocks of up to 4,096 "
        "readings (a whole step of a 100-robot flock): neighbours and metrics robot by robot, "
        "then the block's normals in one call and the flocking terms of all its readings in one "
        "vectorised pass, then the moves: the bearings (atan2) robot by robot, the wheel speeds "
        "and arcs in one vectorised pass (`absolute._run`). The ratio is taken from the median "
        "uM-A run (the runs of a 100-robot flock differ by seed: 13 to 18 readings per robot and "
        "step). The stage profile below shows which of these costs what.",
        "",
        md_table(
            lim,
            {"limit_s": g, "mma_s": g, "ratio": lambda x: f"{g(x)}x", "limit_robot_steps_per_s": g},
        ),
        "",
        "## Flocks of 10,000",
        "",
        'uM-A with `neighbours="all"` (Verlet lists of the robots within R_w + 0.3 m, rebuilt '
        "by an all-pairs pass whenever a robot has moved 0.15 m: O(N^2) per rebuild, O(N) "
        "per step between) against the cell list (cells of side R_w, `neighbours.py`), from "
        "the random initial placement, over the steps given (N > 1000: the first steps only, "
        "when the flock is sparser and faster than later, so those rates are not those of a "
        "whole run; whole runs of 2400 steps on the figure eight, seed 0, CPU seconds, Verlet "
        "against cells: N = 1500 1.30 against 1.77, N = 2000 2.03 against 2.23, N = 2500 2.96 "
        "against 2.93, N = 3000 3.76 against 3.42). The two paths "
        "give bit-identical results: same neighbours, "
        "noise drawn in the same order (neighbour indices sorted), same kNN metrics "
        "(`tests/test_neighbours.py`).",
        "",
        md_table(scal, {"wall_s": g, "cpu_s": g, "robot_steps_per_s": g}),
        "",
        f"Crossover: {crossover(scal)}.",
        "",
        f"Full runs, N = {full['n']:,}, 2400 steps, eight trajectory, metrics every step "
        f"(`simulate`, as `flockpipe bench mma --n {full['n']}`; initial placement included), "
        f"{len(full['walls'])} seeds: "
        f"{', '.join(f'{x:.1f}' for x in full['walls'])} s wall; the best "
        f"{full['wall_s']:.1f} s wall, {full['cpu_s']:.1f} s CPU, speed-up "
        f"{g(full['speedup'])}, {g(full['robot_steps_per_s'])} robot-steps/s.",
        "",
        "## Where the time goes",
        "",
        "uM-A, its step replayed on the poses of one run, one stage added at a time "
        "(`profile_mma.py`, each stage's replay compiled on its own; added_s is the cost of the "
        "stage, share its part of the total). The replay reads recorded poses instead of the "
        "ones it computes, and its total is above the run's own time: the shares, not the "
        "seconds, are what it tells.",
        "",
        md_table(stages, {"added_s": g, "share": lambda x: f"{100 * x:.0f} %"}),
        "",
    ]
    for name, text in prof.items():
        how = (
            "one run timed against MuJoCo's step timer"
            if name == "submicro"
            else f"cProfile of one run, N = 20, {args.profile_steps} steps, top by own time"
        )
        out += [
            f"{name} ({how}):",
            "",
            "```",
            text,
            "```",
            "",
        ]
    out += [lead_block(path), ""]
    path.write_text("\n".join(out))


def mesa_gap(mesa_py, m100: float, lim100: pd.DataFrame, stages: pd.DataFrame) -> str:
    """What uM-A at N = 100 would have to do to be TARGETS["mesa_ratio"] times Mesa's speed."""
    need = mesa_py["wall_s"] / TARGETS["mesa_ratio"]
    share = stages[stages["n"] == 100].set_index("stage")["share"]
    noise_terms = share.get("noise", float("nan")) + share.get("terms", float("nan"))
    lim_s = float(lim100["limit_s"].iloc[0]) if not lim100.empty else float("nan")
    return (
        f"{g(TARGETS['mesa_ratio'])}x would take one uM-A run of 2400 steps in "
        f"{need * 1e3:.1f} ms, {g(m100 / need)} times as fast as the median run above, and "
        f"{g(need / lim_s)} times the limit kernel's own time ({lim_s * 1e3:.1f} ms: all pairs, "
        "no noise, no metrics, no heading; next section). The sensor noise and the flocking "
        f"terms alone are {100 * noise_terms:.0f} % of uM-A's step (stage profile below: "
        f"{noise_terms * m100 * 1e3:.1f} ms of the median run): two normal draws per reading "
        "from a scalar ziggurat, whose table lookups LLVM does not vectorise on this CPU, and "
        "per reading a square root and a division, vectorised four wide."
    )


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--quick", action="store_true", help="fewer N, repeats and steps")
    p.add_argument("--out", default=str(ROOT / "BENCHMARKS.md"))
    p.add_argument("--config", default=str(ROOT / "config" / "config.yaml"))
    p.add_argument("--seed", type=int, default=2023)
    args = p.parse_args(argv)
    args.command = "python benchmarks/run.py" + (" --quick" if args.quick else "")
    one_thread()
    cfg = yaml.safe_load(Path(args.config).read_text())
    ns = list(cfg["experiment"]["n_robots"])
    args.repeat = 3 if args.quick else 5
    args.mesa_n = 10
    args.profile_steps = 200 if args.quick else 400
    info = machine()
    info["date"] = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    t_start = time.perf_counter()
    scen = Scenario.from_config(cfg, traj=MAIN_CASE.traj)
    print("1. models", flush=True)
    models = section_models(
        cfg, [4, 100] if args.quick else ns, args.repeat, 10.0 if args.quick else 20.0, args.seed
    )
    sel = models[models["model"] == "mma"].set_index("n") if "wall_s" in models else None
    mma = {} if sel is None else sel["wall_s"].to_dict()
    mma_cpu = {} if sel is None else sel["cpu_s"].to_dict()
    print("   flockpipe bench", flush=True)
    bench = {}
    for model, n in BENCH_RUNS:
        opts, note = model_options(model)
        bench[model, n] = bench_cli(model, n, args.config, opts) | {"note": note}
    print("2. Mesa peer", flush=True)
    check, mesa_speed = section_mesa(
        scen, args.mesa_n, 6 if args.quick else 20, 240 if args.quick else 2400, args.seed
    )
    print("3. limit", flush=True)
    lim = section_limit(scen, [4, 100] if args.quick else ns, args.repeat, args.seed)
    print("4. scaling", flush=True)
    scal, full = section_scaling(
        scen,
        [100, 300, 1000, 10_000] if args.quick else [100, 200, 300, 500, 1000, 2000, 10_000],
        600 if args.quick else 2400,
        10_000,
        args.seed,
    )
    print("5. profiles", flush=True)
    stages, prof = section_profiles(cfg, 100, 10_000, args.profile_steps, args.seed)
    write_report(
        Path(args.out),
        info,
        args,
        models,
        check,
        mesa_speed,
        lim,
        scal,
        full,
        stages,
        prof,
        mma,
        mma_cpu,
        bench,
        time.perf_counter() - t_start,
        os.getloadavg(),
    )
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

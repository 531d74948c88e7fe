#!/usr/bin/env python
"""Hand-written mutants of flockpipe: does the test suite catch realistic one-line bugs?

    python tests/mutants/run.py [--only NAME ...] [--list] [--jobs N] [--baseline]

Each mutant of :data:`MUTANTS` replaces the ``old`` text of one file (it must occur there
exactly once) by ``new``, in a scratch copy of the repository (Snakefile, workflow/, config/,
profiles/, src/, tests/, pyproject.toml), and runs the tests that should catch it there:
``python -m pytest -p no:cacheprovider -x -q [-n0] TESTS`` from the copy, PYTHONPATH=<copy>/src
(the workflow runs the src/ of its own copy by itself) and a numba cache of its own, deleted
afterwards. A mutant is *caught* when a test fails, *survived* when they all pass, and *broken*
when it cannot be applied or its tests cannot run (old text missing or not unique, a test file
missing, a collection error, no test selected, a time-out). The script prints a table and exits
non-zero when any mutant survived or is broken. docs/mutation-testing.md says how to add one.

Not part of the test suite (pytest collects test_*.py files only; this file has no tests).
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
# What a scratch copy holds: the workflow, its library, the tests and the pytest configuration.
COPIED = ("Snakefile", "workflow", "config", "profiles", "src", "tests", "pyproject.toml")
IGNORED = shutil.ignore_patterns(
    "__pycache__", "*.pyc", ".hypothesis", ".pytest_cache", "*.egg-info", ".snakemake"
)

CAUGHT, SURVIVED, BROKEN = "caught", "survived", "broken"


@dataclass(frozen=True)
class Mutant:
    """One hand-written bug: ``old`` (exactly once in ``file``) becomes ``new``; ``tests`` are
    pytest node ids or test files (relative to the repository root) that must catch it."""

    name: str
    file: str
    old: str
    new: str
    tests: tuple[str, ...]
    description: str


@dataclass
class Outcome:
    mutant: Mutant
    status: str
    seconds: float
    failed: str  # the first failing test (caught), or why the mutant is broken
    log: Path | None = None


def _without(text: str, line: str) -> str:
    """``text`` with the one line ``line`` (and its newline) deleted: a mutant's ``new``."""
    assert text.count(line + "\n") == 1, line
    return text.replace(line + "\n", "")


_SIMULATE_MMA_PARAMS = """\
        "benchmarks/simulate_mma/{model}_{traj}_N{n}.tsv"
    wildcard_constraints:
        model="mma|mma-nokin",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=lambda wc: 500 + int(wc.n) * 40,
        runtime=10,
    params:
        scenario=SCENARIO,
        seed=SEED,
"""

_WHEEL_SCALING = """\
        f = v_max / m
        vl *= f
        vr *= f
"""

T_ABS = "tests/test_absolute.py"
T_BEHAVIOUR = "tests/test_model_behaviour.py"
T_CANONICAL = "tests/test_canonical.py"
T_CONTROL = "tests/test_control.py"
T_PROV = "tests/test_provenance.py"
T_RIS = "tests/test_rng_io_scenario.py"

MUTANTS: tuple[Mutant, ...] = (
    # --- uM-A and the shared numba kernels --------------------------------------------------
    Mutant(
        "mma-simulate-always-kinematics",
        "src/flockpipe/models/absolute.py",
        "s.scenario, poses0, states, s.kinematics, s.record_traj, s.ks, s.neighbours",
        "s.scenario, poses0, states, True, s.record_traj, s.ks, s.neighbours",
        (
            f"{T_ABS}::test_simulate_without_kinematics_moves_a_lone_robot_holonomically",
            f"{T_ABS}::test_simulated_flock_moves_the_way_its_mode_says",
        ),
        "absolute.run passes kinematics=True to the kernel whatever its setup asks",
    ),
    Mutant(
        "mma-flocking-vector-sum-not-mean",
        "src/flockpipe/models/absolute.py",
        "fxs[i] = fx / m if m else 0.0",
        "fxs[i] = fx if m else 0.0",
        (f"{T_ABS}::test_one_step_is_the_robot_by_robot_sensor_and_controller",),
        "move_block sums the x components of the flocking terms instead of averaging them",
    ),
    Mutant(
        "control-action-exponent-6",
        "src/flockpipe/control.py",
        "return 1.0 - r2 * r2 * r2 * r\n",
        "return 1.0 - r2 * r2 * r2\n",
        (f"{T_CONTROL}::test_flocking_term_is_u_of_z_over_z_times_r",),
        "control.action: u(z) = 1 - (D/z)^6 instead of the exponent 7 of eq. 2",
    ),
    Mutant(
        "control-flocking-term-exponent-6",
        "src/flockpipe/control.py",
        "p7 = zc2 * zc2 * zc2 * zc\n",
        "p7 = zc2 * zc2 * zc2\n",
        (
            f"{T_CONTROL}::test_action_zero_at_desired_distance",
            f"{T_CONTROL}::test_flocking_term_is_u_of_z_over_z_times_r",
            f"{T_BEHAVIOUR}::test_um_a_kernel_realises_the_sensor_sigmas",
        ),
        "control.flocking_term (what the kernels use): z^6 where eq. 2 has z^7",
    ),
    Mutant(
        "control-wheel-speeds-clipped-per-wheel",
        "src/flockpipe/control.py",
        _WHEEL_SCALING,
        "        vl, vr = min(max(vl, -v_max), v_max), min(max(vr, -v_max), v_max)\n",
        (f"{T_CONTROL}::test_wheel_saturation_preserves_curvature",),
        "wheel-speed cap clips each wheel instead of scaling both (the arc's curvature changes)",
    ),
    Mutant(
        "control-body-target-turned-the-wrong-way",
        "src/flockpipe/control.py",
        "return cos_th * wx + sin_th * wy, -sin_th * wx + cos_th * wy",
        "return cos_th * wx - sin_th * wy, sin_th * wx + cos_th * wy",
        (f"{T_CONTROL}::test_um_a_controller_is_controller_step",),
        "control.body_target (uM-A's one rotation of F + M) turns by +theta into the body frame",
    ),
    Mutant(
        "kinematics-turn-sign",
        "src/flockpipe/kinematics.py",
        "omega = (vr - vl) / axle",
        "omega = (vl - vr) / axle",
        (f"{T_CONTROL}::test_turning_follows_the_arc",),
        "differential drive turns the wrong way: omega = (v_l - v_r) / L",
    ),
    Mutant(
        "kinematics-arc-y-sign",
        "src/flockpipe/kinematics.py",
        "return x + r * (s1 - sin_th), y - r * (c1 - cos_th), th1, c1, s1",
        "return x + r * (s1 - sin_th), y + r * (c1 - cos_th), th1, c1, s1",
        (
            f"{T_ABS}::test_simulated_flock_moves_the_way_its_mode_says",
            f"{T_BEHAVIOUR}::test_differential_drive_turns_before_it_covers_v_t",
        ),
        "the circular arc's y displacement has the wrong sign (mirrored arcs)",
    ),
    Mutant(
        "sensing-range-noise-doubled",
        "src/flockpipe/sensing.py",
        "scale = 1.0 + sigma_range * n_range",
        "scale = 1.0 + 2.0 * sigma_range * n_range",
        (
            f"{T_BEHAVIOUR}::test_noisy_rotation_scales_by_one_plus_sigma_n",
            f"{T_BEHAVIOUR}::test_aggregated_sensor_noise_has_the_configured_sigmas",
            f"{T_BEHAVIOUR}::test_um_a_kernel_realises_the_sensor_sigmas",
        ),
        "sensing.noisy_rotation applies twice the range noise sigma",
    ),
    Mutant(
        "sensing-board-loss-inverted",
        "src/flockpipe/sensing.py",
        "if dx * dx + dy * dy <= range2 and uniform(s) >= p_loss:",
        "if dx * dx + dy * dy <= range2 and uniform(s) < p_loss:",
        ("tests/test_submicro.py::test_board_loss_rate",),
        "sub-uM's board keeps a message with probability p_loss instead of losing it",
    ),
    Mutant(
        "metrics-md-band-upper-bound-open",
        "src/flockpipe/metrics.py",
        "if D - eps <= z <= D + eps:",
        "if D - eps <= z < D + eps:",
        ("tests/test_edge_cases.py::test_ideal_range_is_closed",),
        "M_d band [D - eps, D + eps] made half-open: a neighbour at D + eps is not ideal",
    ),
    Mutant(
        "metrics-md-band-eps-doubled",
        "src/flockpipe/metrics.py",
        "if D - eps <= z <= D + eps:",
        "if D - 2 * eps <= z <= D + 2 * eps:",
        ("tests/test_metrics.py::test_metrics_match_brute_force",),
        "M_d counts neighbours within D -+ 2 eps",
    ),
    Mutant(
        "neighbours-verlet-knn-skips-nearest",
        "src/flockpipe/neighbours.py",
        "_store_knn(knn, min(kmax, KNN_IN_REGISTERS), b0, b1, b2)",
        "_store_knn(knn, min(kmax, KNN_IN_REGISTERS), b1, b2, np.inf)",
        (
            "tests/test_neighbours.py::test_verlet_lists_follow_a_moving_flock",
            "tests/test_neighbours.py::test_mma_metrics_match_positions",
        ),
        "the Verlet scan's k nearest skip the nearest neighbour",
    ),
    Mutant(
        "neighbours-verlet-rebuild-at-full-skin",
        "src/flockpipe/neighbours.py",
        "if 4.0 * worst <= skin * skin:",
        "if worst <= skin * skin:",
        ("tests/test_neighbours.py::test_verlet_lists_follow_a_moving_flock",),
        "Verlet lists rebuilt only once a robot moved the whole skin instead of half of it",
    ),
    Mutant(
        "rng-ignores-seed",
        "src/flockpipe/rng.py",
        "return np.random.SeedSequence(int(seed), spawn_key=stream_key(*parts))",
        "return np.random.SeedSequence(0, spawn_key=stream_key(*parts))",
        (f"{T_RIS}::test_streams_depend_on_every_key_part",),
        "rng.seed_sequence ignores the seed: every seed draws the same streams",
    ),
    Mutant(
        "rng-second-normal-wrong-layer",
        "src/flockpipe/rng.py",
        "return hz * _WN[iz], gz * _WN[jz], s0, s1, s2, s3",
        "return hz * _WN[iz], gz * _WN[iz], s0, s1, s2, s3",
        (f"{T_RIS}::test_normal_draws_are_standard_normal",),
        "ziggurat: the second normal of a 64-bit draw is scaled by the first one's layer",
    ),
    Mutant(
        "scenario-initial-poses-all-run-0",
        "src/flockpipe/scenario.py",
        'rng = generator(seed, "init", n_robots, traj, run)',
        'rng = generator(seed, "init", n_robots, traj, 0)',
        (
            f"{T_RIS}::test_every_run_starts_from_its_own_placement",
            f"{T_RIS}::test_simulated_runs_start_apart",
        ),
        "scenario.initial_poses keys every run as run 0 (all runs start alike)",
    ),
    Mutant(
        "scenario-eight-velocity-y-halved",
        "src/flockpipe/scenario.py",
        "amplitude * w * math.cos(w * t), amplitude * w * math.cos(2.0 * w * t)",
        "amplitude * w * math.cos(w * t), 0.5 * amplitude * w * math.cos(2.0 * w * t)",
        (f"{T_RIS}::test_eight_velocity_is_derivative_of_position",),
        "the figure eight's y velocity is half the derivative of its position",
    ),
    # --- uM-C, its calibration and the summary ---------------------------------------------
    Mutant(
        "canonical-alias-column-and-alias-swapped",
        "src/flockpipe/models/canonical.py",
        "return np.int64((e >> _S16) & _U16) if keep else np.int64(e & _U16)",
        "return np.int64(e & _U16) if keep else np.int64((e >> _S16) & _U16)",
        (
            f"{T_CANONICAL}::test_alias_draws_follow_the_law_of_eq7",
            f"{T_CANONICAL}::test_chain_steps_follow_the_law_of_eq7",
        ),
        "_alias_draw returns the alias where it keeps the column, and the other way round",
    ),
    Mutant(
        "canonical-md-from-counts-f-before-r",
        "src/flockpipe/models/canonical.py",
        "return min(n_f, max(0.0, k - n_r)) / k",
        "return min(n_f, k) / k",
        (f"{T_CANONICAL}::test_md_from_counts_by_hand",),
        "md_from_counts fills the k nearest from F before R",
    ),
    Mutant(
        "canonical-md-table-f-before-r",
        "src/flockpipe/models/canonical.py",
        "np.minimum(nf, np.maximum(0.0, k - nr)) / k",
        "np.minimum(nf, k) / k",
        (f"{T_CANONICAL}::test_counts_non_negative_and_sum_to_n_ngb",),
        "md_table (the M_d of the chains' states) fills the k nearest from F before R",
    ),
    Mutant(
        "sysid-candidate-gamma-reversed",
        "src/flockpipe/calibration/sysid.py",
        "p = geometric_probabilities(scenario, speed, gamma, R_p)",
        "p = geometric_probabilities(scenario, speed, np.asarray(gamma)[::-1], R_p)",
        ("tests/test_sysid.py::test_candidate_model_is_the_mean_of_the_stochastic_model",),
        "sysid.candidate_md reads Gamma in reverse order",
    ),
    Mutant(
        "transitions-recorded-ignores-trajectory",
        "src/flockpipe/calibration/transitions.py",
        'sub = table[(table["n"] == n_robots) & (table["traj"] == traj)]\n    if sub.empty:',
        'sub = table[table["n"] == n_robots]\n    if sub.empty:',
        (
            "tests/test_transitions.py::"
            "test_recorded_probabilities_are_those_of_the_trajectory_asked_for",
        ),
        "recorded_probabilities ignores the trajectory (takes whichever rows come last)",
    ),
    Mutant(
        "transitions-occupancy-ignores-trajectory",
        "src/flockpipe/calibration/transitions.py",
        'sub = table[(table["n"] == n_robots) & (table["traj"] == traj)]\n    per_zone',
        'sub = table[table["n"] == n_robots]\n    per_zone',
        (
            "tests/test_transitions.py::"
            "test_population_occupancy_is_per_zone_of_the_trajectory_asked_for",
        ),
        "population_occupancy (Table 1's N_X uM-A) mixes the trajectories' rows",
    ),
    Mutant(
        "inputs-unvisited-zone-outflow-zero",
        "src/flockpipe/calibration/inputs.py",
        "np.where(np.isnan(rec), UNVISITED_P, rec)",
        "np.nan_to_num(rec)",
        ("tests/test_calibration_inputs.py",),
        "a zone uM-A never visited gets outflow 0 instead of UNVISITED_P in the chains",
    ),
    Mutant(
        "transitions-population-not-closed",
        "src/flockpipe/calibration/transitions.py",
        "            if near1[i, j]:",
        "            if True:",
        ("tests/test_mmc_population.py::test_only_neighbours_nearest_at_both_steps_are_counted",),
        "a neighbour that leaves the N_ngb nearest at k + 1 is still counted (Table 1 counts)",
    ),
    Mutant(
        "summary-speedups-order",
        "src/flockpipe/analysis/summary/cost.py",
        "growth = Interval(r1.point / r0.point, r1.lo / r0.hi, r1.hi / r0.lo)",
        "growth = Interval(r0.point / r1.point, r0.lo / r1.hi, r0.hi / r1.lo)",
        (
            "tests/test_summary.py::test_mmr_gain_grows_from_the_smallest_to_the_largest_n",
            "tests/test_summary.py::test_the_papers_table3_reproduces_every_speedup_claim",
        ),
        'summary claim "uM-R increases the speed-up further for larger N": the gain over uM-A '
        "checked as shrinking from the smallest to the largest N",
    ),
    # --- artifacts, provenance, config checks and the workflow -------------------------------
    Mutant(
        "io-write-table-not-atomic",
        "src/flockpipe/io.py",
        'fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")',
        "fd, tmp = os.open(path, os.O_WRONLY | os.O_CREAT), path",
        (
            # kills a writer after 1.5 s: misses the mutant when the kill falls between two
            # writes (1 run in 5 here); the workflow test after it catches it always (~4 min)
            "tests/test_fault_tolerance.py::test_write_killed_mid_write_leaves_old_file_or_none",
            "tests/test_fault_tolerance.py::"
            "test_sigkill_during_a_write_leaves_nothing_complete_looking_and_rerun_matches",
        ),
        "io.write_table writes straight to the path instead of a temporary file renamed",
    ),
    Mutant(
        "io-write-table-no-chmod",
        "src/flockpipe/io.py",
        "        os.chmod(tmp, 0o666 & ~_umask())",
        "        pass",
        (f"{T_PROV}::test_artifacts_get_the_permissions_of_the_umask",),
        "io.write_table drops its chmod: artifacts keep mkstemp's mode 0600",
    ),
    Mutant(
        "provenance-closure-top-level-imports-only",
        "src/flockpipe/provenance.py",
        "for node in ast.walk(ast.parse(source)):",
        "for node in ast.parse(source).body:",
        (f"{T_PROV}::test_a_script_fingerprints_exactly_the_modules_it_imports",),
        "provenance.module_closure ignores imports inside functions",
    ),
    Mutant(
        "configcheck-drops-n-in-mmc-rule",
        "src/flockpipe/configcheck.py",
        '    Rule(("experiment.n_robots", "mmc.n_robots"), _comparison_n_in_mmc),\n',
        "",
        ("tests/test_configcheck_cross.py::test_inconsistent_config_is_refused",),
        "configcheck loses the rule that every experiment N is in mmc.n_robots",
    ),
    Mutant(
        "workflow-simulate-mma-drops-seed",
        "workflow/rules/absolute.smk",
        _SIMULATE_MMA_PARAMS,
        _without(_SIMULATE_MMA_PARAMS, "        seed=SEED,"),
        (f"{T_PROV}::test_a_changed_config_key_reruns_exactly_the_rules_that_read_it[seed]",),
        "rule simulate_mma loses its seed=SEED param (a new seed does not rerun it)",
    ),
)


# --- scratch copies ---------------------------------------------------------------------------


def make_copy(dest: Path) -> Path:
    """The parts of the repository a mutant's tests need, under ``dest``."""
    dest.mkdir(parents=True)
    for part in COPIED:
        src = ROOT / part
        if src.is_dir():
            shutil.copytree(src, dest / part, ignore=IGNORED)
        elif src.is_file():
            shutil.copy2(src, dest / part)
    return dest


def environment(copy: Path, numba_cache: Path) -> dict[str, str]:
    """The environment of a copy's tests: its own src/ first, its own numba cache."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(copy / "src")
    env["NUMBA_CACHE_DIR"] = str(numba_cache)
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    return env


def _abort(message: str) -> None:
    """Stop with exit code 2: the environment, not a mutant, is wrong."""
    print(message, file=sys.stderr)
    raise SystemExit(2)


def check_environment(base: Path) -> None:
    """Abort unless ``import flockpipe`` in a copy's environment imports the copy's library."""
    copy = make_copy(base / "check")
    env = environment(copy, base / "check-numba")
    proc = subprocess.run(
        [sys.executable, "-c", "import flockpipe; print(flockpipe.__file__)"],
        cwd=copy,
        env=env,
        capture_output=True,
        text=True,
    )
    where = Path(proc.stdout.strip() or "?").resolve()
    shutil.rmtree(copy, ignore_errors=True)
    if proc.returncode != 0 or not where.is_relative_to((copy / "src").resolve()):
        _abort(
            "error: with PYTHONPATH=<copy>/src, `import flockpipe` in a scratch copy imports "
            f"{where if proc.returncode == 0 else 'nothing'}, not the copy's library under "
            f"{copy / 'src'}; mutants would test the unmutated code. Is flockpipe installed "
            f"non-editable, or injected by a .pth/meta-path hook that wins over PYTHONPATH?\n"
            f"{proc.stderr[-2000:]}"
        )


# --- running ----------------------------------------------------------------------------------


def problem(m: Mutant) -> str | None:
    """Why mutant ``m`` cannot be applied to the repository as it is, or None."""
    path = ROOT / m.file
    if not path.is_file():
        return f"{m.file} does not exist"
    count = path.read_text().count(m.old)
    if count != 1:
        return f"old text occurs {count} times in {m.file}, not once"
    if m.old == m.new:
        return "new text equals old text"
    if not m.tests:
        return "no tests given"
    for test in m.tests:
        if not (ROOT / test.split("::")[0]).is_file():
            return f"test file of {test} does not exist"
    return None


# With pytest-xdist installed, ``-n0`` overrides an ``-n auto`` in the project's addopts: a mutant's
# few tests run in one process (``--jobs`` runs mutants side by side instead), and ``-x`` ends
# the run with exit code 1, where xdist's workers would end it as "interrupted" (2).
NO_XDIST = ("-n0",) if importlib.util.find_spec("xdist") is not None else ()
_FAILED = re.compile(r"^(?:FAILED|ERROR) (.+?)(?: - .*)?$", re.MULTILINE)
_ACTIVE: set[subprocess.Popen] = set()
_LOCK = threading.Lock()
_STOP = threading.Event()  # set on Ctrl-C: start no further pytest


def run_tests(copy: Path, tests: tuple[str, ...], work: Path, timeout: float):
    """``pytest -x`` of ``tests`` in ``copy``: (return code or None on time-out, output)."""
    cmd = [
        sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-x", "-q",
        *NO_XDIST, f"--basetemp={work / 'pytest'}", *tests,
    ]  # fmt: skip
    numba_cache = work / "numba"
    proc = subprocess.Popen(
        cmd,
        cwd=copy,
        env=environment(copy, numba_cache),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,  # its own process group: a time-out kills its children too
    )
    with _LOCK:
        _ACTIVE.add(proc)
        if _STOP.is_set():
            os.killpg(proc.pid, signal.SIGKILL)
    try:
        out, _ = proc.communicate(timeout=timeout)
        return proc.returncode, out
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, _ = proc.communicate()
        return None, out
    finally:
        with _LOCK:
            _ACTIVE.discard(proc)
        shutil.rmtree(numba_cache, ignore_errors=True)


def classify(rc: int | None, out: str, timeout: float) -> tuple[str, str]:
    """(status, first failing test or reason) from pytest's return code and output."""
    failed = _FAILED.findall(out)
    if rc == 0:
        return SURVIVED, ""
    if rc == 1 or (rc == 2 and failed and "\nFAILED " in "\n" + out):
        # 2: a test failed and -x stopped the run as "interrupted" (xdist workers)
        return CAUGHT, failed[0] if failed else "(a test failed)"
    if rc is None:
        return BROKEN, f"timed out after {timeout:.0f} s"
    reasons = {2: "interrupted (collection error?)", 4: "pytest usage error", 5: "no tests ran"}
    reason = reasons.get(rc, f"pytest exited {rc}")
    return BROKEN, f"{reason}: {failed[0]}" if failed else reason


def run_mutant(m: Mutant, base: Path, logs: Path, timeout: float, keep: bool) -> Outcome:
    start = time.monotonic()
    why = problem(m)
    if why is not None:
        return Outcome(m, BROKEN, 0.0, why)
    work = base / m.name
    copy = make_copy(work / "repo")
    try:
        target = copy / m.file
        text = target.read_text()
        target.write_text(text.replace(m.old, m.new, 1))
        rc, out = run_tests(copy, m.tests, work, timeout)
        status, failed = classify(rc, out, timeout)
        log = logs / f"{m.name}.log"
        log.write_text(f"# {m.name}: {m.description}\n# {m.file}\n# tests: {m.tests}\n\n{out}")
        return Outcome(m, status, time.monotonic() - start, failed, log)
    finally:
        if not keep:
            shutil.rmtree(work, ignore_errors=True)


def baseline(selected: list[Mutant], base: Path, timeout: float) -> None:
    """Abort unless every selected mutant's tests pass on the unmutated copy."""
    tests = tuple(dict.fromkeys(t for m in selected for t in m.tests))
    work = base / "baseline"
    copy = make_copy(work / "repo")
    start = time.monotonic()
    print(f"baseline: {len(tests)} test selections on the unmutated code ...", flush=True)
    rc, out = run_tests(copy, tests, work, timeout * max(1, len(selected)))
    shutil.rmtree(work, ignore_errors=True)
    if rc != 0:
        _abort(f"error: the tests fail without any mutant (rc={rc}):\n{out[-4000:]}")
    print(f"baseline: passed in {time.monotonic() - start:.0f} s\n", flush=True)


def table(outcomes: list[Outcome]) -> str:
    rows = [("mutant", "result", "seconds", "first failing test / reason")]
    rows += [(o.mutant.name, o.status, f"{o.seconds:.1f}", o.failed) for o in outcomes]
    widths = [max(len(r[i]) for r in rows) for i in range(3)]
    lines = []
    for i, r in enumerate(rows):
        lines.append(
            "  ".join(c.ljust(w) for c, w in zip(r[:3], widths, strict=True)) + "  " + r[3]
        )
        if i == 0:
            lines.append("  ".join("-" * w for w in widths) + "  " + "-" * 27)
    return "\n".join(lines)


def _interrupt(signum, frame):
    raise KeyboardInterrupt


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--only", nargs="+", metavar="NAME", help="run these mutants only")
    parser.add_argument("--list", action="store_true", help="list the mutants and exit")
    parser.add_argument("--jobs", type=int, default=1, metavar="N", help="mutants at a time")
    parser.add_argument(
        "--baseline", action="store_true", help="first run the tests without mutants"
    )
    parser.add_argument(
        "--timeout", type=float, default=1800, metavar="S", help="seconds per mutant (1800)"
    )
    parser.add_argument("--keep", action="store_true", help="keep the scratch copies")
    args = parser.parse_args(argv)
    signal.signal(signal.SIGTERM, _interrupt)  # a kill ends the running tests too

    names = [m.name for m in MUTANTS]
    assert len(set(names)) == len(names), "mutant names must be unique"
    if args.only:
        unknown = sorted(set(args.only) - set(names))
        if unknown:
            parser.error(f"unknown mutants {unknown}; known: {', '.join(names)}")
    selected = [m for m in MUTANTS if not args.only or m.name in args.only]
    if args.list:
        for m in selected:
            print(f"{m.name}\n    {m.file}: {m.description}")
            for t in m.tests:
                print(f"    - {t}")
        return 0

    base = Path(tempfile.mkdtemp(prefix="flockpipe-mutants-"))
    logs = Path(tempfile.gettempdir()) / "flockpipe-mutants-logs" / time.strftime("%Y%m%d-%H%M%S")
    logs.mkdir(parents=True, exist_ok=True)
    start = time.monotonic()
    outcomes: dict[str, Outcome] = {}
    try:
        check_environment(base)
        if args.baseline:
            baseline([m for m in selected if problem(m) is None], base, args.timeout)
        print(f"{len(selected)} mutants, {args.jobs} at a time; logs in {logs}", flush=True)
        pool = ThreadPoolExecutor(max_workers=max(1, args.jobs))
        futures = [
            pool.submit(run_mutant, m, base, logs, args.timeout, args.keep) for m in selected
        ]
        try:
            for done, fut in enumerate(as_completed(futures), 1):
                o = fut.result()
                outcomes[o.mutant.name] = o
                print(
                    f"[{done:2d}/{len(selected)}] {o.status:8s} {o.mutant.name} "
                    f"({o.seconds:.0f} s) {o.failed}",
                    flush=True,
                )
        except BaseException:  # Ctrl-C: no further mutants, and end the running ones' tests
            pool.shutdown(wait=False, cancel_futures=True)
            with _LOCK:
                _STOP.set()
                for proc in list(_ACTIVE):
                    os.killpg(proc.pid, signal.SIGKILL)
            raise
        pool.shutdown()
    finally:
        if not args.keep:
            shutil.rmtree(base, ignore_errors=True)
    ordered = [outcomes[m.name] for m in selected]
    print()
    print(table(ordered))
    counts = {s: sum(o.status == s for o in ordered) for s in (CAUGHT, SURVIVED, BROKEN)}
    print(
        f"\n{len(ordered)} mutants: {counts[CAUGHT]} caught, {counts[SURVIVED]} survived, "
        f"{counts[BROKEN]} broken in {time.monotonic() - start:.0f} s (logs: {logs})"
    )
    for o in ordered:
        if o.status != CAUGHT:
            print(
                f"\n{o.status.upper()}: {o.mutant.name} ({o.mutant.file}): {o.mutant.description}"
            )
            print(f"  tests: {' '.join(o.mutant.tests)}")
            if o.failed:
                print(f"  {o.failed}")
    return 0 if counts[CAUGHT] == len(ordered) else 1


if __name__ == "__main__":
    try:
        sys.exit(main())
    except KeyboardInterrupt:
        sys.exit("interrupted: the running mutants' tests were stopped")

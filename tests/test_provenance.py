"""Every result follows its inputs: config keys, library code and the kernel warm-up.

Three layers:
- for every leaf key of the config, the rules whose jobs Snakemake itself reruns when the key
  changes (their params or input files change) are exactly those of the table below;
- every library module a script imports, and no other, reaches its rule's code fingerprint;
- real ``snakemake`` calls on a completed run agree: ``--config seed=7``, an edit of
  ``controller.k_u``, a touched module, a warm-up module touched together with a config edit.
"""

from __future__ import annotations

import os
import re
import shutil
import stat
from modulefinder import ModuleFinder
from pathlib import Path

import pandas as pd
import pytest
import yaml
from conftest import snakemake_on_small_run
from smk_helpers import (
    ROOT,
    STAGE_TARGETS,
    job_triggers,
    load_yaml,
    make_workdir,
    merge,
    run_snakemake,
    small_config,
    triggered_rules,
    write_config,
)

from flockpipe.io import ArtifactError, read_checked, read_metadata, write_table
from flockpipe.provenance import PACKAGE_DIR, ProvenanceError, module_closure
from flockpipe.registry import MODELS, model_module

pytestmark = pytest.mark.workflow

SCRIPTS = ROOT / "workflow" / "scripts"

# Rules that build a Scenario from the `scenario` param (every scenario key reaches them).
SCENARIO_READERS = {
    "simulate_submicro",
    "calibrate_motor",
    "simulate_mma",
    "simulate_mma_uncalibrated",
    "perturbation_mma",
    "fit_gamma",
    "gamma_interval",
    "simulate_mmc",
    "simulate_mmr",
    "measure_speedups",
    "kinematics_cost",
    "figure_snapshot",
}
# Rules whose results depend on the seed (split_time: its bootstrap intervals).
STOCHASTIC = {
    "simulate_submicro",
    "calibrate_motor",
    "simulate_mma",
    "simulate_mma_uncalibrated",
    "perturbation_mma",
    "fit_gmm",
    "simulate_mmc",
    "simulate_mmr",
    "measure_speedups",
    "kinematics_cost",
    "split_time",
}
PHYSICS = {"simulate_submicro", "calibrate_motor", "measure_speedups"}
# config key -> (its changed value, the rules Snakemake reruns itself); None: no other value
# is valid at the test config, with the reason. Rules downstream follow through their inputs.
EXPECTED: dict[str, tuple | str] = {
    "seed": (2024, STOCHASTIC),
    **{
        f"robot.{k}": ("x1.1", SCENARIO_READERS)
        for k in load_yaml(ROOT / "config" / "config.yaml")["robot"]
    },
    "sensing.range": (
        1.65,
        SCENARIO_READERS
        | {"extract_transitions", "figure_gmm", "figure_neighbour_pdf", "figure_potential"}
        | {"figure_zones", "fit_gmm", "lattice_geometry", "neighbour_pdfs", "summarise_runs"}
        | {"cohesion"},
    ),
    "sensing.control_period": (0.025, SCENARIO_READERS | {"extract_transitions", "figure_zones"}),
    **{
        f"sensing.{k}": ("x1.1", SCENARIO_READERS)
        for k in (
            "board.range_noise",
            "board.bearing_noise",
            "board.loss_probability",
            "board.max_missed",
            "aggregated.range_noise",
            "aggregated.bearing_noise",
        )
    },
    "controller.D": (
        0.66,
        SCENARIO_READERS
        | {"extract_transitions", "figure_potential", "figure_zones", "fit_gmm"}
        | {"lattice_geometry", "summarise_runs"},
    ),
    "controller.z_min": (0.15, SCENARIO_READERS | {"figure_potential"}),
    **{f"controller.{k}": ("x1.1", SCENARIO_READERS) for k in ("k_u", "k_w", "k_mig")},
    "controller.k_nav": (0.2, SCENARIO_READERS),
    "trajectory.kinds": "must hold both trajectories (configcheck), and their order is free",
    "trajectory.amplitude": (2.2, SCENARIO_READERS),
    "trajectory.period": (132.0, SCENARIO_READERS),
    # the runs at N = 10 stay as they are; what pools every N, or shows the smallest, reruns
    "experiment.n_robots": (
        [10],
        {"all", "calibrate_motor", "calibration_effect", "figure_gmm", "figure_neighbour_pdf"}
        | {"gmm_table", "lattice_geometry", "measure_speedups", "neighbour_pdfs", "summarise_runs"}
        | {"kinematics_cost"},
    ),
    "experiment.n_steps": (401, SCENARIO_READERS),
    "experiment.k_start": (
        99,
        SCENARIO_READERS
        | {"calibration_effect", "extract_transitions", "figure_mmc", "figure_zones"}
        | {"fit_gmm", "neighbour_pdfs", "summarise_runs"},
    ),
    "experiment.repetitions.submicro": (3, {"simulate_submicro"}),
    "experiment.repetitions.mma": (4, {"simulate_mma", "simulate_mma_uncalibrated"}),
    "experiment.repetitions.mmc": (5, {"simulate_mmc"}),
    "experiment.repetitions.mmr": (5, {"simulate_mmr"}),
    "experiment.repetitions.perturbation": (4, {"perturbation_mma"}),
    "metrics.eps": (
        0.165,
        SCENARIO_READERS
        | {"extract_transitions", "figure_potential", "figure_zones", "summarise_runs"},
    ),
    "metrics.k": (
        [2],
        SCENARIO_READERS
        | {"calibration_effect", "figure_kinematics", "figure_mmc", "figure_mmr"}
        | {"figure_models", "model_statistics", "summary", "cost_accuracy", "split_time"}
        | {"summarise_runs"},
    ),
    "metrics.sensitivity.n_robots": "must be one of experiment.n_robots [4, 10] and exceed "
    "max(metrics.sensitivity.k) = 5",
    "metrics.sensitivity.k": (
        [3],
        {"model_statistics", "simulate_mma", "simulate_mma_uncalibrated", "simulate_mmc"}
        | {"simulate_mmr", "simulate_submicro"},
    ),
    # only the targets of `all` change: Figure 4 still draws (so makes) sub-uM kin
    "submicro.modes": (["full"], {"all"}),
    "submicro.physics_timestep": (0.005, PHYSICS),
    "submicro.floor_friction": (1.1, PHYSICS),
    "submicro.threads": (3, set()),  # processes of one job: the same numbers
    "submicro.wheel_kv": (0.055, PHYSICS),
    "submicro.wheel_torque": (0.055, PHYSICS),
    "submicro.contact_timeconst": (0.01375, PHYSICS),
    "mma.motor_gain": (1.1, SCENARIO_READERS),
    # Table 3 and the kinematics cost time uM-A and uM-R as their simulations run them, with
    # the motor table
    "mma.calibrate": (
        False,
        {"simulate_mma", "perturbation_mma", "simulate_mmr", "measure_speedups"}
        | {"kinematics_cost"},
    ),
    "mma.motor_protocol": ("closed_loop", {"calibrate_motor"}),
    "mma.motor_hold": (2.2, {"calibrate_motor"}),
    "mma.motor_levels": (41, {"calibrate_motor"}),
    "mmc.n_robots": (
        [4, 10, 8],
        {"all", "simulate_mma", "simulate_mmc", "extract_transitions", "figure_mmc"},
    ),
    "mmc.R_p": (
        0.154,
        {"figure_zones", "fit_gamma", "gamma_interval", "measure_speedups", "simulate_mmc"},
    ),
    "mmc.init": ("area", {"fit_gamma", "gamma_interval", "measure_speedups", "simulate_mmc"}),
    # the fit N are the inputs of both: a new N is a new perturbation job
    "mmc.sysid.n_robots": ([4], {"fit_gamma", "gamma_interval"}),
    "mmc.sysid.n_eval": ([4], {"fit_gamma"}),
    "mmc.sysid.max_calls": (201, {"fit_gamma", "gamma_interval"}),
    "mmc.sysid.tolerance": (0.0011, {"fit_gamma", "gamma_interval"}),
    "mmc.sysid.gamma0": ([0.4, 0.5, 0.5, 0.5], {"fit_gamma", "gamma_interval"}),
    "mmr.pdf.bin_width": (0.055, {"neighbour_pdfs"}),
    **{f"mmr.gmm.{k}": ("+1", {"fit_gmm"}) for k in ("n_init", "max_iter", "subsample")},
    "mmr.gmm.silhouette_sample": (501, {"fit_gmm"}),
    "mmr.lattice.d0": (0.55, {"lattice_geometry"}),
    "mmr.lattice.noise": (0.22, {"measure_speedups", "simulate_mmr"}),
    "analysis.alpha": (0.055, {"summary", "compare_paper"}),
    "analysis.tolerance": (0.25, {"summary"}),
    "analysis.speedup_repeat": (2, {"measure_speedups"}),
    "analysis.speedup_min_time": (2.2, {"measure_speedups"}),
    "analysis.speedup_max_steps": (2401, {"measure_speedups", "kinematics_cost"}),
    "analysis.gamma_resamples": (21, {"gamma_interval", "compare_paper"}),
    "analysis.kinematics_timing.repeats": (5, {"kinematics_cost"}),
    "analysis.kinematics_timing.batch_s": (0.03, {"kinematics_cost"}),
    "analysis.bootstrap.resamples": (1000, {"summary", "compare_paper"}),
    "analysis.bootstrap.seed": (2024, {"summary", "compare_paper", "gamma_interval"}),
    "analysis.snapshot_n_robots": (4, {"figure_snapshot", "figure_zones"}),
    "analysis.gif_frames": (61, {"figure_snapshot"}),
    "analysis.gif_fps": (11, {"figure_snapshot"}),
    # the flocks of thousands are the target `scale`, not part of `all`
    "scale.n_robots": ([1000], {"summarise_scale"}),
    "scale.runs": (3, {"simulate_scale"}),
    # the design study is the target `design`, not part of `all`: a new value adds its runs
    "design.parameters": (
        [
            {"name": "controller.k_u", "values": [0.4, 0.6, 0.7]},
            {"name": "controller.k_nav", "values": [0.05, 0.1]},
        ],
        {"design_run", "design_study"},
    ),
    # uM-R (GMM) needs the GMM of uM-A at the study's N and trajectory: new jobs of the DAG
    "design.n_robots": (
        4,
        {"design_run", "design_optimise", "design_check", "design_agreement"}
        | {"simulate_mma", "fit_gmm"},
    ),
    "design.trajectory": (
        "static",
        {"design_run", "design_optimise", "design_check", "design_agreement"}
        | {"simulate_mma", "fit_gmm"},
    ),
    "design.runs": (3, {"design_run", "design_agreement"}),
    "design.models": (
        ["submicro", "mma"],
        {"design_study", "design_agreement", "figure_design"},
    ),
    "design.min_one_group": (0.9, {"design_optimise", "design_agreement", "figure_design"}),
    "design.resamples": (500, {"design_agreement"}),
    "design.optimiser.model": (
        "mma-nokin",
        {"design_optimise", "design_check", "design_agreement"},
    ),
    "design.optimiser.bounds": (
        [{"name": "controller.k_u", "low": 0.4, "high": 0.9}],
        {"design_optimise"},
    ),
    "design.optimiser.popsize": (3, {"design_optimise"}),
    "design.optimiser.maxiter": (2, {"design_optimise"}),
    "design.optimiser.runs": (2, {"design_optimise"}),
    "design.optimiser.check_runs": (3, {"design_check"}),
}
TARGETS = {
    "scale.n_robots": ("scale",),
    "scale.runs": ("scale",),
    **{key: ("design",) for key in EXPECTED if key.startswith("design.")},
}


def leaf_keys(node: dict, prefix: str = "") -> dict[str, object]:
    out = {}
    for key, value in node.items():
        dotted = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(leaf_keys(value, dotted + "."))
        else:
            out[dotted] = value
    return out


TEST_CONFIG = merge(
    load_yaml(ROOT / "config" / "config.yaml"), load_yaml(ROOT / "config/test.yaml")
)
LEAVES = leaf_keys(TEST_CONFIG)


def nested(dotted: str, value) -> dict:
    for part in reversed(dotted.split(".")):
        value = {part: value}
    return value


def changed_value(key: str, spec):
    old = LEAVES[key]
    if spec == "x1.1":
        return type(old)(old + 1) if isinstance(old, int) else round(old * 1.1, 12)
    if spec == "+1":
        return old + 1
    return spec


@pytest.fixture(scope="module")
def dag_base(tmp_path_factory):
    work = tmp_path_factory.mktemp("dag")
    cache = {}

    def base(targets):
        if targets not in cache:
            cache[targets] = job_triggers(work, {}, targets)
        return cache[targets]

    return work, base


def test_the_table_covers_every_leaf_key_of_the_config():
    assert sorted(EXPECTED) == sorted(LEAVES)


@pytest.mark.parametrize("key", sorted(EXPECTED))
def test_a_changed_config_key_reruns_exactly_the_rules_that_read_it(key, dag_base):
    spec = EXPECTED[key]
    if isinstance(spec, str):
        pytest.skip(f"{key}: no other valid value at the test config ({spec})")
    work, base = dag_base
    value, expected = spec
    new = changed_value(key, value)
    assert new != LEAVES[key]
    targets = TARGETS.get(key, ("all",))
    variant = job_triggers(work, nested(key, new), targets)
    assert triggered_rules(base(targets), variant) == set(expected), f"{key} -> {new!r}"


# --- code -------------------------------------------------------------------------------------


def finder_closure(script: Path, models=()) -> set[Path]:
    """The flockpipe files that running ``script`` imports, found by the standard library's
    ModuleFinder (byte code, not this package's ast walk), plus the registry models'."""
    finder = ModuleFinder(path=[str(PACKAGE_DIR.parent)])
    finder.run_script(str(script))
    for model in models:
        finder.import_hook(model_module(model))
    return {
        Path(mod.__file__).resolve()
        for name, mod in finder.modules.items()
        if name.split(".")[0] == "flockpipe" and mod.__file__
    }


SCRIPT_CASES = [(s.name, ()) for s in sorted(SCRIPTS.glob("*.py"))] + [
    ("simulate_model.py", (m,)) for m in ("mma", "mmc-recorded", "mmr-gmm", "meanfield")
]


@pytest.mark.parametrize("script, models", SCRIPT_CASES)
def test_a_script_fingerprints_exactly_the_modules_it_imports(script, models):
    ours = {p.resolve() for p in module_closure(SCRIPTS / script, map(model_module, models))}
    if "loader.py" not in {p.name for p in ours}:
        models = ()  # models load by name only through the model loader
    assert ours == finder_closure(SCRIPTS / script, models)


def summary_status(work: Path, snakefile: Path, *args: str, overlays=()) -> pd.DataFrame:
    """``snakemake --summary``: one row per output file, with its rule, status and plan."""
    proc = snakemake_on_small_run(
        work, "--summary", "all", *args, snakefile=snakefile, overlays=overlays
    )
    rows = [line.split("\t") for line in proc.stdout.splitlines() if "\t" in line]
    return pd.DataFrame(rows[1:], columns=rows[0])


def copy_workflow(dest: Path, touched: str) -> Path:
    """The repository's workflow and library under ``dest``, with module ``touched`` edited."""
    dest.mkdir(parents=True)
    for part in ("Snakefile", "workflow", "config", "profiles", "src"):
        src = ROOT / part
        if src.is_dir():
            shutil.copytree(src, dest / part, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(src, dest / part)
    module = dest / "src" / "flockpipe" / touched
    module.write_text(module.read_text() + "\n# edited\n")
    return dest / "Snakefile"


def rule_scripts() -> dict[str, str]:
    """rule -> the file name of its script, read from the rule files."""
    out = {}
    for smk in (ROOT / "workflow" / "rules").glob("*.smk"):
        for block in re.split(r"^(?=rule )", smk.read_text(), flags=re.M):
            name = re.match(r"rule (\w+):", block)
            script = re.search(r'script:\n\s+"\.\./scripts/([\w.]+)"', block)
            if name and script:
                out[name.group(1)] = script.group(1)
    return out


def job_model(output: str) -> tuple[str, ...]:
    """The registry model a job runs, from its output path (results/sim/MODEL/..., etc.)."""
    if output == "results/speedups/kinematics_cost.parquet":
        return ("mma", "mma-nokin")  # uM-A with and without kinematics, timed in one job
    found = re.match(r"results/(?:sim|speedups|scale)/([\w-]+)", output)
    model = found.group(1).removesuffix("-uncal") if found else None
    return (model,) if model in MODELS else ()


@pytest.mark.parametrize("module", ["calibration/neighbourhood.py", "models/canonical.py"])
def test_touching_a_module_reruns_exactly_the_jobs_whose_scripts_import_it(
    module, small_run, tmp_path
):
    """A clone of the workflow and library with one module edited, on the completed small run:
    Snakemake reports "params changed" (the code fingerprint) for exactly the outputs of the
    jobs whose script, or registry model, imports that module, by ModuleFinder's account."""
    snakefile = copy_workflow(tmp_path / "clone", module)
    status = summary_status(small_run, snakefile)
    scripts = rule_scripts()
    touched = (PACKAGE_DIR / module).resolve()
    expected = {
        row.output_file
        for row in status.itertuples()
        if row.rule in scripts
        and touched in finder_closure(SCRIPTS / scripts[row.rule], job_model(row.output_file))
    }
    changed = set(status.loc[status["status"] == "params changed", "output_file"])
    assert expected, f"no script imports {module}"
    assert changed == expected


# --- real snakemake calls on the completed small run ------------------------------------------


def downstream(status: pd.DataFrame) -> set[str]:
    """Rules with an output that the plan would update."""
    return set(status.loc[status["plan"] == "update pending", "rule"])


def test_config_seed_reruns_every_stochastic_simulation(small_run):
    status = summary_status(small_run, ROOT / "Snakefile", "--config", "seed=7")
    direct = set(status.loc[status["status"] == "params changed", "rule"])
    assert direct == STOCHASTIC
    every_sim = {r for r in status["rule"] if r.startswith(("simulate_", "perturbation_"))}
    assert every_sim <= downstream(status)


def test_editing_k_u_reruns_the_simulations_and_everything_downstream(small_run, tmp_path):
    overlay = tmp_path / "k_u.yaml"
    overlay.write_text(yaml.safe_dump({"controller": {"k_u": 0.5}}))
    status = summary_status(small_run, ROOT / "Snakefile", overlays=[overlay])
    direct = set(status.loc[status["status"] == "params changed", "rule"])
    assert {"simulate_submicro", "simulate_mma"} <= direct
    untouched = {"figure_potential", "lattice_geometry"}  # they read no controller gain
    assert downstream(status) == set(status["rule"]) - untouched


def test_the_warm_up_is_off_the_dag_and_a_config_edit_is_done_in_one_call(
    stage_reference, tmp_path
):
    """The kernel warm-up is no rule and no job's script imports it, so a change to it can mask
    no rerun: change the number of runs, call snakemake once, and every edited artifact is up
    to date, with the warm-up done by the ``onstart`` handler of that call.

    The completed run is a copy of stage_reference (STAGE_TARGETS at small_config(), with its
    .snakemake records and mtimes), without the warm-up log of the run that made it."""
    warm = (PACKAGE_DIR / "warm.py").resolve()
    for rule, script in rule_scripts().items():
        assert warm not in finder_closure(SCRIPTS / script, MODELS), rule
    work = tmp_path / "work"
    shutil.copytree(stage_reference, work, symlinks=True)
    (work / "logs" / "warm_kernels" / "warm.log").unlink()
    config = small_config()
    config["experiment"]["repetitions"]["mma"] += 1
    write_config(work, config)
    run_snakemake(work, "-j2", STAGE_TARGETS[0])
    for path in (work / "results" / "sim" / "mma").rglob("*.metrics.parquet"):
        assert read_metadata(path)["runs"] == config["experiment"]["repetitions"]["mma"]
    assert (work / "logs" / "warm_kernels" / "warm.log").exists()
    again = run_snakemake(work, "-n", STAGE_TARGETS[0])
    assert "Nothing to be done" in again.stdout + again.stderr


def test_the_workflow_runs_the_library_of_its_own_repository(tmp_path):
    """A clone whose library says version 9.9.9 writes 9.9.9 into its artifacts, whatever
    flockpipe this Python has installed."""
    work = make_workdir(tmp_path, library="copy")
    init = work / "src" / "flockpipe" / "__init__.py"
    init.write_text(init.read_text().replace('__version__ = "', '__version__ = "9.9.9+'))
    run_snakemake(work, "-j1", "results/calibration/lattice.parquet")
    meta = read_metadata(work / "results" / "calibration" / "lattice.parquet")
    assert meta["flockpipe_version"].startswith("9.9.9+")


def test_a_workflow_without_its_library_stops_with_a_clear_message(tmp_path):
    work = make_workdir(tmp_path, library="copy")
    shutil.rmtree(work / "src")
    proc = run_snakemake(work, "-n", "all", check=False)
    assert proc.returncode != 0
    assert "runs the flockpipe library at" in proc.stdout + proc.stderr


# --- artifacts ---------------------------------------------------------------------------------


def frame():
    return pd.DataFrame({"traj": ["eight"], "n": [4], "p": [0.5]})


def test_a_calibration_made_at_another_D_is_refused_naming_both_files_and_the_key(tmp_path):
    table = write_table(
        pd.DataFrame({"run": [0], "step": [0], "t": [0.0], "k": [3], "mc": [0.0], "md": [1.0]}),
        tmp_path / "transitions.parquet",
        "metrics",
        params={"controller.D": 0.6, "eps": 0.15, "trajectory.kind": "eight"},
    )
    own = {"controller.D": 0.5, "eps": 0.15, "trajectory.kind": "static"}
    with pytest.raises(ProvenanceError) as err:
        read_checked(table, "metrics", own, "results/sim/mmc-recorded/eight/N4.metrics.parquet")
    text = str(err.value)
    assert f"{table} was made with controller.D = 0.6" in text
    assert "but results/sim/mmc-recorded/eight/N4.metrics.parquet uses controller.D = 0.5" in text
    own["controller.D"] = 0.6  # the trajectory is a per-run choice: not a contradiction
    read_checked(table, "metrics", own, "x.parquet")


def test_an_artifact_without_recorded_parameters_is_refused(tmp_path):
    path = write_table(
        pd.DataFrame({"run": [0], "step": [0], "t": [0.0], "k": [3], "mc": [0.0], "md": [1.0]}),
        tmp_path / "old.parquet",
        "metrics",
    )
    with pytest.raises(ProvenanceError, match="records no parameters"):
        read_checked(path, "metrics", {"controller.D": 0.6}, "new.parquet")


def test_metadata_lists_the_rows_and_refuses_a_key_they_contradict(tmp_path):
    rows = pd.DataFrame(
        {"run": [0, 0], "step": [0, 0], "t": [0.0, 0.0], "k": [3, 19], "mc": [0.0] * 2,
         "md": [1.0] * 2}
    )  # fmt: skip
    path = write_table(rows, tmp_path / "m.parquet", "metrics", n=4)
    assert read_metadata(path)["rows"] == {"count": 2, "k": [3, 19]}
    with pytest.raises(
        ArtifactError, match=r"metadata says k = 3, but the rows hold k in \[3, 19\]"
    ):
        write_table(rows, tmp_path / "bad.parquet", "metrics", k=3)


def test_artifacts_get_the_permissions_of_the_umask(tmp_path):
    rows = pd.DataFrame({"run": [0], "step": [0], "t": [0.0], "k": [3], "mc": [0.0], "md": [1.0]})
    old = os.umask(0o022)
    try:
        path = write_table(rows, tmp_path / "m.parquet", "metrics")
    finally:
        os.umask(old)
    assert stat.S_IMODE(path.stat().st_mode) == 0o644


def test_artifacts_record_their_parameters_and_code(small_run):
    meta = read_metadata(small_run / "results" / "sim" / "mma" / "eight" / "N4.metrics.parquet")
    cfg = TEST_CONFIG
    assert meta["params"]["controller.D"] == cfg["controller"]["D"]
    assert meta["params"]["controller.k_u"] == cfg["controller"]["k_u"]
    assert meta["params"]["n_steps"] == cfg["experiment"]["n_steps"]
    assert meta["params"]["eps"] == cfg["metrics"]["eps"]
    assert meta["seed"] == cfg["seed"] and meta["n"] == 4 and meta["traj"] == "eight"
    assert re.fullmatch(r"[0-9a-f]{40}", meta["git_commit"] or "0" * 40)
    assert meta["code_fingerprint"]
    for name in ("transitions", "gamma", "gmm", "motor", "lattice"):
        params = read_metadata(small_run / "results" / "calibration" / f"{name}.parquet")["params"]
        assert params["controller.D"] == cfg["controller"]["D"], name


def test_the_cli_refuses_transitions_recorded_at_another_D(small_run, tmp_path, capsys):
    from flockpipe.cli import main

    transitions = small_run / "results" / "calibration" / "transitions.parquet"
    out = tmp_path / "m.parquet"
    argv = ["simulate", "mmc-recorded", "--n", "4", "--runs", "1", "--steps", "50"]
    argv += ["--option", f"transitions={transitions}", "--out", str(out)]
    assert main([*argv, "--set", "D=0.5"]) == 2
    err = capsys.readouterr().err
    assert f"{transitions} was made with controller.D = 0.6, but {out} uses" in err
    assert not out.exists()
    assert main(argv) == 0 and out.exists()

"""The workflow itself: lint, formatting, dry run of the paper DAG, a small real run, bad config."""

import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml
from smk_helpers import make_workdir, run_snakemake, small_config

from flockpipe.analysis.costmap import pareto_front
from flockpipe.io import read_metadata, read_table
from flockpipe.registry import MODELS

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = [sys.executable, "-m", "snakemake"]

pytestmark = pytest.mark.workflow


def run(args, cwd=ROOT, check=True):
    proc = subprocess.run(args, cwd=cwd, capture_output=True, text=True)
    if check and proc.returncode != 0:
        raise AssertionError(f"{' '.join(map(str, args))} failed:\n{proc.stdout}\n{proc.stderr}")
    return proc


def test_lint_is_clean():
    out = run([*SNAKEMAKE, "--lint"])
    assert "Congratulations" in out.stdout + out.stderr


def test_ruff_check():
    if shutil.which("ruff") is None:
        pytest.skip("ruff not installed")
    run(["ruff", "check", "src", "tests", "workflow", "benchmarks"])
    run(["ruff", "format", "--check", "src", "tests", "workflow/scripts", "benchmarks"])


def test_snakefmt_check():
    if shutil.which("snakefmt") is None:
        pytest.skip("snakefmt not installed")
    run(["snakefmt", "--check", "."])


# One record of a new uM-A variant (the cell list at every N, kinematics on), as docs/design.md
# shows it, added to a scratch copy of the registry.
VARIANT = """\
    _model("mma-cells", "µM-A (cells)", _ABS, {"kinematics": True, "neighbours": "cells"},
           "mma", "submicro", 1, False, 4, motor=True),
"""


def test_a_variant_of_an_existing_stage_is_one_record(tmp_path):
    """The record alone gives the variant its simulations in `all`, made by its stage's rule
    with the motor table the record asks for, its per-run summary and its Table 3 timing."""
    config = small_config({"mma": {"calibrate": True}})
    work = make_workdir(tmp_path / "wf", config, library="copy")
    (work / "docs").mkdir()
    shutil.copy2(ROOT / "docs" / "why-models-miss.md", work / "docs")  # read by the summary
    registry = work / "src" / "flockpipe" / "registry.py"
    text = registry.read_text()
    anchor = '    _model("submicro", "sub-µM"'
    assert text.count(anchor) == 1
    registry.write_text(text.replace(anchor, VARIANT + anchor))
    proc = run_snakemake(work, "-n", "all", timeout=600)
    jobs = (proc.stdout + proc.stderr).split("\n\n")

    def of(model):
        return {j.split("rule ", 1)[1].split(":")[0]: j for j in jobs if f"model={model}" in j}

    sims = [j for j in jobs if "wildcards: model=mma-cells," in j]
    cases = {
        (t, n) for t in config["trajectory"]["kinds"] for n in config["experiment"]["n_robots"]
    }
    assert len(sims) == len(cases) and all("rule simulate_mma:" in j for j in sims)
    for traj, n in cases:
        (job,) = [j for j in sims if f"results/sim/mma-cells/{traj}/N{n}.metrics.parquet" in j]
        assert "input: results/calibration/motor.parquet" in job
    other = of("mma-cells")
    assert "results/summary/mma-cells.runs.parquet" in other["summarise_runs"]
    assert "results/speedups/mma-cells.parquet" in other["measure_speedups"]
    assert "results/calibration/motor.parquet" in other["measure_speedups"]


@pytest.fixture(scope="module")
def paper_dry_run(tmp_path_factory) -> str:
    """What `snakemake -n all` prints for the paper config in an empty directory."""
    work = tmp_path_factory.mktemp("dry")
    out = run([*SNAKEMAKE, "-n", "all", "--directory", str(work), "-s", str(ROOT / "Snakefile")])
    return out.stdout + out.stderr


def test_dry_run_of_the_full_paper_dag(paper_dry_run):
    text = paper_dry_run
    assert "simulate_mma" in text
    assert "design_run" not in text and "results/design/" not in text  # its own target
    # every N and trajectory of the paper config is in the DAG
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    for n in cfg["experiment"]["n_robots"]:
        assert f"N{n}.metrics.parquet" in text


def test_cost_accuracy_map_is_in_the_dag_of_all(paper_dry_run):
    """`all` makes the cost-accuracy map, after Table 3 and the per-run summaries, and the
    summary reads its table."""
    jobs = paper_dry_run.split("\n\n")
    (job,) = [j for j in jobs if "rule cost_accuracy:" in j]
    (target,) = [j for j in jobs if "rule all:" in j]
    for path in (
        "results/stats/cost_accuracy.parquet",
        "results/tables/cost_accuracy.csv",
        "results/figures/cost_accuracy.png",
        "results/figures/cost_accuracy.svg",
    ):
        assert path in job and path in target
    assert "results/speedups.parquet" in job and "results/summary/mmc-recorded.runs" in job
    (summary,) = [j for j in jobs if "rule summary:" in j]
    assert "results/stats/cost_accuracy.parquet" in summary


def test_small_run_writes_the_cost_accuracy_map(small_run):
    """The map's table holds every model against sub-uM and the uM-A-calibrated ones through
    uM-A, with the model_errors rows' abs_error and a front recomputed as stored."""
    table = read_table(small_run / "results/stats/cost_accuracy.parquet", "cost_accuracy")
    csv = pd.read_csv(small_run / "results/tables/cost_accuracy.csv")
    pd.testing.assert_frame_equal(table, csv, check_dtype=False)
    for ext in ("png", "svg"):
        assert (small_run / f"results/figures/cost_accuracy.{ext}").stat().st_size > 10_000
    cfg = yaml.safe_load((ROOT / "config" / "test.yaml").read_text())
    assert set(table["n"]) == set(cfg["experiment"]["n_robots"])
    assert set(table.loc[table["reference"] == "submicro", "model"]) == set(MODELS)
    through = {"mma", "mmr-gmm", "mmr-lattice", "mmc-recorded", "mmc-geometric", "meanfield"}
    assert set(table.loc[table["reference"] == "mma", "model"]) == through
    assert table["speedup"].gt(0).all() and table["error"].ge(0).all()
    errors = read_table(small_run / "results/stats/model_errors.parquet", "comparison")
    meta = read_metadata(small_run / "results/stats/cost_accuracy.parquet")
    errors = errors[(errors["traj"] == meta["traj"]) & (errors["k"] == meta["k"])]
    keys = ["model", "reference", "n", "metric"]
    both = table.merge(errors[[*keys, "abs_error"]], on=keys)
    assert len(both) == len(errors) and (both["error"] == both["abs_error"]).all()
    for _, group in table.groupby(["n", "metric", "reference"]):
        assert group["on_front"].tolist() == pareto_front(group["speedup"], group["error"]).tolist()
    report = (small_run / "results/summary.md").read_text()
    assert "## Cost-accuracy map (Section 6)" in report
    assert report.index("## Cost-accuracy map") > report.index("## Table 3")


def test_small_real_run_writes_valid_artifacts(small_run):
    cfg = yaml.safe_load((ROOT / "config" / "test.yaml").read_text())
    for n in cfg["experiment"]["n_robots"]:
        path = small_run / f"results/sim/mma/eight/N{n}.metrics.parquet"
        df = read_table(path, "metrics")
        meta = read_metadata(path)
        assert meta["model"] == "mma" and int(meta["n"]) == n
        assert df["run"].nunique() == cfg["experiment"]["repetitions"]["mma"]
        assert df["step"].max() == cfg["experiment"]["n_steps"]
        assert df["md"].between(0, 1).all()
    summary = read_table(small_run / "results/summary/mma.runs.parquet", "summary")
    assert set(summary["n"]) == set(cfg["experiment"]["n_robots"])
    assert "split" in summary.columns  # broken flocks are flagged per run
    report = (small_run / "results/summary.md").read_text()
    assert "## Conclusions" in report
    effect = pd.read_csv(small_run / "results/tables/calibration_effect.csv")
    paper = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    n_cases = len(cfg["experiment"]["n_robots"]) * len(paper["trajectory"]["kinds"])
    assert len(effect) == 2 * n_cases  # M_c and M_d of every N and trajectory
    assert effect[["submicro_mean", "calibrated_mean", "uncalibrated_mean"]].notna().all().all()


def test_design_target_runs_a_tiny_study_end_to_end(small_run):
    """`snakemake -j2 design` after `all` at the test config: the agreement table has its
    columns, one row per cheaper model and scope, values in their ranges; the optimiser's check
    has p-values; the summary section and the figure exist; and `all` has nothing to redo."""
    from conftest import snakemake_on_small_run

    from flockpipe.design.intervals import UNDECIDED
    from flockpipe.design.optimise import CHECK_COLUMNS, CHECK_METRICS
    from flockpipe.design.study import BASE, JUDGED_AGREEMENT_COLUMNS, study_settings

    snakemake_on_small_run(small_run, "-j2", "design")
    paper = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    cfg = yaml.safe_load((ROOT / "config" / "test.yaml").read_text())
    study = {**paper["design"], **cfg["design"]}
    settings = set(study_settings(study["parameters"], paper["controller"]))
    scopes = [p["name"] for p in study["parameters"]] + ["all"]
    table = pd.read_csv(small_run / "results/design/agreement.csv", keep_default_na=False)
    assert list(table.columns) == list(JUDGED_AGREEMENT_COLUMNS)
    assert (table["resamples"] == paper["design"]["resamples"]).all()
    assert table["same_best_fraction"].between(0, 1).all()
    assert set(table["same_best_verdict"]) <= {"same", "different", UNDECIDED}
    expected = {("mma", s) for s in scopes}
    expected |= {("mmr-gmm", "controller.k_u"), ("mmr-gmm", "all")}  # k_nav does not reach it
    assert set(study["models"]) == {"submicro", "mma", "mmr-gmm"}
    assert set(zip(table["model"], table["scope"], strict=True)) == expected
    spatial = table[table["model"] != "mmr-gmm"]
    assert spatial[["spearman_md", "spearman_mc"]].apply(pd.to_numeric).abs().le(1).all().all()
    central = pd.to_numeric(table["spearman_md"], errors="coerce")
    assert central.dropna().abs().le(1).all()
    assert table["settings"].between(2, len(settings)).all()
    assert set(table["best_ref"]) <= settings and set(table["best"]) <= settings | {""}
    assert set(table["same_best"].astype(str)) <= {"True", "False"}
    assert (table["same_best"].astype(str) == "True").eq(table["best"] == table["best_ref"]).all()
    assert (table[["cpu_s", "cpu_s_ref"]] > 0).all().all()
    assert (table.loc[table["model"] != "mmr-gmm", ["range_se", "ref_range_se"]] >= 0).all().all()
    assert (table.loc[table["model"] == "mma", "speedup"] > 1).all()  # uM-A is cheaper
    check = pd.read_csv(small_run / "results/design/check.csv")
    assert list(check.columns) == list(CHECK_COLUMNS)
    assert list(check["metric"]) == list(CHECK_METRICS) and check["p"].between(0, 1).all()
    assert (check["runs"] == cfg["experiment"]["repetitions"]["submicro"]).all()
    evaluations = read_table(small_run / "results/design/optimiser/mma.parquet", "design_optimiser")
    assert evaluations["chosen"].sum() == 1 and evaluations["default"].iloc[0]
    runs = read_table(small_run / "results/design/runs.parquet", "design_study")
    assert BASE in set(runs["setting"]) and runs["md"].between(0, 1).all()
    assert "## Design with the models" in (small_run / "results/design/summary.md").read_text()
    for suffix in ("png", "svg"):
        assert (small_run / f"results/figures/design_response.{suffix}").stat().st_size > 1000
    out = snakemake_on_small_run(small_run, "-n", "all")
    assert "Nothing to be done" in out.stdout + out.stderr


def test_second_run_has_nothing_to_do(small_run):
    out = run(
        [
            *SNAKEMAKE,
            "-j2",
            "all",
            "--configfile",
            str(ROOT / "config" / "test.yaml"),
            "--directory",
            str(small_run),
            "-s",
            str(ROOT / "Snakefile"),
        ]
    )
    assert "Nothing to be done" in out.stdout + out.stderr


@pytest.mark.parametrize(
    "patch, messages",
    [
        (
            {"experiment": {"n_robots": [-4, 10]}},
            ["-4 is less than the minimum of 2", "On instance['experiment']['n_robots'][0]"],
        ),
        (
            {"metrics": {"k": [4]}},
            ["metrics.k = 4 needs N > k, but experiment.n_robots contains N = 4"],
        ),
        (
            {"trajectory": {"kinds": ["circle"]}},
            ["'circle' is not one of ['static', 'eight']", "On instance['trajectory']['kinds'][0]"],
        ),
        (
            {"controller": {"D": "far"}},
            ["'far' is not of type 'number'", "On instance['controller']['D']"],
        ),
    ],
)
def test_bad_config_stops_before_any_job(tmp_path, patch, messages):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(yaml.safe_dump(patch))
    out = run(
        [
            *SNAKEMAKE,
            "-n",
            "all",
            "--configfile",
            str(cfg),
            "--directory",
            str(tmp_path),
            "-s",
            str(ROOT / "Snakefile"),
        ],
        check=False,
    )
    assert out.returncode != 0
    text = out.stdout + out.stderr
    for message in messages:  # the specific error, not a key name the output prints anyway
        assert message in text, f"{message!r} not in\n{text}"
    assert not (tmp_path / "results").exists()


def test_missing_key_is_named(tmp_path):
    full = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    del full["controller"]["k_mig"]
    snake = tmp_path / "wf"
    shutil.copytree(ROOT / "workflow", snake / "workflow")
    # the Snakefile runs the library of its own repository: without src/ it stops before the
    # config is read
    shutil.copytree(ROOT / "src", snake / "src", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "Snakefile", snake / "Snakefile")
    (snake / "config").mkdir()
    (snake / "config" / "config.yaml").write_text(yaml.safe_dump(full))
    out = run(
        [*SNAKEMAKE, "-n", "all", "-s", str(snake / "Snakefile"), "--directory", str(snake)],
        check=False,
    )
    text = out.stdout + out.stderr
    # the validation error itself: the schema dump after it names k_mig in any case
    assert out.returncode != 0 and "'k_mig' is a required property" in text, text
    assert "On instance['controller']" in text

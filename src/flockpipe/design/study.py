"""The design study's settings, its runs through the models, the responses per setting and how
far each cheaper model agrees with the ground truth (docs/design-study.md)."""

from __future__ import annotations

import time
import warnings
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa

from flockpipe.design import intervals
from flockpipe.gain_sweep import centroid_error, groups_at
from flockpipe.io import register_schema, traj_array
from flockpipe.metrics import time_mean
from flockpipe.models.loader import model_function
from flockpipe.registry import GROUND_TRUTH, MODELS, SPATIAL
from flockpipe.registry import model as model_record
from flockpipe.scenario import Scenario

BASE = "config"
"""Tag of the config's own setting (no parameter changed)."""
MIGRATION_KEYS = frozenset({"controller.k_mig", "controller.k_nav"})
"""Gains of the migration term, which uM-R's central robot does not run."""
SCOPE_ALL = "all"
"""Scope of an agreement row over every setting of the study."""

RUN_COLUMNS = {
    "model": pa.string(),
    "setting": pa.string(),
    "run": pa.int32(),
    "k": pa.int16(),
    "mc": pa.float64(),
    "md": pa.float64(),
    "groups_start": pa.float64(),
    "groups": pa.float64(),
    "centroid_error": pa.float64(),
}
"""One model's runs at one setting (:func:`run_setting`): eq. 5 means of M_c [m] and M_d [-]
over k >= k_start; connected groups at the first and the last step; mean distance [m] of the
flock's centroid to p_ref(t) over k >= k_start (NaN on the static trajectory). The cohesion
columns are NaN for uM-R, which simulates one robot."""
register_schema("design_runs", RUN_COLUMNS)

STUDY_COLUMNS = {**RUN_COLUMNS, "parameter": pa.string(), "value": pa.float64()}
"""Every run of the study: :data:`RUN_COLUMNS` and the parameter varied with its value (a run
at the config's setting appears once under each parameter, at that parameter's config value)."""
register_schema("design_study", STUDY_COLUMNS)

RESPONSE_COLUMNS = {
    "model": pa.string(),
    "parameter": pa.string(),
    "value": pa.float64(),
    "setting": pa.string(),
    "runs": pa.int32(),
    "mc_mean": pa.float64(),
    "mc_std": pa.float64(),
    "md_mean": pa.float64(),
    "md_std": pa.float64(),
    "one_group_runs": pa.float64(),
    "one_group_fraction": pa.float64(),
    "groups_mean": pa.float64(),
    "centroid_error_mean": pa.float64(),
    "cpu_s": pa.float64(),
}
"""Per model, parameter and value: means and standard deviations over runs of the eq. 5 means,
runs that are one group at the last step and their fraction (NaN for uM-R), mean groups and
centroid error, and the CPU seconds of the model's simulation at that setting."""
register_schema("design_response", RESPONSE_COLUMNS)


AGREEMENT_COLUMNS = (
    "model", "scope", "settings", "spearman_md", "spearman_mc", "best", "best_ref",
    "same_best", "cpu_s", "cpu_s_ref", "speedup", "range_se", "ref_range_se",
)  # fmt: skip
"""Columns of :func:`agreement`'s table."""
JUDGED_AGREEMENT_COLUMNS = (
    *AGREEMENT_COLUMNS[:8],
    "spearman_md_low", "spearman_md_high", "rho_critical", "ranking",
    "same_best_fraction", "same_best_verdict", "resamples",
    *AGREEMENT_COLUMNS[8:],
)  # fmt: skip
"""Columns of :func:`judged_agreement`'s table (results/design/agreement.csv): the agreement
with its bootstrap intervals and verdicts after ``same_best``."""


# --- settings ------------------------------------------------------------------------------------


def reaches(model: str, parameter: str) -> bool:
    """Whether changing the controller parameter ``parameter`` (``controller.k_u``) changes what
    ``model`` simulates. Every one reaches the spatial models (sub-uM, uM-A); uM-R's central
    robot runs the controller without the migration term (its neighbourhood follows no
    reference), so k_mig and k_nav do not reach it; uM-C and the mean field have no controller.
    """
    record = model_record(model)
    if record.spatial:
        return True
    return record.stage == "mmr" and parameter not in MIGRATION_KEYS


def setting_tag(name: str, value: float) -> str:
    """The name of a setting, ``"controller.k_u=0.4"``: a file name and a label (the value as
    Python writes the float, so that two different values never share a name)."""
    return f"{name}={float(value)!r}"


def study_rows(
    parameters: Sequence[Mapping[str, Any]], controller: Mapping[str, float]
) -> list[tuple[str, float, str]]:
    """(parameter, value, setting tag) of every value of the study, parameter by parameter; a
    value equal to the config's (``controller``, the config section) is the setting
    :data:`BASE`."""
    rows = []
    for entry in parameters:
        name = entry["name"]
        own = float(controller[name.split(".", 1)[1]])
        for value in entry["values"]:
            value = float(value)
            rows.append((name, value, BASE if value == own else setting_tag(name, value)))
    return rows


def study_settings(
    parameters: Sequence[Mapping[str, Any]], controller: Mapping[str, float]
) -> dict[str, dict[str, float]]:
    """{setting tag: the change it makes} of every distinct setting of the study, the config's
    own (:data:`BASE`, ``{}``) once however many parameters list their config value."""
    out: dict[str, dict[str, float]] = {}
    for name, value, tag in study_rows(parameters, controller):
        out.setdefault(tag, {} if tag == BASE else {name: value})
    return out


def model_settings(
    parameters: Sequence[Mapping[str, Any]], controller: Mapping[str, float], models: Sequence[str]
) -> list[tuple[str, str]]:
    """(model, setting tag) of every run set of the study: each model at the settings of the
    parameters that reach it (:func:`reaches`), each setting once."""
    out = []
    for model in models:
        tags = {tag for name, _, tag in study_rows(parameters, controller) if reaches(model, name)}
        out.extend((model, tag) for tag in study_settings(parameters, controller) if tag in tags)
    return out


def with_change(scenario: Scenario, change: Mapping[str, float]) -> Scenario:
    """``scenario`` with the controller parameters of ``change`` (``{"controller.k_u": 0.4}``)."""
    return scenario.with_(**{name.split(".", 1)[1]: value for name, value in change.items()})


# --- runs ----------------------------------------------------------------------------------------


def cohesion_of_runs(poses: np.ndarray, scenario: Scenario) -> pd.DataFrame:
    """Per run: connected groups at the first and the last step (robots linked within the
    sensing range) and the centroid's mean distance [m] to p_ref(t) over k >= k_start (NaN on the
    static trajectory). ``poses``: (runs, steps + 1, N, 3)."""
    link = scenario.sensing.range
    if scenario.trajectory.kind == "eight":
        steps = np.arange(poses.shape[1])
        reference = scenario.trajectory.position(steps * scenario.dt)
        error = centroid_error(poses, reference, scenario.k_start)
    else:
        error = np.full(poses.shape[0], np.nan)
    return pd.DataFrame(
        {
            "run": np.arange(poses.shape[0], dtype=np.int32),
            "groups_start": groups_at(poses, 0, link).astype(float),
            "groups": groups_at(poses, -1, link).astype(float),
            "centroid_error": error,
        }
    )


def run_setting(
    model: str, scenario: Scenario, n_robots: int, runs: int, seed: int, **options: Any
) -> tuple[pd.DataFrame, float]:
    """Runs of ``model`` at ``scenario`` (a setting already applied): one row per run and k of
    :data:`RUN_COLUMNS` (without ``model`` and ``setting``), and the CPU seconds of the
    simulation.

    The model is called through its registry name with its usual arguments (``options``: its
    calibration numbers, sub-uM's physics); spatial models record trajectories, from which the
    cohesion columns come. An untimed call of two steps first loads the model's compiled
    kernels, so that the CPU seconds are those of the runs (trajectory recording included).
    """
    sim = model_function(model)
    extra = {"record_traj": True} if model in SPATIAL else {}
    sim(scenario.with_(n_steps=2), n_robots, 1, seed, **options, **extra)
    start = time.process_time()
    result = sim(scenario, n_robots, runs, seed, **options, **extra)
    cpu_s = time.process_time() - start
    table = time_mean(result.metrics, scenario.k_start)
    if model in SPATIAL:
        table = table.merge(cohesion_of_runs(traj_array(result.traj), scenario), on="run")
    else:
        table = table.assign(groups_start=np.nan, groups=np.nan, centroid_error=np.nan)
    table["run"] = table["run"].astype(np.int32)
    table["k"] = table["k"].astype(np.int16)
    return table, float(cpu_s)


def study_table(
    parts: Sequence[tuple[pd.DataFrame, float]], rows: Sequence[tuple[str, float, str]]
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(every run of the study, the CPU seconds per model and setting) from the run sets'
    tables (:data:`RUN_COLUMNS`) with their CPU seconds, and the study's (parameter, value,
    tag) rows (:func:`study_rows`): each run set under every parameter value whose setting it
    is, where the parameter reaches the model (:func:`reaches`; uM-R's run at the config's
    setting belongs to its K_u curve, not to a k_nav curve it does not have). Parameters come in
    the order of ``rows``, models in the order of ``parts``.
    """
    index = pd.DataFrame(rows, columns=["parameter", "value", "setting"])
    runs = pd.concat([table for table, _ in parts], ignore_index=True)
    cost = pd.DataFrame(
        [(t["model"].iloc[0], t["setting"].iloc[0], cpu) for t, cpu in parts],
        columns=["model", "setting", "cpu_s"],
    )
    study = runs.merge(index, on="setting", how="inner")
    keep = [reaches(m, p) for m, p in zip(study["model"], study["parameter"], strict=True)]
    study = study[keep]
    order = {
        "parameter": {p: i for i, p in enumerate(dict.fromkeys(index["parameter"]))},
        "model": {m: i for i, m in enumerate(dict.fromkeys(runs["model"]))},
    }
    study = study.sort_values(
        ["parameter", "model", "value", "run"],
        key=lambda col: col.map(order[col.name]) if col.name in order else col,
        kind="stable",
    )
    return study[list(STUDY_COLUMNS)].reset_index(drop=True), cost


def response(study: pd.DataFrame, cost: pd.DataFrame) -> pd.DataFrame:
    """Per model, parameter and value of :func:`study_table`'s runs: :data:`RESPONSE_COLUMNS`."""
    g = study.groupby(["model", "parameter", "value", "setting"], sort=False)
    spatial = g["groups"].apply(lambda s: s.notna().all())
    out = pd.DataFrame(
        {
            "runs": g["run"].nunique(),
            "mc_mean": g["mc"].mean(),
            "mc_std": g["mc"].std(ddof=1),
            "md_mean": g["md"].mean(),
            "md_std": g["md"].std(ddof=1),
            "one_group_runs": g["groups"].apply(lambda s: float((s == 1).sum())),
            "groups_mean": g["groups"].mean(),
            "centroid_error_mean": g["centroid_error"].mean(),
        }
    )
    out.loc[~spatial, "one_group_runs"] = np.nan
    out["one_group_fraction"] = out["one_group_runs"] / out["runs"]
    out = out.reset_index().merge(cost, on=["model", "setting"], how="left")
    out["runs"] = out["runs"].astype(np.int32)
    return out[list(RESPONSE_COLUMNS)]


# --- agreement with the ground truth -------------------------------------------------------------


def spearman(a: Sequence[float], b: Sequence[float]) -> float:
    """Spearman's rank correlation of ``a`` and ``b``; NaN with fewer than two pairs or when
    either is constant (no ranking to compare)."""
    from scipy.stats import spearmanr

    x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if x.size < 2 or np.all(x == x[0]) or np.all(y == y[0]):
        return float("nan")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return round(float(spearmanr(x, y).statistic), 12)  # rho = 1 is 1, not 1 - 1e-16


def cohesive(rows: pd.DataFrame, min_one_group: float) -> pd.Series:
    """Per row of a response table: whether the setting is cohesive in that model (at least
    ``min_one_group`` of its runs one group at the last step); True where cohesion is not
    defined (uM-R, one robot)."""
    fraction = rows["one_group_fraction"]
    return fraction.isna() | (fraction >= min_one_group - 1e-12)


def best_setting(rows: pd.DataFrame, min_one_group: float) -> str | None:
    """The tag of the setting with the largest mean M_d among the cohesive ones (the first of
    equals, in the rows' order); None when none is cohesive."""
    eligible = rows[cohesive(rows, min_one_group)]
    if eligible.empty:
        return None
    return str(eligible.loc[eligible["md_mean"].idxmax(), "setting"])


def range_in_standard_errors(rows: pd.DataFrame) -> float:
    """(largest - smallest mean M_d of ``rows``) / their mean standard error std / sqrt(runs):
    how many standard errors apart a model's scores of those settings are; NaN without spread
    over runs."""
    se = float((rows["md_std"] / np.sqrt(rows["runs"])).mean())
    spread = float(rows["md_mean"].max() - rows["md_mean"].min())
    return spread / se if se > 0 else float("nan")


def agreement_pairs(
    response_table: pd.DataFrame, reference: str = GROUND_TRUTH
) -> list[tuple[str, str, pd.DataFrame, pd.DataFrame]]:
    """(model, scope, the model's rows, the reference's rows) of every comparison of
    :func:`agreement`: each cheaper model, in the order of the hierarchy, per parameter and
    over every setting (scope :data:`SCOPE_ALL`), on the settings both ran, wherever that is
    two settings or more (a parameter that does not reach a model, :func:`reaches`, gives it
    none but the config's). The rows are response rows, one per setting, in the same order."""
    scopes = [*dict.fromkeys(response_table["parameter"]), SCOPE_ALL]
    order = {name: (record.level, i) for i, (name, record) in enumerate(MODELS.items())}
    models = sorted(set(response_table["model"]) - {reference}, key=lambda m: order[m])
    out = []
    for model in models:
        for scope in scopes:
            in_scope = response_table[
                response_table["parameter"] == scope if scope != SCOPE_ALL else slice(None)
            ]
            own = in_scope[in_scope["model"] == model].drop_duplicates("setting")
            ref = in_scope[in_scope["model"] == reference].drop_duplicates("setting")
            shared = own["setting"][own["setting"].isin(ref["setting"])]
            if len(shared) < 2:  # the parameter does not reach the model: one setting at most
                continue
            own = own.set_index("setting").loc[shared].reset_index()
            ref = ref.set_index("setting").loc[shared].reset_index()
            out.append((model, scope, own, ref))
    return out


def agreement_scopes(
    response_table: pd.DataFrame, reference: str = GROUND_TRUTH
) -> list[tuple[str, str, list[str]]]:
    """(model, scope, settings) of each row of :func:`agreement`, the settings in its order."""
    return [
        (model, scope, list(own["setting"]))
        for model, scope, own, _ in agreement_pairs(response_table, reference)
    ]


def agreement(
    response_table: pd.DataFrame, min_one_group: float, reference: str = GROUND_TRUTH
) -> pd.DataFrame:
    """Each cheaper model against ``reference`` on the settings both ran
    (:func:`agreement_pairs`), :data:`AGREEMENT_COLUMNS`:

    - ``spearman_md``, ``spearman_mc``: Spearman's rank correlation of the model's mean M_d
      (M_c) per setting with the reference's, in [-1, 1]: 1 ranks the settings as the ground
      truth does, NaN when either is constant;
    - ``best``, ``best_ref``: the setting each would choose, the largest M_d among its cohesive
      settings (:func:`best_setting`; empty when none is), and ``same_best``;
    - ``cpu_s``, ``cpu_s_ref``: CPU seconds of the model's and the reference's simulations of
      those settings, ``speedup`` their ratio;
    - ``range_se``, ``ref_range_se``: the range of the model's (the reference's) mean M_d
      over the settings in units of its mean standard error (std / sqrt(runs)): below about 2,
      that model hardly tells the settings apart, and its ranking of them, its best setting
      included, is mostly noise.

    How sure the rank correlation and the best setting are at these runs is
    :func:`flockpipe.design.intervals.bootstrap_agreement`'s (:func:`judged_agreement`).
    """
    rows = []
    for model, scope, own, ref in agreement_pairs(response_table, reference):
        best = best_setting(own, min_one_group)
        best_ref = best_setting(ref, min_one_group)
        cpu, cpu_ref = own["cpu_s"].sum(), ref["cpu_s"].sum()
        rows.append(
            {
                "model": model,
                "scope": scope,
                "settings": len(own),
                "spearman_md": spearman(own["md_mean"], ref["md_mean"]),
                "spearman_mc": spearman(own["mc_mean"], ref["mc_mean"]),
                "best": best or "",
                "best_ref": best_ref or "",
                "same_best": best is not None and best == best_ref,
                "cpu_s": float(cpu),
                "cpu_s_ref": float(cpu_ref),
                "speedup": float(cpu_ref / cpu) if cpu > 0 else float("nan"),
                "range_se": range_in_standard_errors(own),
                "ref_range_se": range_in_standard_errors(ref),
            }
        )
    return pd.DataFrame(rows, columns=list(AGREEMENT_COLUMNS))


def judged_agreement(
    response_table: pd.DataFrame,
    study: pd.DataFrame,
    min_one_group: float,
    resamples: int,
    alpha: float,
    seed: int,
    reference: str = GROUND_TRUTH,
) -> pd.DataFrame:
    """:func:`agreement` with, per row, the bootstrap intervals and verdicts of
    :func:`flockpipe.design.intervals.bootstrap_agreement` on ``study``'s runs
    (:data:`JUDGED_AGREEMENT_COLUMNS`)."""
    table = agreement(response_table, min_one_group, reference)
    scopes = agreement_scopes(response_table, reference)
    judged = intervals.bootstrap_agreement(
        study, scopes, min_one_group, resamples, alpha, seed, reference
    )
    return table.merge(judged, on=["model", "scope"], how="left")[list(JUDGED_AGREEMENT_COLUMNS)]

"""``results/summary.md``: the tables, the p-values, the model errors and the paper's conclusions.

Each conclusion of Sections 3.2 and 6 is checked against our numbers with an explicit criterion
(stated next to it) and marked *reproduced*, *not reproduced* or *not available* (a model it needs
has not been run). "Matches" means that the difference of the means over runs is within the
tolerance ``tol[metric]`` at every N (eq. 5 means, k = 3, figure-eight trajectory).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from flockpipe.plots import MODEL_LABELS

REPRODUCED = "reproduced"
NOT_REPRODUCED = "not reproduced"
NOT_AVAILABLE = "not available"


@dataclass(frozen=True)
class Inputs:
    """Everything the summary reads; absent parts are empty tables (their models did not run)."""

    errors: pd.DataFrame
    kinematics: pd.DataFrame
    speedups: pd.DataFrame
    sensitivity: pd.DataFrame
    models: Sequence[str]
    alpha: float = 0.05
    tol: Mapping[str, float] | None = None
    traj: str = "eight"
    k: int = 3
    extra_tables: Mapping[str, pd.DataFrame] | None = None

    @property
    def tolerance(self) -> Mapping[str, float]:
        return self.tol or {"mc": 0.05, "md": 0.1}


def _fmt(v) -> str:
    """A cell: floats to 4 significant digits (3 in scientific notation below 1e-3 and from 1e9
    on, thousands separated from 1e4 on), NaN as a dash; integers and text as they are."""
    if isinstance(v, (float, np.floating)):
        if not np.isfinite(v):
            return "–" if np.isnan(v) else str(v)
        if v == 0:
            return "0"
        rounded = float(f"{v:.4g}")
        if abs(rounded) < 1e-3 or abs(rounded) >= 1e9:
            return f"{v:.2e}"
        return f"{rounded:,.0f}" if abs(rounded) >= 1e4 else f"{v:.4g}"
    return str(v)


def markdown_table(df: pd.DataFrame) -> str:
    """A GitHub-flavoured Markdown table of ``df`` (numbers to 4 significant digits)."""
    if df.empty:
        return "_(empty)_\n"
    cols = [str(c) for c in df.columns]
    lines = ["| " + " | ".join(cols) + " |", "|" + "|".join("---" for _ in cols) + "|"]
    for row in df.itertuples(index=False):
        lines.append("| " + " | ".join(_fmt(v).replace("|", "\\|") for v in row) + " |")
    return "\n".join(lines) + "\n"


def _number_or_text(v):
    """A number written as text (as a CSV column mixing numbers and counts such as '68/8420' is
    read) made a number again, so that it is printed to 4 significant digits."""
    if isinstance(v, str):
        try:
            return float(v)
        except ValueError:
            return v
    return v


def _header(name) -> str:
    """A column's header; a blank one (pandas' 'Unnamed: 0' of a CSV's index column, or the
    'index' of an unnamed index) is the row labels: 'quantity'."""
    name = str(name)
    return "quantity" if name.startswith("Unnamed:") or name in ("", "index") else name


def tidy_table(df: pd.DataFrame) -> pd.DataFrame:
    """An extra table (Table 1, Table 2, ...) ready to print: row labels of the index kept as a
    column, every column with a header, and numbers stored as text made numbers."""
    out = df.copy() if isinstance(df.index, pd.RangeIndex) else df.reset_index()
    out.columns = [_header(c) for c in out.columns]
    return out.apply(lambda column: column.map(_number_or_text))


def table3_markdown(speedups: pd.DataFrame) -> str:
    """Table 3 as Markdown: one row per N, each cell 'x ours (paper x theirs)'."""
    if speedups.empty:
        return "_(no speed-ups measured)_\n"
    models = list(dict.fromkeys(speedups["model"]))
    out = pd.DataFrame({"N": sorted(speedups["n"].unique())})
    for m in models:
        sub = speedups[speedups["model"] == m].set_index("n")
        cells = []
        for n in out["N"]:
            if n not in sub.index:
                cells.append("–")
                continue
            ours, paper = sub.loc[n, "speedup"], sub.loc[n, "paper_speedup"]
            cell = f"x {_fmt(float(ours))}"
            if np.isfinite(paper):
                cell += f" (paper x {_fmt(float(paper))})"
            cells.append(cell)
        out[MODEL_LABELS.get(m, m)] = cells
    return markdown_table(out)


def _main(inp: Inputs, model: str, metric: str) -> pd.DataFrame:
    e = inp.errors
    return e[
        (e["model"] == model)
        & (e["metric"] == metric)
        & (e["traj"] == inp.traj)
        & (e["k"] == inp.k)
    ]


def _matches(inp: Inputs, model: str, metrics: Sequence[str]) -> tuple[str, str]:
    parts, ok = [], True
    for metric in metrics:
        rows = _main(inp, model, metric)
        if rows.empty:
            return NOT_AVAILABLE, f"no {model} vs reference comparison on {metric}"
        worst = rows.loc[rows["abs_error"].idxmax()]
        good = bool((rows["abs_error"] <= inp.tolerance[metric]).all())
        ok &= good
        parts.append(
            f"{MODEL_LABELS.get(model, model)} {metric}: max |error| "
            f"{_fmt(worst['abs_error'])} at N = "
            f"{int(worst['n'])} (tolerance {inp.tolerance[metric]}); per N "
            + ", ".join(f"{int(r.n)}: {_fmt(r.error)}" for r in rows.itertuples())
        )
    return (REPRODUCED if ok else NOT_REPRODUCED), "; ".join(parts)


def _all_match(inp: Inputs, checks: Sequence[tuple[str, Sequence[str]]]) -> tuple[str, str]:
    results = [_matches(inp, m, mets) for m, mets in checks]
    if any(s == NOT_AVAILABLE for s, _ in results):
        return NOT_AVAILABLE, "; ".join(t for _, t in results)
    status = REPRODUCED if all(s == REPRODUCED for s, _ in results) else NOT_REPRODUCED
    return status, "; ".join(t for _, t in results)


def _kin_significant(inp: Inputs) -> tuple[str, str]:
    rows = inp.kinematics[(inp.kinematics["metric"] == "mc")]
    if rows.empty:
        return NOT_AVAILABLE, "uM-A with or without kinematics missing"
    ok = bool((rows["p"] < inp.alpha).all())
    text = "p(M_c) per N: " + ", ".join(f"{int(r.n)}: {_fmt(r.p)}" for r in rows.itertuples())
    return (REPRODUCED if ok else NOT_REPRODUCED), f"{text} (alpha = {inp.alpha})"


def _kin_smaller_than_gap(inp: Inputs) -> tuple[str, str]:
    kin = inp.kinematics[inp.kinematics["metric"] == "mc"].set_index("n")["abs_error"]
    gap = _main(inp, "mma", "mc").set_index("n")["abs_error"]
    common = kin.index.intersection(gap.index)
    if common.empty:
        return NOT_AVAILABLE, "needs sub-uM and uM-A with and without kinematics"
    ok = bool((gap[common] > kin[common]).all())
    text = ", ".join(
        f"N={n}: |sub-uM - uM-A| {_fmt(gap[n])} vs |kin - nokin| {_fmt(kin[n])}" for n in common
    )
    return (REPRODUCED if ok else NOT_REPRODUCED), text


def _speed(inp: Inputs, model: str) -> pd.Series:
    s = inp.speedups
    return s[s["model"] == model].set_index("n")["speedup"]


def _speed_claim(models: Sequence[str], test: Callable[..., pd.Series], what: str) -> Callable:
    def check(inp: Inputs) -> tuple[str, str]:
        series = [_speed(inp, m) for m in models]
        if any(s.empty for s in series):
            return NOT_AVAILABLE, f"needs speed-ups of {', '.join(models)}"
        idx = series[0].index
        for s in series[1:]:
            idx = idx.intersection(s.index)
        idx = idx.sort_values()  # by N: claims compare the smallest and the largest flock
        if idx.empty:
            return NOT_AVAILABLE, f"needs speed-ups of {', '.join(models)} at a common N"
        vals = test(*[s[idx] for s in series])
        ok = bool(np.all(vals))
        text = ", ".join(
            f"N={n}: "
            + " / ".join(
                f"{MODEL_LABELS.get(m, m)} x {_fmt(s[n])}"
                for m, s in zip(models, series, strict=True)
            )
            for n in idx
        )
        return (REPRODUCED if ok else NOT_REPRODUCED), f"{what}: {text}"

    return check


def _nokin_cheaper(inp: Inputs) -> tuple[str, str]:
    kin, nokin = _speed(inp, "mma"), _speed(inp, "mma-nokin")
    idx = kin.index.intersection(nokin.index)
    if idx.empty:
        return NOT_AVAILABLE, "needs speed-ups of uM-A with and without kinematics"
    saving = 1.0 - kin[idx] / nokin[idx]
    ok = bool(0.15 <= saving.mean() <= 0.35)
    text = ", ".join(f"N={n}: {100 * saving[n]:.0f} %" for n in idx)
    return (REPRODUCED if ok else NOT_REPRODUCED), (
        f"cost saved without kinematics: {text}; mean {100 * saving.mean():.0f} %"
    )


def _mmr_widest(inp: Inputs) -> tuple[str, str]:
    e = inp.errors[(inp.errors["traj"] == inp.traj) & (inp.errors["k"] == inp.k)]
    if "mmr-gmm" not in set(e["model"]):
        return NOT_AVAILABLE, "uM-R (GMM) missing"
    cases, wins = 0, 0
    for _, g in e.groupby(["n", "metric"]):
        if "mmr-gmm" not in set(g["model"]):
            continue
        stds = dict(zip(g["model"], g["std_model"], strict=True))
        stds.update(dict(zip(g["reference"], g["std_ref"], strict=True)))
        cases += 1
        wins += int(max(stds, key=lambda m: stds[m]) == "mmr-gmm")
    status = REPRODUCED if cases and wins == cases else NOT_REPRODUCED
    return (
        status,
        f"uM-R (GMM) has the largest std over runs in {wins} of {cases} (N, metric) cases",
    )


def _sensitivity(inp: Inputs) -> tuple[str, str]:
    """Growth of |error| from the smallest to the largest k: small for every model but uM-R."""
    s = inp.sensitivity
    if s.empty or "mmr-gmm" not in set(s["model"]):
        return NOT_AVAILABLE, "needs the sensitivity comparisons of uM-R (GMM)"
    parts, ok = [], True
    for metric, gm in s.groupby("metric"):
        growth = {}
        for model, g in gm.groupby("model"):
            g = g.sort_values("k")
            growth[model] = float(g["abs_error"].iloc[-1] - g["abs_error"].iloc[0])
            errs = ", ".join(f"k={int(r.k)}: {_fmt(r.error)}" for r in g.itertuples())
            parts.append(f"{MODEL_LABELS.get(model, model)} {metric}: {errs}")
        others = {m: v for m, v in growth.items() if not m.startswith("mmr")}
        ok &= all(v <= inp.tolerance[metric] for v in others.values())
        if "mmr-gmm" in growth:
            ok &= growth["mmr-gmm"] >= max(growth.values())
    return (REPRODUCED if ok else NOT_REPRODUCED), "; ".join(parts)


def _meanfield(inp: Inputs) -> tuple[str, str]:
    mf, rec = _main(inp, "meanfield", "md"), _main(inp, "mmc-recorded", "md")
    if mf.empty or rec.empty:
        return NOT_AVAILABLE, "needs the mean-field model and uM-C (recorded)"
    a = mf.set_index("n")["mean_model"]
    b = rec.set_index("n")["mean_model"]
    idx = a.index.intersection(b.index)
    diff = (a[idx] - b[idx]).abs()
    ok = bool((diff <= inp.tolerance["md"]).all())
    return (
        REPRODUCED if ok else NOT_REPRODUCED
    ), "|M_d mean field - M_d uM-C| per N: " + ", ".join(f"{n}: {_fmt(diff[n])}" for n in idx)


# (section, claim, criterion, check)
CLAIMS: list[tuple[str, str, str, Callable[[Inputs], tuple[str, str]]]] = [
    (
        "3.2",
        "Modelling kinematics has a statistically significant impact on M_c",
        "Mann-Whitney p < alpha at every N",
        _kin_significant,
    ),
    (
        "3.2",
        "The sub-uM vs uM-A discrepancy is larger than the kinematics difference",
        "|mean sub-uM - mean uM-A| > |mean kin - mean nokin| on M_c at every N",
        _kin_smaller_than_gap,
    ),
    (
        "3.2",
        "Omitting kinematics saves ~25 % of uM-A's computational cost",
        "mean saving 1 - t(nokin)/t(kin), CPU s per run, within 15-35 %",
        _nokin_cheaper,
    ),
    (
        "6",
        "uM-A matches the sub-uM ground truth on both metrics",
        "|error| within tolerance at every N on M_c and M_d",
        lambda inp: _all_match(inp, [("mma", ("mc", "md"))]),
    ),
    (
        "6",
        "Calibrated uM-R and uM-C closely match their calibration baseline uM-A",
        "uM-R (GMM) on M_c and M_d, uM-C (recorded) on M_d, within tolerance at every N",
        lambda inp: _all_match(inp, [("mmr-gmm", ("mc", "md")), ("mmc-recorded", ("md",))]),
    ),
    (
        "4.2.1, 5.2.2, 6",
        "Geometric reasoning gives similar performance to recorded calibration",
        "uM-R (lattice) on M_c and M_d, uM-C (geometric) on M_d, within tolerance at every N",
        lambda inp: _all_match(inp, [("mmr-lattice", ("mc", "md")), ("mmc-geometric", ("md",))]),
    ),
    (
        "6",
        "uM-R has the highest standard deviation (lowest precision)",
        "largest std over runs among all models at every N and metric",
        _mmr_widest,
    ),
    (
        "6",
        "Speed-ups order sub-uM < uM-A < uM-R < uM-C",
        "at every N",
        _speed_claim(
            ["submicro", "mma", "mmr-gmm", "mmc-recorded"],
            lambda a, b, c, d: (a < b) & (b < c) & (c < d),
            "speed-ups",
        ),
    ),
    (
        "6",
        "sub-uM kinematic mode gives a slight computational gain",
        "speed-up of sub-uM (kin) > sub-uM at every N",
        _speed_claim(["submicro", "submicro-kin"], lambda a, b: b > a, "speed-ups"),
    ),
    (
        "6",
        "uM-A is about one order of magnitude faster than sub-uM",
        "speed-up ratio uM-A / sub-uM >= 5 at every N",
        _speed_claim(["submicro", "mma"], lambda a, b: b / a >= 5, "speed-ups"),
    ),
    (
        "6",
        "uM-R's gain over uM-A grows with N",
        "ratio uM-R / uM-A speed-up at the largest N > at the smallest N",
        _speed_claim(
            ["mma", "mmr-gmm"], lambda a, b: (b / a).iloc[-1] > (b / a).iloc[0], "speed-ups"
        ),
    ),
    (
        "6",
        "uM-C reaches speed-ups of thousands (four orders of magnitude over sub-uM)",
        "speed-up of uM-C (recorded) >= 1000 at every N",
        _speed_claim(["mmc-recorded"], lambda a: a >= 1000, "speed-ups"),
    ),
    (
        "6",
        "k in the metric has no significant impact on accuracy, except for uM-R",
        "at the sensitivity N, |error| grows from the smallest to the largest k by at most the "
        "tolerance for every model but uM-R, and most for uM-R (GMM)",
        _sensitivity,
    ),
    (
        "6",
        "A macroscopic (mean-field) version of the linear uM-C follows easily",
        "mean-field M_d within the M_d tolerance of uM-C (recorded) at every N",
        _meanfield,
    ),
]


def conclusions(inp: Inputs) -> pd.DataFrame:
    """Each conclusion of Sections 3.2 and 6 with its criterion, status and numbers behind it."""
    rows = []
    for section, claim, criterion, check in CLAIMS:
        status, evidence = check(inp)
        rows.append(
            {
                "section": section,
                "claim": claim,
                "criterion": criterion,
                "status": status,
                "evidence": evidence,
            }
        )
    return pd.DataFrame(rows)


def _errors_view(errors: pd.DataFrame) -> pd.DataFrame:
    cols = [
        "model",
        "reference",
        "traj",
        "n",
        "k",
        "metric",
        "mean_model",
        "std_model",
        "mean_ref",
        "std_ref",
        "error",
        "rel_error",
        "p",
    ]
    return errors[cols].sort_values(["traj", "metric", "model", "k", "n"])


def build_summary(inp: Inputs) -> str:
    """The Markdown text of results/summary.md."""
    from flockpipe.registry import MODELS

    out = ["# flockpipe: the paper, reproduced (summary)\n"]
    out.append(
        "Baumann & Martinoli (2023). Numbers are eq. 5 means over runs; errors are model minus "
        f"reference; p-values are two-sided Mann-Whitney U tests. Tolerances: M_c "
        f"{inp.tolerance['mc']} m, M_d {inp.tolerance['md']}; alpha = {inp.alpha}.\n"
    )
    out.append("## Models\n")
    out.append(
        markdown_table(
            pd.DataFrame(
                {
                    "model": list(MODELS),
                    "label": [MODEL_LABELS.get(m, m) for m in MODELS],
                    "status": ["available" if m in inp.models else NOT_AVAILABLE for m in MODELS],
                }
            )
        )
    )
    concl = conclusions(inp)
    n_rep = int((concl["status"] == REPRODUCED).sum())
    out.append(f"## Conclusions of the paper ({n_rep} of {len(concl)} reproduced)\n")
    out.append(markdown_table(concl))
    out.append("## Section 3.2: uM-A with vs without kinematics (Mann-Whitney U)\n")
    out.append(
        markdown_table(_errors_view(inp.kinematics))
        if not inp.kinematics.empty
        else f"_{NOT_AVAILABLE}_\n"
    )
    out.append("## Table 3: speed-ups (one run, one thread, JIT excluded)\n")
    out.append(table3_markdown(inp.speedups))
    for name, table in (inp.extra_tables or {}).items():
        out.append(f"## {name}\n")
        out.append(markdown_table(tidy_table(table)))
    sens_n = sorted(inp.sensitivity["n"].unique())
    out.append(
        f"## Section 6: sensitivity to k (N = {', '.join(map(str, sens_n))})\n"
        if not inp.sensitivity.empty
        else "## Section 6: sensitivity to k\n"
    )
    out.append(
        markdown_table(_errors_view(inp.sensitivity))
        if not inp.sensitivity.empty
        else f"_{NOT_AVAILABLE}_\n"
    )
    out.append("## Model errors against their references (every N, metric, trajectory, k)\n")
    out.append(
        markdown_table(_errors_view(inp.errors)) if not inp.errors.empty else f"_{NOT_AVAILABLE}_\n"
    )
    return "\n".join(out)

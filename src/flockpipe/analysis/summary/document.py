"""The Markdown text of ``results/summary.md``: the claims judged at a glance, the tables, and
the evidence of each claim."""

from __future__ import annotations

from collections.abc import Sequence

import pandas as pd

from flockpipe.analysis.markdown import fmt, markdown_table, pct, tidy_table
from flockpipe.analysis.speedups import spread_cells
from flockpipe.analysis.summary.claims import beyond_the_paper, claims
from flockpipe.analysis.summary.inputs import Inputs
from flockpipe.analysis.summary.verdicts import (
    DIFFERS,
    NOT_AVAILABLE,
    NOT_REPRODUCED,
    REPRODUCED,
    VERDICTS,
    Claim,
    Verdict,
)
from flockpipe.registry import MODELS, label

TOLERANCE_SCALES = (0.5, 2.0)  # each verdict is also given at half and at twice the tolerance


def table3_markdown(speedups: pd.DataFrame) -> str:
    """Table 3 as Markdown: one row per N, one column per model headed by its label, each cell
    'x median (lo–hi, r runs; paper x theirs)'
    (:func:`flockpipe.analysis.speedups.spread_cells`)."""
    if speedups.empty:
        return "_(no speed-ups measured)_\n"
    cells = spread_cells(speedups)
    return markdown_table(cells.rename(columns={m: label(m) for m in cells.columns[1:]}))


CLAIM_COLUMNS = (
    "claim",
    "section",
    "verdict",
    "cause",
    "interval",
    "at ½ / 2x tolerance",
    "the paper says",
    "models",
    "direction test",
    "magnitude test",
    "computed cause",
    "evidence",
)
GLANCE_COLUMNS = ("claim", "section", "verdict", "cause", "interval", "at ½ / 2x tolerance")
"""The claims table at a glance; the other columns go to each claim's evidence section."""


def _one_line_cause(inp: Inputs, claim: Claim, v: Verdict) -> str:
    """The cause column: '–' when reproduced; for a miss (differs, not reproduced), the measured
    explanation (docs/why-models-miss.md) where there is one; else the computed cause (an
    undecided verdict names the interval that straddles)."""
    if v.status == REPRODUCED:
        return "–"
    explained = (inp.causes or {}).get(claim.name)
    return explained if explained and v.status in (DIFFERS, NOT_REPRODUCED) else v.cause


def judged(inp: Inputs, claim_list: Sequence[Claim]) -> pd.DataFrame:
    """Each claim of ``claim_list`` with its verdict, its one-line cause, its deciding
    interval(s), its verdicts at half and at twice the tolerance, its criteria, the computed
    cause and the numbers behind it."""
    rows = []
    for c in claim_list:
        v = c.judge(inp)
        at = " / ".join(c.judge(inp.scaled(f)).status for f in TOLERANCE_SCALES)
        quote = " … ".join(f"“{q}”" for q in c.quote)
        models = ", ".join(label(m) for m in c.models)
        rows.append(
            (
                c.name,
                c.section,
                v.status,
                _one_line_cause(inp, c, v),
                v.interval or "–",
                at,
                quote,
                models,
                c.direction,
                c.magnitude,
                v.cause,
                v.evidence,
            )
        )
    return pd.DataFrame(rows, columns=list(CLAIM_COLUMNS))


def conclusions(inp: Inputs) -> pd.DataFrame:
    """The paper's conclusions of Sections 3.2 and 6, judged (:func:`claims`)."""
    return judged(inp, claims())


def _verdict_counts(table: pd.DataFrame) -> str:
    counts = table["verdict"].value_counts()
    return ", ".join(f"{int(counts.get(v, 0))} {v}" for v in VERDICTS if counts.get(v, 0))


def _evidence_sections(table: pd.DataFrame) -> str:
    """One subsection per claim: the sentence, the models, both tests, the computed cause and
    every number behind the verdict."""
    out = []
    for r in table.to_dict("records"):
        out.append(
            f"### {r['claim']} (Section {r['section']}): {r['verdict']}\n\n"
            f"- The paper says: {r['the paper says']}\n- Models: {r['models']}\n"
            f"- Direction test: {r['direction test']}\n"
            f"- Magnitude test: {r['magnitude test']}\n"
            f"- Verdict at half / twice the tolerance: {r['at ½ / 2x tolerance']}\n"
            f"- Computed cause: {r['computed cause']}\n- Evidence: {r['evidence']}\n"
        )
    return "\n".join(out)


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


HOW_JUDGED = (
    "Each conclusion quotes the sentence it tests and is judged on the model variants that "
    "sentence is about, by a direction test and a magnitude test fixed from the paper's text "
    "(docs/conclusions.md): *reproduced* when both hold, *reproduced in direction, magnitude "
    "differs* when only the direction does, *not reproduced* when the direction fails, "
    "*undecided at these runs* when the interval a test rests on straddles its threshold, *not "
    "comparable* when our implementation cannot test the sentence fairly, *not available* when "
    "a model it needs has not run. Intervals are 95 % percentile bootstraps over runs (seeded, "
    "resamples stated above) and, for speed-ups, the spread of repeated timings. 'For most N' "
    "is at more than half of the N compared, undecided ones counted both ways. A cause is the "
    "conclusion of the ablation that explains the miss (docs/why-models-miss.md) where there is "
    "one."
)


DESIGN_POINTER = (
    "## Design with the models\n\n"
    "The controller study through the model hierarchy (which model picks the controller the "
    "ground truth picks, at what cost, and whether an optimum found in uM-A holds in sub-uM) is "
    "the target `design`, not part of `all`, so that this summary never waits for it: "
    "`snakemake -j2 design` writes its section, with the agreement table and the optimiser's "
    "check, to results/design/summary.md (docs/design-study.md).\n"
)
"""The closing section of results/summary.md: where the design study's section is. A pointer
and not the section itself, because `all` does not depend on the design study."""


def build_summary(inp: Inputs) -> str:
    """The Markdown text of results/summary.md: the claims at a glance, then the tables and the
    long evidence of each claim."""
    out = ["# flockpipe: the paper, reproduced (summary)\n"]
    out.append(
        "Baumann & Martinoli (2023). Numbers are eq. 5 means over runs; errors are model minus "
        "reference; p-values are two-sided Mann-Whitney U tests. A match allows a relative "
        f"error of +-{pct(inp.tolerance)} (verdicts at +-{pct(inp.tolerance / 2)} and "
        f"+-{pct(inp.tolerance * 2)} beside); alpha = {fmt(inp.alpha)}; bootstrap: "
        f"{inp.resamples} resamples, seed {inp.seed}.\n"
    )
    if inp.versions:
        out.append(f"{inp.versions}\n")
    concl = conclusions(inp)
    n_rep = int((concl["verdict"] == REPRODUCED).sum())
    out.append(f"## Conclusions of the paper ({n_rep} of {len(concl)} reproduced)\n")
    out.append(f"{HOW_JUDGED} Verdicts: {_verdict_counts(concl)}.\n")
    out.append(markdown_table(concl[list(GLANCE_COLUMNS)]))
    beyond = judged(inp, beyond_the_paper())
    out.append("## Beyond the paper (not counted)\n")
    out.append(
        "Results the paper does not claim, judged the same way; they are not among the "
        "conclusions counted above.\n"
    )
    out.append(markdown_table(beyond[list(GLANCE_COLUMNS)]))
    for title, text in (inp.sections or {}).items():
        out.append(f"## {title}\n")
        out.append(text)
    out.append("## Models\n")
    out.append(
        markdown_table(
            pd.DataFrame(
                {
                    "model": list(MODELS),
                    "label": [label(m) for m in MODELS],
                    "status": ["available" if m in inp.models else NOT_AVAILABLE for m in MODELS],
                }
            )
        )
    )
    out.append("## Section 3.2: uM-A with vs without kinematics (Mann-Whitney U)\n")
    out.append(
        markdown_table(_errors_view(inp.kinematics))
        if not inp.kinematics.empty
        else f"_{NOT_AVAILABLE}_\n"
    )
    out.append("## Table 3: speed-ups (median of repeated runs, one thread, JIT excluded)\n")
    out.append(table3_markdown(inp.speedups))
    if inp.cost_accuracy:
        out.append(inp.cost_accuracy)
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
    out.append("## The evidence of each claim\n")
    out.append(_evidence_sections(concl))
    out.append("### Beyond the paper\n")
    out.append(_evidence_sections(beyond))
    out.append(DESIGN_POINTER)
    return "\n".join(out)

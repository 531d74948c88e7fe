"""``results/summary.md``: the tables, the p-values, the model errors and the paper's conclusions.

Each conclusion of the paper's Sections 3.2 and 6 is a :class:`Claim`: the sentence it tests,
quoted (the paper's math set as text, µM-A for ``$\\mu M-A$``, and [...] where words are left
out), the model variants that sentence is about, and two tests fixed from the paper's text, not
from our numbers:

- direction: does the effect go the way the paper says (faster, significant, larger, following
  the reference over N)?
- magnitude: is it as large as the paper says (~25 %, slight, one or four orders of magnitude,
  within the tolerance)?

Verdicts: *reproduced* (both hold); *reproduced in direction, magnitude differs* (the cause
says by how much); *not reproduced* (the direction fails; the cause says what the numbers show);
*not available* (a model it needs has not been run, or too few N or k for a trend). The cause of
every verdict but *reproduced* is computed from the inputs; where the mechanism is known it is
named after the numbers.

A test "for most N" holds at more than half of the flock sizes compared: the paper does not find
every effect at every N (Table 3: µM-A is 8-18x faster than sub-µM up to N = 40 but 200x at
N = 100; the kinematic mode gains nothing at N = 40 and 100), and each criterion is one the
paper's own evidence passes. Accuracy is judged on the main trajectory at the main k (eq. 5
means over runs): a model matches its reference when the difference of the means is within
``tol[metric]`` at every N, and follows it when its mean moves from the smallest to the largest
N the way the reference's does.

What the paper does not claim (the mean-field model; µM-R (lattice) on M_d, which Figure 13
does not show) is judged the same way under "Beyond the paper" and never counted.
docs/conclusions.md gives the reasons for each criterion.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import pandas as pd
from scipy.stats import f as f_distribution

from flockpipe import uncertainty as unc
from flockpipe.registry import MODELS, label
from flockpipe.speedups import (
    kinematics_saving_interleaved,
    kinematics_saving_of,
    spread_cells,
)
from flockpipe.uncertainty import Decision, Interval

REPRODUCED = "reproduced"
DIFFERS = "reproduced in direction, magnitude differs"
NOT_REPRODUCED = "not reproduced"
UNDECIDED = "undecided at these runs"
NOT_COMPARABLE = "not comparable"
NOT_AVAILABLE = "not available"
VERDICTS = (REPRODUCED, DIFFERS, NOT_REPRODUCED, UNDECIDED, NOT_COMPARABLE, NOT_AVAILABLE)

METRICS = {"mc": "M_c", "md": "M_d"}
# Section 6's models (Figure 14): uM-R and uM-C "calibrated with prior experiments using uM-A".
FIGURE14_RIVALS_OF_MMR = ("submicro", "mma", "mmc-recorded")
# The models of Table 3 besides uM-C (the one it puts fastest).
TABLE3_RIVALS_OF_MMC = ("submicro", "submicro-kin", "mma", "mmr-gmm")
# Figure 15's models that "no significant impact" is said of (uM-R (GMM) is the exception).
FIGURE15_UNAFFECTED = ("mma", "mmc-recorded")

SAVING_WITHOUT_KINEMATICS = (0.15, 0.35)  # "~25%": 25 % give or take 10 points
HIGH_SPEEDUP = 10.0  # "a high amount of speedup": one order of magnitude over real time
MMR_GAIN_GROWTH = 10**0.5  # "an even more significant impact for larger numbers": half an order
TOLERANCE_SCALES = (0.5, 2.0)  # each verdict is also given at half and at twice the tolerance


def orders_of_magnitude(orders: int) -> tuple[float, float]:
    """The speed-ups (or ratios) that round to ``orders`` orders of magnitude: [10^(o - 1/2),
    10^(o + 1/2)). The paper's Table 3 is "an indicator of the order of magnitude"."""
    return 10 ** (orders - 0.5), 10 ** (orders + 0.5)


@dataclass(frozen=True)
class Inputs:
    """Everything the summary reads; absent parts are empty tables (their models did not run).

    ``runs`` holds the per-run eq. 5 means of every model (columns model, traj, n, run, k, mc,
    md: the ``summary`` artifacts): every interval over runs is a bootstrap of these.
    ``speedups`` holds Table 3 with the median speed-up of repeated timings and their spread
    (columns speedup, speedup_lo, speedup_hi; without the spread no interval, so a speed claim
    is undecided). ``tolerance`` is the relative error a match allows (|model - reference| /
    |reference|, every match claim alike); ``seed`` and ``resamples`` fix every bootstrap.
    """

    errors: pd.DataFrame
    kinematics: pd.DataFrame
    speedups: pd.DataFrame
    sensitivity: pd.DataFrame
    models: Sequence[str]
    runs: pd.DataFrame = field(default_factory=pd.DataFrame)
    alpha: float = 0.05
    tolerance: float = 0.2
    seed: int = 2023
    resamples: int = 2000
    traj: str = "eight"
    k: int = 3
    extra_tables: Mapping[str, pd.DataFrame] | None = None
    cost_accuracy: str | None = None
    """The cost-accuracy map's section (Markdown, flockpipe.costmap.summary_section), printed
    after Table 3; None leaves it out."""
    paper_claims: pd.DataFrame = field(default_factory=pd.DataFrame)
    """Table 1's two claims per transition as (point, lo, hi, threshold) (the ``paper_claims``
    artifact of rule compare_paper, flockpipe.paper_compare.table1_claims)."""
    sections: Mapping[str, str] | None = None
    """Further Markdown sections by title (the paper's numbers beside ours, split time),
    printed after the claims table and the results beyond the paper."""
    causes: Mapping[str, str] | None = None
    """Per claim name, the one-line conclusion of the ablation that explains its miss
    (docs/why-models-miss.md), quoted in the cause column."""
    kinematics_timing: pd.DataFrame = field(default_factory=pd.DataFrame)
    """uM-A with and without kinematics timed in alternating batches in one job (the
    ``kinematics_timing`` artifact of rule kinematics_cost); empty: the saving is judged from
    Table 3's separate timings."""

    def scaled(self, factor: float) -> Inputs:
        """The same inputs judged at ``factor`` times the tolerance."""
        return replace(self, tolerance=self.tolerance * factor)


# --- numbers and tables ----------------------------------------------------------------------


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


def _pct(fraction: float) -> str:
    """A fraction as a percentage to 3 significant digits: 0.2512 -> '25.1 %'; NaN -> '–'."""
    return f"{100 * fraction:.3g} %" if np.isfinite(fraction) else "–"


def _times(ratio: float) -> str:
    """A ratio to 3 significant digits: 19.67 -> '19.7x', 1000.4 -> '1000x'."""
    return f"{_fmt(float(f'{ratio:.3g}'))}x"


def _ratio(a: float, b: float) -> float:
    """a / b, infinite where b is 0 (and a is not)."""
    a, b = float(a), float(b)
    if b == 0:
        return float("nan") if a == 0 else float("inf") * np.sign(a)
    return a / b


def _x(speedup: float) -> str:
    """A speed-up as Table 3 writes it: 'x 217.5'."""
    return f"x {_fmt(float(speedup))}"


def _span(values: pd.Series, fmt: Callable[[float], str] = _times) -> str:
    """The range of ``values``, formatted: '19.7x' when they are one value, else '8.7x to 9.7x'."""
    lo, hi = fmt(float(values.min())), fmt(float(values.max()))
    return lo if lo == hi else f"{lo} to {hi}"


def _per_n(values: pd.Series, fmt: Callable[[float], str] = _fmt) -> str:
    """'N = 4: a, N = 10: b' of a series indexed by N."""
    return ", ".join(f"N = {n}: {fmt(float(v))}" for n, v in values.items())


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


def nested(markdown: str) -> str:
    """A Markdown document (or section) made a section of the summary: its title (a leading
    '# ' or '## ' line, which the summary's own heading replaces) dropped, and every other
    heading one level deeper ('## ' -> '### ')."""
    lines = markdown.splitlines()
    if lines and (lines[0].startswith("# ") or lines[0].startswith("## ")):
        lines = lines[1:]
    return "\n".join("#" + line if line.startswith("#") else line for line in lines) + "\n"


def table3_markdown(speedups: pd.DataFrame) -> str:
    """Table 3 as Markdown: one row per N, one column per model headed by its label, each cell
    'x median (lo–hi, r runs; paper x theirs)' (:func:`flockpipe.speedups.spread_cells`)."""
    if speedups.empty:
        return "_(no speed-ups measured)_\n"
    cells = spread_cells(speedups)
    return markdown_table(cells.rename(columns={m: label(m) for m in cells.columns[1:]}))


# --- claims, findings and verdicts -----------------------------------------------------------


class Missing(Exception):
    """A claim cannot be judged: what it needs is absent (the message says what)."""


@dataclass(frozen=True)
class Finding:
    """One test of a claim on our numbers: whether it holds (True), fails (False) or is
    undecided at these runs (None: an interval straddles its threshold), the numbers it read,
    the deciding interval(s) in short, and the measured cause for when it does not hold."""

    holds: Decision
    evidence: str
    cause: str = ""
    interval: str = ""


def _all_of(findings: Iterable[Finding]) -> Finding:
    """Several findings as one: it holds when each does, fails when one fails, else is
    undecided; the causes are those of the findings that do not hold."""
    fs = list(findings)
    return Finding(
        unc.all_of(f.holds for f in fs),
        "; ".join(f.evidence for f in fs),
        "; ".join(f.cause for f in fs if f.holds is not True),
        "; ".join(f.interval for f in fs if f.interval),
    )


def _most(flags: Iterable[Decision]) -> Decision:
    """More than half hold ("for most N"), counting undecided ones both ways
    (:func:`flockpipe.uncertainty.most`): the paper does not find every effect at every N."""
    return unc.most(flags)


def _count(flags: Sequence[Decision]) -> str:
    """'3 hold, 1 fails, 1 undecided of 5'."""
    held = sum(f is True for f in flags)
    failed = sum(f is False for f in flags)
    return f"{held} hold, {failed} fail, {len(flags) - held - failed} undecided of {len(flags)}"


Measure = Callable[["Inputs"], tuple[Finding, Finding]]


@dataclass(frozen=True)
class Verdict:
    """A claim judged: its status, the measured cause (a dash when reproduced), the numbers,
    and the deciding interval(s) in short."""

    status: str
    cause: str
    evidence: str
    interval: str = ""


@dataclass(frozen=True)
class Claim:
    """A conclusion of the paper: where it stands, the sentence(s) it tests, the models that
    sentence is about, the criteria of its direction and magnitude tests, and ``measure``, which
    runs both tests on the inputs (raising :class:`Missing` when it cannot). A claim our
    implementation cannot judge fairly has ``not_comparable``, the reason, and no measure."""

    name: str
    section: str
    quote: tuple[str, ...]
    models: tuple[str, ...]
    direction: str
    magnitude: str
    measure: Measure | None
    not_comparable: str = ""

    def judge(self, inp: Inputs) -> Verdict:
        """The direction decides reproduced or not; the magnitude, whether it differs; an
        undecided test makes the verdict undecided at these runs."""
        if self.not_comparable:
            return Verdict(NOT_COMPARABLE, self.not_comparable, "–")
        try:
            direction, magnitude = self.measure(inp)
        except Missing as missing:
            return Verdict(NOT_AVAILABLE, str(missing), "–")
        evidence = f"direction: {direction.evidence}; magnitude: {magnitude.evidence}"
        if direction.holds is False:
            return Verdict(NOT_REPRODUCED, direction.cause, evidence, direction.interval)
        if direction.holds is None:
            return Verdict(
                UNDECIDED, f"direction undecided: {direction.cause}", evidence, direction.interval
            )
        if magnitude.holds is False:
            return Verdict(DIFFERS, magnitude.cause, evidence, magnitude.interval)
        if magnitude.holds is None:
            return Verdict(
                UNDECIDED, f"magnitude undecided: {magnitude.cause}", evidence, magnitude.interval
            )
        return Verdict(REPRODUCED, "–", evidence, magnitude.interval or direction.interval)


# --- reading the inputs ----------------------------------------------------------------------


def _main(inp: Inputs, table: pd.DataFrame) -> pd.DataFrame:
    """The rows of ``table`` on the main trajectory at the main k."""
    return table[(table["traj"] == inp.traj) & (table["k"] == inp.k)]


def _by_n(rows: pd.DataFrame, column: str) -> pd.Series:
    return rows.drop_duplicates("n").set_index("n")[column].astype(float).sort_index()


def _run_values(
    inp: Inputs, model: str, metric: str, k: int | None = None
) -> dict[int, np.ndarray]:
    """Per N, the per-run eq. 5 means of ``model`` on ``metric`` (main trajectory, at ``k`` or
    the main k), NaN dropped; raises :class:`Missing` where the model has none."""
    r = inp.runs
    if r.empty or model not in set(r["model"]):
        raise Missing(f"no per-run {label(model)} results on {METRICS[metric]}")
    rows = r[(r["model"] == model) & (r["traj"] == inp.traj) & (r["k"] == (k or inp.k))]
    out = {}
    for n, g in rows.groupby("n"):
        v = g[metric].to_numpy(dtype=float)
        v = v[np.isfinite(v)]
        if v.size:
            out[int(n)] = v
    if not out:
        raise Missing(
            f"no per-run {label(model)} results on {METRICS[metric]} ({inp.traj}, k = {k or inp.k})"
        )
    return dict(sorted(out.items()))


@dataclass(frozen=True)
class Pair:
    """``model`` and ``reference`` on ``metric`` at their common N: the means over runs (``a``,
    ``b``, Series indexed by N) and the per-run values behind them (``runs_a``, ``runs_b``)."""

    model: str
    reference: str
    metric: str
    a: pd.Series
    b: pd.Series
    runs_a: Mapping[int, np.ndarray]
    runs_b: Mapping[int, np.ndarray]


def _pair(inp: Inputs, model: str, reference: str, metric: str, k: int | None = None) -> Pair:
    ra, rb = _run_values(inp, model, metric, k), _run_values(inp, reference, metric, k)
    common = sorted(set(ra) & set(rb))
    if not common:
        raise Missing(f"no N with both {label(model)} and {label(reference)}")
    ra = {n: ra[n] for n in common}
    rb = {n: rb[n] for n in common}

    def means(r):
        return pd.Series({n: float(v.mean()) for n, v in r.items()}, dtype=float)

    return Pair(model, reference, metric, means(ra), means(rb), ra, rb)


def _every(get: Callable, items: Iterable) -> list:
    """``get`` of each item; where some are missing, one :class:`Missing` that names them all."""
    got, missing = [], []
    for item in items:
        try:
            got.append(get(item))
        except Missing as m:
            missing.append(str(m))
    if missing:
        raise Missing("; ".join(missing))
    return got


def _two_n(values: pd.Series, what: str) -> tuple[int, int]:
    """The smallest and the largest N of ``values``: a trend over N needs two of them."""
    if len(values) < 2:
        raise Missing(f"needs {what} at two N at least")
    return int(values.index[0]), int(values.index[-1])


def _against_paper(inp: Inputs, model: str, ns: Iterable[int]) -> str:
    """How fast our ``model`` runs against the paper's Table 3 at ``ns`` ('' without a figure)."""
    s = inp.speedups
    rows = s[s["model"] == model].drop_duplicates("n").set_index("n")
    rows = rows.loc[rows.index.intersection(list(ns))]
    rows = rows[np.isfinite(rows["paper_speedup"].astype(float))]
    if rows.empty:
        return ""
    ratio = rows["speedup"] / rows["paper_speedup"]
    return f"our {label(model)} runs {_span(ratio)} as fast as the paper's (Table 3)"


def _with_paper(cause: str, *comparisons: str) -> str:
    """``cause``, followed by whichever comparisons with the paper's Table 3 there are."""
    known = [c for c in comparisons if c]
    return f"{cause}; {', '.join(known)}" if known else cause


# --- accuracy: a model against its reference over N ------------------------------------------


def _flat(inp: Inputs, reference: pd.Series) -> bool:
    """The reference moves over N by no more than the tolerance of its mean: no direction to
    follow."""
    scale = float(np.abs(reference).mean())
    return float(reference.max() - reference.min()) <= inp.tolerance * scale


def _follows(inp: Inputs, p: Pair) -> Finding:
    """Direction of a match: over every N, the model's means rank as its reference's do,
    Spearman's rho > 0 with its bootstrap interval over runs above 0 (a reference that moves
    over N by no more than the tolerance of its mean gives no direction to follow)."""
    _two_n(p.a, f"{label(p.model)} and {label(p.reference)}")
    m = METRICS[p.metric]
    ns = list(p.a.index)
    series = (
        f"{m} over N = {', '.join(map(str, ns))}: {label(p.model)} "
        f"{' -> '.join(_fmt(v) for v in p.a)}, {label(p.reference)} "
        f"{' -> '.join(_fmt(v) for v in p.b)}"
    )
    if _flat(inp, p.b):
        return Finding(True, f"{series}; {label(p.reference)} flat within the tolerance")
    rho = unc.rank_correlation_of_means(
        [p.runs_a[n] for n in ns], [p.runs_b[n] for n in ns], seed=inp.seed, resamples=inp.resamples
    )
    holds = rho.above(0.0)
    interval = f"rho({label(p.model)}, {label(p.reference)}; {m}) {rho}"
    cause = (
        f"{label(p.model)}'s {m} does not rank over N as {label(p.reference)}'s "
        f"(Spearman rho {rho}, 95 % bootstrap over runs)"
    )
    return Finding(holds, f"{series}; Spearman rho {rho}", cause, interval)


def _within(inp: Inputs, p: Pair) -> Finding:
    """Magnitude of a match: the relative error (model - reference) / |reference| within
    +-tolerance at every N, each N's bootstrap interval over runs inside the band."""
    tol = inp.tolerance
    m = METRICS[p.metric]
    rel = {
        n: unc.relative_difference(
            p.runs_a[n], p.runs_b[n], seed=inp.seed + n, resamples=inp.resamples
        )
        for n in p.a.index
    }
    decisions = {n: r.within(-tol, tol) for n, r in rel.items()}
    evidence = (
        f"({label(p.model)} - {label(p.reference)}) / {label(p.reference)} on {m}: "
        + ", ".join(f"N = {n}: {r}" for n, r in rel.items())
        + f" (tolerance +-{_pct(tol)})"
    )
    off = [n for n, d in decisions.items() if d is not True]
    cause = (
        f"{label(p.model)} vs {label(p.reference)} on {m} (tolerance +-{_pct(tol)}): "
        + ", ".join(
            f"N = {n} {'misses' if decisions[n] is False else 'undecided'} by "
            f"{_pct(rel[n].point)} [{_pct(rel[n].lo)}, {_pct(rel[n].hi)}] "
            f"({_fmt(p.a[n])} vs {_fmt(p.b[n])})"
            for n in off
        )
    )
    interval = ", ".join(
        f"{label(p.model)} {m} N = {n}: {_pct(rel[n].point)} [{_pct(rel[n].lo)}, {_pct(rel[n].hi)}]"
        for n in (off or [max(rel, key=lambda n: abs(rel[n].point))])
    )
    return Finding(unc.all_of(decisions.values()), evidence, cause, interval)


def _accuracy(pairs: Sequence[tuple[str, str, str]]) -> Measure:
    """A match claim on (model, reference, metric) ``pairs``: each pair follows and is within."""

    def measure(inp: Inputs) -> tuple[Finding, Finding]:
        compared = _every(lambda pair: _pair(inp, *pair), pairs)
        return (
            _all_of(_follows(inp, p) for p in compared),
            _all_of(_within(inp, p) for p in compared),
        )

    return measure


# --- Section 3.2: kinematics -----------------------------------------------------------------


def _significant(inp: Inputs, kin: pd.DataFrame) -> Finding:
    """Direction: the Mann-Whitney test tells with from without kinematics (p < alpha) at one N
    at least (the paper concludes 'significant' from its p-values at five N)."""
    significant = kin["p"] < inp.alpha
    spread = np.sqrt((kin["std_model"] ** 2 + kin["std_ref"] ** 2) / 2)
    evidence = (
        f"p(M_c) < {_fmt(inp.alpha)} at {int(significant.sum())} of {len(kin)} N: "
        f"{_per_n(kin['p'])}"
    )
    per_n = ", ".join(
        f"N = {r.Index}: p = {_fmt(r.p)}, no kin - kin {_fmt(r.error)} m = "
        f"{_fmt(_ratio(r.error, s))} std over runs ({r.n_model} and {r.n_ref} runs)"
        for r, s in zip(kin.itertuples(), spread, strict=True)
    )
    cause = f"µM-A with and without kinematics do not differ significantly on M_c at any N: {per_n}"
    return Finding(bool(significant.any()), evidence, cause)


def _smaller_than_gap(inp: Inputs, kin: Pair, gap: Pair) -> Finding:
    """Magnitude: the kinematics change M_c less than µM-A misses sub-µM, for most N:
    |µM-A - sub-µM| - |µM-A (no kin) - µM-A| > 0, its bootstrap interval over runs above 0."""
    common = [n for n in kin.a.index if n in gap.a.index]
    if not common:
        raise Missing("needs µM-A with and without kinematics and sub-µM at a common N")
    wider = {
        n: unc.abs_gap_difference(
            (kin.runs_a[n], kin.runs_b[n]),
            (gap.runs_a[n], gap.runs_b[n]),
            seed=inp.seed + n,
            resamples=inp.resamples,
        )
        for n in common
    }
    flags = [w.above(0.0) for w in wider.values()]
    per_n = ", ".join(
        f"N = {n}: {_fmt(abs(kin.a[n] - kin.b[n]))} vs {_fmt(abs(gap.a[n] - gap.b[n]))}, "
        f"difference {w}"
        for n, w in wider.items()
    )
    evidence = (
        f"|µM-A (no kin) - µM-A| vs |µM-A - sub-µM| on M_c, m (|gap| - |kinematics|, 95 % "
        f"bootstrap): {per_n}; {_count(flags)}"
    )
    cause = (
        "the kinematics change M_c by no less than µM-A misses sub-µM at "
        + ", ".join(f"N = {n}" for n, f in zip(common, flags, strict=True) if f is not True)
        + f" ({_count(flags)})"
    )
    interval = ", ".join(f"N = {n}: {w}" for n, w in wider.items())
    return Finding(_most(flags), evidence, cause, interval)


def _kinematics(inp: Inputs) -> tuple[Finding, Finding]:
    k = _main(inp, inp.kinematics)
    k = k[k["metric"] == "mc"].drop_duplicates("n").set_index("n").sort_index()
    if k.empty:
        raise Missing("needs µM-A with and without kinematics")
    return _significant(inp, k), _smaller_than_gap(
        inp, _pair(inp, "mma-nokin", "mma", "mc"), _pair(inp, "mma", "submicro", "mc")
    )


def _speed(inp: Inputs, model: str) -> pd.DataFrame:
    """Per N, the median speed-up of ``model``'s repeated timings and its spread (columns
    speedup, lo, hi); NaN spread where the timings were not repeated."""
    rows = inp.speedups[inp.speedups["model"] == model]
    if rows.empty:
        raise Missing(f"needs the speed-ups of {label(model)}")
    rows = rows.drop_duplicates("n").set_index("n").sort_index()
    nan = pd.Series(np.nan, index=rows.index)
    return pd.DataFrame(
        {
            "speedup": rows["speedup"].astype(float),
            "lo": rows["speedup_lo"].astype(float) if "speedup_lo" in rows else nan,
            "hi": rows["speedup_hi"].astype(float) if "speedup_hi" in rows else nan,
        }
    )


def _speed_ratios(inp: Inputs, fast: str, slow: str) -> dict[int, Interval]:
    """Per common N, speed-up(fast) / speed-up(slow): the ratio of the medians and the extreme
    range of the two spreads (:func:`flockpipe.uncertainty.ratio_of_spreads`)."""
    a, b = _speed(inp, fast), _speed(inp, slow)
    common = a.index.intersection(b.index).sort_values()
    if common.empty:
        raise Missing(f"needs the speed-ups of {label(fast)} and {label(slow)} at a common N")
    return {int(n): unc.ratio_of_spreads(tuple(a.loc[n]), tuple(b.loc[n])) for n in common}


def _has_batches(timing: pd.DataFrame, models: Sequence[str]) -> bool:
    """Whether an interleaved timing table holds at least two batches of each of ``models``
    at a common N."""
    if timing.empty or "cpu_s" not in timing:
        return False
    counts = timing.groupby(["n", "model"]).size().unstack("model")
    return set(models) <= set(counts.columns) and bool((counts[list(models)] >= 2).all(1).any())


def _has_repeats(speedups: pd.DataFrame, models: Sequence[str]) -> bool:
    """Whether every row of ``models`` keeps the CPU seconds of each timed run."""
    if "cpu_repeats_s" not in speedups:
        return False
    rows = speedups[speedups["model"].isin(models)]
    return set(rows["model"]) == set(models) and all(
        np.ndim(t) == 1 and len(t) > 0 for t in rows["cpu_repeats_s"]
    )


def _saving(inp: Inputs) -> tuple[Finding, Finding]:
    """Cost saved by omitting the kinematics, 1 - t(no kin) / t(kin), per N and its mean over
    N, each with its percentile bootstrap interval (:func:`flockpipe.speedups.kinematics_saving`):
    over the alternating batches of one job where rule kinematics_cost ran (drift of the
    machine between jobs falls on both models alike), else over the repeats of Table 3's
    separate jobs; without either (a table of single timings), the spread of the medians by
    their extremes."""
    boot = {"n_resamples": inp.resamples, "seed": inp.seed}
    if _has_batches(inp.kinematics_timing, ("mma", "mma-nokin")):
        per_n_table, mean_t = kinematics_saving_interleaved(inp.kinematics_timing, **boot)
        how = "one job, alternating batches: median of the batches [95 % bootstrap over batches]"
    elif _has_repeats(inp.speedups, ("mma", "mma-nokin")):
        per_n_table, mean_t = kinematics_saving_of(inp.speedups, **boot)
        how = "median of the repeats [95 % bootstrap over repeats]"
    else:
        per_n_table = None
    if per_n_table is not None:
        saving = {
            int(r.n): Interval(r.saving, r.saving_lo, r.saving_hi) for r in per_n_table.itertuples()
        }
        mean = Interval(*mean_t)
    else:
        ratios = _speed_ratios(inp, "mma", "mma-nokin")
        saving = {n: Interval(1 - r.point, 1 - r.hi, 1 - r.lo) for n, r in ratios.items()}
        mean = Interval(
            float(np.mean([v.point for v in saving.values()])),
            float(np.mean([v.lo for v in saving.values()])),
            float(np.mean([v.hi for v in saving.values()])),
        )
        how = "median [timing spread]"
    if not saving:
        raise Missing("needs the speed-ups of µM-A and µM-A (no kin) at a common N")
    per_n = ", ".join(f"N = {n}: {_pct_interval(v)}" for n, v in saving.items())
    interval = f"mean saving {_pct_interval(mean)}"
    direction = Finding(
        mean.above(0.0),
        f"cost saved without kinematics, 1 - t(no kin)/t(kin), {how}: {per_n}; mean "
        f"{_pct_interval(mean)}",
        f"omitting kinematics does not make µM-A cheaper on average: {interval}",
        interval,
    )
    low, high = SAVING_WITHOUT_KINEMATICS
    magnitude = Finding(
        mean.within(low, high),
        f"mean {_pct_interval(mean)} against {_pct(low)}-{_pct(high)}",
        f"omitting kinematics saves {_pct_interval(mean)} on average, against the paper's ~25 % "
        f"({_pct(low)}-{_pct(high)})",
        interval,
    )
    return direction, magnitude


def _pct_interval(v: Interval) -> str:
    return f"{_pct(v.point)} [{_pct(v.lo)}, {_pct(v.hi)}]"


# --- Section 6: precision (standard deviations over runs) ------------------------------------


def _log_std_ratio(x, y, axis):
    """log(std(x) / std(y)) over runs (> 0 when x spreads more)."""
    return np.log(x.std(axis, ddof=1)) - np.log(y.std(axis, ddof=1))


def _precision(inp: Inputs) -> tuple[Finding, Finding]:
    """µM-R (GMM)'s spread over runs against one robot of each spatial rival of Figure 14.

    Eq. 14 scores µM-R's one central robot; the rivals' per-run values average N robots and
    spread less for that alone. So µM-R is compared with the same score of one robot of sub-µM
    and of µM-A (columns mc_robot, md_robot of the per-run summaries; µM-C has no robot to score):
    what is left is the randomisation of its neighbourhood, the cause the paper names.
    Direction: the std ratio's bootstrap interval above 1 against the widest rival, in most
    (N, metric) cases; magnitude ('significant'): a one-sided F-test p < alpha there.
    """
    rivals = [m for m in FIGURE14_RIVALS_OF_MMR if m in ("submicro", "mma")]
    direction_flags, magnitude_flags, shown = [], [], []
    for metric, m in METRICS.items():
        own = _run_values(inp, "mmr-gmm", metric)
        their = {}
        for r in rivals:
            try:
                their[r] = _run_values(inp, r, f"{metric}_robot")
            except (Missing, KeyError):
                continue
        for n, x in own.items():
            there = {r: v[n] for r, v in their.items() if n in v and v[n].size > 1}
            if not there or x.size < 2:
                continue
            widest = max(there, key=lambda r: float(np.std(there[r], ddof=1)))
            y = there[widest]
            ratio = unc.bootstrap_interval(
                (x, y), _log_std_ratio, seed=inp.seed + n, resamples=inp.resamples
            ).map(np.exp)
            f = (np.std(x, ddof=1) / np.std(y, ddof=1)) ** 2 if np.std(y) > 0 else np.inf
            p_f = float(f_distribution.sf(f, x.size - 1, y.size - 1))
            direction_flags.append(ratio.above(1.0))
            magnitude_flags.append(p_f < inp.alpha)
            shown.append(
                f"N = {n} {m}: std µM-R (GMM) {_fmt(float(np.std(x, ddof=1)))} / one robot of "
                f"{label(widest)} {_fmt(float(np.std(y, ddof=1)))} = {ratio}, "
                f"F-test p = {_fmt(p_f)}"
            )
    if not shown:
        raise Missing("needs µM-R (GMM) and one robot of sub-µM or µM-A (mc_robot, md_robot)")
    text = "; ".join(shown)
    direction = Finding(
        _most(direction_flags),
        f"{text}; wider: {_count(direction_flags)}",
        f"µM-R (GMM) does not spread more than one robot of its rivals in most cases "
        f"({_count(direction_flags)})",
        text,
    )
    magnitude = Finding(
        _most(magnitude_flags),
        f"F-test p < {_fmt(inp.alpha)}: {_count(magnitude_flags)}",
        f"µM-R (GMM)'s variance is not significantly above one robot's in most cases "
        f"({_count(magnitude_flags)})",
        text,
    )
    return direction, magnitude


# --- Section 6: sensitivity to k -------------------------------------------------------------


def _growth_stat(*samples, axis):
    """|relative error| at the largest k minus at the smallest, of (model k0, reference k0,
    model k1, reference k1) samples; with eight samples, the first growth minus the second."""

    def growth(m0, r0, m1, r1):
        e0 = np.abs((m0.mean(axis) - r0.mean(axis)) / np.abs(r0.mean(axis)))
        e1 = np.abs((m1.mean(axis) - r1.mean(axis)) / np.abs(r1.mean(axis)))
        return e1 - e0

    if len(samples) == 4:
        return growth(*samples)
    return growth(*samples[:4]) - growth(*samples[4:])


def _sensitivity_cases(inp: Inputs) -> dict[str, dict[str, list[np.ndarray]]]:
    """Per (N, metric) case of Figure 15, per model of it that ran: the per-run values
    (model at the smallest k, its reference there, model at the largest k, reference there)."""
    s = inp.sensitivity
    s = s[(s["traj"] == inp.traj) & s["model"].isin(("mmr-gmm", *FIGURE15_UNAFFECTED))]
    if "mmr-gmm" not in set(s["model"]):
        raise Missing("needs the sensitivity comparisons of µM-R (GMM)")
    if s["model"].nunique() < 2:
        raise Missing("needs the sensitivity comparisons of µM-A or µM-C (recorded)")
    cases: dict[str, dict[str, list[np.ndarray]]] = {}
    for (n, metric), g in s.groupby(["n", "metric"]):
        models = {}
        for model, gm in g.groupby("model"):
            ks = sorted(gm["k"].unique())
            if len(ks) < 2:
                raise Missing(f"needs {label(model)} at two k at least")
            ref = str(gm["reference"].iloc[0])
            got = []
            for k in (ks[0], ks[-1]):
                got += [
                    _run_values(inp, model, metric, int(k))[int(n)],
                    _run_values(inp, ref, metric, int(k))[int(n)],
                ]
            models[model] = got
        if "mmr-gmm" in models and len(models) > 1:
            cases[f"N = {n} {METRICS[metric]}"] = models
    if not cases:
        raise Missing("needs µM-R (GMM) and µM-A or µM-C (recorded) at a common N and metric")
    return cases


def _sensitivity(inp: Inputs) -> tuple[Finding, Finding]:
    """Direction: µM-R (GMM)'s |relative error| grows from the smallest to the largest k more
    than each other model's (interval of the difference above 0); magnitude: the others' growth
    below the tolerance and µM-R (GMM)'s above it; each in most (N, metric) cases."""
    cases = _sensitivity_cases(inp)

    def boot(samples, seed):
        return unc.bootstrap_interval(
            samples, _growth_stat, seed=inp.seed + seed, resamples=inp.resamples
        )

    direction_flags, magnitude_flags, shown, off = [], [], [], []
    for i, (case, models) in enumerate(cases.items()):
        growth = {m: boot(v, i) for m, v in models.items()}
        others = [m for m in models if m != "mmr-gmm"]
        more = {m: boot(models["mmr-gmm"] + models[m], 100 + i) for m in others}
        d = unc.all_of(more[m].above(0.0) for m in others)
        mag = unc.all_of(
            [growth["mmr-gmm"].above(inp.tolerance)]
            + [growth[m].below(inp.tolerance) for m in others]
        )
        direction_flags.append(d)
        magnitude_flags.append(mag)
        shown.append(
            f"{case}: growth of |relative error| from the smallest to the largest k: "
            + ", ".join(f"{label(m)} {_pct_interval(g)}" for m, g in growth.items())
        )
        if d is not True or mag is not True:
            off.append(case)
    evidence = "; ".join(shown)
    interval = "; ".join(shown)
    direction = Finding(
        _most(direction_flags),
        f"{evidence}; µM-R (GMM) grows most: {_count(direction_flags)}",
        f"µM-R (GMM)'s error does not grow with k more than the others' ({_count(direction_flags)}"
        f"; at {', '.join(off)})",
        interval,
    )
    magnitude = Finding(
        _most(magnitude_flags),
        f"only µM-R (GMM) beyond the tolerance +-{_pct(inp.tolerance)}: {_count(magnitude_flags)}",
        f"the growths do not separate at the tolerance +-{_pct(inp.tolerance)} "
        f"({_count(magnitude_flags)}; at {', '.join(off)})",
        interval,
    )
    return direction, magnitude


# --- Section 6: speed-ups (Table 3) ----------------------------------------------------------


def _ratios_text(ratios: Mapping[int, Interval], fmt: Callable[[float], str] = _times) -> str:
    return ", ".join(
        f"N = {n}: {fmt(r.point)} [{fmt(r.lo)}, {fmt(r.hi)}]" for n, r in ratios.items()
    )


def _faster(inp: Inputs, fast: str, slow: str) -> Finding:
    """Direction of a speed claim: ``fast`` has the larger speed-up for most N, each N's ratio
    of speed-ups (timing spread carried through) above 1."""
    ratios = _speed_ratios(inp, fast, slow)
    flags = [r.above(1.0) for r in ratios.values()]
    text = f"{label(fast)} / {label(slow)} speed-up, median [spread]: {_ratios_text(ratios)}"
    return Finding(
        _most(flags),
        f"{text}; faster: {_count(flags)}",
        f"{label(fast)} is not faster than {label(slow)} for most N ({_count(flags)})",
        _ratios_text(ratios),
    )


def _rounds_to(
    values: Mapping[int, Interval], orders: int, fmt: Callable[[float], str], says: str, paper
) -> Finding:
    """Magnitude of an 'N orders of magnitude' sentence: ``values`` (per N, with spread) round
    to 10^``orders`` for most N. The cause puts the others in ``says`` ('µM-A is {} faster than
    sub-µM'), with ``paper(N)``, their comparisons with the paper's Table 3."""
    low, high = orders_of_magnitude(orders)
    flags = {n: v.within(low, high) for n, v in values.items()}
    off = {n: values[n] for n, f in flags.items() if f is not True}
    cause = (
        f"{says.format(_ratios_text(off, fmt))}: not {orders} order"
        f"{'s' if orders != 1 else ''} of magnitude "
        f"({fmt(low)} to {fmt(high)}) for most N ({_count(list(flags.values()))})"
    )
    return Finding(
        _most(flags.values()),
        f"{_ratios_text(values, fmt)}; 10^{orders} ({fmt(low)} to {fmt(high)}): "
        f"{_count(list(flags.values()))}",
        _with_paper(cause, *paper(list(off))),
        _ratios_text(values, fmt),
    )


def _one_order_over_submicro(inp: Inputs) -> tuple[Finding, Finding]:
    magnitude = _rounds_to(
        _speed_ratios(inp, "mma", "submicro"),
        1,
        _times,
        "µM-A is {} faster than sub-µM",
        lambda ns: [_against_paper(inp, m, ns) for m in ("mma", "submicro")],
    )
    return _faster(inp, "mma", "submicro"), magnitude


def _mmr_further(inp: Inputs) -> tuple[Finding, Finding]:
    """Magnitude ('an even more significant impact for larger numbers of robots'): µM-R
    (GMM)'s gain over µM-A grows from the smallest to the largest N by half an order of
    magnitude at least (Table 3: 1.2x at N = 4 to 20x at N = 100, a 17-fold growth). That the
    gain grows at all follows from µM-R simulating one robot at every N."""
    ratios = _speed_ratios(inp, "mmr-gmm", "mma")
    ns = sorted(ratios)
    if len(ns) < 2:
        raise Missing("needs the speed-ups of µM-A and µM-R (GMM) at two N at least")
    r0, r1 = ratios[ns[0]], ratios[ns[-1]]
    growth = Interval(r1.point / r0.point, r1.lo / r0.hi, r1.hi / r0.lo)
    text = (
        f"µM-R (GMM)'s gain over µM-A grows {_times(growth.point)} [{_times(growth.lo)}, "
        f"{_times(growth.hi)}] from N = {ns[0]} to {ns[-1]}"
    )
    magnitude = Finding(
        growth.above(MMR_GAIN_GROWTH),
        f"{text} (at least {_times(MMR_GAIN_GROWTH)})",
        f"{text}, less than half an order of magnitude ({_times(MMR_GAIN_GROWTH)})",
        text,
    )
    return _faster(inp, "mmr-gmm", "mma"), magnitude


def _mmc_fastest(inp: Inputs) -> tuple[Finding, Finding]:
    timed = set(inp.speedups["model"])
    rivals = [m for m in TABLE3_RIVALS_OF_MMC if m in timed]
    if not rivals:
        raise Missing("needs the speed-ups of µM-C (recorded) and of another model of Table 3")
    over = {r: _speed_ratios(inp, "mmc-recorded", r) for r in rivals}
    ns = sorted(set.intersection(*(set(v) for v in over.values())))
    if not ns:
        raise Missing(
            "needs the speed-ups of µM-C (recorded) and of "
            + ", ".join(label(r) for r in rivals)
            + " at a common N"
        )
    flags = [unc.all_of(over[r][n].above(1.0) for r in rivals) for n in ns]
    slowest_gap = {n: min((over[r][n] for r in rivals), key=lambda v: v.point) for n in ns}
    direction = Finding(
        _most(flags),
        f"µM-C (recorded) over the fastest rival: {_ratios_text(slowest_gap)}; fastest: "
        f"{_count(flags)}",
        f"µM-C (recorded) is not the fastest of Table 3's models for most N ({_count(flags)}: "
        f"{_ratios_text(slowest_gap)})",
        _ratios_text(slowest_gap),
    )
    own = _speed(inp, "mmc-recorded")
    values = {int(n): Interval(r.speedup, r.lo, r.hi) for n, r in own.iterrows()}
    magnitude = _rounds_to(
        values,
        4,
        _x,
        "µM-C (recorded) runs {}",
        lambda ns: [_against_paper(inp, "mmc-recorded", ns)],
    )
    return direction, magnitude


def _submicro_at_larger_n(inp: Inputs) -> tuple[Finding, Finding]:
    """Direction: sub-µM's speed-up falls at each step to a larger N (its interval of the ratio
    below 1) for most steps; magnitude: below x 10 for most N above the smallest."""
    s = _speed(inp, "submicro")
    ns = list(s.index)
    _two_n(s["speedup"], "the speed-ups of sub-µM")
    steps = {
        int(n1): unc.ratio_of_spreads(tuple(s.loc[n1]), tuple(s.loc[n0]))
        for n0, n1 in zip(ns[:-1], ns[1:], strict=True)
    }
    falls = [r.below(1.0) for r in steps.values()]
    text = "speed-up(N) / speed-up(previous N): " + _ratios_text(steps)
    direction = Finding(
        _most(falls),
        f"{text}; falls: {_count(falls)}",
        f"sub-µM's speed-up does not fall with N at most steps ({_count(falls)})",
        text,
    )
    larger = {int(n): Interval(r.speedup, r.lo, r.hi) for n, r in s.iloc[1:].iterrows()}
    low = {n: v.below(HIGH_SPEEDUP) for n, v in larger.items()}
    high = {n: larger[n] for n, f in low.items() if f is not True}
    magnitude = Finding(
        _most(low.values()),
        f"{_ratios_text(larger, _x)}; below {_x(HIGH_SPEEDUP)}: {_count(list(low.values()))}",
        _with_paper(
            f"sub-µM still runs {_ratios_text(high, _x)}, not below {_x(HIGH_SPEEDUP)} (one "
            "order of magnitude)",
            _against_paper(inp, "submicro", list(high)),
        ),
        _ratios_text(larger, _x),
    )
    return direction, magnitude


# --- Section 4.2: Table 1 against the paper's -------------------------------------------------

TRANSITION_ROWS = ("R-F", "F-R", "F-A", "A-F")
"""Table 1's rows; the row 'all' of paper_claims (medians) is not judged."""


def _table1_claim(name: str, statistic: str) -> Measure:
    """A claim on Table 1's rows: each transition's ``statistic`` (from paper_claims) above its
    threshold, interval included, for most of the four transitions. The sentence states a
    shape over N, not a size, so the magnitude test has nothing to add and holds."""

    def measure(inp: Inputs) -> tuple[Finding, Finding]:
        c = inp.paper_claims
        if c.empty or name not in set(c["claim"]):
            raise Missing("needs Table 1 beside the paper's (rule compare_paper)")
        rows = c[(c["claim"] == name) & c["transition"].isin(TRANSITION_ROWS)]
        if rows.empty or not np.isfinite(rows["threshold"].astype(float)).any():
            raise Missing(f"needs Table 1 at enough N for a {statistic} threshold")
        per = {
            r.transition: (Interval(r.point, r.lo, r.hi), float(r.threshold))
            for r in rows.itertuples()
        }
        flags = [v.above(t) for v, t in per.values()]
        text = ", ".join(f"p_{t} {v} (threshold {_fmt(th)})" for t, (v, th) in per.items())
        direction = Finding(
            _most(flags),
            f"{statistic} of each row over N, 95 % bootstrap over runs: {text}; {_count(flags)}",
            f"{statistic} not above its threshold for most transitions ({_count(flags)}: "
            + ", ".join(
                f"p_{t} {v}"
                for (t, (v, th)), f in zip(per.items(), flags, strict=True)
                if f is not True
            )
            + ")",
            text,
        )
        return direction, Finding(True, "a shape over N; no size to test")

    return measure


# --- the claims ------------------------------------------------------------------------------

MOST_N = "for most N"
FOLLOWS = (
    "Spearman rho over every N above 0, bootstrap over runs; a reference flat within the "
    "tolerance gives no direction"
)
WITHIN = "each N's bootstrap interval inside the band"
KINEMATIC_MODE_NOT_COMPARABLE = (
    "not comparable: our kinematic mode moves the robots by their wheel speeds without MuJoCo "
    "(no physics step at all), while the paper's kinematic mode is still Webots, stepping its "
    "world without contact dynamics; our gain measures skipping the simulator, not the paper's "
    "mode (docs/conclusions.md)"
)


def claims() -> list[Claim]:
    """The conclusions of the paper's Sections 3.2 and 6, each judged on the variants its
    sentence is about (Section 6's µM-R is the GMM variant, its µM-C the recorded one)."""
    return [
        Claim(
            "kinematics-significant",
            "3.2",
            (
                "the impact of accurately simulating kinematics for this case study is "
                "statistically significant, [...] even though the discrepancy between the "
                "submicroscopic model and µM-A is larger than this difference",
            ),
            ("mma", "mma-nokin", "submicro"),
            "µM-A with vs without kinematics: Mann-Whitney p < alpha on M_c at one N at least",
            "|µM-A - sub-µM| - |µM-A (no kin) - µM-A| on M_c, its bootstrap interval above 0, "
            + MOST_N,
            _kinematics,
        ),
        Claim(
            "kinematics-cost",
            "3.2",
            (
                "the kinematics could be omitted, resulting in a ~25% reduction of the "
                "computational cost in our implementation",
            ),
            ("mma", "mma-nokin"),
            "mean over N of 1 - t(no kin)/t(kin) above 0, its timing spread included",
            "that mean's interval within 15-35 %",
            _saving,
        ),
        Claim(
            "nonlinear-in-n",
            "4.2.1",
            (
                "given the spatiality, respectively, non well-mixedness of the system, the "
                "transition probabilities change non-linearly with the number of robots N, as "
                "illustrated by Table 1",
            ),
            ("mma", "mmc-recorded"),
            "each row of our Table 1 bends over N: the curvature |s_lo - s_hi| / (|s_lo| + "
            "|s_hi|) of its slopes over the smaller and the larger N above 1/3 (slopes differing "
            "by a factor of 2), interval included, for most transitions",
            "– (a shape, not a size)",
            _table1_claim("nonlinear-in-n", "curvature"),
        ),
        Claim(
            "table1-trends",
            "4.2",
            ("Table 1 reports the probabilities obtained for different numbers of robots",),
            ("mma", "mmc-recorded"),
            "each row of our Table 1 ranks over N as the paper's: Spearman's rho above the "
            "value unrelated orders reach with probability alpha (0.829 at six N), interval "
            "included, for most transitions",
            "– (ratios ours / paper's are shown, not judged: two implementations)",
            _table1_claim("table1-trends", "Spearman rho"),
        ),
        Claim(
            "mma-matches",
            "6",
            ("the µM-A matches well with the submicroscopic simulator for both metrics",),
            ("mma", "submicro"),
            "on M_c and M_d, µM-A's means rank over N as sub-µM's (" + FOLLOWS + ")",
            "(µM-A - sub-µM) / sub-µM within the tolerance at every N, on M_c and M_d ("
            + WITHIN
            + ")",
            _accuracy([("mma", "submicro", "mc"), ("mma", "submicro", "md")]),
        ),
        Claim(
            "calibrated-match",
            "6",
            ("both calibrated models, µM-R and µM-C, closely match the calibration baseline",),
            ("mmr-gmm", "mmc-recorded", "mma"),
            "µM-R (GMM) on M_c and M_d, µM-C (recorded) on M_d: means rank over N as µM-A's ("
            + FOLLOWS
            + ")",
            "(model - µM-A) / µM-A within the tolerance at every N (" + WITHIN + ")",
            _accuracy(
                [("mmr-gmm", "mma", "mc"), ("mmr-gmm", "mma", "md"), ("mmc-recorded", "mma", "md")]
            ),
        ),
        Claim(
            "geometric-similar",
            "4.2.1, 5.2.2, 6",
            ("using geometrical reasoning results in similar performances",),
            ("mmr-lattice", "mmc-geometric", "mma"),
            "µM-R (lattice) on M_c (Figure 13), µM-C (geometric) on M_d (Figure 8): means "
            "rank over N as µM-A's (" + FOLLOWS + ")",
            "(model - µM-A) / µM-A within the tolerance at every N (" + WITHIN + ")",
            _accuracy([("mmr-lattice", "mma", "mc"), ("mmc-geometric", "mma", "md")]),
        ),
        Claim(
            "mmr-precision",
            "6",
            (
                "µM-R includes a significant standard deviation",
                "µM-R has the highest standard deviation",
            ),
            ("mmr-gmm", *FIGURE14_RIVALS_OF_MMR),
            "µM-R (GMM)'s std over runs above that of one robot of sub-µM and of µM-A (scored "
            "as eq. 14 scores µM-R's robot; µM-C has none): the std ratio's bootstrap interval "
            "above 1 against the widest, in most (N, metric) cases",
            "its variance above that one's, one-sided F-test p < alpha, in most cases",
            _precision,
        ),
        Claim(
            "submicro-scales-badly",
            "6",
            (
                "as soon as robot numbers increase, a submicroscopic simulation cannot provide "
                "a high amount of speedup",
            ),
            ("submicro",),
            "sub-µM's speed-up falls at each step to a larger N (the ratio's spread below 1), "
            "at most steps",
            "below x 10 (one order of magnitude) " + MOST_N + " above the smallest",
            _submicro_at_larger_n,
        ),
        Claim(
            "kinematic-mode-gain",
            "6",
            (
                "When using kinematic mode instead of full physics, a slight computational gain "
                "can be observed.",
            ),
            ("submicro-kin", "submicro"),
            "sub-µM (kin) faster than sub-µM " + MOST_N,
            "less than 1.5x faster " + MOST_N,
            None,
            not_comparable=KINEMATIC_MODE_NOT_COMPARABLE,
        ),
        Claim(
            "mma-one-order",
            "6",
            ("Using a custom µM-A results in an increased speedup by one order of magnitude",),
            ("mma", "submicro"),
            "µM-A faster than sub-µM " + MOST_N,
            "µM-A / sub-µM speed-up in 10^0.5-10^1.5 " + MOST_N,
            _one_order_over_submicro,
        ),
        Claim(
            "mmr-further",
            "6",
            (
                "with µM-R increasing it further with an even more significant impact for "
                "larger numbers of robots",
            ),
            ("mmr-gmm", "mma"),
            "µM-R (GMM) faster than µM-A " + MOST_N,
            "µM-R (GMM) / µM-A speed-up grows from the smallest to the largest N by 10^0.5 "
            "(x 3.16) at least (Table 3: x 17)",
            _mmr_further,
        ),
        Claim(
            "mmc-four-orders",
            "6",
            ("The most extreme speedups of four orders of magnitude are achieved by the µM-C.",),
            ("mmc-recorded", *TABLE3_RIVALS_OF_MMC),
            "µM-C (recorded) has the largest speed-up of Table 3's models " + MOST_N,
            "its speed-up in 10^3.5-10^4.5 " + MOST_N,
            _mmc_fastest,
        ),
        Claim(
            "k-sensitivity",
            "6",
            (
                "No significant impact on the accuracy of the modeling can be observed, with the "
                "exception of µM-R.",
            ),
            ("mmr-gmm", *FIGURE15_UNAFFECTED),
            "at the sensitivity N, µM-R (GMM)'s |relative error| grows from the smallest to the "
            "largest k more than µM-A's and µM-C (recorded)'s (interval of the difference above "
            "0), in most (N, metric) cases",
            "µM-A's and µM-C (recorded)'s growth below the tolerance, µM-R (GMM)'s above it, "
            "in most cases",
            _sensitivity,
        ),
    ]


def beyond_the_paper() -> list[Claim]:
    """Results the paper does not claim, judged like its claims but never counted: the
    mean-field model (the paper says one "can be derived easily" but does not derive it) and
    µM-R (lattice) on M_d (Figure 13 shows M_c only)."""
    return [
        Claim(
            "meanfield",
            "6 (not derived there)",
            (
                "Given the linearity of the µM-C model in our scenario, a macroscopic version "
                "of it can be derived easily.",
            ),
            ("meanfield", "mmc-recorded"),
            "on M_d, the mean field's means rank over N as µM-C (recorded)'s (" + FOLLOWS + ")",
            "(mean field - µM-C (recorded)) / µM-C (recorded) within the tolerance at every N",
            _accuracy([("meanfield", "mmc-recorded", "md")]),
        ),
        Claim(
            "lattice-md",
            "5.2.2 (M_c only there)",
            (
                "Figure 13 shows the resulting performance for µM-R using a Gaussian noise with "
                "σ = 0.2 in comparison to µM-A",
            ),
            ("mmr-lattice", "mma"),
            "on M_d, µM-R (lattice)'s means rank over N as µM-A's (" + FOLLOWS + ")",
            "(µM-R (lattice) - µM-A) / µM-A within the tolerance at every N",
            _accuracy([("mmr-lattice", "mma", "md")]),
        ),
    ]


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


# --- the document ----------------------------------------------------------------------------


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
        f"error of +-{_pct(inp.tolerance)} (verdicts at +-{_pct(inp.tolerance / 2)} and "
        f"+-{_pct(inp.tolerance * 2)} beside); alpha = {_fmt(inp.alpha)}; bootstrap: "
        f"{inp.resamples} resamples, seed {inp.seed}.\n"
    )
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

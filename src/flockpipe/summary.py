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
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.stats import f as f_distribution

from flockpipe.registry import MODELS, label

REPRODUCED = "reproduced"
DIFFERS = "reproduced in direction, magnitude differs"
NOT_REPRODUCED = "not reproduced"
NOT_AVAILABLE = "not available"
VERDICTS = (REPRODUCED, DIFFERS, NOT_REPRODUCED, NOT_AVAILABLE)

METRICS = {"mc": "M_c", "md": "M_d"}
# Section 6's models (Figure 14): uM-R and uM-C "calibrated with prior experiments using uM-A".
FIGURE14_RIVALS_OF_MMR = ("submicro", "mma", "mmc-recorded")
# The models of Table 3 besides uM-C (the one it puts fastest).
TABLE3_RIVALS_OF_MMC = ("submicro", "submicro-kin", "mma", "mmr-gmm")
# Figure 15's models that "no significant impact" is said of (uM-R (GMM) is the exception).
FIGURE15_UNAFFECTED = ("mma", "mmc-recorded")

SAVING_WITHOUT_KINEMATICS = (0.15, 0.35)  # "~25%": 25 % give or take 10 points
SLIGHT_GAIN = 1.5  # "a slight computational gain": less than 50 % faster
HIGH_SPEEDUP = 10.0  # "a high amount of speedup": one order of magnitude over real time


def orders_of_magnitude(orders: int) -> tuple[float, float]:
    """The speed-ups (or ratios) that round to ``orders`` orders of magnitude: [10^(o - 1/2),
    10^(o + 1/2)). The paper's Table 3 is "an indicator of the order of magnitude"."""
    return 10 ** (orders - 0.5), 10 ** (orders + 0.5)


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
    cost_accuracy: str | None = None
    """The cost-accuracy map's section (Markdown, flockpipe.costmap.summary_section), printed
    after Table 3; None leaves it out."""

    @property
    def tolerance(self) -> Mapping[str, float]:
        return self.tol or {"mc": 0.05, "md": 0.1}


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
    """A fraction as a percentage to 3 significant digits: 0.2512 -> '25.1 %'."""
    return f"{100 * fraction:.3g} %"


def _times(ratio: float) -> str:
    """A ratio to 3 significant digits: 19.67 -> '19.7x', 1000.4 -> '1000x'."""
    return f"{_fmt(float(f'{ratio:.3g}'))}x"


def _ratio(a: float, b: float) -> float:
    """a / b, infinite where b is 0 (and a is not)."""
    a, b = float(a), float(b)
    if b == 0:
        return float("nan") if a == 0 else float("inf") * np.sign(a)
    return a / b


def _signed(v: float) -> str:
    """A change with its sign: '+0.02', '-0.01', '0'."""
    return f"+{_fmt(v)}" if v > 0 else _fmt(v)


def _orders(log10: float) -> str:
    """Orders of magnitude to 2 significant digits: 2.2631 -> '2.3'."""
    return f"{log10:.2g}"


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
            cell = _x(ours)
            if np.isfinite(paper):
                cell += f" (paper {_x(paper)})"
            cells.append(cell)
        out[label(m)] = cells
    return markdown_table(out)


# --- claims, findings and verdicts -----------------------------------------------------------


class Missing(Exception):
    """A claim cannot be judged: what it needs is absent (the message says what)."""


@dataclass(frozen=True)
class Finding:
    """One test of a claim on our numbers: whether it holds, the numbers it read, and the
    measured cause for when it does not hold (numbers from the inputs; a mechanism may follow)."""

    holds: bool
    evidence: str
    cause: str = ""


def _all_of(findings: Iterable[Finding]) -> Finding:
    """Several findings as one: it holds when each does; the causes are the failing ones'."""
    fs = list(findings)
    return Finding(
        all(f.holds for f in fs),
        "; ".join(f.evidence for f in fs),
        "; ".join(f.cause for f in fs if not f.holds),
    )


def _most(flags: Iterable[bool]) -> bool:
    """More than half of ``flags`` hold ("for most N"): the paper does not find every effect at
    every N."""
    flags = [bool(f) for f in flags]
    return 2 * sum(flags) > len(flags)


Measure = Callable[["Inputs"], tuple[Finding, Finding]]


@dataclass(frozen=True)
class Verdict:
    """A claim judged: its status, the measured cause (a dash when reproduced), the numbers."""

    status: str
    cause: str
    evidence: str


@dataclass(frozen=True)
class Claim:
    """A conclusion of the paper: where it stands, the sentence(s) it tests, the models that
    sentence is about, the criteria of its direction and magnitude tests, and ``measure``, which
    runs both tests on the inputs (raising :class:`Missing` when it cannot)."""

    name: str
    section: str
    quote: tuple[str, ...]
    models: tuple[str, ...]
    direction: str
    magnitude: str
    measure: Measure

    def judge(self, inp: Inputs) -> Verdict:
        """The direction decides reproduced or not; the magnitude, whether it differs."""
        try:
            direction, magnitude = self.measure(inp)
        except Missing as missing:
            return Verdict(NOT_AVAILABLE, str(missing), "–")
        evidence = f"direction: {direction.evidence}; magnitude: {magnitude.evidence}"
        if not direction.holds:
            return Verdict(NOT_REPRODUCED, direction.cause, evidence)
        if not magnitude.holds:
            return Verdict(DIFFERS, magnitude.cause, evidence)
        return Verdict(REPRODUCED, "–", evidence)


# --- reading the inputs ----------------------------------------------------------------------


def _main(inp: Inputs, table: pd.DataFrame) -> pd.DataFrame:
    """The rows of ``table`` on the main trajectory at the main k."""
    return table[(table["traj"] == inp.traj) & (table["k"] == inp.k)]


def _by_n(rows: pd.DataFrame, column: str) -> pd.Series:
    return rows.drop_duplicates("n").set_index("n")[column].astype(float).sort_index()


def _of_model(inp: Inputs, model: str, metric: str, stat: str = "mean") -> pd.Series:
    """``stat`` (mean, std or n) over runs of ``model`` on ``metric`` per N, main trajectory and
    k: from the comparisons of ``model`` with its reference or, where it is only a reference
    (sub-µM), from those it is the reference of."""
    e = _main(inp, inp.errors)
    e = e[e["metric"] == metric]
    own = e[e["model"] == model]
    if not own.empty:
        return _by_n(own, f"{stat}_model")
    as_reference = e[e["reference"] == model]
    if not as_reference.empty:
        return _by_n(as_reference, f"{stat}_ref")
    raise Missing(f"no {label(model)} comparison on {METRICS[metric]} ({inp.traj}, k = {inp.k})")


def _optional(model_stat: Callable[[], pd.Series]) -> pd.Series | None:
    """``model_stat()``, or None where that model did not run."""
    try:
        return model_stat()
    except Missing:
        return None


@dataclass(frozen=True)
class Pair:
    """The means over runs of ``model`` and ``reference`` on ``metric`` at their common N."""

    model: str
    reference: str
    metric: str
    a: pd.Series
    b: pd.Series


def _pair(inp: Inputs, model: str, reference: str, metric: str) -> Pair:
    a, b = _of_model(inp, model, metric), _of_model(inp, reference, metric)
    common = a.index.intersection(b.index).sort_values()
    if common.empty:
        raise Missing(f"no N with both {label(model)} and {label(reference)}")
    return Pair(model, reference, metric, a[common], b[common])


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


def _speeds(inp: Inputs, models: Sequence[str]) -> pd.DataFrame:
    """Speed-ups (one column per model) at the N every one of ``models`` was timed at."""
    s = inp.speedups
    needs = ", ".join(label(m) for m in models)
    columns = {}
    for m in models:
        rows = s[s["model"] == m]
        if rows.empty:
            raise Missing(f"needs the speed-ups of {needs}")
        columns[m] = _by_n(rows, "speedup")
    table = pd.DataFrame(columns).dropna().sort_index()
    if table.empty:
        raise Missing(f"needs the speed-ups of {needs} at a common N")
    return table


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


def _moves(change: float, up: str = "rises", down: str = "falls") -> str:
    """'rises by 0.02', 'falls by 0.01' or 'stays put'."""
    if change == 0:
        return "stays put"
    return f"{up if change > 0 else down} by {_fmt(abs(change))}"


def _follows(inp: Inputs, p: Pair) -> Finding:
    """Direction of a match: from the smallest to the largest N the model's mean moves the way
    its reference's does (a reference that moves by the tolerance or less gives no direction)."""
    n0, n1 = _two_n(p.a, f"{label(p.model)} and {label(p.reference)}")
    dm, dr = p.a[n1] - p.a[n0], p.b[n1] - p.b[n0]
    holds = abs(dr) <= inp.tolerance[p.metric] or np.sign(dm) == np.sign(dr)
    m = METRICS[p.metric]
    evidence = (
        f"{m} from N = {n0} to {n1}: {label(p.model)} {_fmt(p.a[n0])} -> {_fmt(p.a[n1])}, "
        f"{label(p.reference)} {_fmt(p.b[n0])} -> {_fmt(p.b[n1])}"
    )
    cause = (
        f"{label(p.model)}'s {m} {_moves(dm)} from N = {n0} to {n1} while "
        f"{label(p.reference)}'s {_moves(dr)}"
    )
    return Finding(bool(holds), evidence, cause)


def _within(inp: Inputs, p: Pair) -> Finding:
    """Magnitude of a match: |model - reference| within the tolerance at every N."""
    tol = inp.tolerance[p.metric]
    error = p.a - p.b
    outside = error[error.abs() > tol]
    m = METRICS[p.metric]
    evidence = (
        f"{label(p.model)} - {label(p.reference)} on {m}: {_per_n(error)} (tolerance {_fmt(tol)})"
    )
    cause = (
        f"{label(p.model)} misses {label(p.reference)} on {m} beyond the tolerance "
        f"{_fmt(tol)} at "
        + ", ".join(
            f"N = {n} by {_fmt(e)} ({_fmt(p.a[n])} vs {_fmt(p.b[n])}, {_times(abs(e) / tol)})"
            for n, e in outside.items()
        )
    )
    return Finding(outside.empty, evidence, cause)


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


def _smaller_than_gap(kin: pd.DataFrame, gap: Pair) -> Finding:
    """Magnitude: the kinematics change M_c less than µM-A misses sub-µM, for most N."""
    shift = kin["abs_error"]
    miss = (gap.a - gap.b).abs()
    common = shift.index.intersection(miss.index).sort_values()
    if common.empty:
        raise Missing("needs µM-A with and without kinematics and sub-µM at a common N")
    smaller = shift[common] < miss[common]
    pairs = ", ".join(f"N = {n}: {_fmt(shift[n])} vs {_fmt(miss[n])}" for n in common)
    evidence = (
        f"|µM-A (no kin) - µM-A| vs |µM-A - sub-µM| on M_c: {pairs}; smaller at "
        f"{int(smaller.sum())} of {len(common)} N"
    )
    larger = common[~smaller.to_numpy()]
    cause = (
        f"the kinematics change M_c by more than µM-A misses sub-µM at {len(larger)} of "
        f"{len(common)} N: "
        + ", ".join(
            f"N = {n}: {_fmt(shift[n])} vs {_fmt(miss[n])} ({_times(_ratio(shift[n], miss[n]))})"
            for n in larger
        )
    )
    return Finding(_most(smaller), evidence, cause)


def _kinematics(inp: Inputs) -> tuple[Finding, Finding]:
    k = _main(inp, inp.kinematics)
    k = k[k["metric"] == "mc"].drop_duplicates("n").set_index("n").sort_index()
    if k.empty:
        raise Missing("needs µM-A with and without kinematics")
    return _significant(inp, k), _smaller_than_gap(k, _pair(inp, "mma", "submicro", "mc"))


def _saving(inp: Inputs) -> tuple[Finding, Finding]:
    """Cost saved by omitting the kinematics, 1 - t(no kin) / t(kin), mean over N."""
    s = _speeds(inp, ("mma", "mma-nokin"))
    saving = 1 - s["mma"] / s["mma-nokin"]
    mean = float(saving.mean())
    per_n = _per_n(saving, _pct)
    direction = Finding(
        mean > 0,
        f"cost saved without kinematics, 1 - t(no kin)/t(kin): {per_n}; mean {_pct(mean)}",
        f"omitting kinematics makes µM-A {_pct(abs(mean))} slower on average, not cheaper "
        f"({per_n})",
    )
    low, high = SAVING_WITHOUT_KINEMATICS
    off = mean - 0.25
    magnitude = Finding(
        low <= mean <= high,
        f"mean {_pct(mean)} against {_pct(low)}-{_pct(high)}",
        f"omitting kinematics saves {_pct(mean)} on average, {100 * abs(off):.3g} points "
        f"{'above' if off > 0 else 'below'} the paper's ~25 % ({_pct(low)}-{_pct(high)})",
    )
    return direction, magnitude


# --- Section 6: precision (standard deviations over runs) ------------------------------------


@dataclass(frozen=True)
class Spread:
    """The standard deviation over runs of one model in one (N, metric) case, and its runs."""

    model: str
    std: float
    runs: float


def _spreads(inp: Inputs, model: str, metric: str) -> pd.DataFrame | None:
    """Std over runs and run count of ``model`` on ``metric`` per N; None where it did not run."""
    std = _optional(lambda: _of_model(inp, model, metric, "std"))
    if std is None:
        return None
    return pd.DataFrame({"std": std, "runs": _of_model(inp, model, metric, "n")}).dropna()


def _precision_cases(inp: Inputs) -> list[tuple[str, Spread, Spread]]:
    """Per (N, metric) where µM-R (GMM) and one of Figure 14's other models ran: its spread and
    the widest rival's."""
    cases = []
    for metric, m in METRICS.items():
        mmr = _spreads(inp, "mmr-gmm", metric)
        if mmr is None:
            continue
        rivals = {r: _spreads(inp, r, metric) for r in FIGURE14_RIVALS_OF_MMR}
        for n, own in mmr.iterrows():
            there = [
                Spread(r, t.loc[n, "std"], t.loc[n, "runs"])
                for r, t in rivals.items()
                if t is not None and n in t.index
            ]
            if there:
                widest = max(there, key=lambda s: s.std)
                cases.append((f"N = {n} {m}", Spread("mmr-gmm", own["std"], own["runs"]), widest))
    if not cases:
        raise Missing("needs µM-R (GMM) and one of sub-µM, µM-A, µM-C (recorded) at a common N")
    return cases


def _widest(cases: list[tuple[str, Spread, Spread]]) -> Finding:
    """Direction: µM-R (GMM) has the largest std over runs in most (N, metric) cases."""
    flags = [own.std > rival.std for _, own, rival in cases]
    evidence = f"µM-R (GMM) has the largest std over runs in {sum(flags)} of {len(cases)} cases"
    narrower = ", ".join(
        f"{case}: {label(rival.model)} {_fmt(rival.std)} vs {_fmt(own.std)}"
        f" ({_times(_ratio(rival.std, own.std))})"
        for (case, own, rival), wider in zip(cases, flags, strict=True)
        if not wider
    )
    return Finding(_most(flags), evidence, f"{evidence}; {narrower}")


def _f_test(own: Spread, rival: Spread) -> float:
    """One-sided F-test p-value of 'own's variance is larger than rival's'."""
    if rival.std == 0:
        return 0.0 if own.std > 0 else 1.0
    ratio = (own.std / rival.std) ** 2
    return float(f_distribution.sf(ratio, own.runs - 1, rival.runs - 1))


def _significantly_wider(inp: Inputs, cases: list[tuple[str, Spread, Spread]]) -> Finding:
    """Magnitude ('a significant standard deviation'): µM-R (GMM)'s variance is above the
    widest rival's with a one-sided F-test p < alpha in most cases."""
    p = [_f_test(own, rival) for _, own, rival in cases]
    significant = [v < inp.alpha for v in p]
    per_case = ", ".join(f"{case}: {_fmt(v)}" for (case, _, _), v in zip(cases, p, strict=True))
    evidence = (
        f"F-test p of µM-R (GMM)'s variance against the widest rival's: {per_case}; "
        f"p < {_fmt(inp.alpha)} in {sum(significant)} of {len(cases)} cases"
    )
    not_significant = ", ".join(
        f"{case}: {_fmt(own.std)} vs {label(rival.model)} {_fmt(rival.std)} "
        f"({_times(_ratio(own.std, rival.std))}, {_fmt(own.runs)} vs {_fmt(rival.runs)} runs), "
        f"p = {_fmt(v)}"
        for (case, own, rival), v, s in zip(cases, p, significant, strict=True)
        if not s
    )
    cause = (
        f"µM-R (GMM)'s std is not significantly above the widest rival's in "
        f"{len(cases) - sum(significant)} of {len(cases)} cases: {not_significant}"
    )
    return Finding(_most(significant), evidence, cause)


def _precision(inp: Inputs) -> tuple[Finding, Finding]:
    cases = _precision_cases(inp)
    return _widest(cases), _significantly_wider(inp, cases)


# --- Section 6: sensitivity to k -------------------------------------------------------------


def _growth_with_k(inp: Inputs) -> pd.DataFrame:
    """Per N, metric and model of Figure 15: |error| at the smallest and the largest k."""
    s = inp.sensitivity
    s = s[(s["traj"] == inp.traj) & s["model"].isin(("mmr-gmm", *FIGURE15_UNAFFECTED))]
    if "mmr-gmm" not in set(s["model"]):
        raise Missing("needs the sensitivity comparisons of µM-R (GMM)")
    if s["model"].nunique() < 2:
        raise Missing("needs the sensitivity comparisons of µM-A or µM-C (recorded)")
    rows = []
    for (n, metric, model), g in s.groupby(["n", "metric", "model"]):
        g = g.sort_values("k")
        if len(g) < 2:
            raise Missing(f"needs {label(model)} at two k at least")
        first, last = g.iloc[0], g.iloc[-1]
        rows.append(
            {
                "case": f"N = {n} {METRICS[metric]}",
                "metric": metric,
                "model": model,
                "k0": int(first["k"]),
                "k1": int(last["k"]),
                "e0": float(first["abs_error"]),
                "e1": float(last["abs_error"]),
                "growth": float(last["abs_error"] - first["abs_error"]),
            }
        )
    return pd.DataFrame(rows)


def _grows(r) -> str:
    return (
        f"{label(r.model)} {_fmt(r.e0)} -> {_fmt(r.e1)} from k = {r.k0} to {r.k1} "
        f"({_signed(r.growth)})"
    )


def _mmr(g: pd.DataFrame):
    """The row of µM-R (GMM) in one (N, metric) case of :func:`_growth_with_k`."""
    return next(r for r in g.itertuples() if r.model == "mmr-gmm")


def _exception_degrades_most(cases: list[tuple[str, pd.DataFrame]]) -> Finding:
    """Direction: µM-R (GMM)'s |error| grows with k more than every other model's, in most
    (N, metric) cases."""

    def degrades_most(g: pd.DataFrame) -> bool:
        return _mmr(g).growth > g[g["model"] != "mmr-gmm"]["growth"].max()

    flags = [degrades_most(g) for _, g in cases]
    evidence = "; ".join(
        f"{case} |error|: " + ", ".join(_grows(r) for r in g.itertuples()) for case, g in cases
    )
    cause = "; ".join(
        f"{case}: µM-R (GMM)'s |error| {_moves(_mmr(g).growth, 'grows', 'shrinks')}, "
        "not more than "
        + ", ".join(
            f"{label(r.model)}'s {_fmt(r.growth)}"
            for r in g.itertuples()
            if r.model != "mmr-gmm" and r.growth >= _mmr(g).growth
        )
        for (case, g), f in zip(cases, flags, strict=True)
        if not f
    )
    return Finding(_most(flags), evidence, cause)


def _only_the_exception_beyond_tolerance(
    inp: Inputs, cases: list[tuple[str, pd.DataFrame]]
) -> Finding:
    """Magnitude: the others' |error| grows by at most the tolerance ('no significant impact')
    and µM-R (GMM)'s by more, in most (N, metric) cases."""

    def off(r) -> bool:
        beyond = r.growth > inp.tolerance[r.metric]
        return beyond != (r.model == "mmr-gmm")

    flags = [not any(off(r) for r in g.itertuples()) for _, g in cases]
    evidence = f"within the tolerance but for µM-R (GMM) in {sum(flags)} of {len(cases)} cases"
    cause = "; ".join(
        f"{case}: {label(r.model)}'s |error| {_moves(r.growth, 'grows', 'shrinks')} from "
        f"k = {r.k0} to {r.k1}, {'within' if r.model == 'mmr-gmm' else 'beyond'} the tolerance "
        f"{_fmt(inp.tolerance[r.metric])}"
        for case, g in cases
        for r in g.itertuples()
        if off(r)
    )
    return Finding(_most(flags), evidence, cause)


def _sensitivity(inp: Inputs) -> tuple[Finding, Finding]:
    growth = _growth_with_k(inp)
    cases = [
        (case, g)
        for case, g in growth.groupby("case", sort=False)
        if "mmr-gmm" in set(g["model"]) and len(g) > 1
    ]
    if not cases:
        raise Missing("needs µM-R (GMM) and µM-A or µM-C (recorded) at a common N and metric")
    return _exception_degrades_most(cases), _only_the_exception_beyond_tolerance(inp, cases)


# --- Section 6: speed-ups (Table 3) ----------------------------------------------------------


def _faster(speeds: pd.DataFrame, fast: str, slow: str) -> Finding:
    """Direction of a speed claim: ``fast`` has the larger speed-up for most N."""
    ratio = speeds[fast] / speeds[slow]
    evidence = f"{label(fast)} / {label(slow)} speed-up: {_per_n(ratio, _times)}"
    cause = f"{label(fast)} is not faster than {label(slow)} for most N: {_per_n(ratio, _times)}"
    return Finding(_most(ratio > 1), evidence, cause)


def _in_band(values: pd.Series, band: tuple[float, float]) -> pd.Series:
    lo, hi = band
    return (values >= lo) & (values < hi)


def _slight_gain(inp: Inputs) -> tuple[Finding, Finding]:
    s = _speeds(inp, ("submicro", "submicro-kin"))
    ratio = s["submicro-kin"] / s["submicro"]
    slight = ratio < SLIGHT_GAIN
    magnitude = Finding(
        _most(slight),
        f"below {_times(SLIGHT_GAIN)} at {int(slight.sum())} of {len(ratio)} N",
        f"sub-µM (kin) is {_span(ratio[~slight])} faster than sub-µM, not slightly "
        f"(< {_times(SLIGHT_GAIN)}): without MuJoCo and its contact dynamics, the kinematic "
        "mode skips the physics",
    )
    return _faster(s, "submicro-kin", "submicro"), magnitude


def _rounds_to(
    values: pd.Series, orders: int, fmt: Callable[[float], str], says: str, paper: Callable
) -> Finding:
    """Magnitude of an 'N orders of magnitude' sentence: ``values`` round to 10^``orders``
    for most N. The cause puts the others in ``says`` ('µM-A is {} faster than sub-µM'), with their
    orders of magnitude and ``paper(N)``, their comparisons with the paper's Table 3."""
    band = orders_of_magnitude(orders)
    near = _in_band(values, band)
    off = values[~near]
    at = ", ".join(f"N = {n}" for n in off.index)
    cause = (
        f"{says.format(_span(off, fmt))} at {at}, {_span(np.log10(off), _orders)} orders of "
        f"magnitude, not {orders}"
    )
    return Finding(
        _most(near),
        f"{_per_n(values, fmt)}; 10^{orders} ({fmt(band[0])} to {fmt(band[1])}) at "
        f"{int(near.sum())} of {len(values)} N",
        _with_paper(cause, *paper(off.index)),
    )


def _one_order_over_submicro(inp: Inputs) -> tuple[Finding, Finding]:
    s = _speeds(inp, ("submicro", "mma"))
    magnitude = _rounds_to(
        s["mma"] / s["submicro"],
        1,
        _times,
        "µM-A is {} faster than sub-µM",
        lambda ns: [_against_paper(inp, m, ns) for m in ("mma", "submicro")],
    )
    return _faster(s, "mma", "submicro"), magnitude


def _mmr_further(inp: Inputs) -> tuple[Finding, Finding]:
    s = _speeds(inp, ("mma", "mmr-gmm"))
    ratio = s["mmr-gmm"] / s["mma"]
    n0, n1 = _two_n(ratio, "the speed-ups of µM-A and µM-R (GMM)")
    gain = f"{_times(ratio[n0])} at N = {n0}, {_times(ratio[n1])} at N = {n1}"
    magnitude = Finding(
        bool(ratio[n1] > ratio[n0]),
        f"µM-R (GMM)'s gain over µM-A: {gain}",
        f"µM-R (GMM)'s gain over µM-A does not grow with N: {gain}",
    )
    return _faster(s, "mmr-gmm", "mma"), magnitude


def _mmc_fastest(inp: Inputs) -> tuple[Finding, Finding]:
    timed = set(inp.speedups["model"])
    rivals = [m for m in TABLE3_RIVALS_OF_MMC if m in timed]
    if not rivals:
        raise Missing("needs the speed-ups of µM-C (recorded) and of another model of Table 3")
    s = _speeds(inp, ("mmc-recorded", *rivals))
    fastest_rival = s[rivals].max(axis=1)
    rival_name = s[rivals].idxmax(axis=1)
    fastest = s["mmc-recorded"] > fastest_rival
    direction = Finding(
        _most(fastest),
        f"µM-C (recorded) fastest at {int(fastest.sum())} of {len(s)} N",
        "µM-C (recorded) is not the fastest for most N: "
        + ", ".join(
            f"N = {n}: {label(rival_name[n])} {_x(fastest_rival[n])} vs "
            f"{_x(s.loc[n, 'mmc-recorded'])}"
            for n in s.index[~fastest.to_numpy()]
        ),
    )
    magnitude = _rounds_to(
        s["mmc-recorded"],
        4,
        _x,
        "µM-C (recorded) runs {}",
        lambda ns: [_against_paper(inp, "mmc-recorded", ns)],
    )
    return direction, magnitude


def _submicro_at_larger_n(inp: Inputs) -> tuple[Finding, Finding]:
    s = _speeds(inp, ("submicro",))["submicro"]
    n0, n1 = _two_n(s, "the speed-ups of sub-µM")
    ends = f"sub-µM {_x(s[n0])} at N = {n0}, {_x(s[n1])} at N = {n1}"
    direction = Finding(
        bool(s[n1] < s[n0]), ends, f"sub-µM's speed-up does not fall with N: {ends}"
    )
    larger = s.iloc[1:]
    low = larger < HIGH_SPEEDUP
    high = larger[~low]
    magnitude = Finding(
        _most(low),
        f"below {_x(HIGH_SPEEDUP)} at {int(low.sum())} of {len(larger)} N above N = {n0}",
        _with_paper(
            f"sub-µM still runs {_per_n(high, _x)}, not below {_x(HIGH_SPEEDUP)} (one order "
            "of magnitude)",
            _against_paper(inp, "submicro", high.index),
        ),
    )
    return direction, magnitude


# --- the claims ------------------------------------------------------------------------------

MOST_N = "for most N"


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
            "|µM-A (no kin) - µM-A| < |µM-A - sub-µM| on M_c " + MOST_N,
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
            "mean over N of 1 - t(no kin)/t(kin) > 0",
            "that mean within 15-35 %",
            _saving,
        ),
        Claim(
            "mma-matches",
            "6",
            ("the µM-A matches well with the submicroscopic simulator for both metrics",),
            ("mma", "submicro"),
            "on M_c and M_d, µM-A's mean moves from the smallest to the largest N as sub-µM's",
            "|µM-A - sub-µM| within the tolerance at every N, on M_c and M_d",
            _accuracy([("mma", "submicro", "mc"), ("mma", "submicro", "md")]),
        ),
        Claim(
            "calibrated-match",
            "6",
            ("both calibrated models, µM-R and µM-C, closely match the calibration baseline",),
            ("mmr-gmm", "mmc-recorded", "mma"),
            "µM-R (GMM) on M_c and M_d, µM-C (recorded) on M_d: mean moves from the smallest "
            "to the largest N as µM-A's",
            "|model - µM-A| within the tolerance at every N",
            _accuracy(
                [("mmr-gmm", "mma", "mc"), ("mmr-gmm", "mma", "md"), ("mmc-recorded", "mma", "md")]
            ),
        ),
        Claim(
            "geometric-similar",
            "4.2.1, 5.2.2, 6",
            ("using geometrical reasoning results in similar performances",),
            ("mmr-lattice", "mmc-geometric", "mma"),
            "µM-R (lattice) on M_c (Figure 13), µM-C (geometric) on M_d (Figure 8): mean "
            "moves from the smallest to the largest N as µM-A's",
            "|model - µM-A| within the tolerance at every N",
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
            "µM-R (GMM)'s std over runs above each other Figure 14 model's in most (N, metric) "
            "cases",
            "its variance above the widest rival's, one-sided F-test p < alpha, in most cases",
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
            "sub-µM's speed-up at the largest N below that at the smallest",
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
            _slight_gain,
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
            "µM-R (GMM) / µM-A speed-up larger at the largest N than at the smallest",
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
            "at the sensitivity N, µM-R (GMM)'s |error| grows from the smallest to the largest "
            "k more than µM-A's and µM-C (recorded)'s, in most (N, metric) cases",
            "µM-A's and µM-C (recorded)'s growth within the tolerance, µM-R (GMM)'s beyond it, "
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
            "on M_d, the mean field's mean moves from the smallest to the largest N as µM-C "
            "(recorded)'s",
            "|mean field - µM-C (recorded)| within the M_d tolerance at every N",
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
            "on M_d, µM-R (lattice)'s mean moves from the smallest to the largest N as µM-A's",
            "|µM-R (lattice) - µM-A| within the M_d tolerance at every N",
            _accuracy([("mmr-lattice", "mma", "md")]),
        ),
    ]


CLAIM_COLUMNS = (
    "section",
    "the paper says",
    "models",
    "direction test",
    "magnitude test",
    "verdict",
    "cause",
    "evidence",
)


def judged(inp: Inputs, claim_list: Sequence[Claim]) -> pd.DataFrame:
    """Each claim of ``claim_list`` with its criteria, verdict, cause and the numbers behind it."""
    rows = []
    for c in claim_list:
        v = c.judge(inp)
        quote = " … ".join(f"“{q}”" for q in c.quote)
        models = ", ".join(label(m) for m in c.models)
        criteria = (c.direction, c.magnitude)
        rows.append((c.section, quote, models, *criteria, v.status, v.cause, v.evidence))
    return pd.DataFrame(rows, columns=list(CLAIM_COLUMNS))


def conclusions(inp: Inputs) -> pd.DataFrame:
    """The paper's conclusions of Sections 3.2 and 6, judged (:func:`claims`)."""
    return judged(inp, claims())


def _verdict_counts(table: pd.DataFrame) -> str:
    counts = table["verdict"].value_counts()
    return ", ".join(f"{int(counts.get(v, 0))} {v}" for v in VERDICTS)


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
    "differs* when only the direction does, *not reproduced* when the direction fails, *not "
    "available* when a model it needs has not run. 'For most N' is at more than half of the N "
    "compared: the paper does not find every effect at every N. The cause of every verdict but "
    "*reproduced* is computed from the numbers below."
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
    """The Markdown text of results/summary.md."""
    out = ["# flockpipe: the paper, reproduced (summary)\n"]
    out.append(
        "Baumann & Martinoli (2023). Numbers are eq. 5 means over runs; errors are model minus "
        f"reference; p-values are two-sided Mann-Whitney U tests. Tolerances: M_c "
        f"{_fmt(inp.tolerance['mc'])} m, M_d {_fmt(inp.tolerance['md'])}; "
        f"alpha = {_fmt(inp.alpha)}.\n"
    )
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
    concl = conclusions(inp)
    n_rep = int((concl["verdict"] == REPRODUCED).sum())
    out.append(f"## Conclusions of the paper ({n_rep} of {len(concl)} reproduced)\n")
    out.append(f"{HOW_JUDGED} Verdicts: {_verdict_counts(concl)}.\n")
    out.append(markdown_table(concl))
    out.append("## Beyond the paper (not counted)\n")
    out.append(
        "Results the paper does not claim, judged the same way; they are not among the "
        "conclusions counted above.\n"
    )
    out.append(markdown_table(judged(inp, beyond_the_paper())))
    out.append("## Section 3.2: uM-A with vs without kinematics (Mann-Whitney U)\n")
    out.append(
        markdown_table(_errors_view(inp.kinematics))
        if not inp.kinematics.empty
        else f"_{NOT_AVAILABLE}_\n"
    )
    out.append("## Table 3: speed-ups (one run, one thread, JIT excluded)\n")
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
    out.append(DESIGN_POINTER)
    return "\n".join(out)

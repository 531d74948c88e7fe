"""Numbers and tables as the Markdown of ``results/summary.md`` writes them.

A table cell holds a float to 4 significant digits (:func:`fmt`); a fraction is a percentage
(:func:`pct`), a ratio or speed-up a multiple (:func:`times`). :func:`markdown_table` is the one
GitHub-flavoured table writer of the summary, the cost-accuracy map, the paper's tables beside
ours, split time, the design study and the ablations.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

if TYPE_CHECKING:
    from flockpipe.analysis.uncertainty import Interval


def fmt(v) -> str:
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


def pct(fraction: float) -> str:
    """A fraction as a percentage to 3 significant digits: 0.2512 -> '25.1 %'; NaN -> '–'."""
    return f"{100 * fraction:.3g} %" if np.isfinite(fraction) else "–"


def times(ratio: float) -> str:
    """A ratio to 3 significant digits: 19.67 -> '19.7x', 1000.4 -> '1000x'."""
    return f"{fmt(float(f'{ratio:.3g}'))}x"


def span(values: pd.Series, fmt: Callable[[float], str] = times) -> str:
    """The range of ``values``, formatted: '19.7x' when they are one value, else '8.7x to 9.7x'."""
    lo, hi = fmt(float(values.min())), fmt(float(values.max()))
    return lo if lo == hi else f"{lo} to {hi}"


def pct_interval(v: Interval) -> str:
    """An interval of fractions as percentages: '25.1 % [20.3 %, 30 %]'."""
    return f"{pct(v.point)} [{pct(v.lo)}, {pct(v.hi)}]"


def markdown_table(df: pd.DataFrame) -> str:
    """A GitHub-flavoured Markdown table of ``df`` (numbers to 4 significant digits)."""
    if df.empty:
        return "_(empty)_\n"
    cols = [str(c) for c in df.columns]
    lines = ["| " + " | ".join(cols) + " |", "|" + "|".join("---" for _ in cols) + "|"]
    for row in df.itertuples(index=False):
        lines.append("| " + " | ".join(fmt(v).replace("|", "\\|") for v in row) + " |")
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

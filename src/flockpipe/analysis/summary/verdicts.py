"""A claim of the paper, the findings of its two tests and the verdict they give.

:class:`Claim` holds a conclusion of the paper (its sentence, its models, the criteria of its
direction and magnitude tests) and the measure that runs both tests; :meth:`Claim.judge` turns
the two :class:`Finding` into a :class:`Verdict` (one of :data:`VERDICTS`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

from flockpipe.analysis import uncertainty as unc
from flockpipe.analysis.summary.inputs import Inputs, Missing
from flockpipe.analysis.uncertainty import Decision

REPRODUCED = "reproduced"
DIFFERS = "reproduced in direction, magnitude differs"
NOT_REPRODUCED = "not reproduced"
UNDECIDED = "undecided at these runs"
NOT_COMPARABLE = "not comparable"
NOT_AVAILABLE = "not available"
VERDICTS = (REPRODUCED, DIFFERS, NOT_REPRODUCED, UNDECIDED, NOT_COMPARABLE, NOT_AVAILABLE)


@dataclass(frozen=True)
class Finding:
    """One test of a claim on our numbers: whether it holds (True), fails (False) or is
    undecided at these runs (None: an interval straddles its threshold), the numbers it read,
    the deciding interval(s) in short, and the measured cause for when it does not hold."""

    holds: Decision
    evidence: str
    cause: str = ""
    interval: str = ""


def combined(findings: Iterable[Finding]) -> Finding:
    """Several findings as one: it holds when each does, fails when one fails, else is
    undecided; the causes are those of the findings that do not hold."""
    fs = list(findings)
    return Finding(
        unc.all_of(f.holds for f in fs),
        "; ".join(f.evidence for f in fs),
        "; ".join(f.cause for f in fs if f.holds is not True),
        "; ".join(f.interval for f in fs if f.interval),
    )


def most(flags: Iterable[Decision]) -> Decision:
    """More than half hold ("for most N"), counting undecided ones both ways
    (:func:`flockpipe.analysis.uncertainty.most`): the paper does not find every effect at
    every N."""
    return unc.most(flags)


def count(flags: Sequence[Decision]) -> str:
    """'3 hold, 1 fails, 1 undecided of 5'."""
    held = sum(f is True for f in flags)
    failed = sum(f is False for f in flags)
    return f"{held} hold, {failed} fail, {len(flags) - held - failed} undecided of {len(flags)}"


Measure = Callable[[Inputs], tuple[Finding, Finding]]
"""A claim's measure: the inputs to the findings of its direction and magnitude tests."""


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

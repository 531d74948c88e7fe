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

The modules, from the bottom up: :mod:`.inputs` (what the summary reads), :mod:`.verdicts`
(claims, findings, verdicts), the measures :mod:`.accuracy`, :mod:`.cost` and :mod:`.table1`,
:mod:`.claims` (the paper's sentences and their tests) and :mod:`.document` (the Markdown).
"""

"""The paper's conclusions as :class:`~flockpipe.analysis.summary.verdicts.Claim`: the sentence
each tests, quoted, the model variants it is about, the criteria of its two tests and its
measure. docs/conclusions.md gives the reasons for each criterion."""

from __future__ import annotations

from flockpipe.analysis.summary.accuracy import (
    FIGURE14_RIVALS_OF_MMR,
    FIGURE15_UNAFFECTED,
    accuracy,
    kinematics,
    precision,
    sensitivity,
)
from flockpipe.analysis.summary.cost import (
    TABLE3_RIVALS_OF_MMC,
    cost_saved,
    mmc_fastest,
    mmr_further,
    one_order_over_submicro,
    submicro_at_larger_n,
)
from flockpipe.analysis.summary.table1 import table1_claim
from flockpipe.analysis.summary.verdicts import Claim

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
            kinematics,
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
            cost_saved,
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
            table1_claim("nonlinear-in-n", "curvature"),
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
            table1_claim("table1-trends", "Spearman rho"),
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
            accuracy([("mma", "submicro", "mc"), ("mma", "submicro", "md")]),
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
            accuracy(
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
            accuracy([("mmr-lattice", "mma", "mc"), ("mmc-geometric", "mma", "md")]),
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
            precision,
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
            submicro_at_larger_n,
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
            one_order_over_submicro,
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
            mmr_further,
        ),
        Claim(
            "mmc-four-orders",
            "6",
            ("The most extreme speedups of four orders of magnitude are achieved by the µM-C.",),
            ("mmc-recorded", *TABLE3_RIVALS_OF_MMC),
            "µM-C (recorded) has the largest speed-up of Table 3's models " + MOST_N,
            "its speed-up in 10^3.5-10^4.5 " + MOST_N,
            mmc_fastest,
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
            sensitivity,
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
            accuracy([("meanfield", "mmc-recorded", "md")]),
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
            accuracy([("mmr-lattice", "mma", "md")]),
        ),
    ]

"""Design with the models: a controller parameter study through the model hierarchy, how far
each cheaper model agrees with the ground truth, and an optimiser of the gains in a cheap model
checked in the ground truth (docs/design-study.md).

The paper gives its models a purpose, to "design individual robotic nodes so that the desired
system behavior is produced and the resulting performance optimized", and names the next step,
to "apply them in order to optimize the underlying robot controllers". This module asks which
model would have picked the same controller as sub-uM, and at what cost:

- a *setting* is the config's scenario with one controller parameter changed, e.g.
  ``{"controller.k_u": 0.4}``, or the config's own (:data:`BASE`, no change);
- :func:`run_setting` runs one model at one setting: per run, the eq. 5 means of M_c and M_d
  and the cohesion of the flock (connected groups at the first and the last step, the
  centroid's distance to p_ref), and the CPU seconds of the simulation;
- :func:`response` summarises the runs per model and setting, :func:`agreement` compares each
  cheaper model's responses with sub-uM's (Spearman rank correlation, best setting, cost),
  :func:`judged_agreement` adds their bootstrap intervals over runs and verdicts
  (:mod:`flockpipe.design.intervals`);
- :func:`search` maximises M_d under the cohesion constraint with SciPy's differential
  evolution, :func:`check` compares in sub-uM the best setting it found with the config's, and
  :func:`holds` judges it (the one-group fraction by its Wilson interval: holds, does not hold,
  or undecided at these runs).

The design score is M_d (eq. 4, the fraction of the k nearest neighbours within D +- eps,
higher is better), the quantity the gain sweep maximised (docs/gain-sweep.md); a setting is
*cohesive* in a model when at least ``min_one_group`` of its runs are one connected group at
the last step (robots linked within the sensing range), the sweep's first criterion.

The modules: :mod:`.study` (settings, runs, responses and the agreement with the ground
truth), :mod:`.intervals` (their bootstrap intervals and verdicts), :mod:`.optimise` (the
optimiser and its check in sub-uM) and :mod:`.report` (the Markdown section).
"""

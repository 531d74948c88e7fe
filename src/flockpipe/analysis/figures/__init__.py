"""Every figure of the paper, one function each, by the level of the models it shows.

- :mod:`.common`: the conventions every figure shares (:func:`~.common.save`, a metric's mean
  and spread over runs against N or k, models side by side; Figures 4, 11, 13, 14 and 15);
- :mod:`.flock`: sub-µM and µM-A, the flock itself (Figures 1-3 and 5, cohesion, the GIF);
- :mod:`.mmc`: µM-C and the mean field (Figures 6-8);
- :mod:`.mmr`: µM-R's neighbourhood (Figures 9 and 10);
- :mod:`.hierarchy`: every level at once (the cost-accuracy map, the design study).

Figure functions are called ``figure_<what>``, take tables (DataFrames) and return a
Matplotlib Figure; they never read files. Importing the package selects the file-only Agg
backend and the shared style before any module draws.
"""

import matplotlib

matplotlib.use("Agg")
matplotlib.rcParams.update(
    {"font.size": 10, "axes.grid": True, "grid.alpha": 0.3, "figure.dpi": 150}
)

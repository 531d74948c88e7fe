"""The analysis of the runs (floor 6 of docs/design.md): statistics and intervals, the
speed-ups of Table 3, the paper's numbers beside ours, the cost-accuracy map, every figure
(:mod:`.figures`) and ``results/summary.md`` (:mod:`.summary`)."""

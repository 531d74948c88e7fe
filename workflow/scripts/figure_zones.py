"""Figure 6: uM-C zones and transition zones to scale, V = mean uM-A robot speed (eq. 8)."""

from flockpipe.analysis.figures import common, mmc
from flockpipe.calibration.transitions import mean_speed
from flockpipe.io import read_table, traj_array
from flockpipe.jobs import job

sm = snakemake  # noqa: F821
with job(sm.log[0]) as log:
    p = sm.params
    V = mean_speed(traj_array(read_table(sm.input.traj, "traj")), p.T, p.k_start)
    log.info("V = %.4f m/s", V)
    fig = mmc.figure_zones(p.D, p.eps, p.R_S, p.R_p, V, p.T)
    common.save(fig, sm.output.png[: -len(".png")])

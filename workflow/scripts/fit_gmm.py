"""GMMs of one N and trajectory from uM-A neighbour positions (Section 5.2.1, Figure 10)."""

import time

from threadpoolctl import threadpool_limits

from flockpipe.calibration.neighbourhood import fit_gmm, neighbour_offsets
from flockpipe.geometry import n_neighbours
from flockpipe.io import read_checked, traj_array, write_table
from flockpipe.jobs import job
from flockpipe.rng import generator

sm = snakemake  # noqa: F821
with job(sm.log[0], sm.threads) as log, threadpool_limits(sm.threads):
    p = sm.params
    traj, n = sm.wildcards.traj, int(sm.wildcards.n)
    t0 = time.perf_counter()
    own = {"controller.D": p.D, "sensing.range": p.radius}
    source, source_meta = read_checked(sm.input.traj, "traj", own, sm.output[0])
    rng = generator(p.seed, "gmm", traj, n)
    points = neighbour_offsets(traj_array(source), p.k_start, p.radius, p.subsample, rng)
    n_ngb = n_neighbours(n, p.D, p.radius)
    log.info("%s N=%d: %d points, K = %d..%d", traj, n, len(points), n_ngb, n)
    table = fit_gmm(
        points,
        n_ngb,
        n,
        p.n_init,
        p.max_iter,
        p.silhouette_sample,
        seed=int(rng.integers(2**31 - 1)),
    )
    table.insert(0, "traj", traj)
    table.insert(1, "n", n)
    table.insert(2, "n_ngb", n_ngb)
    best = int(table.loc[table["selected"], "n_components"].iloc[0])
    wall = time.perf_counter() - t0
    log.info("selected K = %d in %.1f s", best, wall)
    write_table(
        table,
        sm.output[0],
        "gmm",
        traj=traj,
        n=n,
        n_ngb=n_ngb,
        n_points=len(points),
        selected_k=best,
        wall_s=round(wall, 1),
        seed=p.seed,
        k_start=p.k_start,
        fit={"n_init": p.n_init, "max_iter": p.max_iter, "subsample": p.subsample},
        params={**source_meta["params"], **own},
    )

"""Search the controller gains in a cheap model: the largest M_d under the cohesion constraint
(differential evolution), every candidate written with its metrics."""

from flockpipe.calibration.inputs import model_call
from flockpipe.design import optimise
from flockpipe.io import write_table
from flockpipe.jobs import job
from flockpipe.rng import seed_sequence
from flockpipe.scenario import Scenario

sm = snakemake  # noqa: F821
with job(sm.log[0], sm.threads) as log:
    p = sm.params
    model = sm.wildcards.model
    scen = Scenario.from_config(p.scenario, traj=p.traj, ks=(p.k,))
    motor = sm.input.get("calibration") or None
    call = model_call(model, scen, p.n, motor=motor, consumer=sm.output[0])
    scen = call.scenario
    evaluate = optimise.evaluator(model, scen, p.n, p.runs, p.seed, **call.kwargs)
    default = {b["name"]: p.scenario["controller"][b["name"].split(".", 1)[1]] for b in p.bounds}
    de_seed = int(
        seed_sequence(p.seed, "design-optimiser", model, p.n, p.traj).generate_state(1)[0]
    )
    log.info("optimise %s N=%d %s runs=%d bounds=%s", model, p.n, p.traj, p.runs, p.bounds)
    table = optimise.search(
        evaluate, p.bounds, default, p.min_one_group, p.popsize, p.maxiter, de_seed
    )
    meta = {"model": model, "n": p.n, "traj": p.traj, "seed": p.seed, "runs": p.runs}
    write_table(table, sm.output[0], "design_optimiser", params=scen.flat_params(), **meta)
    log.info("%d candidates, chosen:\n%s", len(table), table[table["chosen"]].to_string())

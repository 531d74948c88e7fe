"""The models, one module each, each with the same three functions:

- ``setup(scenario, n_robots, **options) -> Setup``: checks, tables, compiled state;
- ``run(setup, n_runs, seed) -> base.Runs``: the simulation, arrays in and out (Table 3 times it);
- ``simulate(scenario, n_robots, n_runs, seed, **options) -> base.Result``: both, as tables.
"""

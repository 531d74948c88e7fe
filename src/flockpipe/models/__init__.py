"""The models, one module each, all with ``simulate(scenario, n_robots, n_runs, seed, ...) -> Result``."""

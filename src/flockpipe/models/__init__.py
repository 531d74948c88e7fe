"""The models, one module each: ``simulate(scenario, n_robots, n_runs, seed, ...) -> Result``."""

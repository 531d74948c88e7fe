"""flockpipe: multi-level modelling of robot flocks (Baumann & Martinoli, 2023) as a Snakemake pipeline."""

__version__ = "0.1.0"

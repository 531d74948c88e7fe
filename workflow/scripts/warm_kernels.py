"""Compile the numba kernels of every implemented model once (fills the shared on-disk cache)."""

from flockpipe.jobs import job, warm_kernels
from flockpipe.registry import MODELS, model_function

sm = snakemake  # noqa: F821
with job(sm.log[0]):
    available = []
    for name in MODELS:
        try:
            model_function(name)
            available.append(name)
        except NotImplementedError:
            print(f"skip {name}: not implemented")
    warm_kernels(available)

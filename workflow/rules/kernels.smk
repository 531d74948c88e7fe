# Compile numba kernels once before the simulations (see the rule docstring).


rule warm_kernels:
    """Compile every model's numba kernels once into the on-disk cache before the simulations,
    so parallel jobs only read the cache instead of compiling (and writing) it concurrently.
    It runs once per results directory: numba itself invalidates a cache entry whose source
    changed, and its cache writes are atomic (temporary file, then rename), so after a code
    change the worst case is that two jobs compile the same kernel."""
    output:
        touch("results/.kernels/warm.ok"),
    log:
        "logs/warm_kernels/warm.log",
    conda:
        CONDA_ENV
    script:
        "../scripts/warm_kernels.py"

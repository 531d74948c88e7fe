# Local defaults, picked up automatically by Snakemake as the workflow profile.
# On a SLURM cluster use `--workflow-profile profiles/slurm` instead (docs/slurm.md).
# No `cores:` here on purpose: give it on the command line (`snakemake -j2 all`). With `cores` in
# the profile AND -j on the command line, Snakemake 9.27 stopped counting threads: two
# two-thread jobs ran at once on two cores (seen with a toy workflow), which broke the
# nothing-else-running measurement of measure_speedups.
printshellcmds: true
# A job killed mid-run leaves its outputs marked incomplete (artifacts are only ever renamed into
# place once complete); the next run redoes them. After a SIGKILL of snakemake itself, run
# `snakemake --unlock` once first.
rerun-incomplete: true
keep-going: false
latency-wait: 5

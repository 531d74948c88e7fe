# Local defaults, picked up automatically by Snakemake as the workflow profile.
# On a SLURM cluster use `--workflow-profile profiles/slurm` instead (docs/slurm.md).
cores: 2
printshellcmds: true
# A job killed mid-run leaves its outputs marked incomplete (artifacts are only ever renamed into
# place once complete); the next run redoes them. After a SIGKILL of snakemake itself, run
# `snakemake --unlock` once first.
rerun-incomplete: true
keep-going: false
latency-wait: 5

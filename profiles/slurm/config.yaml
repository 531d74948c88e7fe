# flockpipe on a SLURM cluster, through snakemake-executor-plugin-slurm (pip install
# "flockpipe[slurm]" or snakemake-executor-plugin-slurm). Use it instead of profiles/default:
#
#   snakemake --workflow-profile profiles/slurm all
#
# Per-rule needs (threads, mem_mb, runtime in minutes) are set in the rules from measured runs,
# never here. Only what is specific to a cluster lives below; see docs/slurm.md.
executor: slurm
# At most this many SLURM jobs queued or running at once.
jobs: 50
# What `workflow.cores` is in the rules: a rule that takes a whole machine (measure_speedups, the
# Table 3 timings) asks SLURM for this many CPUs. Without it that rule cannot even be parsed
# ("Workflow requires a total number of cores to be defined").
cores: 8
# Jobs run on other nodes: wait this long for their outputs to appear on the shared filesystem.
latency-wait: 60
printshellcmds: true
rerun-incomplete: true
keep-going: true
# A job that SLURM kills (node failure, preemption) is submitted once more before the run fails.
retries: 1

default-resources:
  # Used only by a rule that sets none of its own.
  mem_mb: 2000
  runtime: 30
  # Partition and account are your cluster's: uncomment and fill in, or pass them on the command
  # line (--default-resources slurm_partition=... slurm_account=...).
  # slurm_partition: "<partition>"
  # slurm_account: "<account>"
  # Without slurm_account the plugin tries to guess one with `sacct` and validates it with
  # `sacctmgr`/`sshare`. On a cluster without accounting the guess fails with a warning and jobs
  # are submitted without -A, which is what such a cluster expects.

# Job status: the plugin picks `sacct` when the command exists, which needs SLURM accounting
# (slurmdbd). On a cluster without accounting (`sacct` answers "Slurm accounting storage is
# disabled"), use squeue instead; it only sees a finished job for MinJobAge seconds after it ends,
# so MinJobAge in slurm.conf must be well above the status-check interval (>= 120 s, the plugin
# warns otherwise). The test cluster of .ci/setup_slurm.sh has no accounting and sets
# MinJobAge=600; tests/test_slurm.py passes --slurm-status-command squeue.
# slurm-status-command: squeue
# First status check this many seconds after submission (the plugin's default is 40).
slurm-init-seconds-before-status-checks: 20
# Job names "flockpipe_<run uuid>": easy to find with squeue --name / -u.
slurm-jobname-prefix: flockpipe
# SLURM's own job logs; kept only for failed jobs. Each rule's log: is under logs/ as usual.
slurm-logdir: logs/slurm

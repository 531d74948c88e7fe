# Local defaults, picked up automatically by Snakemake as the workflow profile.
cores: 2
printshellcmds: true
rerun-incomplete: true
keep-going: false
latency-wait: 5

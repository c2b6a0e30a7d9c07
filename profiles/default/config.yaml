# Used automatically by `snakemake` run from the repository root (workflow profile).
cores: 2
rerun-incomplete: true
show-failed-logs: true
printshellcmds: true

# Run the workflow on a SLURM cluster (snakemake-executor-plugin-slurm), from a login node
# with the project's environment active and the repository on a shared file system:
#   snakemake --profile profiles/slurm                                    # the paper run
#   snakemake --profile profiles/slurm --configfile config/sweeps/u_max.yaml
# A dry run (-n) plans the jobs without SLURM tools (no sbatch/sinfo/sacct needed).
# Needs the cluster extra: `make cluster` (pip install -e ".[cluster]").
# The workflow profile profiles/default (cores: 2, ...) still applies; this one adds the
# executor. Tables, figures and sweep summaries run on the login node (`localrules:` in
# workflow/rules/*.smk); everything that synthesizes or simulates is submitted.
executor: slurm
# How Snakemake learns that a job has finished. `squeue` asks slurmctld, which keeps a
# finished job for MinJobAge seconds (300 by default; the plugin falls back to sacct when
# it is under 3 x the first-check delay): it works on clusters without accounting, where
# `sacct` never reports the job and the run waits forever. On a site with accounting
# (slurmdbd; `sacct -X` lists your jobs) set `slurm-status-command: sacct`, which also
# sees jobs older than MinJobAge.
slurm-status-command: squeue
# Jobs run with the Python environment snakemake was started from (shared file system).
# Without one, add `software-deployment-method: conda` (every rule has conda: envs/stt.yaml).
# Jobs in the queue at once (a sweep batch is one job; see sweep.batch_size).
jobs: 50
# Shared file systems can show a finished job's files late.
latency-wait: 60
# A preempted or node-failed job is resubmitted once.
retries: 1
# Keep going with independent jobs when one fails (e.g. one sweep batch).
keep-going: true
# Resources of every submitted job unless set below. runtime in minutes.
# Site-specific, uncomment and fill in:  slurm_account: <account>  slurm_partition: <partition>
default-resources:
  runtime: 10
  mem_mb: 2000
  cpus_per_task: 1
  disk_mb: 1000
# Per rule. The batch job runs its points one after another in one process
# (single-threaded IPOPT and Z3), so 1 CPU; about 0.2 s per (point, method) plus ~2 s
# of start-up, so 30 min is ample for batches of up to a few thousand points.
set-resources:
  sweep_batch:
    runtime: 30
    mem_mb: 3000
    cpus_per_task: 1
    disk_mb: 1000
  sweep_frontier:
    runtime: 10
    mem_mb: 2000
    cpus_per_task: 1
    disk_mb: 1000
  claim_robustness:
    runtime: 15
    mem_mb: 2000
    cpus_per_task: 1
    disk_mb: 1000
  # Monte Carlo over disturbances for the saturated controller (workflow/rules/robustness.smk).
  robustness:
    runtime: 60
    mem_mb: 2000
    cpus_per_task: 1
    disk_mb: 1000

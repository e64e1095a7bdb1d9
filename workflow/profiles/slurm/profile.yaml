# SLURM profile (snakemake-executor-plugin-slurm, `pip install -e '.[cluster]'`):
#   snakemake --profile workflow/profiles/slurm
# Run it on the login node, in the project directory on the shared filesystem; every job
# is an sbatch job running `srun ... python -m snakemake` in the same directory.
#
# Resources: sobol_chunk asks for mem_mb and runtime derived from
# sobol.chunk_size, the time-series rate and simulation.duration / dt (sobol_chunk_* helpers,
# end of workflow/rules/common.smk); every other rule is small and gets the defaults below.
# The site-specific keys (partition, account) are commented out: without them the plugin
# uses the cluster's default partition and tries to guess the account from sacct.
executor: slurm
jobs: 100                    # SLURM jobs queued or running at once
latency-wait: 60             # [s] for outputs to appear on the shared filesystem
rerun-incomplete: true
retries: 1                   # a second try with twice the memory and time (attempt in the helpers)
printshellcmds: true
set-threads:
  sobol_chunk: 2             # numba threads of a chunk job; its cpus_per_task follows
default-resources:
  mem_mb: 2000               # [MB] a small job peaks below 400 MB (benchmarks/*.tsv)
  runtime: 30                # [min]
  cpus_per_task: 1
  # slurm_partition: "<partition>"
  # slurm_account: "<account>"
# Job status: sacct (the plugin's default when it is installed) needs the accounting database
# (slurmdbd). Without one, use squeue, which only sees jobs for MinJobAge seconds after they
# end: MinJobAge (scontrol show config) must be at least 3x the first status check delay.
# slurm-status-command: squeue
# slurm-init-seconds-before-status-checks: 40

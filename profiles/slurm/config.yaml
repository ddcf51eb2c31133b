# SLURM clusters: pip install 'rtvcore[cluster]'; set your account and partition (docs/cluster.md).
# Rule resources (mem_mb, runtime in minutes, threads) map to sbatch --mem, --time,
# --cpus-per-task. Without an accounting database (no sacct) add --slurm-status-command squeue;
# tests/test_slurm.py runs the test study so on a one-node SLURM (scripts/slurm_local.sh).
executor: slurm
jobs: 200
printshellcmds: true
rerun-incomplete: true
latency-wait: 60
retries: 1
default-resources:
  slurm_account: "your_account"
  slurm_partition: "standard"
  mem_mb: 4000
  runtime: 120
  cpus_per_task: 1

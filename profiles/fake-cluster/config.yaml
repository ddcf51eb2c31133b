# The cluster-generic executor with a local fake scheduler (tests only; see profiles/slurm for SLURM).
executor: cluster-generic
cluster-generic-submit-cmd: "bash profiles/fake-cluster/submit.sh"
cluster-generic-status-cmd: "bash profiles/fake-cluster/status.sh"
cluster-generic-cancel-cmd: "bash profiles/fake-cluster/cancel.sh"
jobs: 4
latency-wait: 10
# the stand-in scheduler answers at once: poll every second (snakemake's default is 10 s)
seconds-between-status-checks: 1
rerun-incomplete: true
default-resources:
  mem_mb: 2000
  runtime: 60

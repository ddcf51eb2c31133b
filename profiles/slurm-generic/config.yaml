# SLURM through the cluster-generic executor: sbatch, squeue / scontrol (no sacct needed) and
# scancel, for sites that prefer plain submit scripts to the SLURM plugin (profiles/slurm).
# Run from the project folder (the scripts' paths are relative to it); add your account and
# partition to the sbatch line. Rule resources reach sbatch as --mem, --time, --cpus-per-task.
executor: cluster-generic
cluster-generic-submit-cmd: "sbatch --parsable --job-name=rtv-{rule} --mem={resources.mem_mb} --time={resources.runtime} --cpus-per-task={threads} --output=.snakemake/slurm-generic-%j.log"
cluster-generic-status-cmd: "bash profiles/slurm-generic/status.sh"
cluster-generic-cancel-cmd: "scancel"
jobs: 200
printshellcmds: true
rerun-incomplete: true
latency-wait: 60
retries: 1
default-resources:
  mem_mb: 4000
  runtime: 120

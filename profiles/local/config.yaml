# Default profile: this machine, all its cores, one BLAS thread per job (set in the Snakefile).
cores: all
printshellcmds: true
rerun-incomplete: true
rerun-triggers: [mtime, params, input, software-env, code]
latency-wait: 5
show-failed-logs: true
default-resources:
  mem_mb: 2000
  runtime: 60

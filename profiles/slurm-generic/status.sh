#!/usr/bin/env bash
# Status of a SLURM job for the cluster-generic executor: running, success or failed, from
# squeue, else scontrol (a finished job stays there MinJobAge seconds), else sacct.
id="$1"
state=$(squeue -h -j "$id" -o %T 2>/dev/null | head -1)
if [ -z "$state" ]; then
  state=$(scontrol show job "$id" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -1)
fi
if [ -z "$state" ] && command -v sacct >/dev/null; then
  state=$(sacct -n -X -j "$id" -o State 2>/dev/null | head -1 | tr -d ' +')
fi
case "$state" in
  COMPLETED) echo success ;;
  PENDING|CONFIGURING|RUNNING|COMPLETING|SUSPENDED|REQUEUED|RESIZING|SIGNALING|STAGE_OUT) echo running ;;
  # gone without a record (or failed, cancelled, timed out): failed, so the executor resubmits
  *) echo failed ;;
esac

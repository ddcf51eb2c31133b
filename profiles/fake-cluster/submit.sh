#!/usr/bin/env bash
# A local stand-in for a batch scheduler (sbatch): runs the job script in the background,
# records its exit code, prints a job id. Used by the test suite to exercise the cluster path.
set -euo pipefail
jobscript="${@: -1}"
spool="${FAKE_SCHEDULER_SPOOL:-.fake-scheduler}"
mkdir -p "$spool"
id="$(date +%s%N)-$$"
( bash "$jobscript" > "$spool/$id.out" 2>&1; echo $? > "$spool/$id.exit" ) &
echo "$!" > "$spool/$id.pid"
echo "$id"

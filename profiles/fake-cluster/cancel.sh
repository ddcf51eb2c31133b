#!/usr/bin/env bash
# Cancel fake-scheduler jobs: kill their process groups.
spool="${FAKE_SCHEDULER_SPOOL:-.fake-scheduler}"
for id in "$@"; do
  if [ -f "$spool/$id.pid" ]; then kill "$(cat "$spool/$id.pid")" 2>/dev/null || true; fi
done

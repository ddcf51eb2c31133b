#!/usr/bin/env bash
# Job status for the fake scheduler: running, success or failed.
id="$1"
spool="${FAKE_SCHEDULER_SPOOL:-.fake-scheduler}"
if [ -f "$spool/$id.exit" ]; then
  if [ "$(cat "$spool/$id.exit")" = "0" ]; then echo success; else echo failed; fi
else
  echo running
fi

#!/usr/bin/env bash
# Beside a running campaign: appends "UTC time + line" to WORK/progress-stamped.log each time
# WORK/campaign.log gains a line, so that the run's wall time can be summed across sessions
# (the campaign's own progress lines carry no time). Ends when the campaign does.
# Usage: stamp.sh WORK
cd "${1:?usage: stamp.sh WORK}"
last=$(wc -l < campaign.log)
while pgrep -f "icedrill campaign" > /dev/null; do
  n=$(wc -l < campaign.log)
  if [ "$n" -gt "$last" ]; then
    tail -n $((n - last)) campaign.log | while read -r l; do echo "$(date -u +%FT%TZ) $l"; done \
      >> progress-stamped.log
    last=$n
  fi
  sleep 20
done

#!/usr/bin/env bash
# window.sh CKPT_COPY LABEL STOP: continues a copy of a 1-thread row's checkpoint twice over
# the same window (to simulated time STOP), plain and with --thaw, one after the other, 1
# thread; series to CSV; compare.py LABEL T0 reads the pair. Run it in a folder whose
# .icedrill-cache holds the row's settled bed (session 24: a link to the row's own), so that
# the restart finds the bed the checkpoint ran over. ICEDRILL: the binary (a build with --thaw).
set -euo pipefail
ck=$1; label=$2; stop=$3
bin=${ICEDRILL:-icedrill}
here=$(cd "$(dirname "$0")" && pwd)
python3 "$here/../../../../../scripts/checkpoint-scenario.py" "$ck" "$label.json"
for mode in plain thaw; do
  extra=""; [ $mode = thaw ] && extra="--thaw"
  start=$(date -u +%FT%TZ)
  $bin simulate -s $label.json --restart "$ck" --stop-time "$stop" --threads 1 --json \
    -o $label-$mode.h5 --series-csv $label-$mode.csv $extra > $label-$mode.json 2> $label-$mode.err
  echo "$label $mode $start $(date -u +%FT%TZ)" >> windows.log
done

#!/usr/bin/env bash
# window.sh CKPT_COPY LABEL STOP: continues a copy of a 1-thread row's checkpoint twice over
# the same window (to simulated time STOP), plain and with --thaw, one after the other, 1
# thread; series to CSV; compare.py LABEL T0 reads the pair. Run it in a folder whose
# .icedrill-cache holds the row's settled bed (session 24: a link to the row's own), so that
# the restart finds the bed the checkpoint ran over. ICEDRILL: the binary (a build with --thaw).
set -euo pipefail
ck=$1; label=$2; stop=$3
bin=${ICEDRILL:-icedrill}
python3 - "$ck" "$label.json" <<'PY'
import struct, sys
b = open(sys.argv[1], 'rb').read(1 << 20)
m = b"icedrill-checkpoint 1\n"
assert b.startswith(m)
n = struct.unpack_from('<Q', b, len(m))[0]
open(sys.argv[2], 'wb').write(b[len(m) + 8:len(m) + 8 + n])
PY
for mode in plain thaw; do
  extra=""; [ $mode = thaw ] && extra="--thaw"
  start=$(date -u +%FT%TZ)
  $bin simulate -s $label.json --restart "$ck" --stop-time "$stop" --threads 1 --json \
    -o $label-$mode.h5 --series-csv $label-$mode.csv $extra > $label-$mode.json 2> $label-$mode.err
  echo "$label $mode $start $(date -u +%FT%TZ)" >> windows.log
done

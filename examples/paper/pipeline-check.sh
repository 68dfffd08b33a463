#!/usr/bin/env bash
# Runs the reference campaign's whole pipeline (docs/validation.md, "What runs") on a
# miniature of reference.json in seconds: the same 54-lane calibration design, map, heat model
# and drill, but a 12 mm bed of 2-2.4 mm spheres (about 240) and 0.1 s of fast drilling, a
# dwell and a short lift. Checks that every step after the long run works — the 54 lanes' run
# file, results.csv, calibrate.py, icedrill fit — before (or without) waiting for the real one.
# The numbers mean nothing physically (0.1 s, not 80 s; the responses are taken at 0.1 s and
# renamed @80s for calibrate.py). It does not reach the real run's sizes: icedrill a247632,
# which cannot write the real 54-lane run file (its results attribute is over 64 KiB; fixed in
# 8eef053, test SimulateCli.ManyLanesFitTheRunFile), passes this check.
# Usage: examples/paper/pipeline-check.sh [WORK_FOLDER]   (ICEDRILL=path to override)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
icedrill=${ICEDRILL:-$here/../../build/bin/icedrill}
work=${1:-$(mktemp -d)}
mkdir -p "$work"
cd "$work"
python3 - "$here" <<'PY'
import json, sys
here = sys.argv[1]
d = json.load(open(f"{here}/reference.json"))
d["name"] = "miniature of the reference scenario (pipeline check)"
d["bed"]["depth_mm"] = 12
d["bed"]["zones"] = [{"outer_radius_mm": 22.5, "radius_min_mm": 2.0, "radius_max_mm": 2.4}]
d["bed"]["settle"]["max_time_s"] = 0.6
d["bed"]["cache_dir"] = "cache"
d["protocol"]["phases"] = [{"type": "drill", "duration_s": 0.1, "feed_mm_per_min": 3000},
                           {"type": "dwell", "duration_s": 0.01},
                           {"type": "lift", "height_mm": 0.2, "speed_mm_per_min": 600}]
d["output"] = {"series_interval_s": 0.01, "snapshot_interval_s": 0.05,
               "checkpoint_interval_s": 0.05}
d["heat"]["probe_interval_s"] = 0.01
json.dump(d, open("mini.json", "w"), indent=1)
m = json.load(open(f"{here}/map.json"))
m["times_s"] = [0.1]
json.dump(m, open("map.json", "w"), indent=1)
PY
"$icedrill" design ccd --factors "$here/factors.json" --alpha rotatable --center 6 -o design.csv \
  > /dev/null
python3 "$here/calibration-design.py" design.csv > design-calibration.csv
rm -rf out
"$icedrill" campaign -d design-calibration.csv -s mini.json -m map.json -o out --threads 1 \
  > campaign.log 2>&1
sed -i '1s/@0\.1s/@80s/g' out/results.csv
python3 "$here/calibrate.py" out/results.csv "$here/table4-runs-10-14-exchanged.csv" out \
  > calibrate.log
for r in bit_c@80s; do
  "$icedrill" fit --data out/results-calibrated.csv --factors "$here/factors.json" --response "$r" \
    > "fit-$r.txt"
done
for f in out/run-000.h5 out/results.csv out/results-calibrated.csv out/calibration.json \
         fit-bit_c@80s.txt; do
  [ -s "$f" ] || { echo "pipeline-check: $f missing or empty" >&2; exit 1; }
done
lanes=$(python3 -c "import csv; print(len(list(csv.DictReader(open('out/results.csv')))))")
echo "pipeline-check: ok in $work (results.csv rows: $lanes; run-000.h5, calibration, fit written)"

#!/usr/bin/env bash
# Continues (or starts) the reference-CCD campaign of docs/validation.md in a work folder
# outside the repository, from the state saved in this folder (save.sh), with icedrill built
# from the commit the campaign started with (state/COMMIT), so that every piece of the run
# comes from the same code. Runs in the background; progress goes to WORK/campaign.log.
# Usage: examples/paper/campaign-state/resume.sh WORK_FOLDER [THREADS] [STATE]
# STATE names the saved state in this folder: state (the first campaign, default) or state-gr
# (the CCD at the calibrated drill-contact modulus, gr-design.py). STATE/DESIGN names the
# design script (default calibration-design.py), STATE/SCENARIO the scenario (a path under
# examples/paper/, default reference.json; the convergence rows name convergence/<row>.json).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../../.." && pwd)
work=${1:?usage: resume.sh WORK_FOLDER [THREADS] [STATE]}
threads=${2:-2}
st="$here/${3:-state}"
[ -d "$st" ] || { echo "resume.sh: no saved state $st" >&2; exit 2; }
design_script=$(cat "$st/DESIGN" 2>/dev/null || echo calibration-design.py)
scenario=$(cat "$st/SCENARIO" 2>/dev/null || echo reference.json)
mkdir -p "$work/out"
work=$(cd "$work" && pwd)
if pgrep -f "icedrill campaign .* -o $work/out" > /dev/null; then
  echo "resume.sh: a campaign into $work/out is already running" >&2; exit 2
fi
commit=$(cat "$st/COMMIT" 2>/dev/null || git -C "$repo" rev-parse HEAD)
# The binary, built once per work folder from that commit (a git worktree of this repository).
if [ ! -x "$work/icedrill" ]; then
  src="$work/src"
  [ -d "$src" ] || git -C "$repo" worktree add --detach "$src" "$commit"
  bash "$repo/scripts/install-deps.sh"
  cmake -S "$src" -B "$src/build" -G Ninja -DCMAKE_BUILD_TYPE=Release > "$work/build.log"
  cmake --build "$src/build" --target icedrill -j "$(nproc)" >> "$work/build.log"
  cp "$src/build/bin/icedrill" "$work/icedrill"
fi
echo "$commit" > "$work/COMMIT"
echo "$design_script" > "$work/DESIGN"
echo "$scenario" > "$work/SCENARIO"
[ -f "$st/HISTORY" ] && [ ! -f "$work/HISTORY" ] && cp "$st/HISTORY" "$work/HISTORY"
# Inputs: those of the repository at that commit.
for f in map.json factors.json calibrate.py "$design_script" table4-runs-10-14-exchanged.csv; do
  git -C "$repo" show "$commit:examples/paper/$f" > "$work/$f"
done
git -C "$repo" show "$commit:examples/paper/$scenario" > "$work/scenario.json"
cd "$work"
if [ ! -f design-calibration.csv ]; then
  ./icedrill design ccd --factors factors.json --alpha rotatable --center 6 -o design.csv > /dev/null
  python3 "$design_script" design.csv > design-calibration.csv
fi
# The saved state: fingerprints, journal entries and the last checkpoint.
if [ -f "$st/campaign.json" ] && [ ! -f out/campaign.json ]; then
  cp "$st/campaign.json" out/
  [ -d "$st/runs" ] && mkdir -p out/runs && cp "$st"/runs/*.json out/runs/
  [ -f "$st/campaign.log" ] && cp "$st/campaign.log" campaign.log
  [ -f "$st/progress-stamped.log" ] && cp "$st/progress-stamped.log" .
  for x in "$st"/*.checkpoint.xz; do
    [ -e "$x" ] && xz -dc "$x" > "out/$(basename "${x%.xz}")"
  done
fi
rm -f out/*.h5.tmp.*
# OpenMP waits by spinning (the default): about 25 % faster than OMP_WAIT_POLICY=passive on
# the idle 2-core machine. Beside other heavy work, pause it (kill -STOP / -CONT) instead.
cmd=(./icedrill campaign -d design-calibration.csv -s scenario.json -m map.json -o "$work/out"
     --threads "$threads" --resume)
if [ -n "${RESUME_DRY:-}" ]; then echo "prepared $work; would run: ${cmd[*]}"; exit 0; fi
nohup ./icedrill campaign -d design-calibration.csv -s scenario.json -m map.json -o "$work/out" \
  --threads "$threads" --resume >> campaign.log 2>&1 &
pid=$!
sleep 2
# One stamper per work folder (one left from a campaign killed and resumed at once goes on).
pgrep -f "stamp.sh $work\$" > /dev/null || nohup "$here/stamp.sh" "$work" > /dev/null 2>&1 &
echo "campaign running (pid $pid) in $work; progress in $work/campaign.log"

#!/usr/bin/env bash
# Packs the resumable state of a reference-CCD campaign folder into this folder, so that the
# campaign can continue on another machine (docs/validation.md, "Running it across sessions").
# Usage: examples/paper/campaign-state/save.sh CAMPAIGN_WORK_FOLDER [STATE]   (STATE: state, state-gr)
# The work folder is the one resume.sh made: inputs, COMMIT, campaign.log and out/.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
work=${1:?usage: save.sh CAMPAIGN_WORK_FOLDER [STATE]}
st="$here/${2:-state}"
[ -f "$work/out/campaign.json" ] || { echo "save.sh: $work/out/campaign.json not found: not a campaign work folder" >&2; exit 2; }
tmp=$(mktemp -d "$here/.save.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
cp "$work/COMMIT" "$work/out/campaign.json" "$tmp/"
for f in HISTORY DESIGN SCENARIO; do cp "$work/$f" "$tmp/" 2>/dev/null || true; done
cp "$work/campaign.log" "$tmp/campaign.log" 2>/dev/null || true
# Checkpoint lines with the UTC time they appeared (wall-time accounting across sessions).
cp "$work/progress-stamped.log" "$tmp/" 2>/dev/null || true
if compgen -G "$work/out/runs/*.json" > /dev/null; then
  mkdir -p "$tmp/runs" && cp "$work"/out/runs/*.json "$tmp/runs/"
fi
# The checkpoint is copied first and compressed from the copy: the running campaign renames a
# new one into place every 2 s of simulated time, never writes one in place.
ck=$(ls "$work"/out/run-*.h5.checkpoint 2>/dev/null | head -1 || true)
if [ -n "$ck" ]; then
  cp "$ck" "$tmp/$(basename "$ck")"
  xz -T1 -6 "$tmp/$(basename "$ck")"
fi
rm -rf "$st"
mv "$tmp" "$st"
trap - EXIT
chmod 755 "$st"
echo "saved: $(ls "$st" | tr '\n' ' ')"
du -sh "$st"

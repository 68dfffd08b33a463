#!/usr/bin/env bash
# The README's main job: `icedrill demo -o demo-out` (the embedded default end to end; open
# demo-out/report.md afterwards). A demo-out folder left by an earlier demo is replaced.
set -euo pipefail
bin=${1:-build/bin/icedrill}
out=${DEMO_OUT:-demo-out}
# `icedrill demo --help` without a demo subcommand prints the root help and exits 0, so look
# for the demo subcommand's own usage line.
if "$bin" demo --help 2>/dev/null | grep -q '^Usage: .*icedrill demo'; then
  if [ -f "$out/scenario.json" ] && grep -q '"icedrill demo' "$out/scenario.json"; then
    rm -rf "$out"
  fi
  exec "$bin" demo -o "$out" --threads "${DEMO_THREADS:-2}"
fi
exec "$bin" design ccd --factors examples/paper/factors.json --alpha rotatable --center 6

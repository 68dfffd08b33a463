#!/usr/bin/env bash
# The README's main job. Runs `icedrill demo` when that subcommand exists; until then it
# prints the seed paper's 30-run central composite design.
set -euo pipefail
bin=${1:-build/bin/icedrill}
# `icedrill demo --help` without a demo subcommand prints the root help and exits 0, so look
# for the demo subcommand's own usage line.
if "$bin" demo --help 2>/dev/null | grep -q '^Usage: .*icedrill demo'; then
  exec "$bin" demo -o demo-out
fi
exec "$bin" design ccd --factors examples/paper/factors.json --alpha rotatable --center 6
